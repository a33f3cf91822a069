"""What runs in a check's own process, the one place a student's code runs:
the limits, the student's modules, the calls a check asks for, and what
came back, sent to the grader as plain data of bounded size. Nothing here
decides a verdict: the grader compares the answers with the contract in
its own process (judge.py).

    python -I -S -c BOOT SETTINGS     (the grader starts it; see sandbox.py)

SETTINGS is one JSON object (the token and this module come on standard
input): 'mode' ('check' or 'program'), 'student' (the
folder of the student's files), 'index' (the check's, in all_checks()),
'samples', 'channel' (the file the answers go to), 'limits'
(CPU seconds, bytes of memory, bytes of a file, processes), and for a
program 'program' and 'args'. The answers are JSON lines on the channel:
one {'q': n, ...} a question of a function check, {'called': name} for
each of the assignment's functions and methods the student's code calls
(named as the contract's subjects), and for a program {'raised': ...} when
it ended in an exception, {'exited': ...} when a module it imports ended
it (sys.exit as it is imported).

Every module the probe uses is imported before the student's folder is on
the module path, so that no student module (a resource.py, a json.py)
stands in for one. The student's code runs with the builtins a student's
own python gives (exit and quit included), isolated from the user's
environment and site packages (-I -S). This module and contract.py import
nothing of the project.
"""

import builtins
import importlib
import io
import json
import os
import signal
import site
import stat
import sys
import traceback
import types

from . import contract

try:
    import resource
except ImportError:  # not on Windows: the grader's wall clock still holds
    resource = None

# What an answer keeps: characters of a string, items of a list, levels of
# objects inside objects, bytes of an image printed or written (a check's
# images are 20 x 20: some 5 kB), so that an answer line stays well inside
# what the grader reads of them (sandbox.READ_MOST).
TEXT_MOST = 400
ITEMS_MOST = 40
DEPTH_MOST = 4
IMAGE_MOST = 1 << 20
# The student's calls are traced for this many Python calls, or this many
# seconds of CPU time, at most: by then every function a program uses has
# been called many times, and the rest of a long render runs at full speed
# (tracing makes a loop of few calls run two or three times slower).
CALLS_TRACED = 200000
TRACED_SECONDS = 0.25
# The assignment's functions and methods that the checks judge.
SUBJECTS = frozenset(subject for found in contract.all_checks()
                     for subject in getattr(found, 'subjects', ()))


def main(argv, token):
    """Run the check or program that argv[0] (the settings, JSON) names,
    sending answers with token (see run)."""
    run(json.loads(argv[0]), token)


def run(settings, token):
    """Run the check or program settings name, sending answers with token,
    then end the process: a program as python ends, its files closed and
    flushed; a function check at once, no exit handler of the student's
    running. Standard input has been read to its end (sandbox.BOOT, serve):
    the student's input() finds it empty."""
    set_limits(*settings['limits'])
    give_builtins()
    channel = Channel(settings['channel'], token)
    _STUDENT[0] = settings['student']
    sys.path.insert(0, settings['student'])
    trace_calls(Calls(settings['student'], channel))
    if settings['mode'] == 'program':
        code = run_program(settings, channel)
        sys.settrace(None)
        sys.exit(code)
    run_check(settings, channel)
    sys.settrace(None)
    os._exit(0)


def ask_questions(check, student, channel):
    """Run each question of check on student, sending its answer as it
    comes; a TimedOut is sent as the answer, then raised again."""
    for number, question in enumerate(check.ask(student)):
        record = {'q': number}
        student.labels, student.kept = {}, []
        captured = io.TextIOWrapper(io.BytesIO(), encoding='utf-8', errors='replace')
        saved = sys.stdout, sys.stderr
        sys.stdout = sys.stderr = captured
        try:
            record['answer'] = describe(question.run(), student.labels)
        except TimedOut as timed_out:
            record['timed out'] = timed_out.args[0]
            raise
        except Missing as missing:
            record['missing'] = str(missing)
        except ModuleFailed as failed:
            record['module'], record['error'] = failed.module, failed.error
        except BaseException as error:
            record['raised'] = describe_error(error, student.directory)
        finally:
            sys.stdout, sys.stderr = saved
            channel.send(record)


