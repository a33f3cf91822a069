"""The ray caster: reads a file of spheres, casts the scene and writes the
image, image.ppm (P3) in the current directory unless -o names another file.

    python ray_caster.py <filename> [flags]

The flags, the --compare mode and the exit codes are in commandline.HELP
(python ray_caster.py --help).

Each line of the scene file is one sphere: eleven numbers,
x y z radius r g b ambient diffuse specular roughness. A line that is not
exactly eleven finite numbers is reported and skipped.

The image is written to a temporary file beside the output and renamed over
it only when complete, so that a run that fails or is interrupted leaves the
previous image as it was. Every problem ends in one line on standard error.
"""

import contextlib
import errno
import math
import os
import re
import signal
import stat
import sys
import tempfile
import time

import commandline
from engine import exact, image, render
from commandline import shown
from data import Color, Finish, Light, Point, Sphere

# The eleven numbers of a sphere line, in order.
SPHERE_FIELDS = 11

# A scene line longer than this cannot be a sphere a person wrote; it is
# reported as malformed without being held in memory whole.
MAX_LINE = 1 << 16

EXIT_OK, EXIT_ERROR, EXIT_USAGE = 0, 1, 2
EXIT_HUNG_UP, EXIT_INTERRUPTED, EXIT_TERMINATED = 129, 130, 143


class RayCasterError(Exception):
    """A problem that stops the program with a one-line message."""


class Stopped(BaseException):
    """A signal that ends the run arrived (a BaseException, like
    KeyboardInterrupt, so that only the cleanup code sees it on its way
    out). message and code are what main says and returns for it."""

    def __init__(self, signum):
        super().__init__(signum)
        self.message, self.code = _STOPS.get(signum, ('terminated', EXIT_TERMINATED))


# What each ending signal prints, and the exit code: 128 + its number.
_STOPS = {signal.SIGINT: ('interrupted', EXIT_INTERRUPTED),
          signal.SIGTERM: ('terminated', EXIT_TERMINATED)}
if hasattr(signal, 'SIGHUP'):
    _STOPS[signal.SIGHUP] = ('hung up', EXIT_HUNG_UP)


def cannot(verb, name, error):
    """Return the message for a file that cannot be read or written:
    'cannot VERB NAME: reason', the reason from the OSError or ValueError."""
    reason = getattr(error, 'strerror', None) or error
    return 'cannot %s %s: %s' % (verb, shown(name), reason)


# ---------------------------------------------------------------- the scene

def sphere_from_line(line):
    """Return the Sphere a scene line describes, or None when the line is
    not exactly eleven finite numbers."""
    numbers = sphere_numbers(line)
    if numbers is None:
        return None
    x, y, z, radius, r, g, b, ambient, diffuse, specular, roughness = numbers
    return Sphere(Point(x, y, z), radius, Color(r, g, b),
                  Finish(ambient, diffuse, specular, roughness))


def sphere_numbers(line):
    """Return the eleven numbers of a scene line as a list of floats, or
    None when the line is not exactly eleven finite numbers. The list is a
    plain list for a moderate line (see exact.MODERATE_LENGTH), else one
    with .words."""
    words = line.split()
    if (len(words) != SPHERE_FIELDS
            or commandline.NUMBERS_LINE.fullmatch(line) is None):
        return None
    try:
        numbers = [float(word) for word in words]
    except ValueError:  # such as "1e", "+-1" or "."
        return None
    # A moderate line (exact.MODERATE_LENGTH): every number finite and under
    # 2**20 in size (the hypotenuse is at least the largest size, inf for an
    # inf), no exponent, not long.
    if math.hypot(*numbers) < _TEXT_ABOVE and not ('e' in line or 'E' in line
                                                   or len(line) > _MODERATE_LENGTH):
        return numbers
    # Finite (1e400 overflows to inf; the characters allow no nan), and,
    # for exact.py, beyond what its doubles hold or not.
    largest, least = max(numbers), min(numbers)
    if not (largest < math.inf and least > -math.inf):
        return None
    return _NotModerate(numbers, words if exact.keeps_text(largest, least, numbers, line)
                        else None)


