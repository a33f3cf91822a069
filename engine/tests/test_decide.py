"""Tests of the decisions (engine/decide.py and engine/exactly.py): each
kind the assignment's algorithm makes, in scenes that put it exactly on its
edge, against the exact image of the scene's text (samples/exact_reference.py,
in decimals); the bounds on cases worked by hand; the course scenes, whose
every decision the floats settle; and a channel no precision settles."""

import io
import os
import random
import unittest

import cast
import commandline
from data import Color, Finish, Light, Point, Sphere
from engine import decide, exact, exactly, render
from engine.scene import read_spheres

from engine.tests.support import in_temporary_directory, read_bytes, run_main, sample
import exact_reference  # noqa: E402  (samples/, put on the path by support)
import families  # noqa: E402


def prepared_plan(argv, lines):
    """Return the ScenePlan the program makes of ray_caster.py's arguments
    after the scene file's name, and the scene file's lines."""
    settings = commandline.parse_arguments(['scene.in'] + list(argv))
    spheres = read_spheres(lines, lambda message: None)
    return render.ScenePlan(exact.prepare(settings.view, settings.eye, settings.light,
                                          settings.ambient, spheres, settings.texts))


def teaching_image(scene):
    """Return cast.cast_all_rays' image of a families scene, its numbers
    read as doubles."""
    view, eye, spheres, ambient, light = scene
    number = float
    out = io.StringIO()
    cast.cast_all_rays(*map(number, view[:4]), *view[4:], Point(*map(number, eye)),
                       [Sphere(Point(*map(number, s[:3])), number(s[3]),
                               Color(*map(number, s[4:7])), Finish(*map(number, s[7:])))
                        for s in spheres],
                       Color(*map(number, ambient)),
                       Light(Point(*map(number, light[:3])), Color(*map(number, light[3:]))),
                       out)
    return out.getvalue()


def pixels_apart(first, second):
    """Return how many pixels two P3 texts of one size differ in."""
    a, b = first.split()[4:], second.split()[4:]
    return sum(a[k:k + 3] != b[k:k + 3] for k in range(0, len(a), 3))


class _Counted:
    """render._exact_pixel, counting its calls."""

    def __init__(self):
        self.calls, self.made = 0, render._exact_pixel

    def __call__(self, *arguments):
        self.calls += 1
        return self.made(*arguments)


