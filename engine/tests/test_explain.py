"""Tests of --explain (engine/explain.py): one pixel's steps, whose colour
is cast_ray's and whose integers are the renderer's bytes."""

import contextlib
import io
import os
import tracemalloc
import unittest

import cast
import commandline
import ray_caster
from engine import exact, explain, render
from engine.scene import read_spheres
from data import Color, Light, Point

from engine.tests.support import (in_temporary_directory, sample, SMALL_VIEW)

import families  # noqa: E402  (samples/, put on the path by support)


def sample_lines(*parts):
    """Return the lines of a scene file in samples/."""
    with open(sample(*parts)) as stream:
        return stream.read().splitlines()


class TestExplain(unittest.TestCase):
    """--explain: the steps of one pixel, whose colour is cast_ray's and
    whose integers are the renderer's bytes, on every pixel of small
    images of the kinds of scene there are."""

    def scene(self, lines, argv):
        """Return (the exact.Scene both renderers take, rebuilt) for scene
        lines and flags, as ray_caster.py makes them."""
        settings = commandline.parse_arguments(['scene.in'] + argv)
        spheres = read_spheres(lines, self.fail)
        rebuilt = exact.needs_preparing(settings.view, settings.eye, settings.light,
                                        settings.ambient, spheres)
        return exact.prepare(settings.view, settings.eye, settings.light, settings.ambient,
                             spheres, settings.texts), rebuilt

    def test_every_pixel_is_written_as_explained(self):
        # The course scenes (sphere.in's shadow on its floor, Part 5, the
        # bunny), a light on a surface, a scene rebuilt from its text far
        # from the origin, subnormal colours: the explanation's colour is
        # cast_ray's to the bit, its integers the fast renderer's bytes.
        view = ['-view', '-10', '10', '-7.5', '7.5', '24', '18']
        scenes = {
            'sphere.in': (sample_lines('sphere.in'), view),
            'part 5, small view': (sample_lines('casting_test', 'part5.in'), SMALL_VIEW),
            'bunny_small.in': (sample_lines('bunny_small.in'), view),
        }
        for name in ('the light on top of the small sphere', 'moved by 1e15 in x and y',
                     'subnormal colours, finishes and lights of 1e160'):
            argv, lines = families.scene_arguments(families.FAMILIES[name])
            scenes[name] = (lines, argv[:5] + ['24', '18'] + argv[7:])
        pixels = 0
        for name, (lines, argv) in scenes.items():
            scene, rebuilt = self.scene(lines, argv)
            width, height = scene.view[4:]
            x, y, z, r, g, b = scene.light
            args = scene.view + (Point(*scene.eye), list(scene.spheres), Color(*scene.ambient),
                                 Light(Point(x, y, z), Color(r, g, b)))
            plan = render.ScenePlan(scene)
            written = [int(word) for word in render.image_text(plan, 1).split()[4:]]
            rows = list(cast.cast_rows(*args, plane_z=scene.plane_z))
            with self.subTest(name=name):
                for row in range(height):
                    for column in range(width):
                        lines = explain.explain_pixel(scene, column, row, rebuilt)
                        at = 3 * (row * width + column)
                        self.assertEqual(explain.written_channels(lines),
                                         tuple(written[at:at + 3]), (column, row))
                        colour = rows[row][column]
                        if colour != cast.BACKGROUND:
                            self.assertIn('10. The colour: ', lines[-2])
                            self.assertIn('= (%r, %r, %r).' % colour, lines[-2])
                        pixels += 1
        self.assertEqual(pixels, 4 * 24 * 18 + 400 + 24 * 18)

    def test_one_pixel_costs_one_pixel(self):
        # A pixel of a 1 x 100,000,000 view (within the pixel limit): its
        # ray is found alone, no row's y listed first, so the steps take
        # what one pixel takes, whatever the view's size. Its colour is
        # cast_ray's for the ray through that pixel, worked out here.
        lines = sample_lines('sphere.in')
        scene, rebuilt = self.scene(lines, ['-view', '-10', '10', '-7.5', '7.5',
                                            '1', '100000000'])
        tracemalloc.start()
        try:
            steps = explain.explain_pixel(scene, 0, 50000000, rebuilt)
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
        self.assertLess(peak, 4 * 1024 * 1024)  # a list of 10**8 ys alone is 800 MB
        ray = cast.eye_ray(Point(0.0, 0.0, -14.0),
                           Point(-10.0, 7.5 - 50000000 * (15.0 / 100000000), 0.0))
        colour = cast.cast_ray(ray, list(scene.spheres), Color(*scene.ambient),
                               Light(Point(*scene.light[:3]), Color(*scene.light[3:])),
                               Point(0.0, 0.0, -14.0))
        self.assertIn('= (%r, %r, %r).' % (colour.r, colour.g, colour.b), steps[-2])

    def test_a_pixel_in_a_shadow(self):
        # sphere.in: the floor (sphere 2) below the magenta sphere, in its
        # shadow; the ray through the pixel, worked by hand: the view
        # point is (-10 + 26 * 0.625, 7.5 - 20 * 0.625, 0) = (6.25, -5, 0).
        code, output = self.explain(sample('sphere.in'), '-view', '-10', '10', '-7.5',
                                    '7.5', '32', '24', '--explain', '26', '20')
        self.assertEqual(code, 0)
        lines = output.splitlines()
        self.assertEqual(lines[0], 'Pixel (26, 20): column 26 of 0..31, row 20 of 0..23 '
                                   '(from the top left).')
        self.assertIn('through the view point (6.25, -5.0, 0.0)', lines[1])
        self.assertIn('ray.dir = vector_from_to(eye, point) = <6.25, -5.0, 14.0>.', lines[1])
        steps = [line.split('.')[0] for line in lines if line[:1].isdigit()]
        self.assertEqual(steps, [str(n) for n in (1, 2, 3, 4, 5, 6, 7, 10, 11)])
        self.assertIn('3. The nearest: sphere 2,', output)
        self.assertIn('   sphere 1, centre (1.0, 1.0, 0.0), radius 2.0, blocks the light: '
                      'in shadow', output)
        # Ambient only: 0.2 0.2 0.6 x 0.4 x 1 = 0.08 0.08 0.24, times 255: 20 20 61.
        self.assertTrue(lines[-1].endswith('capped to 0..255: 20 20 61.'), lines[-1])

    def test_a_pixel_that_meets_nothing(self):
        # Part 5's two spheres are far from the top left corner.
        code, output = self.explain(sample('casting_test', 'part5.in'), '--explain', '0', '0')
        self.assertEqual(code, 0)
        self.assertIn('2. The spheres it meets (sphere_intersection_point): 0 of 2.', output)
        self.assertIn('3. It meets no sphere: the background, white (1.0, 1.0, 1.0).', output)
        self.assertTrue(output.endswith('capped to 0..255: 255 255 255.\n'))

    def test_a_pixel_outside_the_image_is_a_usage_error(self):
        code, output = self.explain(sample('sphere.in'), '-view', '-1', '1', '-1', '1',
                                    '4', '3', '--explain', '4', '0')
        self.assertEqual(code, 2)
        self.assertEqual(output, 'ray_caster: --explain 4 0: the image is 4 x 3, so the '
                                 'column is 0..3 and the row 0..2\n')
        for words in (['--explain'], ['--explain', '1'], ['--explain', '1', '-2'],
                      ['--explain', '1.5', '2'], ['--explain', 'a', 'b']):
            with self.subTest(words=words):
                self.assertEqual(self.explain(sample('sphere.in'), *words),
                                 (2, commandline.EXPLAIN_USAGE + '\n'))

    def test_no_image_is_written(self):
        out, errors = io.StringIO(), io.StringIO()
        with in_temporary_directory(), contextlib.redirect_stdout(out), \
                contextlib.redirect_stderr(errors):
            code = ray_caster.main([sample('sphere.in'), '--explain', '1', '1'])
            written = os.listdir('.')
        self.assertEqual((code, errors.getvalue(), written), (0, '', []))
        self.assertTrue(out.getvalue().startswith('Pixel (1, 1): column 1 of 0..511,'))

    def explain(self, *argv):
        """Return (exit code, standard output and error) of ray_caster.main."""
        out = io.StringIO()
        with in_temporary_directory(), contextlib.redirect_stdout(out), \
                contextlib.redirect_stderr(out):
            code = ray_caster.main(list(argv))
        return code, out.getvalue()
