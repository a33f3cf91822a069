"""The ray caster: reads a file of spheres, casts the scene and writes a P3
image to image.ppm in the current directory.

    python ray_caster.py <filename> [-eye x y z]
        [-view min_x max_x min_y max_y width height]
        [-light x y z r g b] [-ambient r g b]

Each line of the scene file is one sphere: eleven numbers,
x y z radius r g b ambient diffuse specular roughness. A line that is not
exactly eleven finite numbers is reported and skipped.

Exit codes: 0 image written, 1 error (nothing written), 2 usage.
"""

import math
import os
import re
import sys

import cast
import commandline
from data import Color, Finish, Light, Point, Sphere

OUTPUT_NAME = 'image.ppm'

# The eleven numbers of a sphere line, in order.
SPHERE_FIELDS = 11

# Only these characters can make up a line of decimal numbers. Within them
# float() accepts just the plain decimal notation commandline.parse_number
# takes (no "nan", "inf", "1_000" or other digits), and checking the line at
# once is much faster than matching each word.
_NUMBER_CHARACTERS = re.compile(r'[0-9eE+\-. \t\r\n\f\v]*')


class RayCasterError(Exception):
    """A problem that stops the program with a one-line message."""


def sphere_from_line(line):
    """Return the Sphere a scene line describes, or None when the line is
    not exactly eleven finite numbers."""
    words = line.split()
    if len(words) != SPHERE_FIELDS or _NUMBER_CHARACTERS.fullmatch(line) is None:
        return None
    try:
        numbers = [float(word) for word in words]
    except ValueError:  # such as "1e", "+-1" or "."
        return None
    if not all(map(math.isfinite, numbers)):  # 1e400 overflows to inf
        return None
    x, y, z, radius, r, g, b, ambient, diffuse, specular, roughness = numbers
    return Sphere(Point(x, y, z), radius, Color(r, g, b),
                  Finish(ambient, diffuse, specular, roughness))


def read_spheres(lines, warn):
    """Return the spheres of the scene lines, in order, calling warn with a
    message for each line that is not a sphere (lines count from 1)."""
    spheres = []
    for number, line in enumerate(lines, 1):
        sphere = sphere_from_line(line)
        if sphere is None:
            warn('malformed sphere on line %d ... skipping' % number)
        else:
            spheres.append(sphere)
    return spheres


def load_scene(filename, warn):
    """Return the spheres in the file filename; raise RayCasterError when it
    cannot be read."""
    try:
        with open(filename, 'rb') as scene:
            # Bytes that are not ASCII cannot be part of a number, so a
            # one-to-one decoding keeps every line and makes it malformed.
            return read_spheres((line.decode('latin-1') for line in scene),
                                warn)
    except OSError as error:
        raise RayCasterError('cannot read %s: %s'
                             % (filename, error.strerror or error))


def write_atomically(path, write):
    """Call write(stream) on a new file beside path and move it into place
    only when write returns, so that path is never left half written."""
    directory = os.path.dirname(path) or '.'
    temporary = os.path.join(directory, '.%s.%d.tmp'
                             % (os.path.basename(path), os.getpid()))
    try:
        with open(temporary, 'w', newline='\n') as stream:
            write(stream)
        os.replace(temporary, path)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


def render(settings, spheres, stream):
    """Write the image that settings and spheres describe to stream."""
    eye = Point(*settings.eye)
    x, y, z, r, g, b = settings.light
    light = Light(Point(x, y, z), Color(r, g, b))
    ambient = Color(*settings.ambient)
    min_x, max_x, min_y, max_y, width, height = settings.view
    cast.cast_all_rays(min_x, max_x, min_y, max_y, width, height, eye,
                       spheres, ambient, light, stream, jobs=settings.jobs)


def main(argv=None):
    """Run the ray caster on argv (the arguments after the program name)
    and return the exit code."""
    argv = sys.argv[1:] if argv is None else argv

    def warn(message):
        print(message, file=sys.stderr)

    try:
        settings = commandline.parse_arguments(argv)
    except commandline.UsageError as error:
        warn(str(error))
        return 2
    for warning in settings.warnings:
        warn('ray_caster: ' + warning)
    try:
        spheres = load_scene(settings.filename, warn)
        write_atomically(OUTPUT_NAME,
                         lambda stream: render(settings, spheres, stream))
    except RayCasterError as error:
        warn('ray_caster: %s' % error)
        return 1
    except OSError as error:
        warn('ray_caster: cannot write %s: %s'
             % (OUTPUT_NAME, error.strerror or error))
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