class TestDecisionsOnTheirEdge(unittest.TestCase):

    # Where the teaching path (cast.py, in doubles) parts from the exact
    # image, and why; the families not named here it happens to get right.
    TEACHING_PARTS = {
        'rays exactly tangent (3-4-5, times 1.1)':
            'the discriminant of a tangent ray rounds below 0: missed',
        'the eye on a surface':
            'the eye, on the sphere in decimal, is off it in doubles',
        'R . V_dir exactly 1, roughness 1e-16':
            'R . V_dir rounds below 1 and its power 1e16 to 0: no highlight',
        'a channel of exactly 0.7 + 0.1':
            '0.7 + 0.1 is 0.7999999999999999 in doubles: 203 for 204',
        'roughness 1e300':
            'the highlight 1 - 1e-300 rounds to 1: 255 for 254',
        'scaled by 1e-200 and moved to (1, 1)':
            '1 + 1e-200 is 1 in doubles: the picture shifts',
        'radii 1e-150 to 5e-324 on pixel rays':
            'radius**2 underflows to 0: never met',
    }

    def setUp(self):
        self.counted = _Counted()
        render._exact_pixel = self.counted
        self.addCleanup(setattr, render, '_exact_pixel', self.counted.made)

    def test_every_decision_on_its_edge_is_exact(self):
        for name, scene in families.DECISIONS.items():
            with self.subTest(family=name):
                exactly_made = exact_reference.exact_image(*scene)
                plan = prepared_plan(*families.scene_arguments(scene))
                self.assertEqual(render.image_text(plan, 1), exactly_made)
                teaching = teaching_image(scene)
                if name in self.TEACHING_PARTS:
                    self.assertGreater(pixels_apart(teaching, exactly_made), 0)
        self.assertGreater(self.counted.calls, 0)  # some pixels made exactly

    def test_the_course_scenes_never_fall_back(self):
        # Every decision of the course's images is settled in floats: no
        # pixel is made exactly, and every byte is the course's.
        small = ('-view', '0.05859357', '0.44921857', '2.03125', '2.421875', '20', '20')
        images = [(('casting_test', 'part%d.ppm' % part), ('casting_test', 'part%d.in' % part),
                   ()) for part in range(1, 6)]
        images += [(('casting_test', 'part%d_small.ppm' % part),
                    ('casting_test', 'part%d.in' % part), small) for part in range(1, 6)]
        images += [(('sphere_light_ambient.ppm',), ('sphere.in',),
                    ('-light', '-100', '100', '-100', '0.8', '1.5', '0.8',
                     '-ambient', '0.2', '1.0', '0.2')),
                   (('independent', 'sphere.ppm'), ('sphere.in',), ()),
                   (('independent', 'bunny_small.ppm'), ('bunny_small.in',), ())]
        for reference, scene, argv in images:
            with self.subTest(image=os.path.join(*reference)):
                with open(sample(*scene)) as lines:
                    plan = prepared_plan(argv, list(lines))
                self.assertTrue(render.image_text(plan, 1).encode()
                                == read_bytes(sample(*reference)))
        self.assertEqual(self.counted.calls, 0)

    def test_small_spheres_are_settled_in_floats(self):
        # Spheres of radius 0.0158 (as 100,000 of samples/large_scene.py's
        # have), 30 to 40 from the eye, over a floor of radius 10,000 (348
        # pixels made exactly at the narrowest band): a hit's error over so small
        # a radius leaves the normal too loose at the narrowest grazing
        # band, so their bounds take a wider one (decide.GRAZES), and a
        # shadow ray's bounds are taken again at its own distance where the
        # scene-wide ones do not settle it. Few pixels are made exactly,
        # and the image is the one made with every pixel exact.
        rng = random.Random(7)
        lines = ['0 -10010 10 10000 0.8 0.8 0.7 0.2 0.4 0.5 0.05']
        lines += ['%.5f %.5f %.5f 0.0158 %.3f %.3f %.3f 0.2 0.4 0.5 0.05'
                  % (rng.uniform(-1.0, 1.0), rng.uniform(-0.75, 0.75), rng.uniform(30.0, 40.0),
                     rng.random(), rng.random(), rng.random()) for _ in range(400)]
        argv = ('-view', '-0.3', '0.3', '-0.225', '0.225', '64', '48')
        fast = render.image_text(prepared_plan(argv, lines), 1)
        self.assertLess(self.counted.calls, 8)
        floor_only = render.image_text(prepared_plan(argv, lines[:1]), 1)
        self.assertGreater(pixels_apart(fast, floor_only), 250)  # the small spheres seen
        made = decide.sphere_bounds
        decide.sphere_bounds = lambda *arguments: decide.STIFF
        try:
            self.assertEqual(fast, render.image_text(prepared_plan(argv, lines), 1))
        finally:
            decide.sphere_bounds = made
        self.assertGreater(self.counted.calls, 250)

    def test_a_channel_no_precision_settles_keeps_the_float_answer_and_says_so(self):
        # 0.7 + (0.1 + 1e-60) x 1 is 204/255 + 1e-60: 204, and doubles give
        # 203. With the precision capped at 40 digits the exact arithmetic
        # cannot settle it: the float answer stands, said once.
        scene = families.DECISIONS['a channel of exactly 0.7 + 0.1']
        spheres = [row[:8] + ['0.1' + '0' * 58 + '1'] + row[9:] for row in scene[2]]
        scene = scene[:2] + (spheres,) + scene[3:]
        argv, lines = families.scene_arguments(scene)
        centre = 3 * (12 * 32 + 23)  # pixel (23, 12), through (4.2, 0)
        self.assertEqual(exact_reference.exact_image(*scene).split()[4 + centre], '204')
        self.assertEqual(render.image_text(prepared_plan(argv, lines), 1).split()[4 + centre],
                         '204')
        said = []
        most = exactly.MOST_DIGITS
        exactly.MOST_DIGITS = exactly.FIRST_DIGITS
        try:
            plan = prepared_plan(argv, lines)
            plan.warn = said.append
            words = render.image_text(plan, 1).split()
        finally:
            exactly.MOST_DIGITS = most
        self.assertEqual(words[4 + centre], '203')
        self.assertEqual(len(said), 1)
        self.assertIn('closer than the exact arithmetic settles', said[0])