_TEXT_ABOVE, _MODERATE_LENGTH = exact.TEXT_ABOVE, exact.MODERATE_LENGTH


class _NotModerate(list):
    """The numbers of a scene line that is not moderate (see
    exact.MODERATE_LENGTH), and .words: its decimal words where they say
    more than its doubles (exact.keeps_text), else None."""

    def __init__(self, numbers, words):
        super().__init__(numbers)
        self.words = words


def scene_lines(stream):
    """Yield the lines of a binary stream as text, with None in place of a
    line longer than MAX_LINE bytes (which is read past, not kept).

    A line ends at \\n, \\r\\n or a lone \\r (as old Mac editors wrote), and
    a UTF-8 byte-order mark at the start is dropped. Bytes that are not
    ASCII cannot be part of a number, so the one-to-one latin-1 decoding
    keeps every line and leaves such a line malformed."""
    pending = _start_of(stream)
    skipping = False  # past a line too long to keep, up to its end
    while True:
        block = stream.read(_READ_BLOCK)
        data = pending + block
        if block:
            end = max(data.rfind(b'\n'), data.rfind(b'\r', 0, len(data) - 1))
            complete, pending = data[:end + 1], data[end + 1:]
        else:
            complete, pending = data, b''
        lines = complete.splitlines()
        if skipping and lines:
            del lines[0]  # the rest of the long line
            skipping = False
        for line in lines:
            yield None if len(line) > MAX_LINE else line.decode('latin-1')
        if len(pending) > MAX_LINE:
            if not skipping:
                yield None
            pending, skipping = b'', True
        if not block:
            return


# Scene files are read in blocks of this many bytes.
_READ_BLOCK = 1 << 16
_BYTE_ORDER_MARK = b'\xef\xbb\xbf'


def _start_of(stream):
    """Return the first bytes of stream with a UTF-8 byte-order mark
    dropped (reading until three bytes are in, or the stream ends)."""
    start = b''
    while len(start) < len(_BYTE_ORDER_MARK):
        more = stream.read(len(_BYTE_ORDER_MARK) - len(start))
        if not more:
            break
        start += more
    return start[len(_BYTE_ORDER_MARK):] if start == _BYTE_ORDER_MARK else start


def read_spheres(lines, warn):
    """Return the spheres of the scene lines, in order, as a compact
    render.SphereArray, calling warn with a message for each line that is
    not a sphere (lines count from 1)."""
    spheres, count = render.SphereArray(), 0
    for number, line in enumerate(lines, 1):
        numbers = None if line is None else sphere_numbers(line)
        if numbers is None:
            warn('malformed sphere on line %d ... skipping' % number)
            continue
        if type(numbers) is list:  # a moderate line
            spheres.extend(numbers, None, True)
        else:
            spheres.extend(numbers, numbers.words)
        count += 1
        if count % _ROOM_EVERY == 0:
            render.check_room(count, more=True)  # not read on for ever
    render.check_room(len(spheres))
    return spheres


# While a scene is read, whether its plan will fit is asked every this
# many spheres.
_ROOM_EVERY = 1 << 16


def load_scene(filename, warn):
    """Return the spheres in the file filename; raise RayCasterError when it
    cannot be read."""
    try:
        with open(filename, 'rb') as scene, render.collector_paused():
            return read_spheres(scene_lines(scene), warn)
    except render.NoRoom as error:
        raise RayCasterError('%s: %s' % (shown(filename), error))
    except (OSError, ValueError) as error:  # ValueError: "embedded null byte"
        raise RayCasterError(cannot('read', filename, error))


# ---------------------------------------------------------------- the output

