"""Error against run time: what accuracy each rendering path buys at what
cost, on the course scenes and on stiff ones.

    python samples/report.py            # the table, and error_against_time.svg
    python samples/report.py --quick    # the stiff scenes only

For each scene it prints the spheres and pixels, and for each path the
error of its image against a trusted reference (pixels that differ and the
largest channel difference) and its seconds. The reference is the course's own image where
there is one, else the exact image of samples/exact_reference.py (decimal
arithmetic at the digits its numbers need, given in the table; rendered
again with 100 digits more, which must change nothing). The paths:
- fast: what ray_caster.py does, from the scene's text (exact.py's
  preparation where it applies, then the fast renderer, one process);
- teaching: cast_ray, one Point and Vector at a time, on the same
  prepared doubles;
- exact: the exact reference itself;
- textbook: for contrast, the scene read as plain doubles (no
  preparation) and cast_ray with the assignment's textbook quadratic
  (B*B - 4AC, (-B -+ sqrt)/2A) in place of the stable intersection.
The picture, error_against_time.svg beside this script, puts each scene
and path at its seconds (across) and its pixels off (up).
"""

import io
import math
import os
import platform
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SAMPLES = os.path.join(ROOT, 'samples')
sys.path.insert(0, ROOT)
sys.path.insert(0, SAMPLES)

import cast  # noqa: E402  (after the path is set)
import collisions  # noqa: E402
import commandline  # noqa: E402
import exact_reference  # noqa: E402
import families  # noqa: E402
from data import Color, Light, Point  # noqa: E402
from engine import exact, image, render  # noqa: E402
from engine.scene import read_spheres, teaching  # noqa: E402

PATHS = ('fast', 'teaching', 'exact', 'textbook')
SMALL = '-view 0.05859357 0.44921857 2.03125 2.421875 20 20'.split()
PICTURE = os.path.join(SAMPLES, 'error_against_time.svg')

# The course scenes with a course image: label, scene file, flags, image,
# paths (the slow ones only where they take seconds).
COURSE = [
    ('sphere, light and ambient', 'sphere.in',
     '-light -100 100 -100 0.8 1.5 0.8 -ambient 0.2 1.0 0.2'.split(),
     'sphere_light_ambient.ppm', PATHS),
    ('part 5', 'casting_test/part5.in', [], 'casting_test/part5.ppm', PATHS),
    ('part 5, small view', 'casting_test/part5.in', SMALL, 'casting_test/part5_small.ppm',
     PATHS),
    ('sphere (independent image)', 'sphere.in', [], 'independent/sphere.ppm', PATHS),
    ('bunny_small (independent image)', 'bunny_small.in', [], 'independent/bunny_small.ppm',
     ('fast',)),
]


def scene_of_text(lines, argv):
    """Return (settings, spheres) for scene lines and flags, as
    ray_caster.py reads them."""
    settings = commandline.parse_arguments(['scene.in'] + argv)
    return settings, read_spheres(lines, print)


def course_text_scene(lines, argv):
    """Return a course scene's (view, eye, spheres, ambient, light) as the
    decimal words read (a default's as its double's repr), for
    exact_reference.exact_image."""
    settings = commandline.parse_arguments(['scene.in'] + argv)

    def words(name):
        values = getattr(settings, name)
        texts = settings.texts.get(name) or [None] * len(values)
        return tuple(repr(value) if text is None else text for value, text in zip(values, texts))
    view = words('view')[:4] + tuple(settings.view[4:])
    return (view, words('eye'), [line.split() for line in lines if line.split()],
            words('ambient'), words('light'))


def plain_arguments(settings, spheres):
    """Return cast_all_rays' arguments for the scene as read (doubles)."""
    x, y, z, r, g, b = settings.light
    return settings.view + (Point(*settings.eye), list(spheres),
                            Color(*settings.ambient), Light(Point(x, y, z), Color(r, g, b)))


def render_path(path, settings, spheres, text_scene):
    """Return (P3 text, seconds) of the scene rendered by path."""
    start = time.perf_counter()
    if path == 'exact':
        text = exact_reference.exact_image(*text_scene)
    elif path == 'textbook':
        stable = collisions.sphere_intersection_t
        collisions.sphere_intersection_t = textbook_t
        try:
            out = io.StringIO()
            cast.cast_all_rays(*plain_arguments(settings, spheres), out)
            text = out.getvalue()
        finally:
            collisions.sphere_intersection_t = stable
    else:
        scene = exact.prepare(settings.view, settings.eye, settings.light,
                              settings.ambient, spheres, settings.texts)
        if path == 'fast':
            text = render.image_text(render.ScenePlan(scene), 1)
        else:
            rows = cast.cast_rows(*scene.view, *teaching(scene), plane_z=scene.plane_z)
            text = image.p3_header(*scene.view[4:]) + ''.join(map(image.row_text, rows))
    return text, time.perf_counter() - start


def textbook_t(ray, sphere):
    """Return the nearest t >= 0 by the assignment's textbook quadratic."""
    d, f = ray.dir, ray.pt
    center = sphere.center
    fx, fy, fz = f.x - center.x, f.y - center.y, f.z - center.z
    a = d.x * d.x + d.y * d.y + d.z * d.z
    b = 2 * (fx * d.x + fy * d.y + fz * d.z)
    c = (fx * fx + fy * fy + fz * fz) - sphere.radius * sphere.radius
    discriminant = b * b - 4 * a * c
    if not a > 0 or discriminant < 0:
        return None
    root = discriminant ** 0.5
    for t in ((-b - root) / (2 * a), (-b + root) / (2 * a)):
        if t >= 0:
            return t
    return None


