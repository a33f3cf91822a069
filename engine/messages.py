"""The messages of a program: every line it says on standard error is
made here, as 'program: what: why', and every line of its results goes to
standard output here, so that neither can fail with a traceback.

    voice = Voice('ray_caster')
    voice.warn('cannot read', 'scene.in', 'No such file or directory')
      -> ray_caster: cannot read: scene.in: ... (each part joined by ': ')

A Voice whose standard error is closed says nothing and goes on (the
program's work matters more than its warnings); one whose standard output
is closed or full says why once, on standard error, and sends nothing
more there, not even at exit. A reader that stops reading early (| head)
gets no message at all.
"""

import contextlib
import errno
import os
import sys

from commandline import shown


class Voice:
    """The standard error and standard output of the program named
    program (None: messages without a name, such as a usage line)."""

    def __init__(self, program):
        self.program = program

    def line(self, *parts):
        """Return the message 'program: part: part ...'."""
        return ': '.join(((self.program,) if self.program else ()) + parts)

    def warn(self, *parts):
        """Say the message of parts on standard error (see line)."""
        self.plain(self.line(*parts))

    def plain(self, text):
        """Write text and a newline to standard error, as it is; when that
        is closed or gone, say nothing and go on."""
        if sys.stderr is None:
            return
        with contextlib.suppress(OSError, ValueError):
            print(text, file=sys.stderr, flush=True)

    def say(self, text):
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
            self.warn(cannot('write', 'standard output', error))
        # Nothing more goes there, not even the flush at exit.
        with contextlib.suppress(OSError, AttributeError, ValueError):
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return False


def cannot(verb, name, error):
    """Return the message for a file that cannot be read or written:
    'cannot VERB NAME: reason', the reason from the OSError or ValueError,
    the name shown escaped where it would not print as itself."""
    reason = getattr(error, 'strerror', None) or error
    return 'cannot %s %s: %s' % (verb, shown(name), reason)


def end(code):
    """End the process with code, now. Every file is closed by then and
    every message flushed (Voice flushes as it writes), so the
    interpreter's exit would only free each object one by one: 8 ms, 3% of
    sphere.in."""
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError, AttributeError):
            stream.flush()
    os._exit(code)