@contextlib.contextmanager
def replacing(path):
    """Yield a binary stream whose bytes take the place of the file path
    only when the block ends without an exception; until then path stays as
    it was, and on failure the temporary file is removed. Raise OSError when
    the output cannot be written.

    - A regular file is written to a temporary file beside it, flushed to
      disk and renamed over it. Symbolic links are followed to the file
      they name.
    - A file with other hard links, or in a directory this process may not
      write (where the file itself is writable), is written to a complete
      temporary file first and then copied into place, so that every name
      sees the new image; signals wait during the copy.
    - A file this process may not write is refused, as the shell refuses
      "> file".
    - A descriptor (/dev/stdout, /dev/fd/N) is written through, and
      anything else that is not a regular file (a device, a pipe) is
      written directly: there is nothing to keep."""
    if '\0' in path:
        raise OSError(errno.EINVAL, 'a file name cannot hold a NUL character')
    descriptor = _descriptor_named(path)
    if descriptor is not None:
        with os.fdopen(os.dup(descriptor), 'wb') as stream:
            yield stream
        return
    target = os.path.realpath(path)
    try:
        status = os.stat(target)
    except FileNotFoundError:
        status = None
    if status is not None and stat.S_ISDIR(status.st_mode):
        raise IsADirectoryError(errno.EISDIR, 'Is a directory')
    if status is not None and not stat.S_ISREG(status.st_mode):
        with open(target, 'wb') as stream:
            yield stream
        return
    if status is not None and not os.access(target, os.W_OK):
        raise PermissionError(errno.EACCES, 'Permission denied')
    directory, name = os.path.split(target)
    writable = os.access(directory, os.W_OK | os.X_OK)
    in_place = status is not None and (status.st_nlink > 1 or not writable)
    temporary = _temporary_file(name, directory if writable or not in_place
                                else tempfile.gettempdir())
    renamed = False
    try:
        with open(temporary, 'wb') as stream:
            yield stream
            stream.flush()
            os.fsync(stream.fileno())
        if in_place:
            _copy_in_place(temporary, target)
        else:
            os.chmod(temporary, _mode_for(target))
            os.replace(temporary, target)
            renamed = True
    finally:
        if not renamed:  # a second signal must not leave it behind
            with render.signals_held(), contextlib.suppress(OSError):
                os.unlink(temporary)


def _descriptor_named(path):
    """Return the file descriptor that path names (/dev/stdout, /dev/fd/1,
    /proc/self/fd/1 and links to them), or None for any other path."""
    own = r'/dev/fd/(\d+)|/proc/(?:self|%d)/fd/(\d+)' % os.getpid()
    for _ in range(8):  # links to links, up to a point
        named = re.fullmatch(own, path)
        if named:
            return int(named.group(1) or named.group(2))
        if not os.path.islink(path):
            return None
        path = os.path.join(os.path.dirname(path), os.readlink(path))
    return None


def _temporary_file(name, directory):
    """Create an empty temporary file for the output name in directory and
    return its path: '.NAME.XXXXXXXX.tmp', NAME shortened where the whole
    would be longer than a file name may be there. Signals wait while it
    is made, so that the caller learns of every file it leaves."""
    encoded = os.fsencode(name)
    try:
        longest = os.pathconf(directory, 'PC_NAME_MAX')
    except (OSError, ValueError):
        longest = 255
    room = longest - len(b'..') - len(b'.tmp') - 8  # mkstemp adds 8 letters
    prefix = '.%s.' % os.fsdecode(encoded[:max(0, room)])
    try:
        with render.signals_held():
            descriptor, temporary = tempfile.mkstemp(prefix=prefix, suffix='.tmp',
                                                     dir=directory)
            os.close(descriptor)
    except OSError as error:
        raise OSError(error.errno, 'cannot create a file in %s: %s'
                      % (shown(directory), error.strerror)) from None
    return temporary


def _copy_in_place(temporary, target):
    """Copy the complete file temporary over the contents of target, which
    keeps its links, owner and permissions; raise OSError, before changing
    target, when its file system has no room for the new contents."""
    size = os.path.getsize(temporary)
    room = os.statvfs(os.path.dirname(target))
    if size > room.f_bavail * room.f_frsize + os.path.getsize(target):
        raise OSError(errno.ENOSPC, 'No space left on device')
    with render.signals_held(), open(temporary, 'rb') as source:
        descriptor = os.open(target, os.O_WRONLY)
        try:
            while True:
                block = source.read(1 << 20)
                if not block:
                    break
                view = memoryview(block)
                while view:
                    view = view[os.write(descriptor, view):]
            os.ftruncate(descriptor, size)
            os.fsync(descriptor)
        finally:
            os.close(descriptor)


