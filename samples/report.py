"""Error against run time: what accuracy each rendering path buys at what
cost, on the course scenes and on stiff scenes.

    python samples/report.py

For each scene it prints the spheres, pixels, seconds and the error of the
image against a trusted reference: pixels that differ and the largest
channel difference. The reference is the course's own image where there is
one, and elsewhere the exact image: the teaching functions run on
decimal.Decimal at 50 digits. Three paths are timed:
- fast: the renderer ray_caster.py uses (all cores);
- teaching: cast_ray, one Point and Vector at a time, in floats;
- exact: the teaching functions on 50-digit decimals;
- textbook: for contrast, the teaching path with the textbook quadratic
  (B*B - 4AC and (-B -+ sqrt)/2A) in place of the stable intersection.
The slow paths run only where they finish in seconds.
"""

import decimal
import io
import os
import platform
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SAMPLES = os.path.join(ROOT, 'samples')
sys.path.insert(0, ROOT)

import cast  # noqa: E402  (after the path is set)
import collisions  # noqa: E402
import commandline  # noqa: E402
import ray_caster  # noqa: E402
import render as fast_renderer  # noqa: E402
from data import Color, Finish, Light, Point, Sphere  # noqa: E402

SMALL = '-view 0.05859357 0.44921857 2.03125 2.421875 20 20'
TELEPHOTO = '-view -2 2 -1.5 1.5 64 48'
MOVED = ('-eye 1e9 1e9 -14 -view 999999990 1000000010 999999992.5 1000000007.5 '
         '64 48 -light 999999900 1000000100 -100 1.5 1.5 1.5')

# Each row: a label, the scene, its flags, the reference image (None: the
# exact image) and the paths to time.
SCENES = [
    ('sphere, light and ambient', 'sphere.in',
     '-light -100 100 -100 0.8 1.5 0.8 -ambient 0.2 1.0 0.2',
     'sphere_light_ambient.ppm', ('fast', 'teaching')),
    ('part 5', 'casting_test/part5.in', '', 'casting_test/part5.ppm',
     ('fast', 'teaching')),
    ('part 5, small view', 'casting_test/part5.in', SMALL,
     'casting_test/part5_small.ppm', ('fast', 'teaching', 'exact', 'textbook')),
    ('sphere (independent image)', 'sphere.in', '', 'independent/sphere.ppm',
     ('fast',)),
    ('bunny_small (independent image)', 'bunny_small.in', '',
     'independent/bunny_small.ppm', ('fast',)),
    ('unit sphere from 1e7', 'stiff/unit_sphere.in', '-eye 0 0 -1e7 ' + TELEPHOTO,
     None, ('fast', 'teaching', 'exact', 'textbook')),
    ('unit sphere from 1e8', 'stiff/unit_sphere.in', '-eye 0 0 -1e8 ' + TELEPHOTO,
     None, ('fast', 'teaching', 'exact', 'textbook')),
    ('unit sphere from 1e12', 'stiff/unit_sphere.in', '-eye 0 0 -1e12 ' + TELEPHOTO,
     None, ('fast', 'teaching', 'exact')),
    ('part 5 moved by 1e9', 'stiff/part5_moved_1e9.in', MOVED, None,
     ('fast', 'teaching', 'exact')),
]


def scene_arguments(scene, flags):
    """Return the cast_all_rays arguments (floats) for a scene and flags."""
    settings = commandline.parse_arguments([os.path.join(SAMPLES, scene)]
                                           + flags.split())
    spheres = ray_caster.load_scene(settings.filename, print)
    x, y, z, r, g, b = settings.light
    return (settings.view + (Point(*settings.eye), spheres,
                             Color(*settings.ambient),
                             Light(Point(x, y, z), Color(r, g, b))))


def exact(value):
    """Return a float of the scene as the Decimal of its shortest repr (the
    number as written in the file or on the command line)."""
    return decimal.Decimal(repr(value))


