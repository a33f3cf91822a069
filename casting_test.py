"""The Part 5 system test: prints the two-sphere scene as a P3 image.

    python casting_test.py > image.ppm
"""

import contextlib
import errno
import os
import sys

from cast import cast_all_rays
from data import Color, Finish, Light, Point, Sphere


def main():
    """Cast the Part 5 scene to standard output."""
    eye = Point(0.0, 0.0, -14.0)
    spheres = [
        Sphere(Point(1.0, 1.0, 0.0), 2.0, Color(0.0, 0.0, 1.0),
               Finish(0.2, 0.4, 0.5, 0.05)),
        Sphere(Point(0.5, 1.5, -3.0), 0.5, Color(1.0, 0.0, 0.0),
               Finish(0.4, 0.4, 0.5, 0.05)),
    ]
    light = Light(Point(-100.0, 100.0, -100.0), Color(1.5, 1.5, 1.5))
    ambient = Color(1.0, 1.0, 1.0)
    cast_all_rays(-10.0, 10.0, -7.5, 7.5, 512, 384, eye, spheres, ambient,
                  light)


def _stopped(code, message=None):
    """Say message on standard error (if any, and if standard error is
    there), send nothing more to standard output, not even at exit, and end
    with code."""
    if message is not None:
        with contextlib.suppress(OSError, ValueError, AttributeError):
            print(message, file=sys.stderr, flush=True)
    with contextlib.suppress(OSError, ValueError, AttributeError):
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    sys.exit(code)


if __name__ == '__main__':
    try:
        if sys.stdout is None:  # python casting_test.py >&-
            raise OSError(errno.EBADF, os.strerror(errno.EBADF))
        main()
        sys.stdout.flush()
    except KeyboardInterrupt:
        _stopped(130, 'interrupted')
    except BrokenPipeError:  # the reader stopped early (| head): no message
        _stopped(1)
    except OSError as error:  # a full disk, a closed standard output
        _stopped(1, 'casting_test: cannot write standard output: %s'
                 % error.strerror)