def run_check(settings, channel):
    """Run the function check settings['index'] on the student."""
    check = contract.all_checks()[settings['index']]
    try:
        ask_questions(check, Student(settings['student'], settings['samples']), channel)
    except TimedOut:
        pass


def run_program(settings, channel):
    """Run the student's program as python runs a script given by name:
    as __main__, its folder first on the module path; return the exit
    code (1 after an exception, which is printed as python prints it)."""
    path = settings['program']
    main = types.ModuleType('__main__')
    main.__file__, main.__builtins__ = path, builtins
    sys.modules['__main__'] = main
    sys.argv = [os.path.basename(path)] + list(settings['args'])
    try:
        with open(path, 'rb') as stream:
            source = stream.read()
        exec(compile(source, path, 'exec'), main.__dict__)
    except SystemExit as leaving:
        where = describe_error(leaving, settings['student'])
        if where['where'] and where['where'][2] == '<module>' and where['where'][0] != \
                os.path.basename(path):  # a module the program imports ended it
            channel.send({'exited': where})
        return _exit_code(leaving)
    except TimedOut as timed_out:
        channel.send({'timed out': timed_out.args[0]})
        os._exit(1)
    except BaseException as error:
        channel.send({'raised': describe_error(error, settings['student'])})
        traceback.print_exc()
        return 1
    return 0


def _exit_code(leaving):
    """Return the exit code a SystemExit gives, as python gives it."""
    value = leaving.code
    if value is None:
        return 0
    if isinstance(value, int):
        return value & 0xff
    try:
        print(value, file=sys.stderr)
    except BaseException:
        pass
    return 1


# ---------------------------------------------------------------- what can go wrong

class TimedOut(BaseException):
    """The CPU time is up (raised by the SIGXCPU handler; a BaseException,
    so that a student's except Exception does not swallow it): where the
    student's code was."""


class Missing(LookupError):
    """A file or a name a question needs is not there."""


class ModuleFailed(ImportError):
    """A module of the student's cannot be imported: .module, and .error,
    the description of what its import raised."""

    def __init__(self, module, error):
        super().__init__(module)
        self.module, self.error = module, error


# ---------------------------------------------------------------- the student

