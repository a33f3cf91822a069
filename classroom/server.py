"""The check server: a process the grader starts once, before any
student's code runs, that forks each check's process, so that a check
costs no start of Python and no import of the probe. It runs in the
check's process too (it is what forked it) and, like the probe, imports
nothing of the project.

    python -I -S -c SERVE_BOOT      (the grader starts it; see sandbox.py)

Where there is no os.fork (Windows), the grader starts a new process for
each check instead.
"""

import json
import os
import select
import signal


def serve():
    """Be the grader's check server: fork a process for each check it asks
    for, so that no check pays for starting Python and importing this; tell
    it each one's process id, and its exit status and CPU seconds once it
    is reaped (with what was left in its session killed). Requests are
    JSON lines on standard input: {'id', 'settings', 'token', 'work',
    'env', 'stdout', 'stderr'} to run a check, {'kill': id} to end one;
    its end ends every check and this process. Replies are JSON lines on
    standard output. In each forked process, return its request, the
    process set up to run it: a session of its own, the check's folder,
    environment and files; this process itself never returns."""
    reading, waking = os.pipe()
    os.set_blocking(waking, False)
    signal.set_wakeup_fd(waking)
    signal.signal(signal.SIGCHLD, lambda signum, frame: None)
    server = _Server(reading, waking)
    while True:
        request = server.step()
        if request is not None:  # in the forked process
            return request


class _Server:
    """The check server's state: the requests read so far, the checks
    running ({id: pid}), and the pipe SIGCHLD wakes it through."""

    def __init__(self, reading, waking):
        self.reading, self.waking = reading, waking
        self.buffer, self.running = b'', {}

    def step(self):
        """Wait for a request or a child's end and deal with it; return the
        request in a process forked for it, else None."""
        try:
            ready, _, _ = select.select([0, self.reading], [], [])
        except InterruptedError:
            ready = []
        if self.reading in ready:
            with _suppressed(OSError):
                os.read(self.reading, 4096)
        self._reap()
        if 0 in ready:
            data = os.read(0, 1 << 16)
            if not data:
                self._end()
            self.buffer += data
            while b'\n' in self.buffer:
                line, self.buffer = self.buffer.split(b'\n', 1)
                request = json.loads(line.decode('utf-8', 'surrogateescape'))
                if 'kill' in request:
                    self._kill(self.running.get(request['kill']))
                elif self._fork(request):
                    return request
        return None

    def _fork(self, request):
        """Fork the process of a check; return True in it, ready to run."""
        pid = os.fork()
        if pid == 0:
            self._child(request)
            return True
        self.running[request['id']] = pid
        _reply({'id': request['id'], 'pid': pid})
        return False

    def _child(self, request):
        """Set this forked process up for its check: its own session, no
        pipe of the server's, its files as standard streams, its folder and
        environment, the signals as a new process has them."""
        os.setsid()
        signal.set_wakeup_fd(-1)
        signal.signal(signal.SIGCHLD, signal.SIG_DFL)
        for descriptor in (self.reading, self.waking):
            os.close(descriptor)
        for descriptor, path, flags in ((0, os.devnull, os.O_RDONLY),
                                        (1, request['stdout'], os.O_WRONLY),
                                        (2, request['stderr'], os.O_WRONLY)):
            opened = os.open(path, flags)
            os.dup2(opened, descriptor)
            os.close(opened)
        os.chdir(request['work'])
        os.environ.clear()
        os.environ.update(request['env'])

    def _reap(self):
        """Reap every check that has ended, end what it left in its session,
        and tell the grader."""
        while self.running:
            try:
                pid, status, usage = os.wait4(-1, os.WNOHANG)
            except ChildProcessError:
                return
            if pid == 0:
                return
            self._kill(pid)
            for number, running in list(self.running.items()):
                if running == pid:
                    del self.running[number]
                    _reply({'id': number, 'status': status,
                            'cpu': usage.ru_utime + usage.ru_stime})

    @staticmethod
    def _kill(pid):
        """End the session of the check process pid (None: none)."""
        if pid is not None:
            with _suppressed(OSError):
                os.killpg(pid, signal.SIGKILL)

    def _end(self):
        """The grader is done (or gone): end every check, then this process."""
        for pid in self.running.values():
            self._kill(pid)
        while self.running:
            try:
                pid, _, _ = os.wait4(-1, 0)
            except ChildProcessError:
                break
            for number, running in list(self.running.items()):
                if running == pid:
                    del self.running[number]
        os._exit(0)


def _reply(record):
    """Write a reply line to the grader (standard output)."""
    data = (json.dumps(record) + '\n').encode('ascii')
    while data:
        data = data[os.write(1, data):]


class _suppressed:
    """with _suppressed(OSError): ... ignores that error (contextlib's
    suppress, without importing contextlib into every check)."""

    def __init__(self, *kinds):
        self.kinds = kinds

    def __enter__(self):
        return self

    def __exit__(self, kind, value, trace):
        return kind is not None and issubclass(kind, self.kinds)
