"""A check's process, from start to the last process it left: started
afresh (python -I -S, probe.py) in a session of its own, in an empty
folder, with limits; waited for against a wall clock; and once it ends,
every process it started ended too.

    with Sandbox() as sandbox:
        sandbox.run(settings, work, limits, wall)  -> Ran(records, code, cpu, ...)

What each platform gets:
- Linux: the grader is the child subreaper of its checks while it grades
  (prctl through ctypes), so that a process a check starts, even a daemon
  in a session of its own, is the grader's child once its parent is gone;
  each time a check ends, every such process is stopped, with all it
  started, then killed and reaped.
- other POSIX systems (macOS, the BSDs): each check's session is killed
  when it ends; a process that left its session (setsid) is out of reach.
- Windows: only the check's own process is killed at its end; nothing
  limits its CPU time or memory but the wall clock.
Where the resource module is missing, the wall clock alone limits a check.

The student's code runs with the user's permissions: the empty folder
keeps what it writes by a plain name away from the student's folder and
the grader's, not what it writes by an absolute path.
"""

import collections
import contextlib
import json
import marshal
import os
import secrets
import signal
import subprocess
import sys
import threading

from engine.processes import signals_held

from .probe import read_regular

# The project's folder, which holds the classroom package the probe is.
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
_HERE = os.path.dirname(os.path.abspath(__file__))

# What a check's process runs: the probe's modules come on standard input,
# after the token, compiled by the grader as it started (PROBE_MODULES), so
# that no file the student's code may change (or shadow: -I puts no folder
# on the module path) decides what runs, and none of the project's modules
# is on the module path to be found instead of the student's.
BOOT = '\n'.join([
    'import marshal, sys, types',
    "token, payload = sys.stdin.buffer.read().split(b'\\n', 1)",
    'for name, path, code in marshal.loads(payload):',
    '    module = sys.modules[name] = types.ModuleType(name)',
    "    module.__file__, module.__package__ = path, 'classroom'",
    "    if name == 'classroom':",
    '        module.__path__ = []',
    '    exec(code, module.__dict__)',
    "sys.modules['classroom.probe'].main(sys.argv[1:], token.decode('ascii'))"])
PROBE_MODULES = (('classroom', '__init__.py'), ('classroom.contract', 'contract.py'),
                 ('classroom.probe', 'probe.py'), ('classroom.server', 'server.py'))
# The check server (server.serve) takes the same modules, read to their
# length (given on the first line) rather than to the end, then requests.
SERVE_BOOT = '\n'.join([
    'import marshal, os, sys, types',
    'def take(count):',
    "    data = b''",
    '    while len(data) < count:',
    '        piece = os.read(0, count - len(data))',
    '        if not piece:',
    '            os._exit(1)',
    '        data += piece',
    '    return data',
    "size = b''",
    "while not size.endswith(b'\\n'):",
    '    size += take(1)',
    'for name, path, code in marshal.loads(take(int(size))):',
    '    module = sys.modules[name] = types.ModuleType(name)',
    "    module.__file__, module.__package__ = path, 'classroom'",
    "    if name == 'classroom':",
    '        module.__path__ = []',
    '    exec(code, module.__dict__)',
    "request = sys.modules['classroom.server'].serve()",
    "sys.modules['classroom.probe'].run(request['settings'], request['token'])"])


def probe_payload():
    """Return the probe's modules as BOOT takes them: marshalled (name,
    path, code) of each; raise OSError when one cannot be read."""
    modules = []
    for name, file_name in PROBE_MODULES:
        path = os.path.join(_HERE, file_name)
        with open(path, 'rb') as stream:
            modules.append((name, path, compile(stream.read(), path, 'exec')))
    return marshal.dumps(modules)

# The most of a check's answers, and of a program's output, the grader reads.
READ_MOST = 8 << 20
# A sweep gives up after this many rounds, and stops at most this many
# processes in a round: a fork bomb's rounds are ended by the next check's.
SWEEPS_MOST = 50
TREE_MOST = 4096

PR_SET_CHILD_SUBREAPER, PR_GET_CHILD_SUBREAPER = 36, 37

# The limits of one check: CPU seconds, bytes of memory (address space), bytes
# of a file it writes, processes its user may have (None: no limit).
Limits = collections.namedtuple('Limits', 'seconds memory file_size processes')