class Student:
    """The student's modules, imported by name when first asked for from
    the folder directory, and their objects made for a question."""

    def __init__(self, directory, samples):
        self.directory, self.samples = directory, samples
        self.modules, self.failed = {}, {}
        self.labels, self.kept = {}, []

    def module(self, name):
        """Return the student's module name; raise Missing when there is
        no such file, ModuleFailed when it cannot be imported (once: the
        failure is kept, not run again)."""
        if name in self.modules:
            return self.modules[name]
        if name in self.failed:
            raise ModuleFailed(name, self.failed[name])
        if not os.path.isfile(os.path.join(self.directory, name + '.py')):
            raise Missing('no %s.py' % name)
        try:
            self.modules[name] = importlib.import_module(name)
        except TimedOut:
            raise
        except BaseException as error:  # SyntaxError, SystemExit, anything
            self.failed[name] = describe_error(error, self.directory)
            raise ModuleFailed(name, self.failed[name]) from None
        return self.modules[name]

    def get(self, module, name):
        """Return the class or function module.name; raise Missing when
        the module defines none."""
        found = getattr(self.module(module), name, None)
        if found is None:
            raise Missing('%s.py defines no %s' % (module, name))
        return found

    def call(self, module, name, *args):
        """Return what the student's module.name(*args) returns."""
        return self.get(module, name)(*args)

    def make(self, kind, *args):
        """Return the student's data.kind(*args)."""
        return self.call('data', kind, *args)

    def point(self, x, y, z):
        return self.make('Point', x, y, z)

    def vector(self, x, y, z):
        return self.make('Vector', x, y, z)

    def color(self, r, g, b):
        return self.make('Color', r, g, b)

    def ray(self, origin, direction):
        """Return a Ray from plain numbers: the origin and the direction."""
        return self.make('Ray', self.point(*map(float, origin)),
                         self.vector(*map(float, direction)))

    def sphere(self, center, radius, color=(1.0, 1.0, 1.0), finish=(0.2, 0.4, 0.5, 0.05)):
        """Return a Sphere: center a Point, color and finish numbers."""
        return self.make('Sphere', center, radius, self.color(*color),
                         self.make('Finish', *finish))

    def known(self, value, label):
        """Return value, named label so that an answer can be told to be it."""
        self.labels[id(value)] = label
        self.kept.append(value)  # alive, so that its id names nothing else
        return value

    def defines_eq(self, kind):
        """Return True when data.kind defines __eq__ (or a class it derives
        from does); raise Missing when it does not."""
        cls = self.get('data', kind)
        if getattr(cls, '__eq__', object.__eq__) is object.__eq__:
            raise Missing('data.%s defines no __eq__' % kind)
        return True

    def scene(self, name):
        """Return the student's Spheres of a scene file of the samples
        (eleven numbers a line, as the course's files hold them)."""
        with open(os.path.join(self.samples, *name.split('/'))) as stream:
            numbers = [[float(word) for word in line.split()] for line in stream]
        return [self.sphere(self.point(*n[0:3]), n[3], tuple(n[4:7]), tuple(n[7:11]))
                for n in numbers]

    def printed(self, module, name, *args):
        """Return what module.name(*args) printed and wrote to image.ppm
        (Part E has cast_all_rays write the file), as an Output. A function
        that takes one argument more than the assignment's, the file to
        write to, is given image.ppm opened for writing."""
        function = self.get(module, name)
        extra = _wants_file(function, len(args))
        captured = io.TextIOWrapper(io.BytesIO(), encoding='utf-8', errors='replace',
                                    write_through=True)
        saved, sys.stdout = sys.stdout, captured
        try:
            if extra:
                with open('image.ppm', 'w') as stream:
                    function(*args, stream)
            else:
                function(*args)
        finally:
            sys.stdout = saved
        text = captured.buffer.getvalue()[:IMAGE_MOST].decode('utf-8', 'replace')
        return Output(text, read_regular('image.ppm', IMAGE_MOST))


class Output:
    """What a call printed, and the text of the image.ppm it wrote (None
    when it wrote none)."""

    def __init__(self, printed, wrote):
        self.printed, self.wrote = printed, wrote


def _wants_file(function, given):
    """Return True when function (a plain function) takes exactly one
    positional argument more than given, with no default: an output file."""
    code = getattr(function, '__code__', None)
    if code is None or code.co_flags & _VARARGS:
        return False
    defaults = len(getattr(function, '__defaults__', None) or ())
    return code.co_argcount == given + 1 and defaults == 0


_VARARGS = 0x04  # a code object's flag for *args


def read_regular(path, most):
    """Return the text (Latin-1) of the regular file at path, at most most
    bytes of it, or None when there is none there: a link (to
    /proc/self/mem, say) is not followed, a FIFO not waited for."""
    flags = os.O_RDONLY | getattr(os, 'O_NOFOLLOW', 0) | getattr(os, 'O_NONBLOCK', 0)
    try:
        descriptor = os.open(path, flags)
    except OSError:
        return None
    try:
        if not stat.S_ISREG(os.fstat(descriptor).st_mode):
            return None
        with os.fdopen(descriptor, 'rb', closefd=False) as stream:
            return stream.read(most).decode('latin-1')
    except OSError:
        return None
    finally:
        os.close(descriptor)


# ---------------------------------------------------------------- describing

def describe(value, labels, depth=0):
    """Return value as plain data (JSON's): None, booleans and numbers as
    themselves, a string, list or tuple as {'str'|'list'|'tuple': ...}
    (cut short), an object named in labels as {'ref': label}, any other
    object as {'class': its class's name, 'attributes': {the assignment's
    attributes it has: their descriptions}}. Whatever the student's code
    raises meanwhile (a property, __float__) is described instead."""
    try:
        return _describe(value, labels, depth)
    except TimedOut:
        raise
    except BaseException as error:
        return {'raised': describe_error(error)}


