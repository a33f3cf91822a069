"""Processes, signals and memory: what the renderer, the program and the
grader share about the system they run on.

- in_order(items, work, jobs): work(item) for every item, in order, the
  items spread over forked worker processes, this one rendering its share;
  a worker that dies leaves its items to this process;
- the ending signals (Ctrl-C, SIGTERM, a closed terminal): Stopped, what
  each one says and its exit code, handlers that raise it, and holding the
  signals back while a block must not be cut short;
- memory: how much more this process may take, and NoRoom when a job
  would not fit;
- available_cores, and collector_paused for blocks that make many objects.

Every platform gets what it has: without os.fork the work is done in this
process; without signal masks nothing is held back (a signal then arrives
at once); without SIGHUP only Ctrl-C and SIGTERM end a run; without
/proc/meminfo or the resource module, memory_available says None. Each is
looked up when it is used, not at import, so that a test can hide it.
"""

import contextlib
import gc
import os
import signal


# ---------------------------------------------------------------- work in processes

def can_fork():
    """Return True when this platform can fork worker processes."""
    return hasattr(os, 'fork')


def in_order(items, work, jobs):
    """Yield work(item) for each of items (a list), in order; work returns
    str or bytes. Item n is done by process n % jobs: this one does its
    share while forked workers do theirs and send them back through pipes.
    A worker that dies, or cannot be started, leaves its items to this
    process: the results are the same."""
    jobs = max(1, min(jobs, len(items))) if can_fork() else 1
    workers = []
    try:
        for first in range(1, jobs):
            # Signals wait until the worker is in the list, so that the
            # cleanup below finds every process that was started.
            with signals_held():
                worker = _Worker.start(items[first::jobs], work, workers)
                if worker is None:  # no more processes: work here
                    break
                workers.append(worker)
        for number, item in enumerate(items):
            turn = number % jobs  # 0: this process; n: workers[n - 1]
            worker = workers[turn - 1] if 0 < turn <= len(workers) else None
            data = worker.receive() if worker else None
            yield work(item) if data is None else data
    finally:
        # A second signal must not cut the cleanup short and leave workers
        # running: they are held until every worker is reaped.
        with signals_held():
            for worker in workers:
                worker.stop()


class _Worker:
    """A forked process that does work on its items and writes each result
    to a pipe: a kind byte (b's' for text, b'b' for bytes), eight bytes of
    length, the data."""

    def __init__(self, pid, pipe):
        self.pid, self.pipe = pid, pipe

    @classmethod
    def start(cls, items, work, others):
        """Fork a worker for items and return it, or None when the system
        has no process or pipe to spare. The caller holds the signals (see
        signals_held) until it has recorded it; others are the workers
        already running."""
        try:
            read_end, write_end = os.pipe()
        except OSError:
            return None
        try:
            pid = os.fork()
        except OSError:
            os.close(read_end)
            os.close(write_end)
            return None
        if pid == 0:  # the worker; it never returns from here
            set_signal_handlers(worker_signals())
            # Only this worker's pipe stays open in it, so that a write
            # fails (and the worker ends) once the parent is gone.
            for other in others:
                os.close(other.pipe.fileno())
            os.close(read_end)
            cls._work(items, work, write_end)
        os.close(write_end)
        return cls(pid, os.fdopen(read_end, 'rb'))

    @staticmethod
    def _work(items, work, write_end):
        """Do the items into the pipe write_end, then end the process: 0
        when all were sent, 1 when the pipe closed or anything failed."""
        status = 1
        try:
            with signals_released(), os.fdopen(write_end, 'wb') as pipe:
                for item in items:
                    data = work(item)
                    kind = b's' if isinstance(data, str) else b'b'
                    if kind == b's':
                        data = data.encode('ascii')
                    pipe.write(kind + len(data).to_bytes(8, 'big') + data)
            status = 0
        except BaseException:  # the parent is gone, or stopped this worker
            pass
        finally:
            os._exit(status)

    def receive(self):
        """Return the next result, or None when the worker is gone (it is
        then stopped and its items are the caller's)."""
        if self.pipe is None:
            return None
        head = self.pipe.read(9)
        size = int.from_bytes(head[1:], 'big') if len(head) == 9 else -1
        data = self.pipe.read(size) if size >= 0 else b''
        if len(data) != size:
            self.stop()
            return None
        return data.decode('ascii') if head[:1] == b's' else data

    def stop(self):
        """End the worker, if it still runs, and reap it; again, nothing."""
        if self.pipe is not None:
            self.pipe.close()
            self.pipe = None
        if self.pid is not None:
            # SIGKILL: the worker holds nothing to clean up, and it ends
            # even if stopped. The process stays a zombie until reaped, so
            # its pid cannot meanwhile name another process.
            with contextlib.suppress(OSError):
                os.kill(self.pid, signal.SIGKILL)
            with contextlib.suppress(ChildProcessError):
                os.waitpid(self.pid, 0)
            self.pid = None


def available_cores():
    """Return the number of cores this process may run on."""
    if hasattr(os, 'sched_getaffinity'):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