# What a check's process left: its answers (a list of JSON objects, or None
# when what it sent is not answers), its exit code (-N: killed by signal N),
# the CPU seconds it used (None where the platform does not tell), the
# wall-clock seconds it was given when they ran out (None: they did not),
# its standard output and error (bytes), and the text of the image.ppm it
# wrote (None: none).
Ran = collections.namedtuple('Ran', 'records code cpu wall_out stdout stderr image')


class Sandbox:
    """Runs checks' processes, several at once (from threads), and ends
    every process they leave; stop() ends every one and starts no more."""

    def __init__(self):
        self.payload = probe_payload()
        self.running = {}  # pid: Popen, of the checks started and not reaped
        self.lock = threading.Lock()
        self.stopped = False
        self.reaping = False
        self.before = frozenset()
        self.server = None

    def __enter__(self):
        self.reaping = _set_subreaper(True)
        self.before = frozenset(children() or ())
        if can_serve():
            try:
                self.server = Server(self.payload)
            except OSError:  # no process to spare: each check a new one
                self.server = None
        return self

    def __exit__(self, *exception):
        self.stop()
        self.sweep()
        if self.reaping:
            _set_subreaper(False)

    def run(self, settings, work, limits, wall):
        """Run the probe with settings (see probe.py; 'channel' and 'limits'
        are set here) in the empty folder work, with limits, for at most
        wall seconds of wall clock; return what it left (Ran), or None when
        the grading was stopped. The check server forks it where there is
        one (and it has not been ended); else it is a new process."""
        channel = work + '.answers'
        settings = dict(settings, channel=channel, limits=list(limits))
        token = secrets.token_hex(16)
        with open(channel, 'wb'), open(work + '.out', 'w+b') as out, \
                open(work + '.err', 'w+b') as err:
            ended = None
            if self.server is not None:
                ended = self.server.run(settings, token, work, out.name, err.name, wall)
            if ended is None:
                ended = self._run_fresh(settings, work, out, err, token, wall)
            if ended is None:
                return None
            code, cpu, wall_out = ended
            self.sweep()
            stdout, stderr = _read_start(out), _read_start(err)
        return Ran(read_answers(channel, token), code, cpu, wall_out, stdout,
                   stderr, read_regular(os.path.join(work, 'image.ppm'), READ_MOST))

    def _run_fresh(self, settings, work, out, err, token, wall):
        """Run the check in a new process; return (exit code, CPU seconds,
        wall_out) or None once stopped."""
        process = self.start(settings, work, out, err, token)
        if process is None:
            return None
        wall_out, cpu = self.wait(process, wall)
        return process.returncode, cpu, wall_out

    def start(self, settings, work, stdout, stderr, token):
        """Start the probe and give it token; return its Popen (None once
        stopped)."""
        command = [sys.executable, '-I', '-S', '-c', BOOT, json.dumps(settings)]
        with self.lock:
            if self.stopped:
                return None
            process = subprocess.Popen(command, cwd=work, stdin=subprocess.PIPE,
                                       stdout=stdout, stderr=stderr,
                                       env=environment(work), **_session())
            self.running[process.pid] = process
        with contextlib.suppress(OSError):  # a probe gone already reads nothing
            process.stdin.write(token.encode('ascii') + b'\n' + self.payload)
        with contextlib.suppress(OSError):
            process.stdin.close()
        return process

    def wait(self, process, seconds):
        """Wait for process at most seconds of wall clock (then end it);
        return (seconds when they ran out, else None; the CPU seconds it
        used or None), with every process it left ended."""
        expired = threading.Event()

        def expire():
            expired.set()
            self.kill(process)
        timer = threading.Timer(min(seconds, threading.TIMEOUT_MAX), expire)
        timer.start()
        try:
            cpu = _reap(process)
        finally:
            timer.cancel()
            self.kill(process)  # its session, should anything of it be left
            with self.lock:
                self.running.pop(process.pid, None)
        return (seconds if expired.is_set() else None), cpu

    @staticmethod
    def kill(process):
        """End process and its session (what it started and kept there).
        The thread that waits for it reaps it: only one may."""
        if hasattr(os, 'killpg'):
            with contextlib.suppress(OSError):
                os.killpg(process.pid, signal.SIGKILL)
        if process.returncode is None:
            with contextlib.suppress(OSError):
                process.kill()

    def stop(self):
        """End every check that runs, and start no more (their threads
        reap them)."""
        with self.lock:
            self.stopped = True
            running = list(self.running.values())
        for process in running:
            self.kill(process)
        if self.server is not None:
            self.server.close()

    def sweep(self):
        """End the processes the grader did not start that are its children
        (as subreaper: what checks left behind, daemons too), everything
        they started with them, and reap them. Children it had before it
        graded are left alone."""
        if not self.reaping:
            return
        with self.lock:
            for _ in range(SWEEPS_MOST):
                strays = (children() or set()) - set(self.running) - self.before - (
                    {self.server.process.pid} if self.server is not None else set())
                if not strays:
                    return
                for pid in stopped_tree(strays):
                    with contextlib.suppress(OSError):
                        os.kill(pid, signal.SIGKILL)
                for pid in strays:
                    with contextlib.suppress(ChildProcessError):
                        os.waitpid(pid, 0)