def _mode_for(target):
    """Return the permissions the output gets: those of the file it
    replaces, else what the umask leaves of rw-rw-rw-."""
    try:
        return os.stat(target).st_mode & 0o7777
    except OSError:
        umask = os.umask(0)
        os.umask(umask)
        return 0o666 & ~umask


def write_image(stream, plan, jobs, kind, progress):
    """Render plan to the binary stream as P3 text or, for kind 'png', a
    PNG, calling progress(rows done) after each block of rows."""
    if kind == 'png':
        writer = image.PngWriter(stream, plan.width, plan.height)
        chunks = render.cast_chunks(plan, image.PNG_DATA, jobs)
        with contextlib.closing(chunks):
            for rows, data in chunks:
                writer.write(data)
                progress(rows)
        writer.close()
        return
    stream.write(image.p3_header(plan.width, plan.height).encode('ascii'))
    chunks = render.cast_chunks(plan, image.P3_TEXT, jobs)
    with contextlib.closing(chunks):
        for rows, text in chunks:
            stream.write(text.encode('ascii'))
            progress(rows)


def image_kind(path):
    """Return 'png' for a name ending in .png (any case), else 'ppm'."""
    return 'png' if path.lower().endswith('.png') else 'ppm'


# The progress line appears once a render has run this many seconds; the
# environment variable RAY_CASTER_PROGRESS_AFTER sets another (0: from the
# first block of rows on).
PROGRESS_AFTER = 0.5
# It is redrawn at most once in this many seconds.
_PROGRESS_EVERY = 0.1


class Progress:
    """A one-line progress display on a terminal: percent, rows, elapsed
    time and an estimate of what is left, shown once a render has run for
    progress_after() seconds, updated in place at most ten times a second,
    cleared at the end. It prints nothing when the stream is not a
    terminal."""

    def __init__(self, stream, total, active):
        self.stream, self.total = stream, total
        self.active = active and _is_terminal(stream)
        self.after = progress_after()
        self.start = time.monotonic()
        self.shown = None  # when the line was last drawn
        self.visible = False

    def __call__(self, rows):
        if not self.active or rows >= self.total:
            return
        now = time.monotonic()
        elapsed = now - self.start
        if elapsed < self.after or (self.shown is not None
                                    and now - self.shown < _PROGRESS_EVERY):
            return
        left = elapsed * (self.total - rows) / max(rows, 1)
        self.stream.write('\rrendering %3d%%  %d/%d rows  %s elapsed, about %s left'
                          % (100 * rows // self.total, rows, self.total,
                             _clock(elapsed), _clock(left)) + '\033[K')
        self.stream.flush()
        self.shown, self.visible = now, True

    def clear(self):
        """Remove the line, if it was shown."""
        if self.visible:
            self.stream.write('\r\033[K')
            self.stream.flush()
            self.visible = False


def progress_after():
    """Return the seconds after which a render shows its progress line:
    RAY_CASTER_PROGRESS_AFTER when it is a number of seconds (0 or more),
    else PROGRESS_AFTER."""
    value = commandline.parse_number(os.environ.get('RAY_CASTER_PROGRESS_AFTER', ''))
    return PROGRESS_AFTER if value is None or value < 0 else value


def _is_terminal(stream):
    """Return True when stream is a terminal."""
    try:
        return stream.isatty()
    except (AttributeError, ValueError):
        return False


def _clock(seconds):
    """Return seconds as m:ss."""
    return '%d:%02d' % divmod(int(seconds), 60)


def render_image(settings, spheres, warn):
    """Render the scene to settings.output; raise OSError when it cannot be
    written."""
    start = time.monotonic()
    scene = prepared_scene(settings, spheres)
    x, y, z, r, g, b = scene.light
    plan = render.ScenePlan(*scene.view, Point(*scene.eye), scene.spheres,
                            Color(*scene.ambient), Light(Point(x, y, z), Color(r, g, b)),
                            plane_z=scene.plane_z)
    progress = Progress(sys.stderr, plan.height, not settings.quiet)
    try:
        with replacing(settings.output) as stream:
            write_image(stream, plan, settings.jobs,
                        image_kind(settings.output), progress)
    finally:
        progress.clear()
    if not settings.quiet and _is_terminal(sys.stderr):
        warn('wrote %s: %d x %d, %d sphere%s, %.2f s'
             % (settings.output, plan.width, plan.height, len(spheres),
                '' if len(spheres) == 1 else 's', time.monotonic() - start))