# ---------------------------------------------------------------- signals

# The signals that end a run, by name: what the program says, and its exit
# code is 128 + the signal's number (130, 143, 129).
_ENDINGS = (('SIGINT', 'interrupted'), ('SIGTERM', 'terminated'), ('SIGHUP', 'hung up'))


def ending_signals():
    """Return the numbers of the signals that end a run, of those this
    platform has: Ctrl-C, kill's default, the terminal closing."""
    return tuple(getattr(signal, name) for name, _ in _ENDINGS if hasattr(signal, name))


class Stopped(BaseException):
    """An ending signal arrived (a BaseException, like KeyboardInterrupt,
    so that only the cleanup code sees it on its way out): message is what
    the program says for it, code its exit code."""

    def __init__(self, signum):
        super().__init__(signum)
        self.signum = signum
        self.message = next((said for name, said in _ENDINGS
                             if getattr(signal, name, None) == signum), 'terminated')
        self.code = 128 + signum


def run_stoppable(function, stopped):
    """Return function(), where an ending signal (one the caller does not
    ignore: nohup's stays ignored) raises Stopped; when one does, return
    stopped(the Stopped) instead. Once function is done, a further signal
    is ignored until stopped has run, then every handler is put back."""

    def stop(signum, frame):
        raise Stopped(signum)

    handlers = {signum: stop for signum in ending_signals()
                if signal.getsignal(signum) != signal.SIG_IGN}
    saved = set_signal_handlers(handlers)
    try:
        try:
            return function()
        finally:
            # From here on a further signal could only cut the exit short.
            set_signal_handlers({signum: signal.SIG_IGN for signum in handlers})
    except Stopped as stop_signal:
        return stopped(stop_signal)
    except KeyboardInterrupt:  # SIGINT where no handler could be set
        return stopped(Stopped(signal.SIGINT))
    finally:
        set_signal_handlers(saved)


def worker_signals():
    """Return the handlers of a worker process: it leaves Ctrl-C and a
    closed terminal to its parent, which stops it, and ends at once on
    SIGTERM."""
    return {signum: (signal.SIG_DFL if signum == signal.SIGTERM else signal.SIG_IGN)
            for signum in ending_signals()}


def set_signal_handlers(handlers):
    """Set the handler of each signal in handlers, a dict {signal number:
    handler}, and return a dict of the handlers they had. Outside the main
    thread, where Python cannot set them, set nothing and return {}."""
    previous = {}
    try:
        for signum, handler in handlers.items():
            # None: a handler set outside Python, which cannot be put back.
            previous[signum] = signal.signal(signum, handler or signal.SIG_DFL)
    except ValueError:
        pass
    return previous


def signals_held():
    """Hold back the ending signals for a with block, where the system can:
    one that arrives meanwhile is delivered when the block ends."""
    return _signal_mask(getattr(signal, 'SIG_BLOCK', None))


def signals_released():
    """Let the ending signals through for a with block (in a worker forked
    while its parent held them)."""
    return _signal_mask(getattr(signal, 'SIG_UNBLOCK', None))


@contextlib.contextmanager
def _signal_mask(how):
    """Change this thread's mask of the ending signals by how (SIG_BLOCK or
    SIG_UNBLOCK) for the block, and put it back after; nothing where the
    system has no masks."""
    if how is None or not hasattr(signal, 'pthread_sigmask'):
        yield
        return
    previous = signal.pthread_sigmask(how, ending_signals())
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


# ---------------------------------------------------------------- memory

class NoRoom(MemoryError):
    """A job too large for the memory this process may have."""


def memory_available():
    """Return how many more bytes this process may take, as the system
    tells: the memory available to new work (Linux's MemAvailable), or less
    where an address-space limit (ulimit -v) leaves less; None when the
    system says neither."""
    room = None
    with contextlib.suppress(OSError, ValueError):
        with open('/proc/meminfo') as meminfo:
            for line in meminfo:
                if line.startswith('MemAvailable:'):
                    room = int(line.split()[1]) * 1024
    with contextlib.suppress(ImportError, OSError, ValueError, AttributeError):
        import resource
        limit = resource.getrlimit(resource.RLIMIT_AS)[0]
        if limit != resource.RLIM_INFINITY:
            with open('/proc/self/statm') as statm:
                used = int(statm.read().split()[0]) * os.sysconf('SC_PAGE_SIZE')
            room = limit - used if room is None else min(room, limit - used)
    return None if room is None else max(0, room)


def gigabytes(count):
    """Return a count of bytes as '1.5 GB' (or MB below a gigabyte)."""
    if count >= 1 << 30:
        return '%.1f GB' % (count / (1 << 30))
    return '%d MB' % (count >> 20)


@contextlib.contextmanager
def collector_paused():
    """Run the block with Python's cyclic garbage collector off, and leave
    it as it was (on or off) afterwards.

    For blocks that make many long-lived objects and no reference cycles,
    such as reading a scene and building its plan: there the collector
    walks the objects made so far again and again and finds nothing to
    free (at 100,000 spheres, a tenth of the work)."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()