def can_serve():
    """Return True when checks can be forked from a check server: where
    os.fork is (POSIX)."""
    return os.name == 'posix' and hasattr(os, 'fork')


class Server:
    """The check server (server.serve, started once, before any student's
    code runs), which forks each check's process: a check then costs no
    start of Python. A check the server cannot run (it is gone) is run in
    a new process instead."""

    def __init__(self, payload):
        self.process = subprocess.Popen(
            [sys.executable, '-I', '-S', '-c', SERVE_BOOT], stdin=subprocess.PIPE,
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, cwd=os.sep,
            env=environment(os.sep), start_new_session=True)
        self.lock = threading.Lock()
        self.pending, self.number, self.gone = {}, 0, False
        self._send(b'%d\n' % len(payload) + payload)
        self.reader = threading.Thread(target=self._read, daemon=True)
        with signals_held():  # the ending signals are the main thread's to take
            self.reader.start()

    def run(self, settings, token, work, stdout, stderr, wall):
        """Run a check (see Sandbox.run); return (exit code, CPU seconds,
        wall_out), or None when the server is gone."""
        state = {'done': threading.Event(), 'status': None, 'cpu': None}
        with self.lock:
            if self.gone:
                return None
            self.number += 1
            number = self.number
            self.pending[number] = state
        request = {'id': number, 'settings': settings, 'token': token, 'work': work,
                   'env': environment(work), 'stdout': stdout, 'stderr': stderr}
        self._send((json.dumps(request) + '\n').encode('ascii'))
        wall_out = None
        if not state['done'].wait(min(wall, threading.TIMEOUT_MAX)):
            wall_out = wall
            self._send(('{"kill": %d}\n' % number).encode('ascii'))
            state['done'].wait(REAPED_WITHIN)
        with self.lock:
            self.pending.pop(number, None)
        status = state['status']
        if status is None:
            return None
        code = -os.WTERMSIG(status) if os.WIFSIGNALED(status) else os.WEXITSTATUS(status)
        return code, state['cpu'], wall_out

    def _send(self, data):
        """Write data to the server; a server gone takes nothing."""
        with self.lock:
            try:
                self.process.stdin.write(data)
                self.process.stdin.flush()
            except (OSError, ValueError):
                self.gone = True

    def _read(self):
        """Take the server's replies, in a thread of their own, until it is
        gone: each check's end wakes the thread that waits for it."""
        for line in self.process.stdout:
            try:
                reply = json.loads(line.decode('ascii'))
            except (UnicodeDecodeError, ValueError):
                continue
            state = self.pending.get(reply.get('id'))
            if state is not None and 'status' in reply:
                state['status'], state['cpu'] = reply['status'], reply['cpu']
                state['done'].set()
        with self.lock:
            self.gone = True
            waiting = list(self.pending.values())
        for state in waiting:
            state['done'].set()

    def close(self):
        """End the server, and with it every check it runs."""
        with self.lock:
            self.gone = True
            with contextlib.suppress(OSError, ValueError):
                self.process.stdin.close()
        try:
            self.process.wait(REAPED_WITHIN)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
        self.reader.join(REAPED_WITHIN)
        with contextlib.suppress(OSError, ValueError):
            self.process.stdout.close()