# ---------------------------------------------------------------- compare

def open_image(path, files):
    """Return a PpmReader of the file path, which files (an ExitStack)
    closes; raise RayCasterError when it cannot be opened or its header
    read, image.ImageError (naming it) when it is not a PPM image."""
    try:
        stream = files.enter_context(open(path, 'rb'))
        status = os.fstat(stream.fileno())
    except (OSError, ValueError) as error:
        raise RayCasterError(cannot('read', path, error))
    size = status.st_size if stat.S_ISREG(status.st_mode) else None
    return image.PpmReader(stream, size, shown(path))


class _Unreported(Exception):
    """Standard output could not take the comparison's report."""


def compare_images(settings, say, warn):
    """Compare the two images settings names, as streams, saying the first
    differing pixels as they are found and then the result, and writing the
    picture of where they differ to settings.output if it names a file;
    return the exit code: 0 the same, 1 they differ, 2 they could not be
    compared or the result not reported."""
    first, second = settings.compare

    def report(column, row, pixel, other):
        if not say('(%d, %d): %s has %d %d %d, %s has %d %d %d   [--explain %d %d]'
                   % ((column, row, shown(first)) + pixel + (shown(second),) + other
                      + (column, row))):
            raise _Unreported()

    try:
        with contextlib.ExitStack() as files:
            if settings.output is not None:
                _refuse_overwriting(settings.output, [first, second])
            a, b = open_image(first, files), open_image(second, files)
            if (a.width, a.height) != (b.width, b.height):
                reported = say('the sizes differ: %s is %d x %d, %s is %d x %d'
                               % (shown(first), a.width, a.height,
                                  shown(second), b.width, b.height))
                return EXIT_ERROR if reported else EXIT_USAGE
            if settings.output is None:
                pixels, largest = image.compare(a, b, report=report)
            else:
                with replacing(settings.output) as stream:
                    picture = image.PictureWriter(stream, a.width, a.height,
                                                  image_kind(settings.output))
                    pixels, largest = image.compare(a, b, picture, report)
                    picture.close()
    except (RayCasterError, image.ImageError) as error:
        warn('ray_caster: %s' % error)
        return EXIT_USAGE
    except OSError as error:
        warn('ray_caster: ' + cannot('write', settings.output, error))
        return EXIT_USAGE
    except _Unreported:
        return EXIT_USAGE
    if pixels == 0:
        summary = 'identical: %d x %d' % (a.width, a.height)
    else:
        summary = ('%d x %d: %d pixel%s, largest channel difference %d'
                   % (a.width, a.height, pixels,
                      ' differs' if pixels == 1 else 's differ', largest))
    if pixels:
        summary += ('\nhow the renderer makes a pixel, step by step: python ray_caster.py '
                    '<scene> [flags that made the image] --explain COLUMN ROW')
    if not say(summary):
        return EXIT_USAGE
    return EXIT_OK if pixels == 0 else EXIT_ERROR


def _refuse_overwriting(output, inputs):
    """Raise RayCasterError when output is one of the input files (writing
    it would destroy what is being read)."""
    for name in inputs:
        with contextlib.suppress(OSError, ValueError):
            if os.path.samefile(output, name):
                raise RayCasterError('%s is the input %s: choose another -o'
                                     % (output, name))


# ---------------------------------------------------------------- main

def prepared_scene(settings, spheres):
    """Return the exact.Scene both renderers take: the one read, or rebuilt
    from its decimal text where exact.needs_preparing says so."""
    return exact.prepare(settings.view, settings.eye, settings.light,
                         settings.ambient, spheres, settings.texts)