def _describe(value, labels, depth):
    """describe's work, where what the student's code raises goes up."""
    if value is None or value is True or value is False:
        return value
    if id(value) in labels:
        return {'ref': labels[id(value)]}
    if isinstance(value, int):
        return float(value) if abs(value) < 2 ** 1000 else {'number': 'too large'}
    if isinstance(value, float):
        return float(value) if value - value == 0 else {'number': repr(float(value))}
    if isinstance(value, str):
        return {'str': value[:TEXT_MOST]}
    if isinstance(value, Output):
        return {'printed': value.printed, 'wrote': value.wrote}
    if isinstance(value, (list, tuple)):
        kind = 'list' if isinstance(value, list) else 'tuple'
        if depth >= DEPTH_MOST:
            return {kind: [], 'length': len(value)}
        return {kind: [describe(item, labels, depth + 1) for item in value[:ITEMS_MOST]],
                'length': len(value)}
    found = {'class': _class_name(value)}
    if depth < DEPTH_MOST:
        found['attributes'] = {name: describe(getattr(value, name), labels, depth + 1)
                               for name in contract.ATTRIBUTES if _has(value, name)}
    return found


def _class_name(value):
    """Return the name of value's class, cut short ('?' if it is no text)."""
    name = type(value).__name__
    return name[:TEXT_MOST] if isinstance(name, str) else '?'


def _has(value, name):
    """Return True when value has the attribute name (hasattr, except that
    an attribute whose reading raises counts: its error is the answer)."""
    try:
        getattr(value, name)
        return True
    except AttributeError:
        return False
    except Exception:
        return True


def describe_error(error, directory=None):
    """Return an exception as plain data: 'kind' (its class's name), 'line'
    (its last line, as a traceback ends), 'where' ([file, line, function]
    of the last frame in the student's files, or None), and for a
    SyntaxError 'syntax' ([file, line, the line's text, the message]; the
    file and line None where it names none, as for null bytes)."""
    found = {'kind': _class_name(error), 'line': _last_line(error), 'where': None}
    if isinstance(error, SyntaxError):
        found['syntax'] = [os.path.basename(str(error.filename))[:TEXT_MOST]
                           if error.filename else None,
                           error.lineno, str(error.text or '')[:TEXT_MOST],
                           str(error.msg or '')[:TEXT_MOST]]
    frames = [frame for frame in traceback.extract_tb(error.__traceback__)
              if _in_student(frame.filename, directory)]
    if frames:
        frame = frames[-1]
        found['where'] = [os.path.basename(frame.filename), frame.lineno, frame.name]
    return found


def _last_line(error):
    """Return an exception as a traceback ends: 'Kind: message' (the whole
    message, newlines and all: one_line escapes them where it is shown),
    or for a SyntaxError its last line."""
    try:
        text = ''.join(traceback.format_exception_only(type(error), error)).strip()
    except BaseException:  # a __str__ that raises
        text = ''
    if isinstance(error, SyntaxError):
        text = (text.splitlines() or [''])[-1]
    return (text or _class_name(error))[:TEXT_MOST]


def _in_student(filename, directory):
    """Return True when filename is one of the student's files (not this
    probe's, not the standard library's)."""
    if directory is None:
        directory = _STUDENT[0]
    return directory is not None and os.path.dirname(filename) == directory


_STUDENT = [None]  # the student's folder, once known


# ---------------------------------------------------------------- tracing