# A check server reaps a check it is asked to end within this many seconds.
REAPED_WITHIN = 30


def _reap(process):
    """Wait for process to end; return the CPU seconds it used (None where
    the platform does not tell), its returncode set as Popen sets it."""
    if not hasattr(os, 'wait4'):
        process.wait()
        return None
    _, status, usage = os.wait4(process.pid, 0)
    process.returncode = (-os.WTERMSIG(status) if os.WIFSIGNALED(status)
                          else os.WEXITSTATUS(status))
    return usage.ru_utime + usage.ru_stime


def processes_limit(margin):
    """Return how many processes a check's user may have: as many as it has
    now and margin more (a brake on a fork bomb); None where that is not
    known or does not bind (root)."""
    if not hasattr(os, 'getuid') or os.getuid() == 0:
        return None
    try:
        names = [name for name in os.listdir('/proc') if name.isdigit()]
    except OSError:
        return None
    count = 0
    for name in names:
        with contextlib.suppress(OSError):
            if os.stat('/proc/' + name).st_uid == os.getuid():
                count += 1
    return count + margin


def environment(work):
    """Return the environment of a check's process: work as its home and
    temporary folder, UTF-8 text, the PATH (and on Windows what Python
    needs to start), nothing of the user's."""
    found = {'HOME': work, 'TMPDIR': work, 'PATH': os.environ.get('PATH', os.defpath),
             'LC_ALL': 'C.UTF-8', 'LANG': 'C.UTF-8'}
    for name in ('SYSTEMROOT', 'SystemRoot'):
        if name in os.environ:
            found[name] = os.environ[name]
    return found


def _session():
    """Return Popen's options for a session of the process's own."""
    if os.name == 'posix':
        return {'start_new_session': True}
    return {'creationflags': getattr(subprocess, 'CREATE_NEW_PROCESS_GROUP', 0)}


# ---------------------------------------------------------------- processes

def _set_subreaper(on):
    """Make this process the child subreaper of its descendants (on) or
    not; return True when it now is one (Linux only)."""
    if not sys.platform.startswith('linux'):
        return False
    try:
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        if libc.prctl(PR_SET_CHILD_SUBREAPER, int(on), 0, 0, 0) != 0:
            return False
        state = ctypes.c_int(0)
        libc.prctl(PR_GET_CHILD_SUBREAPER, ctypes.byref(state), 0, 0, 0)
        return bool(state.value)
    except (ImportError, OSError, AttributeError):
        return False


def children(pid='self'):
    """Return the set of the process ids whose parent is pid (this process
    by default), each of its threads' children; None where the system does
    not tell (no /proc/PID/task/TID/children)."""
    found = set()
    try:
        tasks = os.listdir('/proc/%s/task' % pid)
    except OSError:
        return None if pid == 'self' else found
    for task in tasks:
        try:
            with open('/proc/%s/task/%s/children' % (pid, task)) as stream:
                found.update(int(word) for word in stream.read().split())
        except (OSError, ValueError):
            if pid == 'self':
                return None
    return found


def stopped_tree(pids):
    """Stop each process of pids and all its descendants (SIGSTOP, so that
    none starts another meanwhile); return the ids stopped."""
    found, frontier = [], list(pids)
    while frontier and len(found) < TREE_MOST:
        for pid in frontier:
            with contextlib.suppress(OSError):
                os.kill(pid, signal.SIGSTOP)
        found += frontier
        frontier = [child for pid in frontier for child in sorted(children(pid) or ())]
    return found


# ---------------------------------------------------------------- what it left

def _read_start(stream):
    """Return the first READ_MOST bytes written to a file."""
    stream.seek(0)
    return stream.read(READ_MOST)


def read_answers(path, token):
    """Return the JSON objects of the answers file, one a line (at most
    READ_MOST bytes of it), without their token; None when a line is not
    one, or not one with token (the student's code wrote there)."""
    with open(path, 'rb') as stream:
        data = stream.read(READ_MOST + 1)
    if len(data) > READ_MOST:
        return None
    records = []
    for line in data.splitlines():
        try:
            record = json.loads(line.decode('ascii'))
        except (UnicodeDecodeError, ValueError, RecursionError):
            return None
        if not isinstance(record, dict) or record.pop('token', None) != token:
            return None
        records.append(record)
    return records
