"""Tests of the scene rebuilt from its decimal text (engine/exact.py): every
stiff family of samples/families.py against the exact reference renderer,
through the fast path and through the exact path alone."""

import os
import random
import unittest
from fractions import Fraction

import commandline
from engine import decide, exact, render
from engine.scene import (MODERATE_LENGTH, SphereArray, load_scene, read_spheres,
                          sphere_numbers)

from engine.tests.support import (case_count, in_temporary_directory,
                                  read_bytes, run_main, sample, SMALL_VIEW)

import exact_reference  # noqa: E402  (samples/, put on the path by support)
import families  # noqa: E402  (samples/, put on the path by support)


def image_difference(first, second):
    """Return (pixels that differ, largest channel difference) of two P3
    texts of the same size."""
    a, b = first.split()[4:], second.split()[4:]
    assert len(a) == len(b)
    channels = [abs(int(x) - int(y)) for x, y in zip(a, b)]
    pixels = sum(1 for i in range(0, len(channels), 3) if any(channels[i:i + 3]))
    return pixels, max(channels, default=0)


def at_size(scene, width, height):
    """Return a families scene with its view at width x height pixels."""
    view, *rest = scene
    return (tuple(view[:4]) + (width, height), *rest)


class TestExact(unittest.TestCase):
    """Stiff scenes read from their decimal text, each against the exact
    image samples/exact_reference.py renders (decimal arithmetic, apart
    from this project's code): every family of samples/families.py at 0
    pixels off, by the fast path and by the exact path alike, and the
    course scenes read as they are."""

    def rendered(self, scene):
        """Return the P3 text ray_caster.py writes for scene (text)."""
        argv, lines = families.scene_arguments(scene)
        with in_temporary_directory():
            with open('scene.in', 'w') as out:
                out.write('\n'.join(lines) + '\n')
            code, errors = run_main(['scene.in'] + argv + ['-j', '1'])
            self.assertEqual((code, errors), (0, ''))
            return read_bytes('image.ppm').decode()

    def test_every_family_is_exact(self):
        # At 32 x 24 (the families' pixels, every other one), through the
        # program.
        for name, scene in families.FAMILIES.items():
            with self.subTest(name=name):
                scene = at_size(scene, 32, 24)
                self.assertEqual(image_difference(self.rendered(scene),
                                                  exact_reference.exact_image(*scene)),
                                 (0, 0))

    def test_both_paths_agree_on_every_family(self):
        # The fast path, which settles what its floats can, and the
        # program's exact path, every pixel made exactly (every sphere
        # stiff): the same bytes, at 16 x 12.
        made = decide.sphere_bounds
        for name, scene in list(families.FAMILIES.items()) + list(families.DECISIONS.items()):
            with self.subTest(name=name):
                argv, lines = families.scene_arguments(at_size(scene, 16, 12))
                settings = commandline.parse_arguments(['scene.in'] + argv)

                def plan():
                    return render.ScenePlan(exact.prepare(
                        settings.view, settings.eye, settings.light, settings.ambient,
                        read_spheres(lines, self.fail), settings.texts))
                fast = render.image_text(plan(), 1)
                decide.sphere_bounds = lambda *arguments: decide.STIFF
                try:
                    exactly_made = render.image_text(plan(), 1)
                finally:
                    decide.sphere_bounds = made
                self.assertEqual(fast, exactly_made)

    def test_the_reference_has_digits_enough(self):
        # Moved by 1e100, the scene needs its digits of size 1 kept: the
        # reference takes 246 digits (the roughness 0.05 takes 2 of them),
        # more change nothing, and 50 (enough for the course scene as it
        # is) give another image.
        scene = families.FAMILIES['moved by 1e100 in x and y']
        digits = exact_reference.precision(*scene[:3], scene[4])
        self.assertEqual(digits, 2 * (100 - (-2)) + 2 + exact_reference.SPARE_DIGITS)
        image = exact_reference.exact_image(*scene)
        self.assertEqual(exact_reference.exact_image(*scene, digits=digits + 100), image)
        self.assertNotEqual(exact_reference.exact_image(*scene, digits=50), image)

    def test_the_reference_gives_the_course_images(self):
        # Written apart from the project, it agrees with the course.
        course = families.FAMILIES['course scene']
        small = (('0.05859357', '0.44921857', '2.03125', '2.421875', 20, 20),) + course[1:]
        full = (course[0][:4] + (512, 384),) + course[1:]
        for scene, name in ((small, 'part5_small.ppm'), (full, 'part5.ppm')):
            with self.subTest(name=name):
                self.assertEqual(exact_reference.exact_image(*scene).encode(),
                                 read_bytes(sample('casting_test', name)))

    def test_the_reference_gives_the_grading_images(self):
        # grade.py's images of sphere.in at 64x48 (samples/grading/) are
        # the exact renderer's, from the scene file's text.
        with open(sample('sphere.in')) as stream:
            spheres = [line.split() for line in stream if line.strip()]
        view = ('-10', '10', '-7.5', '7.5', 64, 48)
        for name, ambient, light in (
                ('sphere_64x48.ppm', families.AMBIENT, families.LIGHT),
                ('sphere_light_ambient_64x48.ppm', ('0.2', '1.0', '0.2'),
                 ('-100', '100', '-100', '0.8', '1.5', '0.8'))):
            with self.subTest(name=name):
                scene = (view, families.EYE, spheres, ambient, light)
                self.assertEqual(exact_reference.exact_image(*scene).encode(),
                                 read_bytes(sample('grading', name)))

    def test_the_course_scenes_are_read_as_they_are(self):
        # No course scene calls for preparing: each is rendered from the
        # doubles as read, its SphereArray the very one read.
        scenes = [('sphere.in', []), ('bunny_small.in', []), ('bunny_large.in', []),
                  ('dragon.in', []),
                  ('sphere.in', '-light -100 100 -100 0.8 1.5 0.8 -ambient 0.2 1.0 0.2'.split())]
        scenes += [(os.path.join('casting_test', 'part%d.in' % part), flags)
                   for part in range(1, 6) for flags in ([], SMALL_VIEW)]
        for name, flags in scenes:
            with self.subTest(name=name, flags=flags):
                settings = commandline.parse_arguments([sample(name)] + flags)
                spheres = load_scene(settings.filename, self.fail)
                self.assertFalse(exact.needs_preparing(settings.view, settings.eye,
                                                       settings.light, settings.ambient,
                                                       spheres))
                scene = exact.prepare(settings.view, settings.eye, settings.light,
                                      settings.ambient, spheres, settings.texts)
                self.assertIs(scene.spheres, spheres)
                self.assertEqual((scene.view, scene.plane_z, scene.eye, scene.ambient,
                                  scene.light),
                                 (settings.view, 0.0, settings.eye, settings.ambient,
                                  settings.light))

    def test_moderate_lines_are_decided_as_a_full_scan_decides(self):
        # read_spheres marks the lines it found moderate, and needs_preparing
        # then leaves their colours and coordinates unscanned: it must
        # decide as it does on the same numbers with nothing marked. The
        # words straddle each bound: 2**20, a radius under 2**-10 (far
        # against a coordinate of 2**20 - 1), 2**-200 written out in 61 and
        # 62 characters, exponents, a subnormal.
        tiny = '.' + '0' * 60 + '6'  # 6e-61, under 2**-200
        words = ['0', '1', '-2.5', '0.01', '0.0009', '1048575', '-1048575', '1048576',
                 '.' + '0' * 59 + '6', tiny, '1e-61', '3e5', '5e-324', '7E2']
        short = words[:7]  # a line of these is moderate if short enough
        rng = random.Random(20)
        view, eye = commandline.DEFAULT_VIEW, commandline.DEFAULT_EYE
        light, ambient = commandline.DEFAULT_LIGHT, commandline.DEFAULT_AMBIENT
        outcomes, moderate_lines = set(), 0
        for _ in range(case_count(400)):
            pool = rng.choice((short, words))
            lines = [' '.join(rng.choice(pool) for _ in range(11))
                     for _ in range(rng.randint(1, 3))]
            read = read_spheres(lines, self.fail)
            for line in lines:
                numbers = sphere_numbers(line)
                if type(numbers) is list:
                    moderate_lines += 1
                    self.assertTrue(all(abs(n) < 2 ** 20 and (n == 0 or abs(n) >= 2 ** -200)
                                        for n in numbers), line)
            unmarked = SphereArray()
            for row in read.rows():
                unmarked.extend(row)
            self.assertFalse(unmarked.moderate)
            decided = exact.needs_preparing(view, eye, light, ambient, read)
            self.assertEqual(decided,
                             exact.needs_preparing(view, eye, light, ambient, unmarked))
            outcomes.add((read.moderate, decided))
        self.assertEqual(outcomes, {(True, True), (True, False), (False, True), (False, False)})
        self.assertGreater(moderate_lines, 0)
        # The shortest line that holds a number under 2**-200 unwritten
        # with an exponent is longer than a moderate line may be.
        shortest = ' '.join([tiny] + ['1'] * 10)
        self.assertEqual(len(shortest), MODERATE_LENGTH + 2)
        self.assertIsNot(type(sphere_numbers(shortest)), list)

    def test_moving_to_the_eye_is_exact(self):
        # 1e30 + 1 is read as the double 1e30, but its text is kept: moved
        # to the eye at 1e30, the sphere is at 1, exactly; the view plane
        # at z = 0 follows the eye, to z = 14.
        spheres = read_spheres(['1000000000000000000000000000001 0 0 2 1 1 1 '
                                           '0.2 0.4 0.5 0.05'], self.fail)
        settings = commandline.parse_arguments(
            ['s.in', '-eye', '1e30', '0', '-14', '-view', '999999999999999999999999999990',
             '1000000000000000000000000000010', '-7.5', '7.5', '64', '48'])
        scene = exact.prepare(settings.view, settings.eye, settings.light,
                              settings.ambient, spheres, settings.texts)
        self.assertEqual(list(scene.spheres.numbers[:4]), [1.0, 0.0, 14.0, 2.0])
        self.assertEqual((scene.eye, scene.plane_z), ((0.0, 0.0, 0.0), 14.0))
        self.assertEqual(scene.view, (-10.0, 10.0, -7.5, 7.5, 64, 48))
        self.assertEqual(scene.light, (-1e30 - 100, 100.0, -86.0, 1.5, 1.5, 1.5))

    def test_colours_are_balanced_exactly(self):
        # A colour of 1e-322 (a subnormal, 1.2% off as a double) with an
        # ambient finish and an ambient light of 1e160: each product of the
        # light model keeps its value, now from doubles near 1.
        spheres = read_spheres(['0 0 0 1 1e-322 0 0 1e160 2 0.5 0.05'], self.fail)
        settings = commandline.parse_arguments(['s.in', '-ambient', '1e160', '1', '1',
                                                '-light', '0', '9', '-9', '3', '3', '3'])
        scene = exact.prepare(settings.view, settings.eye, settings.light,
                              settings.ambient, spheres, settings.texts)
        numbers = scene.spheres.numbers
        r, ka, kd, ks = numbers[4], numbers[7], numbers[8], numbers[9]
        self.assertTrue(0.5 <= r <= 2.0)
        # ambient: r * ka * ambient light; diffuse: light * r * kd; specular:
        # light * ks (the exact products: 1e-322 * 1e160 * 1e160, 3 * 1e-322
        # * 2, 3 * 0.5).
        products = [(Fraction(r) * Fraction(ka) * Fraction(scene.ambient[0]),
                     Fraction('1e-322') * Fraction('1e160') * Fraction('1e160')),
                    (Fraction(scene.light[3]) * Fraction(r) * Fraction(kd),
                     3 * Fraction('1e-322') * 2),
                    (Fraction(scene.light[3]) * Fraction(ks), Fraction('1.5'))]
        for balanced, product in products:
            with self.subTest(product=float(product)):
                self.assertAlmostEqual(float(balanced / product), 1.0, places=14)