class Calls:
    """Sends which of the assignment's functions and methods the student's
    code calls, each as it is first called, so that a process that ends
    itself early has told them (sys.settrace, for the first CALLS_TRACED
    calls)."""

    def __init__(self, directory, channel):
        self.directory, self.channel = directory, channel
        self.names, self.sent = {}, set()
        self.left = CALLS_TRACED

    def trace(self, frame, event, arg):
        """The trace function: note a call of a subject; no line events."""
        self.left -= 1
        if self.left <= 0:
            sys.settrace(None)
            return None
        code = frame.f_code
        if code not in self.names:
            self.names[code] = name = self._subject(frame)
            if name is not None and name not in self.sent:
                self.sent.add(name)
                self.channel.send({'called': name})
        return None

    def _subject(self, frame):
        """Return the subject the frame's function is, or None."""
        code = frame.f_code
        if os.path.dirname(code.co_filename) != self.directory:
            return None
        module = os.path.basename(code.co_filename)[:-3]
        name = '%s.%s' % (module, code.co_name)
        if code.co_name in ('__init__', '__eq__') and code.co_varnames:
            owner = frame.f_locals.get(code.co_varnames[0])
            name = '%s.%s.%s' % (module, type(owner).__name__, code.co_name)
        return name if name in SUBJECTS else None


# ---------------------------------------------------------------- the process

def set_limits(seconds, memory, file_size, processes):
    """Limit this process's CPU seconds (SIGXCPU, then SIGKILL a second
    later), its memory, the size of a file it writes and the processes
    its user may have, each no higher than the hard limit it already has,
    where the platform has them; and let every signal through (the
    grader's threads that start checks hold some back)."""
    if hasattr(signal, 'pthread_sigmask'):
        signal.pthread_sigmask(signal.SIG_SETMASK, [])
    if hasattr(signal, 'SIGXCPU'):
        signal.signal(signal.SIGXCPU, _timed_out)
    if resource is None:
        return
    for name, value, hard in (('RLIMIT_CPU', seconds, seconds + 1),
                              ('RLIMIT_AS', memory, memory),
                              ('RLIMIT_FSIZE', file_size, file_size),
                              ('RLIMIT_NPROC', processes, processes)):
        kind = getattr(resource, name, None)
        if kind is None or value is None:
            continue
        _, ceiling = resource.getrlimit(kind)
        if ceiling != resource.RLIM_INFINITY:
            value, hard = min(value, ceiling), min(hard, ceiling)
        try:
            resource.setrlimit(kind, (value, hard))
        except (ValueError, OSError):
            pass  # this platform refuses that limit: the others still hold


def _timed_out(signum, frame):
    """SIGXCPU: the CPU time is used up; say where the student's code was."""
    while frame is not None:
        if _in_student(frame.f_code.co_filename, None):
            raise TimedOut([os.path.basename(frame.f_code.co_filename), frame.f_lineno,
                            frame.f_code.co_name])
        frame = frame.f_back
    raise TimedOut(None)


def trace_calls(calls):
    """Trace the calls with calls.trace for a while (see TRACED_SECONDS),
    in this process only: a process it forks starts untraced."""
    sys.settrace(calls.trace)
    if hasattr(os, 'register_at_fork'):
        os.register_at_fork(after_in_child=_stop_tracing)
    if hasattr(signal, 'setitimer') and hasattr(signal, 'SIGPROF'):
        signal.signal(signal.SIGPROF, _stop_tracing)
        signal.setitimer(signal.ITIMER_PROF, TRACED_SECONDS)


def _stop_tracing(*ignored):
    """Stop tracing calls (a signal handler, or after a fork)."""
    sys.settrace(None)


def give_builtins():
    """Give the student's code the builtins that site gives a python of
    their own (exit, quit, help, copyright): -S leaves them out."""
    for name in ('setquit', 'setcopyright', 'sethelper'):
        make = getattr(site, name, None)
        if make is not None:
            make()


class Channel:
    """The file the answers go to, a JSON object a line, opened before any
    of the student's code runs; each carries the token the grader gave on
    standard input, so that a line the student's code writes there is not
    taken for an answer."""

    def __init__(self, path, token):
        self.descriptor = os.open(path, os.O_WRONLY | os.O_APPEND)
        self.token = token

    def send(self, record):
        """Write record; a channel the student's code closed takes nothing."""
        data = (json.dumps(dict(record, token=self.token), allow_nan=False)
                + '\n').encode('ascii')
        try:
            while data:
                data = data[os.write(self.descriptor, data):]
        except OSError:
            pass