class TestBounds(unittest.TestCase):

    def test_a_channel_saturates_only_where_nothing_can_take_it_below_1(self):
        self.assertTrue(decide.saturates(2.0, (1.0, 0.4, 0.5), 1.0, 1.5))
        self.assertTrue(decide.saturates(1e300, (1e300, 0.4, 0.5), 1.0, 1.5))  # inf
        self.assertFalse(decide.saturates(1.0, (1.0, 0.4, 0.5), 1.0, 1.5))  # just 1
        self.assertFalse(decide.saturates(2.0, (1.0, -0.4, 0.5), 1.0, 1.5))  # diffuse < 0
        self.assertFalse(decide.saturates(2.0, (1.0, 0.4, 0.5), 1.0, -1.5))  # light < 0
        self.assertFalse(decide.saturates(0.5, (1.0, 0.4, 0.5), 1.0, 1.5))

    def test_an_unlit_channel_from_its_text(self):
        # surface x finish ambient x ambient light x 255, truncated: worked
        # by hand from the decimals.
        cases = [((0.7, 1.0, 1.0), ('0.7', None, None), 178),    # 178.5
                 ((0.8, 1.0, 1.0), ('0.8', None, None), 204),    # 204 exactly
                 ((0.1, 0.3, 1.0), ('0.1', '0.3', None), 7),     # 7.65
                 ((1e300, 1e300, 1.0), ('1e300', '1e300', '1'), 255),
                 ((-1e300, 1e300, 1.0), ('-1e300', '1e300', '1'), 0),
                 ((1e-300, 1.0, 1.0), ('1e-300', '1', '1'), 0),
                 ((2.0, 0.5, 1.0), ('2', '0.5', '1'), 255),      # 1 x 255
                 ((1.0, 1.0, 1.0), ('0.99999999999999999999', '1', '1'), 254)]
        for values, words, expected in cases:
            with self.subTest(words=words):
                self.assertEqual(decide.exact_ambient([values], [words]), (expected,))

    def test_a_dyadic_view_gives_exact_directions(self):
        # -10 10 -7.5 7.5 at 512 x 384 steps by 20/512 = 15/384 = 5 x 2**-7:
        # every direction (min_x + i dx, max_y - j dy, 0) - eye is exact for
        # the eye (0, 0, -14); an eye at -14.1 (no double holds it) is not.
        view = (-10.0, 10.0, -7.5, 7.5, 512, 384)
        texts = {'view': ['-10', '10', '-7.5', '7.5', '512', '384'], 'eye': ['0', '0', '-14']}
        self.assertEqual(decide.direction_error(view, 0.0, (0.0, 0.0, -14.0), texts), 0.0)
        texts['eye'] = ['0', '0', '-14.1']
        self.assertGreater(decide.direction_error(view, 0.0, (0.0, 0.0, -14.1), texts), 0.0)

    def test_an_overflowing_view_is_stiff_not_an_error(self):
        bounds = decide.PlanBounds((-1e308, 1e308, -1.0, 1.0, 4, 4), 0.0, (0.0, 0.0, -14.0),
                                   (-100.0, 100.0, -100.0, 1.5, 1.5, 1.5))
        self.assertTrue(bounds.stiff)


class TestNumbersAtTheEnds(unittest.TestCase):
    """Numbers the program cannot afford exactly, or that overflow doubles:
    one line said, the image made, no traceback."""

    SMALL = ['-view', '-10', '10', '-7.5', '7.5', '32', '24']

    def run_scene(self, line, *argv):
        """Return (exit code, standard error, image text) of the program on
        a scene of one line, at 32 x 24."""
        with in_temporary_directory():
            with open('scene.in', 'w') as out:
                out.write(line + '\n')
            code, errors = run_main(['scene.in'] + self.SMALL + list(argv) + ['-j', '1'])
            image = read_bytes('image.ppm').decode() if code == 0 else None
        return code, errors, image

    def test_an_exponent_beyond_reach_is_taken_as_its_double_and_said_once(self):
        # 1e-999999999 would take a billion digits: it is its double, 0.0,
        # said once for the line, and the image is that of a 0.
        line = '0 0 0 2 1e-999999999 0.5 0.5 0.2 0.4 0.5 1e-999999999'
        code, errors, made = self.run_scene(line)
        self.assertEqual(code, 0)
        self.assertEqual(errors.count('\n'), 1)
        self.assertIn('line 1: 1e-999999999 is beyond the exact range', errors)
        self.assertEqual(made, self.run_scene('0 0 0 2 0 0.5 0.5 0.2 0.4 0.5 0')[2])

    def test_an_eye_beyond_reach_is_said_once(self):
        line = '1 1 0 2 1 0.5 0.2 0.2 0.4 0.5 0.05'
        code, errors, made = self.run_scene(line, '-eye', '0', '0', '-1e-99999999')
        self.assertEqual(code, 0)
        self.assertEqual(errors.count('\n'), 1)
        self.assertIn('-eye: -1e-99999999 is beyond the exact range', errors)
        self.assertEqual(made, self.run_scene(line, '-eye', '0', '0', '0')[2])

    def test_a_word_of_thousands_of_digits_is_read_exactly(self):
        # A radius of 5,000 threes: kept as text (more than 15 digits), no
        # message, and the image the exact reference gives it.
        radius = '0.' + '3' * 5000
        line = '0 0 0 %s 1 0.5 0.2 0.2 0.4 0.5 0.05' % radius
        code, errors, made = self.run_scene(line)
        self.assertEqual((code, errors), (0, ''))
        self.assertEqual(made, exact_reference.exact_image(
            ('-10', '10', '-7.5', '7.5', 32, 24), ('0', '0', '-14'), [line.split()],
            ('1', '1', '1'), ('-100', '100', '-100', '1.5', '1.5', '1.5')))

    def test_colours_that_overflow_doubles_are_255(self):
        # A colour and an ambient finish of 1e300 (their product inf in
        # doubles), lights of 1e300 and 1e-300: the exact image.
        line = '1 1 0 2 1 1e300 1 1e300 0.4 0.5 0.05'
        argv = ['-light', '-100', '100', '-100', '1e300', '1.5', '1e-300']
        code, errors, made = self.run_scene(line, *argv)
        self.assertEqual((code, errors), (0, ''))
        self.assertEqual(made, exact_reference.exact_image(
            ('-10', '10', '-7.5', '7.5', 32, 24), ('0', '0', '-14'), [line.split()],
            ('1', '1', '1'), ('-100', '100', '-100', '1e300', '1.5', '1e-300')))


if __name__ == '__main__':
    unittest.main()