def decimal_arguments(arguments):
    """Return the cast_all_rays arguments in Decimals."""
    min_x, max_x, min_y, max_y, width, height, eye, spheres, color, light = arguments
    point = lambda p: Point(exact(p.x), exact(p.y), exact(p.z))  # noqa: E731
    colour = lambda c: Color(exact(c.r), exact(c.g), exact(c.b))  # noqa: E731
    scene = [Sphere(point(s.center), exact(s.radius), colour(s.color),
                    Finish(exact(s.finish.ambient), exact(s.finish.diffuse),
                           exact(s.finish.specular), exact(s.finish.roughness)))
             for s in spheres]
    return (exact(min_x), exact(max_x), exact(min_y), exact(max_y), width,
            height, point(eye), scene, colour(color),
            Light(point(light.pt), colour(light.color)))


def textbook_t(ray, sphere):
    """Return the nearest t >= 0 by the assignment's textbook quadratic."""
    d, f = ray.dir, ray.pt
    center = sphere.center
    fx, fy, fz = f.x - center.x, f.y - center.y, f.z - center.z
    a = d.x * d.x + d.y * d.y + d.z * d.z
    b = 2 * (fx * d.x + fy * d.y + fz * d.z)
    c = (fx * fx + fy * fy + fz * fz) - sphere.radius ** 2
    discriminant = b * b - 4 * a * c
    if discriminant < 0:
        return None
    root = discriminant ** 0.5
    for t in ((-b - root) / (2 * a), (-b + root) / (2 * a)):
        if t >= 0:
            return t
    return None


def render(arguments, path):
    """Return (P3 text, seconds) of the scene rendered by path."""
    out = io.StringIO()
    start = time.perf_counter()
    if path == 'textbook':
        stable = collisions.sphere_intersection_t
        collisions.sphere_intersection_t = textbook_t
        try:
            cast.cast_all_rays(*arguments, out)
        finally:
            collisions.sphere_intersection_t = stable
    elif path == 'exact':
        with decimal.localcontext() as context:
            context.prec = 50
            cast.cast_all_rays(*decimal_arguments(arguments), out)
    elif path == 'teaching':
        cast.cast_all_rays(*arguments, out)
    else:
        out.write(fast_renderer.image_text(fast_renderer.ScenePlan(*arguments)))
    return out.getvalue(), time.perf_counter() - start


def difference(image, reference):
    """Return (pixels that differ, largest channel difference)."""
    a, b = image.split()[4:], reference.split()[4:]
    channels = [abs(int(x) - int(y)) for x, y in zip(a, b)]
    pixels = sum(1 for i in range(0, len(channels), 3) if any(channels[i:i + 3]))
    return pixels, max(channels, default=0)


def main():
    print('Machine: %s, %d cores, Python %s\n'
          % (platform.machine(), os.cpu_count() or 1, platform.python_version()))
    print('| scene | reference | spheres | pixels | path | seconds '
          '| pixels that differ | largest difference |')
    print('|---|---|---|---|---|---|---|---|')
    for label, scene, flags, reference, paths in SCENES:
        arguments = scene_arguments(scene, flags)
        images = {}
        for path in paths:
            try:
                images[path] = render(arguments, path)
            except ArithmeticError as error:  # the textbook formula, far away
                images[path] = (None, type(error).__name__)
        if reference is None:
            trusted, source = images['exact'][0], 'exact (50 digits)'
        else:
            with open(os.path.join(SAMPLES, reference)) as stream:
                trusted, source = stream.read(), reference
        for path in paths:
            image, seconds = images[path]
            if image is None:
                print('| %s | %s | %d | %d | %s | fails: %s | | |'
                      % (label, source, len(arguments[7]),
                         arguments[4] * arguments[5], path, seconds))
                continue
            pixels, largest = difference(image, trusted)
            print('| %s | %s | %d | %d | %s | %.3f | %d | %d |'
                  % (label, source, len(arguments[7]),
                     arguments[4] * arguments[5], path, seconds, pixels, largest))


if __name__ == '__main__':
    main()