def explain_pixel(settings, spheres, say):
    """Say how the pixel settings.explain of the scene is made, step by
    step (explain.py), from the scene as the renderers take it; return the
    exit code."""
    from engine import explain  # only this mode needs it (every run compiles what it imports)
    scene = prepared_scene(settings, spheres)
    column, row = settings.explain
    # prepare returns the very spheres read unless it rebuilt the scene.
    lines = explain.explain_pixel(scene, column, row, scene.spheres is not spheres)
    return EXIT_OK if say('\n'.join(lines)) else EXIT_ERROR


def run(argv, warn):
    """Do what argv asks; return the exit code."""
    try:
        settings = commandline.parse_arguments(argv)
    except commandline.UsageError as error:
        warn(str(error) if str(error).startswith('usage') else
             'ray_caster: %s' % error)
        return EXIT_USAGE
    if settings.mode == 'help':
        return EXIT_OK if say(commandline.HELP) else EXIT_ERROR
    for warning in settings.warnings:
        warn('ray_caster: ' + warning)
    if settings.mode == 'compare':
        return compare_images(settings, say, warn)
    try:
        _refuse_overwriting(settings.output, [settings.filename])
        spheres = load_scene(settings.filename, warn)
        if not spheres:
            warn('ray_caster: %s holds no spheres; the image is all background'
                 % settings.filename)
        if settings.mode == 'explain':
            return explain_pixel(settings, spheres, say)
        render_image(settings, spheres, warn)
    except RayCasterError as error:
        warn('ray_caster: %s' % error)
        return EXIT_ERROR
    except OSError as error:
        warn('ray_caster: ' + cannot('write', settings.output, error))
        return EXIT_ERROR
    except MemoryError:
        warn('ray_caster: out of memory rendering %s' % shown(settings.filename))
        return EXIT_ERROR
    return EXIT_OK


def main(argv=None):
    """Run the ray caster on argv (the arguments after the program name,
    sys.argv[1:] by default) and return the exit code. Ctrl-C, SIGTERM and
    a closed terminal (SIGHUP) end it after the cleanup with one line and
    130, 143 or 129; a signal the caller ignores (nohup) stays ignored."""
    argv = sys.argv[1:] if argv is None else argv

    def stop(signum, frame):
        raise Stopped(signum)

    handlers = {signum: stop for signum in render.ENDING_SIGNALS
                if signal.getsignal(signum) != signal.SIG_IGN}
    saved = render.set_signal_handlers(handlers)
    try:
        try:
            return run(argv, warn)
        finally:
            # From here on a further signal could only cut the exit short.
            render.set_signal_handlers({signum: signal.SIG_IGN
                                        for signum in handlers})
    except Stopped as stopped:
        warn(stopped.message)
        return stopped.code
    except KeyboardInterrupt:  # SIGINT where no handler could be set
        warn(Stopped(signal.SIGINT).message)
        return EXIT_INTERRUPTED
    finally:
        render.set_signal_handlers(saved)


def warn(message):
    """Write message and a newline to standard error; when that is closed
    or gone, say nothing and go on (the image matters more)."""
    if sys.stderr is None:
        return
    with contextlib.suppress(OSError, ValueError):
        print(message, file=sys.stderr, flush=True)


def say(text):
    """Write text and a newline to standard output; return False when it
    cannot be written (a closed pipe, a full disk), after saying why on
    standard error unless the reader just stopped reading (| head)."""
    try:
        if sys.stdout is None:
            raise OSError(errno.EBADF, 'standard output is closed')
        print(text, flush=True)
        return True
    except BrokenPipeError:
        pass
    except (OSError, ValueError) as error:
        warn('ray_caster: ' + cannot('write', 'standard output', error))
    # Nothing more goes there, not even the flush at exit.
    with contextlib.suppress(OSError, AttributeError, ValueError):
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return False


def end(code):
    """End the process with code, now. Every file is closed by then and
    every message flushed (say and warn flush as they write), so the
    interpreter's exit would only free each object one by one: 8 ms, 3% of
    sphere.in."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError, AttributeError):
            stream.flush()
    os._exit(code)


if __name__ == '__main__':
    end(main())
