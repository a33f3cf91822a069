"""The Part 5 system test: prints the two-sphere scene as a P3 image.

    python casting_test.py > image.ppm
"""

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


if __name__ == '__main__':
    try:
        main()
        sys.stdout.flush()
    except BrokenPipeError:  # the reader stopped early (| head): no traceback
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(1)
