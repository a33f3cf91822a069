"""The output: the image written to its file safely, and the progress
line while it renders.

- replacing(path) gives a stream whose bytes take the place of the file
  only when complete: a run that fails, fills the disk or is stopped by a
  signal leaves the previous file as it was and no temporary file behind
  (the kinds of file and what each gets are in its docstring);
- render_image renders a scene's plan into it, as P3 text or a PNG;
- Progress is the one-line display on a terminal.
"""

import contextlib
import errno
import os
import re
import stat
import sys
import tempfile
import time

import commandline
from commandline import shown

from . import image, processes, render


# ---------------------------------------------------------------- the file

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
            with processes.signals_held(), contextlib.suppress(OSError):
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
        with processes.signals_held():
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
    with processes.signals_held(), open(temporary, 'rb') as source:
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


# ---------------------------------------------------------------- progress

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


# ---------------------------------------------------------------- the image

def render_image(scene, output, jobs, quiet, warn):
    """Render the scene (a scene.Scene) to the file output with jobs
    processes (None: one per core), showing the progress line and, on a
    terminal, the summary unless quiet; raise OSError when it cannot be
    written."""
    start = time.monotonic()
    # The plan's objects and the render's make no reference cycles: the
    # collector would only walk them (2% of bunny_large.in).
    with processes.collector_paused():
        plan = render.ScenePlan(scene, jobs=jobs)  # (a large scene's culling: by jobs too)
        plan.warn = warn  # for a channel no precision settles (render.unsettled)
        progress = Progress(sys.stderr, plan.height, not quiet)
        try:
            with replacing(output) as stream:
                write_image(stream, plan, jobs, image_kind(output), progress)
        finally:
            progress.clear()
    if not quiet and _is_terminal(sys.stderr):
        count = len(scene.spheres)
        warn('wrote %s: %d x %d, %d sphere%s, %.2f s'
             % (output, plan.width, plan.height, count,
                '' if count == 1 else 's', time.monotonic() - start))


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


class SameFile(ValueError):
    """The output names a file the run reads."""


def refuse_overwriting(output, inputs):
    """Raise SameFile when output is one of the input files (writing it
    would destroy what is being read)."""
    for name in inputs:
        same = False
        with contextlib.suppress(OSError, ValueError):  # no such file: not the same
            same = os.path.samefile(output, name)
        if same:
            raise SameFile('%s is the input %s: choose another -o' % (output, name))