def difference(image_text, reference):
    """Return (pixels that differ, largest channel difference)."""
    a, b = image_text.split()[4:], reference.split()[4:]
    channels = [abs(int(x) - int(y)) for x, y in zip(a, b)]
    pixels = sum(1 for i in range(0, len(channels), 3) if any(channels[i:i + 3]))
    return pixels, max(channels, default=0)


def scenes(quick):
    """Yield (label, lines, flags, reference file or None, paths, text
    scene or None) for every scene of the report."""
    if not quick:
        for label, name, flags, reference, paths in COURSE:
            with open(os.path.join(SAMPLES, name)) as stream:
                lines = stream.read().splitlines()
            yield label, lines, flags, reference, paths, course_text_scene(lines, flags)
    for group in (families.FAMILIES, families.DECISIONS):
        for label, text_scene in group.items():
            argv, lines = families.scene_arguments(text_scene)
            yield label, lines, argv, None, PATHS, text_scene


def main():
    quick = '--quick' in sys.argv[1:]
    print('Machine: %s, %d cores, Python %s\n'
          % (platform.machine(), os.cpu_count() or 1, platform.python_version()))
    print('Each path: pixels that differ / largest channel difference, seconds.\n')
    print('| scene | reference | spheres | pixels | %s |' % ' | '.join(PATHS))
    print('|---|---|---|---|%s' % ('---|' * len(PATHS)))
    points = []
    for label, lines, argv, reference, paths, text_scene in scenes(quick):
        settings, spheres = scene_of_text(lines, argv)
        pixels = settings.view[4] * settings.view[5]
        images = {path: render_path(path, settings, spheres, text_scene) for path in paths}
        if reference is None:
            trusted = images['exact'][0]
            digits = exact_reference.precision(*text_scene[:3], text_scene[4])
            more = exact_reference.exact_image(*text_scene, digits=digits + 100)
            unsettled = '' if more == trusted else ' (MORE DIGITS DIFFER)'
            source = 'exact, %d digits%s' % (digits, unsettled)
        else:
            with open(os.path.join(SAMPLES, reference)) as stream:
                trusted, source = stream.read(), reference
        cells = []
        for path in PATHS:
            if path not in images:
                cells.append('')
                continue
            text, seconds = images[path]
            off, largest = difference(text, trusted)
            points.append((label, path, seconds, off))
            cells.append('%d / %d, %.3f s' % (off, largest, seconds))
        print('| %s | %s | %d | %d | %s |'
              % (label, source, len(spheres), pixels, ' | '.join(cells)))
    with open(PICTURE, 'w') as out:
        out.write(svg(points))
    print('\nThe picture: %s' % os.path.relpath(PICTURE, ROOT))


# ---------------------------------------------------------------- the picture

COLOURS = {'fast': '#1f6fd1', 'teaching': '#2a9d3f', 'exact': '#7a3fb0',
           'textbook': '#d1461f'}
WIDTH, HEIGHT, LEFT, BOTTOM = 720, 440, 70, 50


def svg(points):
    """Return an SVG picture of points (label, path, seconds, pixels off):
    seconds across on a log scale, pixels off up (0 at the foot, then a log
    scale from 1 to the most), a mark a point, coloured by path."""
    seconds = [s for _, _, s, _ in points]
    most = max([off for _, _, _, off in points] + [10])
    low = math.floor(math.log10(max(min(seconds), 1e-4)))
    high = math.ceil(math.log10(max(seconds)))

    def across(s):
        return LEFT + (WIDTH - LEFT - 20) * (math.log10(max(s, 10 ** low)) - low) / (high - low)

    def up(off):
        rise = 0.0 if off == 0 else 0.08 + 0.92 * math.log10(off) / math.log10(most)
        return HEIGHT - BOTTOM - (HEIGHT - BOTTOM - 30) * rise

    parts = ['<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" '
             'font-family="sans-serif" font-size="12">' % (WIDTH, HEIGHT),
             '<rect width="100%" height="100%" fill="white"/>',
             '<text x="%d" y="18" font-size="14">Pixels off against the exact image, '
             'and seconds, for each scene and path</text>' % LEFT]
    for power in range(low, high + 1):
        x = across(10 ** power)
        parts.append('<line x1="%.1f" y1="30" x2="%.1f" y2="%d" stroke="#ddd"/>'
                     % (x, x, HEIGHT - BOTTOM))
        parts.append('<text x="%.1f" y="%d" text-anchor="middle">1e%d s</text>'
                     % (x, HEIGHT - BOTTOM + 16, power))
    for off in [0] + [10 ** k for k in range(int(math.log10(most)) + 1)] + [most]:
        y = up(off)
        parts.append('<line x1="%d" y1="%.1f" x2="%d" y2="%.1f" stroke="#ddd"/>'
                     % (LEFT, y, WIDTH - 20, y))
        parts.append('<text x="%d" y="%.1f" text-anchor="end">%d</text>' % (LEFT - 6, y + 4, off))
    for label, path, s, off in points:
        parts.append('<circle cx="%.1f" cy="%.1f" r="4" fill="%s" fill-opacity="0.75">'
                     '<title>%s, %s: %d pixels off, %.3f s</title></circle>'
                     % (across(s), up(off), COLOURS[path], _escaped(label), path, off, s))
    for number, path in enumerate(PATHS):
        x = LEFT + 10 + 120 * number
        parts.append('<circle cx="%d" cy="%d" r="5" fill="%s"/>' % (x, HEIGHT - 14, COLOURS[path]))
        parts.append('<text x="%d" y="%d">%s</text>' % (x + 9, HEIGHT - 10, path))
    parts.append('</svg>\n')
    return '\n'.join(parts)


def _escaped(text):
    """Return text with &, < and > escaped for XML."""
    return text.replace('&', '&amp;').replace('<', '&lt;').replace('>', '&gt;')


if __name__ == '__main__':
    main()
