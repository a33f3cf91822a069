"""The slower tests, loaded by tests.py (python tests.py runs them all).

The fast renderer against the teaching path, culling, stiff and extreme
scenes against exact images, the program's messages and exit codes,
robustness (lost output, hostile input, signals, a fuzz test), the user
interface, and the system tests against the course's reference images.
None of them depends on how fast the machine is: renders that must be slow
are made long, waits are for something observable, and the random tests
run a fixed, seeded number of cases (RAY_CASTER_TEST_CASES multiplies it,
for a longer run).
"""

import ast
import contextlib
import csv
import errno
import gc
from fractions import Fraction
import inspect
import io
import json
import math
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import tracemalloc
import unittest
import unittest.mock

import cast
import collisions
import commandline
import culling
import contract
import exact
import explain
import grade
import image
import ray_caster
import render
from data import Color, Finish, Light, Point, Ray, Sphere, Vector
from tests import (SMALL_VIEW, VectorAssertions, decode_png, plain_sphere,
                   ppm_values, read_bytes, sample)
from vector_math import normalize_vector, vector_from_to

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, 'samples'))
import exact_reference  # noqa: E402  (samples/, after the path is set)
import families  # noqa: E402
import textbook  # noqa: E402


# What --compare says after the summary when the images differ.
EXPLAIN_HINT = ('how the renderer makes a pixel, step by step: python ray_caster.py '
                '<scene> [flags that made the image] --explain COLUMN ROW\n')


# The signal tests signal the programs they start, which keep a signal
# their caller ignores (as under nohup): the suite, started with one
# ignored (a background job of a script), passes the ignoring on. For the
# suite's length it takes those signals itself, doing nothing, and its
# programs start with the default (an exec keeps an ignored signal, not a
# handler).
_INHERITED = {}


def _passed_over(signum, frame):
    """A signal the suite's caller ignores: still ignored."""


def setUpModule():
    for signum in render.ENDING_SIGNALS:
        if signal.getsignal(signum) == signal.SIG_IGN:
            _INHERITED[signum] = signal.signal(signum, _passed_over)


def tearDownModule():
    for signum, handler in _INHERITED.items():
        signal.signal(signum, handler)
    _INHERITED.clear()


def case_count(count):
    """Return how many cases a random test runs: count, times the whole
    number in RAY_CASTER_TEST_CASES when it is set (for a longer run)."""
    factor = os.environ.get('RAY_CASTER_TEST_CASES', '1')
    return count * (int(factor) if factor.isdigit() and int(factor) > 0 else 1)


def teaching_image(*scene):
    """Return the P3 text cast.cast_all_rays prints for scene, its
    arguments (view, eye, spheres, ambient colour and light)."""
    out = io.StringIO()
    cast.cast_all_rays(*scene, out)
    return out.getvalue()


def fast_image(*scene, jobs=None, cull=True):
    """Return the P3 text the fast renderer gives for the same scene."""
    return render.image_text(render.ScenePlan(*scene, cull=cull), jobs)


DEFAULT_LIGHT_AT = Light(Point(-100.0, 100.0, -100.0), Color(1.5, 1.5, 1.5))


# ---------------------------------------------------------------- culling

class TestCulling(unittest.TestCase):
    """The bounds of culling.py, by hand, and never a sphere dropped that
    the intersection test hits."""

    def test_slope_range(self):
        # A circle of radius 1 at distance 2 straight ahead: the tangents
        # are at 30 degrees, slopes +-tan(30) = +-1/sqrt(3).
        low, high = culling.slope_range(0.0, 2.0, 1.0)
        self.assertAlmostEqual(low, -1 / math.sqrt(3))
        self.assertAlmostEqual(high, 1 / math.sqrt(3))
        # Wholly behind: no ray with V > 0 meets it.
        self.assertIsNone(culling.slope_range(0.0, -2.0, 1.0))
        # Beside the origin, crossing V = 0: unbounded on one side.
        low, high = culling.slope_range(2.0, 0.0, 1.0)
        self.assertEqual(high, math.inf)
        self.assertAlmostEqual(low, math.tan(math.pi / 2 - math.pi / 6))
        # The origin inside: every slope.
        self.assertEqual(culling.slope_range(0.1, 0.1, 1.0),
                         (-math.inf, math.inf))

    def test_light_cone(self):
        # From a light at the origin, a sphere at (0, 0, 10) of radius 5
        # spans asin(5/10) = 30 degrees: limit -cos(30 degrees) (widened by
        # 1e-9), reach (10 - 5) * 1e4 - 10 = 49990.
        mx, my, mz, limit, reach = culling.light_cone((0.0, 0.0, 0.0),
                                                      (0.0, 0.0, 10.0), 5.0)
        self.assertEqual((mx, my, mz), (0.0, 0.0, 1.0))
        self.assertAlmostEqual(limit, -math.sqrt(3) / 2)
        self.assertGreater(limit, -math.sqrt(3) / 2)  # widened: fewer rays left out
        self.assertAlmostEqual(reach, 49990.0, places=3)
        # the light inside the sphere, or a cone too narrow: every ray
        for center, radius in (((0.0, 0.0, 10.0), 20.0), ((0.0, 0.0, 10.0), 1e-6)):
            with self.subTest(radius=radius):
                self.assertEqual(culling.light_cone((0.0, 0.0, 0.0), center,
                                                    radius), culling.NO_CONE)

    def test_ranges(self):
        # Each row: numbers, and whether they are plain (0, or 2**-100 to
        # 2**100 in size) and within the range of screen boxes (1e150).
        rows = [((-10.0, 10.0, 4.0, 0.0, -0.0), True, True),
                ((2.0 ** 100, -2.0 ** -100), True, True),
                ((2.0 ** 101,), False, True), ((2.0 ** -101,), False, True),
                ((1e76,), False, True), ((1e-300,), False, True),
                ((1e150,), False, True), ((2e150,), False, False)]
        for numbers, plain, boxed in rows:
            with self.subTest(numbers=numbers):
                self.assertIs(collisions.is_plain(*numbers), plain)
                self.assertIs(culling.within_box_range(*numbers), boxed)

    def test_culling_never_drops_a_sphere_that_is_hit(self):
        # Random spheres and rays: every sphere the intersection test hits
        # is among the candidates the screen bins and the light buffer give.
        rng = random.Random(101)
        for trial in range(case_count(6)):
            spheres = [plain_sphere(rng.uniform(-6, 6), rng.uniform(-5, 5),
                                    rng.uniform(-4, 12), rng.uniform(0.05, 2.5))
                       for _ in range(25)]
            bounds = [(s.center.x, s.center.y, s.center.z, s.radius) for s in spheres]
            eye = (rng.uniform(-3, 3), rng.uniform(-3, 3),
                   rng.choice([-14.0, -6.0, 14.0]))
            xs, ys = cast.pixel_points(-10.0, 10.0, -7.5, 7.5, 40, 30)
            bins = culling.ScreenBins(eye, xs, ys, bounds)
            for j, pixels in enumerate(bins.rows(0, len(ys))):
                for i, candidates in enumerate(pixels):
                    ray = Ray(Point(*eye), Vector(xs[i] - eye[0], ys[j] - eye[1],
                                                  0.0 - eye[2]))
                    for index, sphere in enumerate(spheres):
                        if collisions.sphere_intersection_point(ray, sphere):
                            self.assertIn(index, candidates or ())
            light = (rng.uniform(-100, 100), rng.uniform(-100, 100),
                     rng.uniform(-100, 100))
            buffer = culling.LightBuffer(light, bounds)
            for _ in range(300):
                start = Point(rng.uniform(-8, 8), rng.uniform(-8, 8),
                              rng.uniform(-8, 14))
                ray = Ray(start, normalize_vector(vector_from_to(start, Point(*light))))
                groups = buffer.candidates(start.x, start.y, start.z)
                if groups is None:
                    continue  # every sphere is tried
                named = set(groups[0]) | set(groups[1])
                for index, sphere in enumerate(spheres):
                    if collisions.sphere_intersection_point(ray, sphere):
                        self.assertIn(index, named)


# ---------------------------------------------------------------- render

class _Watched(float):
    """A float that counts the subtractions it is the right operand of (as
    in p_e - centre), giving the same results as a plain float."""

    def __new__(cls, value, counter):
        watched = super().__new__(cls, value)
        watched.counter = counter
        return watched

    def __rsub__(self, other):
        self.counter.append(other)
        return float(other) - float(self)


class TestRender(unittest.TestCase):
    """The fast renderer against the teaching path: random scenes and
    rays, every process count, each thing it leaves out, and the plan's
    tuple layouts."""

    def render(self, spheres, view=(-10.0, 10.0, -7.5, 7.5, 48, 36),
               eye=Point(0.0, 0.0, -14.0), light=DEFAULT_LIGHT_AT,
               teaching=False, jobs=None):
        """Return the P3 text of the scene by either path."""
        scene = view + (eye, spheres, Color(1.0, 1.0, 1.0), light)
        return teaching_image(*scene) if teaching else fast_image(*scene, jobs=jobs)

    def random_scene(self, rng, count):
        return [plain_sphere(rng.uniform(-8, 8), rng.uniform(-6, 6),
                             rng.uniform(-6, 20), rng.uniform(0.2, 3),
                             color=(rng.random(), rng.random(), rng.random()),
                             finish=(rng.random() * 0.5, rng.random(),
                                     rng.choice([0.0, rng.random()]),
                                     rng.choice([0.05, 0.5, rng.random()])))
                for _ in range(count)]

    def test_fast_path_matches_teaching_path_on_random_scenes(self):
        rng = random.Random(7)
        for trial in range(case_count(5)):
            spheres = self.random_scene(rng, 12)
            eye = Point(rng.uniform(-2, 2), rng.uniform(-2, 2),
                        rng.choice([-14.0, -30.0, 25.0]))
            light = Light(Point(rng.uniform(-100, 100), rng.uniform(-100, 100),
                                rng.uniform(-100, 100)), Color(1.5, 1.2, 0.9))
            with self.subTest(trial=trial):
                self.assertEqual(self.render(spheres, eye=eye, light=light),
                                 self.render(spheres, eye=eye, light=light,
                                             teaching=True))

    def test_fast_path_matches_teaching_path_on_many_rays(self):
        # Ray by ray, random directions from a random eye, including rays
        # that start inside spheres.
        rng = random.Random(11)
        spheres = self.random_scene(rng, 10)
        light = Light(Point(30.0, 60.0, -40.0), Color(1.0, 1.0, 1.0))
        for _ in range(case_count(40)):
            eye = Point(rng.uniform(-8, 8), rng.uniform(-6, 6), rng.uniform(-20, 5))
            view = (-10.0, 10.0, -7.5, 7.5, 6, 5)
            self.assertEqual(self.render(spheres, view=view, eye=eye, light=light),
                             self.render(spheres, view=view, eye=eye, light=light,
                                         teaching=True))

    def test_fast_path_same_bytes_for_any_number_of_processes(self):
        rng = random.Random(3)
        spheres = self.random_scene(rng, 30)
        view = (-10.0, 10.0, -7.5, 7.5, 160, 120)
        one = self.render(spheres, view=view, jobs=1)
        self.assertEqual(one, self.render(spheres, view=view, jobs=2))
        self.assertEqual(one, self.render(spheres, view=view, jobs=3))

    def test_omissions_move_no_pixel(self):
        # Each scene exercises one thing the plan leaves out: a sphere no
        # primary ray reaches (behind the eye), specular 0 (no highlight
        # computed), roughness 0, radius 0, few spheres (no light buffer),
        # many (light buffer), the shadow early out and the own sphere's
        # shadow test (every lit point).
        scenes = {
            'behind the eye': ['0 0 -30 3 1 0 0 0.2 0.4 0.5 0.05',
                               '0 0 5 3 0 1 0 0.2 0.4 0.5 0.05'],
            'specular 0': ['0 0 0 3 1 1 1 0.2 0.4 0 0.05'],
            'roughness 0': ['0 0 0 3 1 1 1 0.2 0.4 0.5 0'],
            'radius 0': ['0 0 0 0 1 1 1 0.2 0.4 0.5 0.05', '0 1 0 2 1 1 1 0.2 0.4 0.5 0.05'],
            'many spheres': ['%d %d %d 0.8 0.5 0.5 1 0.2 0.4 0.5 0.05' % (x, y, z)
                             for x in (-4, 0, 4) for y in (-3, 0, 3) for z in (0, 6)],
        }
        view = (-10.0, 10.0, -7.5, 7.5, 64, 48)
        for name, lines in scenes.items():
            with self.subTest(scene=name):
                spheres = [ray_caster.sphere_from_line(line) for line in lines]
                self.assertEqual(self.render(spheres, view=view),
                                 self.render(spheres, view=view, teaching=True))

    def test_a_lit_point_never_tests_its_own_sphere(self):
        # cast.in_shadow leaves the point's own sphere out; the fast path
        # must too. The centre of one sphere, watched (it counts the
        # subtractions it is the right operand of, as in p_e - centre), is
        # never subtracted by the shadow rays of its own points, in whole
        # images lit from three sides.
        for light_at in ((-100.0, 100.0, -100.0), (0.0, 0.0, -50.0), (30.0, -5.0, 2.0)):
            with self.subTest(light=light_at):
                counter = []
                plan = self.watched_plan([plain_sphere(0.0, 0.0, 0.0, 3.0)], light_at, counter)
                render.fast_rows(plan, 0, 24)
                self.assertEqual(counter, [])
        # The watch works: a second sphere's points do test the first.
        counter = []
        plan = self.watched_plan([plain_sphere(0.0, 0.0, 0.0, 3.0),
                                  plain_sphere(8.0, 0.0, 6.0, 4.0)], (-40.0, 0.0, -20.0), counter)
        render.fast_rows(plan, 0, 24)
        self.assertGreater(len(counter), 0)

    def watched_plan(self, spheres, light_at, counter):
        """Return the plan of spheres at 32 x 24 with the first sphere's
        Shadow tuple's centre x a _Watched float appending to counter."""
        plan = render.ScenePlan(-10.0, 10.0, -7.5, 7.5, 32, 24, Point(0.0, 0.0, -14.0),
                                spheres, Color(1.0, 1.0, 1.0),
                                Light(Point(*light_at), Color(1.0, 1.0, 1.0)))
        first = render.Primary(*plan.primary[0])
        shading = render.Shading(*first.shading)
        own = tuple(render.Shadow(*shading.own)._replace(sx=_Watched(shading.own[0], counter)))
        plan.primary[0] = tuple(first._replace(shading=tuple(shading._replace(own=own))))
        plan.shadow[0] = own
        plan.primary = render.with_casters(plan.primary, plan.shadow)
        plan.bins = culling.ScreenBins(plan.eye, plan.xs, plan.ys,
                                       [(s.center.x, s.center.y, s.center.z, s.radius)
                                        for s in spheres], plan.primary)
        return plan

    def test_one_far_sphere_costs_one_sphere(self):
        # A sphere at 1e76, beyond plain numbers, used to turn culling off
        # for the whole scene (the estimate said 14 minutes for the bunny).
        # Now shadow rays try it in full (cast.blocks), its screen box
        # leaves it out of sight, the rest are culled as before, and the
        # image is the teaching path's.
        spheres = list(ray_caster.load_scene(sample('bunny_small.in'), self.fail))
        far = plain_sphere(1e76, 0.0, 0.0, 1.0)
        scene = (-10.0, 10.0, -7.5, 7.5, 24, 18, Point(0.0, 0.0, -14.0),
                 spheres + [far], Color(1.0, 1.0, 1.0), DEFAULT_LIGHT_AT)
        plan = render.ScenePlan(*scene)
        self.assertEqual([sphere for sphere, _ in plan.in_full], [far])
        self.assertEqual(len(plan.shadow), len(spheres))
        self.assertIsNotNone(plan.light_buffer)
        boxes = plan.bins.boxes
        self.assertNotIn(len(spheres), [box[0] for box in boxes])  # out of sight
        self.assertLess(len(boxes), len(spheres))  # spheres out of sight: no box
        self.assertEqual(render.image_text(plan), teaching_image(*scene))
        # In sight, it is in the pixels it covers, which cast_ray renders.
        seen = plain_sphere(0.0, 0.0, 1e76, 5e74)
        scene = scene[:7] + (spheres + [seen],) + scene[8:]
        plan = render.ScenePlan(*scene)
        covered = [box for box in plan.bins.boxes if box[0] == len(spheres)]
        self.assertEqual(len(covered), 1)
        _, i0, i1, j0, j1 = covered[0]
        self.assertLess((i1 - i0 + 1) * (j1 - j0 + 1), 24 * 18)
        self.assertEqual(render.image_text(plan), teaching_image(*scene))

    def test_an_eye_on_the_view_plane_still_culls(self):
        # -eye 0 0 0: every primary ray lies in the plane z = 0, so only the
        # spheres that cross it can be hit (the rest were tried by every
        # ray); the image is the teaching path's.
        spheres = ray_caster.load_scene(sample('bunny_small.in'), self.fail)
        scene = (-10.0, 10.0, -7.5, 7.5, 16, 12, Point(0.0, 0.0, 0.0), spheres,
                 Color(1.0, 1.0, 1.0), DEFAULT_LIGHT_AT)
        plan = render.ScenePlan(*scene)
        crossing = [s for s in spheres if abs(s.center.z) <= s.radius]
        self.assertEqual(len(plan.bins.boxes), len(crossing))
        self.assertLess(len(crossing), len(spheres) // 2)
        self.assertEqual(render.image_text(plan), teaching_image(*scene))

    def test_rows_wider_than_a_block_render_in_spans(self):
        # 5,000 columns: each row is rendered in two spans of columns,
        # which together give the teaching path's bytes; and every span
        # count the same.
        spheres = self.random_scene(random.Random(13), 8)
        scene = (-10.0, 10.0, -7.5, 7.5, 5000, 3, Point(0.0, 0.0, -14.0), spheres,
                 Color(1.0, 1.0, 1.0), DEFAULT_LIGHT_AT)
        self.assertEqual(render._chunks(5000, 3)[:2], [(0, 1, 0, 4096), (0, 1, 4096, 5000)])
        expected = teaching_image(*scene)
        for jobs in (1, 2):
            with self.subTest(jobs=jobs):
                self.assertEqual(fast_image(*scene, jobs=jobs), expected)

    def test_culling_moves_no_pixel(self):
        # The plan with its bins and light buffer against the same plan
        # trying every sphere for every ray, on the bunny at low resolution.
        spheres = ray_caster.load_scene(sample('bunny_small.in'), self.fail)
        scene = (-10.0, 10.0, -7.5, 7.5, 128, 96, Point(0.0, 0.0, -14.0),
                 spheres, Color(1.0, 1.0, 1.0), DEFAULT_LIGHT_AT)
        culled = render.ScenePlan(*scene)
        self.assertIn(None, next(culled.bins.rows(0, 1)))  # it does cull
        self.assertIsNotNone(culled.light_buffer)
        self.assertEqual(render.image_text(culled, 1),
                         fast_image(*scene, jobs=1, cull=False))

    def tuple_names(self, function, layouts):
        """Return {variable: names} for each tuple of plain names in
        function's source that is assigned to, or unpacked from, a variable
        named in layouts (a for loop's target counts as unpacked)."""
        found = {}
        for node in ast.walk(ast.parse(inspect.getsource(function))):
            if isinstance(node, ast.For):
                pairs = [(node.target, node.iter)]
            elif isinstance(node, ast.Assign) and len(node.targets) == 1:
                pairs = [(node.targets[0], node.value), (node.value, node.targets[0])]
            else:
                continue
            for names, variable in pairs:
                if (isinstance(names, ast.Tuple) and isinstance(variable, ast.Name)
                        and variable.id in layouts):
                    found.setdefault(variable.id, []).append(
                        tuple(element.id for element in names.elts))
        return found

    def test_the_plan_layouts_are_unpacked_as_they_are_built(self):
        # _compile_sphere writes each tuple out from variables named as the
        # fields of its layout, and fast_rows unpacks it into those names
        # in that order: the candidates of a primary ray into Primary, the
        # hit into Shading, each shadow candidate into Shadow.
        layouts = {'primary': render.Primary, 'shading': render.Shading,
                   'shadow': render.Shadow}
        built = self.tuple_names(render._compile_sphere, layouts)
        self.assertEqual(built, {name: [layout._fields]
                                 for name, layout in layouts.items()})
        layouts = {'candidates': render.Primary, 'hit': render.Shading,
                   'shadow': render.Shadow}
        unpacked = self.tuple_names(render.fast_rows, layouts)
        self.assertEqual(unpacked, {name: [layout._fields]
                                    for name, layout in layouts.items()})

    def test_collector_paused_leaves_the_collector_as_it_was(self):
        # Off inside; afterwards on or off as before, also after an error.
        was_enabled = gc.isenabled()
        try:
            for before in (True, False):
                (gc.enable if before else gc.disable)()
                with render.collector_paused():
                    self.assertFalse(gc.isenabled())
                self.assertIs(gc.isenabled(), before)
                with self.assertRaises(KeyError):
                    with render.collector_paused():
                        raise KeyError('inside')
                self.assertIs(gc.isenabled(), before)
        finally:
            (gc.enable if was_enabled else gc.disable)()


# ---------------------------------------------------------------- stability

def image_difference(first, second):
    """Return (pixels that differ, largest channel difference) of two P3
    texts of the same size."""
    a, b = first.split()[4:], second.split()[4:]
    assert len(a) == len(b)
    channels = [abs(int(x) - int(y)) for x, y in zip(a, b)]
    pixels = sum(1 for i in range(0, len(channels), 3) if any(channels[i:i + 3]))
    return pixels, max(channels, default=0)


class TestStability(unittest.TestCase, VectorAssertions):
    """Extreme scenes: never a crash, every channel in 0..255, the fast and
    the teaching path alike (TestExact checks stiff scenes against exact
    images)."""

    def assertValidImage(self, text, width, height):
        words = text.split()
        self.assertEqual(words[:4], ['P3', str(width), str(height), '255'])
        values = [int(word) for word in words[4:]]
        self.assertEqual(len(values), width * height * 3)
        self.assertTrue(all(0 <= value <= 255 for value in values))
        return values

    def render_both(self, spheres, view=(-1.0, 1.0, -1.0, 1.0, 2, 2),
                    eye=(0.0, 0.0, -14.0), ambient=(1.0, 1.0, 1.0),
                    light=(-100.0, 100.0, -100.0, 1.5, 1.5, 1.5)):
        """Return the image of both paths after checking they agree."""
        scene = [s if isinstance(s, Sphere) else ray_caster.sphere_from_line(s)
                 for s in spheres]
        args = view + (Point(*eye), scene, Color(*ambient),
                       Light(Point(*light[:3]), Color(*light[3:])))
        fast = fast_image(*args)
        self.assertEqual(fast, teaching_image(*args))
        return self.assertValidImage(fast, view[4], view[5])

    def test_eye_on_the_view_plane_at_a_pixel(self):
        # The eye at (0, 0, 0) is pixel (1, 1) of this view: a ray of zero
        # direction, which meets nothing (white). The other rays run along
        # the plane; the one through (-1, 1, 0) meets the sphere at (-3, 3, 0).
        values = self.render_both(['-3 3 0 1 1 0 0 1 0 0 0.5'],
                                  eye=(0.0, 0.0, 0.0))
        self.assertEqual(values[9:12], [255, 255, 255])
        self.assertEqual(values[0:3], [255, 0, 0])

    def test_sphere_of_radius_zero_is_never_hit(self):
        # The ray through pixel (1, 1) = (0, 0, 0) passes the centre exactly.
        values = self.render_both(['0 0 0 0 1 0 0 1 0 0 0.5'])
        self.assertEqual(values, [255] * 12)

    def test_roughness_zero_and_tiny_add_no_highlight(self):
        plain = self.render_both(['0 0 0 2 1 0.5 0.2 0.2 0.4 0 0.05'],
                                 view=(-2.0, 2.0, -2.0, 2.0, 16, 16))
        for roughness in ('0', '1e-320', '-0.5'):
            with self.subTest(roughness=roughness):
                shiny = self.render_both(
                    ['0 0 0 2 1 0.5 0.2 0.2 0.4 0.5 ' + roughness],
                    view=(-2.0, 2.0, -2.0, 2.0, 16, 16))
                self.assertEqual(shiny, plain)

    def test_overflowing_colours_stay_in_range(self):
        # colour 1e308 and finish ambient 1e308: red (1e308 * 1e308) * 1 is
        # inf, 255; green (1e308 * 1e308) * 0 is nan in plain floats but 0
        # exactly, so 0; blue 255. Diffuse 0 and specular 0 add nothing.
        hot = Sphere(Point(0.0, 0.0, 0.0), 5.0, Color(1e308, 1e308, 1e308),
                     Finish(1e308, 0.0, 0.0, 0.5))
        values = self.render_both([hot], ambient=(1.0, 0.0, 1.0))
        self.assertEqual(values, [255, 0, 255] * 4)

    def test_huge_and_negative_light_and_colours_stay_in_range(self):
        scenes = [['0 0 0 5 1 1 1 0.2 0.4 0.5 0.05'],
                  ['0 0 0 5 -1 1e308 -1e308 1e308 1e308 1e308 0.05']]
        lights = [(-100.0, 100.0, -100.0, 1e308, -1e308, 0.0),
                  (-100.0, 100.0, -100.0, 1.5, 1.5, 1.5)]
        for spheres in scenes:
            for light in lights:
                for ambient in ((1e308, 1e308, 1e308), (-1.0, 0.0, 1e308)):
                    with self.subTest(spheres=spheres, light=light, ambient=ambient):
                        self.render_both(spheres, ambient=ambient, light=light,
                                         view=(-4.0, 4.0, -4.0, 4.0, 6, 6))

    def test_eye_inside_a_sphere(self):
        # From the centre the ray leaves through the far wall, where N points
        # away from the eye; the light behind the eye lights nothing there
        # (N.L < 0), so only ambient: colour * 0.2 = (51, 25, 10).
        values = self.render_both(['0 0 0 20 1 0.5 0.2 0.2 0.4 0.5 0.05'],
                                  eye=(0.0, 0.0, 0.0),
                                  light=(0.0, 0.0, -10.0, 1.5, 1.5, 1.5))
        self.assertEqual(values[9:12], [255, 255, 255])  # zero direction
        self.assertEqual(values[0:3], [51, 25, 10])

    def test_light_inside_a_sphere(self):
        # The light at the centre of the sphere the eye sees from outside:
        # from p_e the light is behind the surface, so only ambient.
        values = self.render_both(['0 0 0 5 1 0.5 0.2 0.2 0.4 0.5 0.05'],
                                  light=(0.0, 0.0, 0.0, 1.5, 1.5, 1.5))
        self.assertEqual(values, [51, 25, 10] * 4)

    def test_two_spheres_touching(self):
        # Spheres at (-1, 0, 0) and (1, 0, 0) of radius 1 touch at the
        # origin, where the ray through pixel (1, 1) grazes both at t = 14:
        # a tie, so the first sphere in the file wins.
        for first, second, expected in (('1 0 0', '0 0 1', [51, 0, 0]),
                                        ('0 0 1', '1 0 0', [0, 0, 51])):
            with self.subTest(first=first):
                values = self.render_both(
                    ['-1 0 0 1 %s 0.2 0 0 0.5' % first,
                     '1 0 0 1 %s 0.2 0 0 0.5' % second])
                self.assertEqual(values[9:12], expected)

    def test_regression_products_that_overflow_and_culling(self):
        # With a view edge at 1e154 the rays' squared lengths are near 1e308
        # and a * discriminant overflows: the intersection reported a hit at
        # t = -0 that the screen bins had (rightly, in exact arithmetic)
        # left out. Beyond the culling range every ray tries every sphere.
        spheres = [Sphere(Point(-3.9, -1.0, -1.0), 9.5, Color(1.0, 0.5, 0.2),
                          Finish(0.2, 0.4, 0.5, 0.05))]
        args = (1e154, -3.8, -19.0, 1e8, 4, 1, Point(10.75, 1.0, 1.0), spheres,
                Color(1.0, 1.0, 1.0),
                Light(Point(0.0, 14.0, 0.0), Color(1.5, 1.5, 1.5)))
        self.assertEqual(fast_image(*args), teaching_image(*args))
        self.assertEqual(render.ScenePlan(*args).bins.boxes, [(0, 0, 3, 0, 0)])

    def test_fast_path_matches_teaching_path_on_extreme_values(self):
        # Random scenes whose numbers are often extreme (1e308, 5e-324,
        # -0.0, 1e154 whose square is near the top of the range): the fast
        # path, culling included where it culls, must give the teaching
        # path's bytes, and neither may raise.
        rng = random.Random(31)
        extremes = [0.0, -0.0, 1.0, -1.0, 0.5, 1e308, -1e308, 1e-308, 5e-324,
                    -5e-324, 1e154, 1e-160, 1e8, -1e8, 14.0, 100.0]

        def number():
            return rng.choice(extremes) if rng.random() < 0.3 else rng.uniform(-20, 20)

        for _ in range(case_count(3000)):
            spheres = [Sphere(Point(number(), number(), number()), number(),
                              Color(number(), number(), number()),
                              Finish(number(), number(), number(), number()))
                       for _ in range(rng.randrange(1, 9))]
            args = ([number() for _ in range(4)] + [rng.randrange(1, 6), rng.randrange(1, 6)]
                    + [Point(number(), number(), number()), spheres,
                       Color(number(), number(), number()),
                       Light(Point(number(), number(), number()),
                             Color(number(), number(), number()))])
            self.assertEqual(fast_image(*args, jobs=1), teaching_image(*args), args)

    def test_light_almost_touching_a_sphere(self):
        # The light 1e-7 off a sphere's surface, lighting a floor far below:
        # the light cone may not be trusted there, and both paths agree.
        self.render_both(['0 0 5 2 1 1 1 0.2 0.4 0.5 0.05',
                          '0 -1005 5 1000 0.5 0.5 1 0.2 0.4 0.5 0.05'],
                         view=(-10.0, 10.0, -7.5, 7.5, 40, 30),
                         light=(0.0, 0.0, 7.0000001, 1.5, 1.5, 1.5))

    def test_grazing_rays_agree_between_paths(self):
        # Many rays close to the silhouette of a sphere, both paths alike.
        self.render_both(['0 0 0 1 1 1 1 0.2 0.4 0.5 0.05'],
                         view=(0.999, 1.001, -0.001, 0.001, 40, 4),
                         eye=(0.0, 0.0, -1e6))


@contextlib.contextmanager
def in_temporary_directory():
    """Run the body in a new empty directory, then go back and remove it."""
    previous = os.getcwd()
    with tempfile.TemporaryDirectory() as directory:
        os.chdir(directory)
        try:
            yield directory
        finally:
            os.chdir(previous)


def run_main(argv):
    """Return (exit code, standard error) of ray_caster.main(argv)."""
    errors = io.StringIO()
    with contextlib.redirect_stderr(errors):
        code = ray_caster.main(argv)
    return code, errors.getvalue()


class TestRayCaster(unittest.TestCase):
    """Reading scene lines, the messages, the exit codes, the output file."""

    def test_sphere_from_line(self):
        sphere = ray_caster.sphere_from_line(
            '1.0 1.0 0.0 2.0 1.0 0.0 1.0 0.2 0.4 0.5 0.05\n')
        self.assertEqual(sphere, plain_sphere(1.0, 1.0, 0.0, 2.0, (1.0, 0.0, 1.0),
                                              (0.2, 0.4, 0.5, 0.05)))
        # Integers, tabs and a CRLF end are fine.
        self.assertEqual(ray_caster.sphere_from_line('1\t1 0 2 1 0 1 .2 .4 .5 .05\r\n'),
                         sphere)

    def test_malformed_lines(self):
        # Each row: a line that is not a sphere, and why.
        rows = [
            '',                                                  # blank
            '   \n',                                             # only spaces
            '1.0 1.0 0.0',                                       # too few
            '1.0 1.0 0.0 2.0 1.0 0.0 1.0 0.2 0.4 0.5 0.05 3',    # too many
            '4.7 1.0 2.0 2.0 2.0 bob 2.0 0.2 0.4 0.8 0.0',       # a word
            'nan 1.0 0.0 2.0 1.0 0.0 1.0 0.2 0.4 0.5 0.05',      # nan
            '1.0 inf 0.0 2.0 1.0 0.0 1.0 0.2 0.4 0.5 0.05',      # infinity
            '1.0 1.0 1e400 2.0 1.0 0.0 1.0 0.2 0.4 0.5 0.05',    # overflows
            '1.0,1.0,0.0,2.0,1.0,0.0,1.0,0.2,0.4,0.5,0.05',      # commas
        ]
        for line in rows:
            with self.subTest(line=line):
                self.assertIsNone(ray_caster.sphere_from_line(line))

    def test_read_spheres_reports_each_malformed_line(self):
        messages = []
        with open(sample('malformed.in'), 'rb') as scene:
            lines = [line.decode('latin-1') for line in scene]
        spheres = ray_caster.read_spheres(lines, messages.append)
        with open(sample('malformed.expected')) as expected:
            self.assertEqual(messages, expected.read().splitlines())
        self.assertEqual(len(spheres), 2)

    def test_line_endings_do_not_matter(self):
        expected = ray_caster.load_scene(sample('sphere.in'), self.fail)
        for name in ('sphere_crlf.in', 'sphere_no_final_newline.in'):
            with self.subTest(name=name):
                self.assertEqual(ray_caster.load_scene(sample(name), self.fail),
                                 expected)

    def test_scene_files_from_other_editors(self):
        # Each row: sphere.in's bytes as another editor saves them. A UTF-8
        # byte-order mark (Notepad) used to make line 1 malformed, and lone
        # CR line ends (old Mac editors) the whole file one malformed line.
        text = read_bytes(sample('sphere.in'))
        expected = ray_caster.load_scene(sample('sphere.in'), self.fail)
        rows = {'byte-order mark': b'\xef\xbb\xbf' + text,
                'CR line ends': text.replace(b'\n', b'\r'),
                'both, and CRLF': b'\xef\xbb\xbf' + text.replace(b'\n', b'\r\n'),
                'a blank CR line': text.replace(b'\n', b'\r\r', 1)}
        for name, data in rows.items():
            with self.subTest(name=name), in_temporary_directory():
                with open('scene.in', 'wb') as scene:
                    scene.write(data)
                messages = []
                self.assertEqual(ray_caster.load_scene('scene.in', messages.append), expected)
                self.assertEqual(messages, ['malformed sphere on line 2 ... skipping']
                                 if name == 'a blank CR line' else [])

    def test_no_arguments_prints_usage_and_exits_2(self):
        code, errors = run_main([])
        self.assertEqual(code, 2)
        self.assertEqual(errors, commandline.USAGE + '\n')

    def test_missing_file_exits_1_and_writes_nothing(self):
        with in_temporary_directory():
            code, errors = run_main(['no-such-scene.in'])
            self.assertEqual(code, 1)
            self.assertEqual(errors.count('\n'), 1)
            self.assertIn('no-such-scene.in', errors)
            self.assertIn('No such file', errors)
            self.assertEqual(os.listdir('.'), [])

    def test_directory_as_scene_exits_1(self):
        with in_temporary_directory():
            os.mkdir('scene')
            code, errors = run_main(['scene'])
            self.assertEqual(code, 1)
            self.assertIn('scene', errors)
            self.assertEqual(os.listdir('.'), ['scene'])

    def test_writes_image_and_messages(self):
        # The sample's two valid lines are sphere.in's two spheres, so the
        # image is the independent rendering of sphere.in.
        with in_temporary_directory():
            code, errors = run_main([sample('malformed.in')])
            self.assertEqual(code, 0)
            with open(sample('malformed.expected')) as expected:
                self.assertEqual(errors, expected.read())
            self.assertEqual(sorted(os.listdir('.')), ['image.ppm'])
            self.assertTrue(read_bytes('image.ppm')
                            == read_bytes(sample('independent', 'sphere.ppm')))

    def test_unknown_flag_is_reported_on_stderr(self):
        with in_temporary_directory():
            code, errors = run_main([sample('sphere.in'), '-fish'] + SMALL_VIEW)
            self.assertEqual(code, 0)
            self.assertIn("'-fish'", errors)


class TestRobustness(unittest.TestCase):
    """Never lose an image, never show a traceback: output that cannot be
    written, hostile input, sizes, signals, and a fuzz test."""

    PREVIOUS = b'P3\n1 1\n255\n1\n2\n3\n'

    def run_in_directory(self, argv, before=PREVIOUS):
        """Return (exit code, standard error) of main(argv) in a new
        directory holding image.ppm with the bytes before, and that
        directory's files (name -> bytes) afterwards."""
        with in_temporary_directory():
            if before is not None:
                with open('image.ppm', 'wb') as previous:
                    previous.write(before)
            code, errors = run_main(argv)
            files = {}
            for name in os.listdir('.'):
                files[name] = read_bytes(name) if os.path.isfile(name) else None
        return code, errors, files

    def test_failed_write_keeps_the_previous_image_and_no_temporary(self):
        # The disk fills up half way through the image.
        real = render.cast_chunks

        def filling_up(plan, encoding, jobs=None):
            chunks = real(plan, encoding, jobs)
            yield next(chunks)
            chunks.close()
            raise OSError(errno.ENOSPC, 'No space left on device')

        render.cast_chunks = filling_up
        try:
            code, errors, files = self.run_in_directory(
                [sample('sphere.in'), '-view', '-10', '10', '-7.5', '7.5', '512', '64'])
        finally:
            render.cast_chunks = real
        self.assertEqual(code, 1)
        self.assertEqual(errors, 'ray_caster: cannot write image.ppm: '
                                 'No space left on device\n')
        self.assertEqual(files, {'image.ppm': self.PREVIOUS})

    def test_full_device_through_a_symlink(self):
        with in_temporary_directory():
            os.symlink('/dev/full', 'image.ppm')
            code, errors = run_main([sample('sphere.in')] + SMALL_VIEW)
            self.assertEqual(code, 1)
            self.assertEqual(errors, 'ray_caster: cannot write image.ppm: '
                                     'No space left on device\n')
            self.assertEqual(os.readlink('image.ppm'), '/dev/full')
            self.assertEqual(os.listdir('.'), ['image.ppm'])

    def test_symlink_to_a_file_is_followed(self):
        with in_temporary_directory():
            with open('real.ppm', 'wb') as real:
                real.write(self.PREVIOUS)
            os.symlink('real.ppm', 'image.ppm')
            self.assertEqual(run_main([sample('sphere.in')] + SMALL_VIEW)[0], 0)
            self.assertTrue(os.path.islink('image.ppm'))
            self.assertTrue(read_bytes('real.ppm').startswith(b'P3\n20 20\n'))

    def test_directory_named_image_ppm(self):
        with in_temporary_directory():
            os.mkdir('image.ppm')
            code, errors = run_main([sample('sphere.in')] + SMALL_VIEW)
            self.assertEqual(code, 1)
            self.assertEqual(errors, 'ray_caster: cannot write image.ppm: '
                                     'Is a directory\n')
            self.assertEqual(os.listdir('.'), ['image.ppm'])

    def test_output_directory_missing(self):
        code, errors, files = self.run_in_directory(
            [sample('sphere.in'), '-o', 'no/such/place.ppm'] + SMALL_VIEW)
        self.assertEqual(code, 1)
        self.assertIn('cannot write no/such/place.ppm', errors)
        self.assertEqual(errors.count('\n'), 1)
        self.assertEqual(files, {'image.ppm': self.PREVIOUS})

    def test_output_over_the_scene_is_refused(self):
        with in_temporary_directory():
            with open('scene.in', 'wb') as scene:
                scene.write(read_bytes(sample('sphere.in')))
            code, errors = run_main(['scene.in', '-o', './scene.in'])
            self.assertEqual(code, 1)
            self.assertEqual(errors, 'ray_caster: ./scene.in is the input scene.in: '
                                     'choose another -o\n')
            self.assertEqual(read_bytes('scene.in'), read_bytes(sample('sphere.in')))
            code, errors = run_main(['--compare', 'scene.in', 'scene.in', '-o', 'scene.in'])
            self.assertEqual(code, 2)
            self.assertEqual(read_bytes('scene.in'), read_bytes(sample('sphere.in')))

    def test_written_image_keeps_the_previous_permissions(self):
        with in_temporary_directory():
            with open('image.ppm', 'wb') as previous:
                previous.write(self.PREVIOUS)
            os.chmod('image.ppm', 0o640)
            self.assertEqual(run_main([sample('sphere.in')] + SMALL_VIEW)[0], 0)
            self.assertEqual(os.stat('image.ppm').st_mode & 0o777, 0o640)

    def test_hostile_scene_files(self):
        # Each row: the bytes of a scene, the exit code, and what standard
        # error must say. Every one leaves a valid image or the old one.
        valid = b'1.0 1.0 0.0 2.0 1.0 0.0 1.0 0.2 0.4 0.5 0.05\n'
        rng = random.Random(17)
        rows = [
            (bytes(rng.randrange(256) for _ in range(5000)), 0, 'malformed sphere on line 1 '),
            (b'\xff\xfe1.0 1.0\n' + valid, 0, 'malformed sphere on line 1 '),
            (valid.replace(b' ', b'\x00', 1) + valid, 0, 'malformed sphere on line 1 '),
            (b'', 0, 'holds no spheres'),
            (b'x\n' * 1000000 + valid, 0, 'malformed sphere on line 1000000 '),
            (b'1 ' * 1000000 + b'\n' + valid, 0, 'malformed sphere on line 1 '),
            (valid.replace(b'\n', b'\r\n') + valid.rstrip(), 0, ''),
            (b'1.0 1.0 0.0 2.0 1.0 0.0 1.0 0.2 0.4 0.5 nan\n', 0, 'line 1 '),
        ]
        for data, expected_code, expected in rows:
            with self.subTest(data=data[:40]):
                with in_temporary_directory():
                    with open('scene.in', 'wb') as scene:
                        scene.write(data)
                    code, errors = run_main(['scene.in', '-view', '-10', '10', '-7.5',
                                             '7.5', '8', '6'])
                    self.assertEqual(code, expected_code)
                    self.assertNotIn('Traceback', errors)
                    self.assertIn(expected, errors)
                    self.assertTrue(read_bytes('image.ppm').startswith(b'P3\n8 6\n255\n'))

    def test_sizes(self):
        # Each row: width and height words and the size of the image.
        rows = [('0', '0', (512, 384)), ('-5', '7', (512, 7)), ('2.5', '3', (512, 3)),
                ('3', '1e400', (3, 384)), ('4.0', '2', (4, 2))]
        for width, height, size in rows:
            with self.subTest(width=width, height=height):
                code, errors, files = self.run_in_directory(
                    [sample('sphere.in'), '-view', '-1', '1', '-1', '1', width, height])
                self.assertEqual(code, 0)
                self.assertTrue(files['image.ppm'].startswith(
                    ('P3\n%d %d\n' % size).encode()))

    def test_absurd_size_is_refused_before_any_work(self):
        # Not even the (missing) scene file is looked at.
        code, errors, files = self.run_in_directory(
            ['no-such-scene.in', '-view', '-10', '10', '-7.5', '7.5',
             '100000000', '100000000'])
        self.assertEqual(code, 2)
        self.assertEqual(errors, 'ray_caster: a view of 100000000 x 100000000 pixels '
                                 'is over the limit of 100,000,000 pixels\n')
        self.assertEqual(files, {'image.ppm': self.PREVIOUS})

    def test_signals_while_workers_run(self):
        for signum, group, expected_code, line in ENDINGS:
            with self.subTest(signum=signum):
                code, errors, names, kept, left = interrupted_render(signum, group)
                self.assertEqual((code, errors), (expected_code, line))
                self.assertEqual(sorted(names), ['bunny.in', 'image.ppm'])
                self.assertEqual(kept, self.PREVIOUS)
                self.assertEqual(left, [])

    def test_ctrl_c_then_sigterm_during_the_cleanup(self):
        # A second signal in the middle of the cleanup: still one line, no
        # traceback, the old image and no process left. (The exit code is
        # 130, or the SIGTERM's own if it lands after main has returned.)
        code, errors, names, kept, left = interrupted_render(
            signal.SIGINT, group=True, then=signal.SIGTERM)
        self.assertIn(code, (130, 143, -signal.SIGTERM))
        self.assertIn(errors, (b'interrupted\n', b'terminated\n'))
        self.assertEqual(sorted(names), ['bunny.in', 'image.ppm'])
        self.assertEqual(kept, self.PREVIOUS)
        self.assertEqual(left, [])

    def test_regression_nul_in_a_file_name(self):
        # main(['\x00']) once let open()'s ValueError escape.
        code, errors, files = self.run_in_directory(['scene\x00.in'])
        self.assertEqual(code, 1)
        self.assertIn('embedded null byte', errors)
        code, errors, files = self.run_in_directory([sample('sphere.in'), '-o', 'a\x00b'])
        self.assertEqual(code, 1)
        self.assertEqual(files, {'image.ppm': self.PREVIOUS})

    def test_regression_light_1e308_away(self):
        # A light 1e308 away from the spheres once divided by zero building
        # the light buffer (its axis had an infinite length).
        spheres = read_bytes(sample('bunny_small.in'))[:2000].rsplit(b'\n', 1)[0]
        with in_temporary_directory():
            with open('scene.in', 'wb') as scene:
                scene.write(spheres + b'\n')
            code, errors = run_main(['scene.in', '-view', '-10', '10', '-7.5', '7.5',
                                     '16', '12', '-light', '-100', '-1e308', '-100',
                                     '1.5', '1.5', '1.5'])
            self.assertEqual((code, errors), (0, ''))

    def test_fuzz(self):
        # Scene files and flag lists mutated at random (fixed seeds): for
        # every case the exit code is 0, 1 or 2, nothing escapes main, a
        # success leaves a valid P3 of the size asked for, and a failure the
        # previous image.
        rng = random.Random(2024)
        base = read_bytes(sample('sphere.in')) + read_bytes(sample('bunny_small.in'))[:3000]
        values = ['0', '-1', '1.5', '7', 'nan', 'inf', '-inf', '1e400', '1e-400',
                  '1e308', '-1e308', 'bob', '', '0x10', '1_0', '16', '3', '\x00', '-eye']
        flags = [['-eye', '0', '0', '-14'], ['-light', '-100', '100', '-100', '1.5', '1.5', '1.5'],
                 ['-ambient', '1', '1', '1'], ['-j', '1'], ['-q'], ['-fish', '2']]
        with in_temporary_directory():
            for _ in range(case_count(300)):
                data = bytearray(base)
                for _ in range(rng.randrange(4)):
                    kind = rng.randrange(5)
                    at = rng.randrange(len(data) + 1)
                    if kind == 0:
                        data[at:at] = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 30)))
                    elif kind == 1:
                        del data[at:at + rng.randrange(1, 200)]
                    elif kind == 2:
                        data[at:at] = rng.choice(values).encode('latin-1') + b' '
                    elif kind == 3:
                        data[at:at] = data[:rng.randrange(200)]
                    else:
                        data = data[:at]
                with open('scene.in', 'wb') as scene:
                    scene.write(data)
                argv = ['scene.in', '-view', '-10', '10', '-7.5', '7.5',
                        rng.choice(['16', '8', '1', rng.choice(values)]),
                        rng.choice(['12', '6', '1', rng.choice(values)])]
                for flag in rng.sample(flags, rng.randrange(len(flags) + 1)):
                    flag = list(flag)
                    if rng.random() < 0.5 and len(flag) > 1:
                        flag[rng.randrange(1, len(flag))] = rng.choice(values)
                    if rng.random() < 0.2:
                        flag = flag[:rng.randrange(len(flag) + 1)]
                    argv += flag * rng.choice([1, 1, 2])
                if rng.random() < 0.1:
                    argv = rng.sample(argv, len(argv))
                with open('image.ppm', 'wb') as previous:
                    previous.write(self.PREVIOUS)
                try:
                    code, errors = run_main(argv)
                except BaseException as error:  # a traceback, for a user
                    self.fail('%r escaped main for %r' % (error, argv))
                self.assertIn(code, (0, 1, 2), argv)
                self.assertNotIn('Traceback', errors)
                written = read_bytes('image.ppm')
                if code != 0:
                    self.assertEqual(written, self.PREVIOUS, argv)
                    continue
                settings = commandline.parse_arguments(argv)
                words = written.split()
                width, height = settings.view[4:]
                self.assertEqual(words[:4], [b'P3', b'%d' % width, b'%d' % height, b'255'])
                numbers = [int(word) for word in words[4:]]
                self.assertEqual(len(numbers), width * height * 3, argv)
                self.assertTrue(all(0 <= n <= 255 for n in numbers), argv)
                self.assertEqual(sorted(os.listdir('.')), ['image.ppm', 'scene.in'])


# The signals that end a run: each with whether it goes to the whole
# process group (as a terminal sends Ctrl-C and the hang-up), and the exit
# code and the line the program ends with.
ENDINGS = [(signal.SIGINT, True, 130, b'interrupted\n'),
           (signal.SIGTERM, False, 143, b'terminated\n'),
           (signal.SIGHUP, True, 129, b'hung up\n')]


def interrupted_render(signum, group, then=None):
    """Start a long render with a worker process, signal it once the worker
    runs (and then again with then, at once), and return the exit code,
    standard error, the directory's files, image.ppm and the processes left
    (the render is many seconds of work, of which only the start is done)."""
    with tempfile.TemporaryDirectory() as directory:
        with open(os.path.join(directory, 'image.ppm'), 'wb') as previous:
            previous.write(TestRobustness.PREVIOUS)
        scene = os.path.join(directory, 'bunny.in')
        with open(scene, 'wb') as copy:
            copy.write(read_bytes(sample('bunny_large.in')))
        process = subprocess.Popen(
            [sys.executable, os.path.join(HERE, 'ray_caster.py'), scene, '-view',
             '-10', '10', '-7.5', '7.5', '4096', '3072', '-j', '2'], cwd=directory,
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
        if not wait_for_child(process):
            process.kill()
            process.communicate()
            raise AssertionError('no worker started')
        (os.killpg if group else os.kill)(process.pid, signum)
        if then is not None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(process.pid, then)
        _, errors = process.communicate(timeout=60)
        return (process.returncode, errors, os.listdir(directory),
                read_bytes(os.path.join(directory, 'image.ppm')),
                processes_naming(scene))


def children(pid):
    """Return the process ids whose parent is pid (from /proc)."""
    found = []
    for name in os.listdir('/proc'):
        if name.isdigit():
            try:
                with open('/proc/%s/stat' % name, 'rb') as stat:
                    fields = stat.read().rsplit(b')', 1)[1].split()
            except OSError:  # gone meanwhile
                continue
            if int(fields[1]) == pid:
                found.append(int(name))
    return found


def wait_for_child(process, timeout=60.0):
    """Wait until process has a child process; return True, or False when
    it ends first or none appears within timeout seconds."""
    deadline = time.monotonic() + timeout
    while process.poll() is None and time.monotonic() < deadline:
        if children(process.pid):
            return True
        time.sleep(0.002)
    return False


def _command_line(pid):
    """Return the command line of process pid, or b'' when it is gone."""
    try:
        with open('/proc/%s/cmdline' % pid, 'rb') as stream:
            return stream.read()
    except OSError:
        return b''


# ---------------------------------------------------------------- exact

class TestExact(unittest.TestCase):
    """Stiff scenes read from their decimal text, each against the exact
    image samples/exact_reference.py renders (decimal arithmetic, apart
    from this project's code): every family of samples/families.py at 0
    pixels off, the limits of doubles as README gives them, and the course
    scenes read as they are."""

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
        for name, scene in families.FAMILIES.items():
            with self.subTest(name=name):
                self.assertEqual(image_difference(self.rendered(scene),
                                                  exact_reference.exact_image(*scene)),
                                 (0, 0))

    def test_both_paths_agree_on_every_prepared_family(self):
        # The fast path and cast_ray take the prepared scene alike: the
        # same bytes, view plane moved and all.
        for name, scene in list(families.FAMILIES.items()) + list(families.LIMITS.items()):
            with self.subTest(name=name):
                argv, lines = families.scene_arguments(scene)
                settings = commandline.parse_arguments(['scene.in'] + argv)
                prepared = exact.prepare(settings.view, settings.eye, settings.light,
                                         settings.ambient,
                                         ray_caster.read_spheres(lines, self.fail),
                                         settings.texts)
                x, y, z, r, g, b = prepared.light
                args = prepared.view + (Point(*prepared.eye), list(prepared.spheres),
                                        Color(*prepared.ambient),
                                        Light(Point(x, y, z), Color(r, g, b)))
                teaching = image.p3_header(*prepared.view[4:]) + ''.join(
                    image.row_text(row) for row in cast.cast_rows(
                        *args, plane_z=prepared.plane_z))
                plan = render.ScenePlan(*args, plane_z=prepared.plane_z)
                self.assertEqual(render.image_text(plan, 1), teaching)

    def test_what_doubles_cannot_resolve(self):
        # README's table: each limit scene's pixels off and largest channel
        # difference, at most.
        measured = {'unit sphere from 1e12': (0, 0), 'unit sphere from 1e13': (36, 1),
                    'unit sphere from 1e14': (209, 7), 'unit sphere from 1e15': (485, 44),
                    'radius 1e-7 from 1': (0, 0), 'radius 1e-8 from 1': (1, 245)}
        self.assertEqual(set(measured), set(families.LIMITS))
        for name, scene in families.LIMITS.items():
            with self.subTest(name=name):
                pixels, largest = image_difference(self.rendered(scene),
                                                   exact_reference.exact_image(*scene))
                most_pixels, most_difference = measured[name]
                self.assertLessEqual(pixels, most_pixels)
                self.assertLessEqual(largest, most_difference)

    def test_the_reference_has_digits_enough(self):
        # Moved by 1e100, the scene needs its digits of size 1 kept: the
        # reference takes 244 digits, more change nothing, and 50 (enough
        # for the course scene as it is) give another image.
        scene = families.FAMILIES['moved by 1e100 in x and y']
        digits = exact_reference.precision(*scene[:3], scene[4])
        self.assertEqual(digits, 2 * (100 - (-2)) + exact_reference.SPARE_DIGITS)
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
                spheres = ray_caster.load_scene(settings.filename, self.fail)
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
            read = ray_caster.read_spheres(lines, self.fail)
            for line in lines:
                numbers = ray_caster.sphere_numbers(line)
                if type(numbers) is list:
                    moderate_lines += 1
                    self.assertTrue(all(abs(n) < 2 ** 20 and (n == 0 or abs(n) >= 2 ** -200)
                                        for n in numbers), line)
            unmarked = render.SphereArray()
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
        self.assertEqual(len(shortest), exact.MODERATE_LENGTH + 2)
        self.assertIsNot(type(ray_caster.sphere_numbers(shortest)), list)

    def test_moving_to_the_eye_is_exact(self):
        # 1e30 + 1 is read as the double 1e30, but its text is kept: moved
        # to the eye at 1e30, the sphere is at 1, exactly; the view plane
        # at z = 0 follows the eye, to z = 14.
        spheres = ray_caster.read_spheres(['1000000000000000000000000000001 0 0 2 1 1 1 '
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
        spheres = ray_caster.read_spheres(['0 0 0 1 1e-322 0 0 1e160 2 0.5 0.05'], self.fail)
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


# ---------------------------------------------------------------- faults

def without_privileges(function, *args):
    """Return function(*args) as a process without root's powers would
    compute it: in a forked child that has become the user nobody when this
    process is root (the child can use only the modules already imported),
    in this process otherwise. The result must be a str, int, list or
    tuple of those."""
    if os.geteuid() != 0:
        return function(*args)
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(read_end)
        status = 1
        try:
            os.setgroups([])
            os.setgid(NOBODY)
            os.setuid(NOBODY)
            result = repr(function(*args)).encode()
            with os.fdopen(write_end, 'wb') as pipe:
                pipe.write(result)
            status = 0
        finally:
            os._exit(status)
    os.close(write_end)
    with os.fdopen(read_end, 'rb') as pipe:
        result = pipe.read()
    _, status = os.waitpid(pid, 0)
    if status != 0:
        raise AssertionError('the unprivileged child failed (status %d)' % status)
    return ast.literal_eval(result.decode())


NOBODY = 65534


def main_in(directory, argv):
    """Return (exit code, standard error) of ray_caster.main(argv) run in
    directory (the working directory is put back only where it can be: an
    unprivileged child may not enter it)."""
    previous = os.getcwd()
    os.chdir(directory)
    try:
        return run_main(argv)
    finally:
        with contextlib.suppress(OSError):
            os.chdir(previous)


def temporaries(directory):
    """Return the temporary files ray_caster leaves in directory, if any."""
    return [name for name in os.listdir(directory) if name.endswith('.tmp')]


def processes_naming(text):
    """Return the ids of the processes whose command line holds text."""
    return [pid for pid in os.listdir('/proc') if pid.isdigit()
            and text.encode() in _command_line(pid)]


# Runs a command in a process of its own session and reports, on the file
# descriptor it is given, the command's pid and then its wait status and
# peak memory. A process forked from this test process would count the
# test's own memory in its peak; one forked from this small one does not.
_MEASURING = r"""
import os, sys
report = os.fdopen(int(sys.argv[1]), 'w')
pid = os.fork()
if pid == 0:
    os.setsid()
    os.execv(sys.argv[2], sys.argv[2:])
report.write('%d\n' % pid)
report.flush()
_, status, usage = os.wait4(pid, 0)
report.write('%d %d\n' % (status, usage.ru_maxrss))
"""


class Measured:
    """A program of this package started through _MEASURING: pid is the
    program's own (signal it there), stdout and stderr are its pipes, and
    finish() waits for it."""

    def __init__(self, directory, argv, script='ray_caster.py', **options):
        read_end, write_end = os.pipe()
        options.setdefault('stdout', subprocess.PIPE)
        options.setdefault('stderr', subprocess.PIPE)
        self.wrapper = subprocess.Popen(
            [sys.executable, '-c', _MEASURING, str(write_end), sys.executable,
             os.path.join(HERE, script)] + list(argv), cwd=directory,
            pass_fds=(write_end,), **options)
        os.close(write_end)
        self.report = os.fdopen(read_end)
        self.pid = int(self.report.readline())
        self.stdout, self.stderr = self.wrapper.stdout, self.wrapper.stderr

    def finish(self):
        """Wait for the program; return (exit code, standard output,
        standard error, peak memory in MiB of it and the workers it
        reaped)."""
        output, errors = self.wrapper.communicate(timeout=120)
        status, peak = map(int, self.report.read().split())
        self.report.close()
        code = -os.WTERMSIG(status) if os.WIFSIGNALED(status) else os.WEXITSTATUS(status)
        return code, output or b'', errors or b'', peak / 1024


class TestFaults(unittest.TestCase):
    """Every promise README makes, kept under faults: workers that die,
    signals at any moment, standard streams that close or fill, output
    files of every kind, scene files from other editors, and the messages
    for odd command lines."""

    PREVIOUS = b'P3\n1 1\n255\n1\n2\n3\n'

    def program(self, directory, *argv, script='ray_caster.py', **options):
        """Start a program of this package in directory (a session of its
        own, standard output and error piped unless options say else)."""
        options.setdefault('stdout', subprocess.PIPE)
        options.setdefault('stderr', subprocess.PIPE)
        return subprocess.Popen([sys.executable, os.path.join(HERE, script)]
                                + list(argv), cwd=directory,
                                start_new_session=True, **options)

    def scene_directory(self, scene='sphere.in'):
        """Return a new directory (removed after the test) holding scene
        (as scene.in) and the previous image.ppm."""
        directory = tempfile.mkdtemp()
        self.addCleanup(shutil.rmtree, directory, True)
        with open(os.path.join(directory, 'scene.in'), 'wb') as copy:
            copy.write(read_bytes(sample(scene)))
        with open(os.path.join(directory, 'image.ppm'), 'wb') as previous:
            previous.write(self.PREVIOUS)
        return directory

    def assertKeptOrComplete(self, directory, expected):
        """image.ppm holds the previous bytes or all of expected, and no
        temporary file is left."""
        written = read_bytes(os.path.join(directory, 'image.ppm'))
        self.assertIn(written, (self.PREVIOUS, expected))
        self.assertEqual(temporaries(directory), [])

    # Workers that die.

    def test_a_worker_that_dies_leaves_its_blocks_to_the_parent(self):
        # 15 blocks of 32 rows over 3 processes; one worker or both killed
        # by SIGKILL or SIGTERM, before the first block reaches the parent
        # or after 7: the image is the one-process image, and every worker
        # is reaped.
        rng = random.Random(5)
        spheres = TestRender.random_scene(None, rng, 30)
        plan = render.ScenePlan(-10.0, 10.0, -7.5, 7.5, 128, 480, Point(0.0, 0.0, -14.0),
                                spheres, Color(1.0, 1.0, 1.0), DEFAULT_LIGHT_AT)
        expected = render.image_text(plan, 1)
        for signum in (signal.SIGKILL, signal.SIGTERM):
            for which in ('one', 'all'):
                for after in (0, 7):
                    with self.subTest(signum=signum, which=which, after=after):
                        texts = []
                        for number, (_, text) in enumerate(
                                render.cast_chunks(plan, image.P3_TEXT, 3)):
                            texts.append(text)
                            if number == after:
                                workers = children(os.getpid())
                                self.assertEqual(len(workers), 2)
                                for pid in workers[:1] if which == 'one' else workers:
                                    os.kill(pid, signum)
                        self.assertEqual(image.p3_header(128, 480) + ''.join(texts),
                                         expected)
                        self.assertEqual(children(os.getpid()), [])

    def test_a_worker_killed_from_outside_costs_only_time(self):
        # As from htop, where workers carry the parent's command line: the
        # render ends with the whole image and says nothing.
        expected = fast_image(-10.0, 10.0, -7.5, 7.5, 640, 480, Point(0.0, 0.0, -14.0),
                              ray_caster.load_scene(sample('bunny_small.in'), self.fail),
                              Color(1.0, 1.0, 1.0), DEFAULT_LIGHT_AT, jobs=1)
        for signum in (signal.SIGKILL, signal.SIGTERM):
            with self.subTest(signum=signum):
                directory = self.scene_directory('bunny_small.in')
                process = self.program(directory, 'scene.in', '-view', '-10', '10',
                                       '-7.5', '7.5', '640', '480', '-j', '3')
                self.assertTrue(wait_for_child(process), 'no worker started')
                os.kill(children(process.pid)[0], signum)
                _, errors = process.communicate(timeout=120)
                self.assertEqual((process.returncode, errors), (0, b''))
                self.assertEqual(read_bytes(os.path.join(directory, 'image.ppm')),
                                 expected.encode())

    # Signals at any moment.

    def signal_while_forking(self, signum, group):
        """Start a render of 200 blocks with -j 200 and send signum as soon
        as the first worker exists, while the rest are being forked; return
        the exit code, standard error and the directory."""
        directory = self.scene_directory()
        process = self.program(directory, 'scene.in', '-view', '-10', '10', '-7.5',
                               '7.5', '64', '12800', '-j', '200')
        self.assertTrue(wait_for_child(process), 'no worker started')
        (os.killpg if group else os.kill)(process.pid, signum)
        _, errors = process.communicate(timeout=120)
        self.assertEqual(processes_naming(directory), [])
        return process.returncode, errors, directory

    def test_signals_while_the_workers_start(self):
        # Each of the ENDINGS; the render takes many seconds, so it cannot
        # have finished.
        for signum, group, code, line in ENDINGS:
            with self.subTest(signum=signum):
                returned, errors, directory = self.signal_while_forking(signum, group)
                self.assertEqual((returned, errors), (code, line))
                self.assertEqual(read_bytes(os.path.join(directory, 'image.ppm')),
                                 self.PREVIOUS)
                self.assertEqual(temporaries(directory), [])

    def test_an_ignored_signal_stays_ignored(self):
        # Under nohup (SIGHUP ignored) a hang-up changes nothing.
        directory = self.scene_directory()
        process = self.program(directory, 'scene.in', '-view', '-10', '10', '-7.5',
                               '7.5', '256', '1536', '-j', '2',
                               preexec_fn=lambda: signal.signal(signal.SIGHUP,
                                                                signal.SIG_IGN))
        self.assertTrue(wait_for_child(process), 'no worker started')
        os.killpg(process.pid, signal.SIGHUP)
        _, errors = process.communicate(timeout=120)
        self.assertEqual((process.returncode, errors), (0, b''))
        self.assertTrue(read_bytes(os.path.join(directory, 'image.ppm'))
                        .startswith(b'P3\n256 1536\n255\n'))

    # Standard streams that close or fill.

    def closed_reader(self):
        """Return the write end of a pipe whose reader has gone."""
        read_end, write_end = os.pipe()
        os.close(read_end)
        self.addCleanup(os.close, write_end)
        return write_end

    def test_standard_output_that_closes_or_fills(self):
        # Each row: arguments, where standard output goes, and the exit
        # code. A reader that stops early (| true) gets no message; a full
        # disk gets one line. With --compare a failure to report is 2, not
        # the 1 of "the images differ".
        course = sample('casting_test', 'part5_small.ppm')
        other = sample('casting_test', 'part4_small.ppm')
        full = open('/dev/full', 'wb')
        self.addCleanup(full.close)
        rows = [(['--help'], 'closed pipe', 1, b''),
                (['--help'], 'full', 1,
                 b'ray_caster: cannot write standard output: No space left on device\n'),
                (['--compare', course, other], 'closed pipe', 2, b''),
                (['--compare', course, course], 'full', 2,
                 b'ray_caster: cannot write standard output: No space left on device\n')]
        for argv, where, code, expected in rows:
            with self.subTest(argv=argv, where=where):
                out = self.closed_reader() if where == 'closed pipe' else full
                process = self.program(HERE, *argv, stdout=out)
                _, errors = process.communicate(timeout=60)
                self.assertEqual((process.returncode, errors), (code, expected))

    def test_casting_test_on_closed_full_and_interrupted_output(self):
        full = open('/dev/full', 'wb')
        self.addCleanup(full.close)
        rows = [('closed', {'preexec_fn': lambda: os.close(1), 'stdout': None}, 1,
                 b'casting_test: cannot write standard output: Bad file descriptor\n'),
                ('full', {'stdout': full}, 1,
                 b'casting_test: cannot write standard output: No space left on device\n'),
                ('closed pipe', {'stdout': self.closed_reader()}, 1, b'')]
        for name, options, code, expected in rows:
            with self.subTest(output=name):
                process = self.program(HERE, script='casting_test.py', **options)
                _, errors = process.communicate(timeout=60)
                self.assertEqual((process.returncode, errors), (code, expected))
        # Ctrl-C once the image has begun to arrive.
        process = self.program(HERE, script='casting_test.py')
        self.assertEqual(process.stdout.read(3), b'P3\n')
        os.killpg(process.pid, signal.SIGINT)
        _, errors = process.communicate(timeout=60)
        self.assertEqual((process.returncode, errors), (130, b'interrupted\n'))

    def test_standard_error_that_closes_early_costs_no_image(self):
        # 2>&1 | head -1: the first warning is read, then the reader goes;
        # the later warnings cannot be written, and the image still is.
        directory = self.scene_directory()
        with open(os.path.join(directory, 'scene.in'), 'ab') as scene:
            scene.write(b'junk\n' * 2000)
        read_end, write_end = os.pipe()
        process = self.program(directory, 'scene.in', '-view', '-10', '10', '-7.5',
                               '7.5', '64', '48', stdout=write_end, stderr=write_end)
        os.close(write_end)
        with os.fdopen(read_end, 'rb') as reader:
            self.assertEqual(reader.readline(), b'malformed sphere on line 3 ... skipping\n')
        self.assertEqual(process.wait(timeout=60), 0)
        self.assertTrue(read_bytes(os.path.join(directory, 'image.ppm'))
                        .startswith(b'P3\n64 48\n255\n'))

    def test_output_to_standard_output(self):
        # -o /dev/stdout into a pipe, and into a file (> file) written
        # through the descriptor, not swapped for a new file.
        expected = read_bytes(sample('casting_test', 'part5_small.ppm'))
        argv = [sample('casting_test', 'part5.in'), '-o', '/dev/stdout'] + SMALL_VIEW
        process = self.program(HERE, *argv)
        output, errors = process.communicate(timeout=60)
        self.assertEqual((process.returncode, output, errors), (0, expected, b''))
        directory = self.scene_directory()
        path = os.path.join(directory, 'out.ppm')
        with open(path, 'wb') as out:
            inode = os.fstat(out.fileno()).st_ino
            process = self.program(directory, *argv, stdout=out)
            _, errors = process.communicate(timeout=60)
            self.assertEqual((process.returncode, errors), (0, b''))
        self.assertEqual((os.stat(path).st_ino, read_bytes(path)), (inode, expected))

    # Memory that grows with the input only where it must.

    def test_wide_and_tall_views_render_in_bounded_memory(self):
        # 1 x 500,000 and 500,000 x 1 pixels: the image goes out a block of
        # about 4,096 pixels at a time and the pixel coordinates are made
        # when needed (they were lists of the whole width or height: about
        # 130 bytes a pixel).
        for width, height in ((1, 500000), (500000, 1)):
            with self.subTest(width=width, height=height):
                directory = self.scene_directory()
                code, _, errors, peak = Measured(
                    directory, ['scene.in', '-view', '-10', '10', '-7.5', '7.5',
                                str(width), str(height)]).finish()
                self.assertEqual((code, errors), (0, b''))
                self.assertLess(peak, 40)
                written = read_bytes(os.path.join(directory, 'image.ppm'))
                self.assertTrue(written.startswith(b'P3\n%d %d\n255\n' % (width, height)))
                self.assertEqual(written.count(b'\n'), 3 + 3 * 500000)

    def test_a_scene_too_large_for_the_memory_is_refused(self):
        # Under a limit of 250 MB of address space, 140,000 spheres (which
        # need about 2.6 KB each to render) are refused with one line, at
        # the latest once 131,072 of them are read; the image stays.
        directory = self.scene_directory()
        rng = random.Random(9)
        with open(os.path.join(directory, 'scene.in'), 'w') as scene:
            for _ in range(140000):
                scene.write('%.4f %.4f %.4f 0.01 1 1 1 0.2 0.4 0.5 0.05\n'
                            % (rng.uniform(-9, 9), rng.uniform(-7, 7), rng.uniform(0, 9)))

        def limited():
            import resource
            resource.setrlimit(resource.RLIMIT_AS, (250 << 20, 250 << 20))

        process = self.program(directory, 'scene.in', '-view', '-10', '10', '-7.5',
                               '7.5', '16', '12', preexec_fn=limited)
        _, errors = process.communicate(timeout=120)
        self.assertEqual(process.returncode, 1)
        self.assertRegex(errors.decode(), r'^ray_caster: scene.in: (65,536|131,072) spheres '
                                          r'and more need about \d+ MB of memory to render, '
                                          r'and \d+ MB are available\n$')
        self.assertEqual(read_bytes(os.path.join(directory, 'image.ppm')), self.PREVIOUS)
        self.assertEqual(temporaries(directory), [])

    def test_memory_per_sphere(self):
        # 5,000 small spheres of as many colours: the scene as read and
        # its plan take 1.35 KB a sphere (tracemalloc), 1.67 at the build's
        # peak; they took 1.57 and 1.98 while the scene was kept as
        # data.Sphere objects (0.5 KB each).
        rng = random.Random(21)
        lines = ['%.5f %.5f %.5f 0.03 %.3f %.3f %.3f 0.2 0.4 0.5 0.05'
                 % (rng.uniform(-10, 10), rng.uniform(-7.5, 7.5), rng.uniform(0, 20),
                    rng.random(), rng.random(), rng.random()) for _ in range(5000)]
        gc.collect()
        tracemalloc.start()
        try:
            spheres = ray_caster.read_spheres(lines, self.fail)
            plan = render.ScenePlan(-10.0, 10.0, -7.5, 7.5, 64, 48, Point(0.0, 0.0, -14.0),
                                    spheres, Color(1.0, 1.0, 1.0), DEFAULT_LIGHT_AT)
            kept, peak = tracemalloc.get_traced_memory()
        finally:
            tracemalloc.stop()
        self.assertEqual(len(plan.primary), 5000)
        self.assertLess(kept / 5000, 1450)
        self.assertLess(peak / 5000, 1800)

    def test_running_out_of_memory_is_one_line(self):
        # Where the system refuses memory that it said was there.
        def refused(*args, **options):
            raise MemoryError()

        directory = self.scene_directory()
        with unittest.mock.patch.object(render, 'ScenePlan', refused):
            code, errors = main_in(directory, ['scene.in'])
        self.assertEqual((code, errors), (1, 'ray_caster: out of memory rendering scene.in\n'))
        self.assertEqual(read_bytes(os.path.join(directory, 'image.ppm')), self.PREVIOUS)
        self.assertEqual(temporaries(directory), [])

    # --compare on hostile files.

    def compare_files(self, directory, first, second, *more):
        """Run --compare on two files of directory in a process of its own;
        return the exit code, standard output and error, and peak MiB."""
        return Measured(directory, ['--compare', first, second] + list(more)).finish()

    def test_compare_streams_large_images_in_bounded_memory(self):
        # Two P3 files of 1536 x 1024 pixels (17 MiB each, one value a
        # line as the course writes them) that differ in their last pixel:
        # the whole file read once used to take 22 times its size.
        directory = tempfile.mkdtemp()
        self.addCleanup(shutil.rmtree, directory, True)
        values = 3 * 1536 * 1024
        body = b'200\n' * (values - 1)
        for name, last in (('a.ppm', b'200\n'), ('b.ppm', b'201\n')):
            with open(os.path.join(directory, name), 'wb') as out:
                out.write(b'P3\n1536 1024\n255\n' + body + last)
        code, output, errors, peak = self.compare_files(directory, 'a.ppm', 'b.ppm',
                                                        '-o', 'd.png')
        self.assertEqual((code, errors), (1, b''))
        self.assertEqual(output, b'(1535, 1023): a.ppm has 200 200 200, b.ppm has 200 200 201'
                                 b'   [--explain 1535 1023]\n'
                                 b'1536 x 1024: 1 pixel differs, largest channel difference 1\n'
                                 + EXPLAIN_HINT.encode())
        self.assertLess(peak, 60)
        width, height, pixels = decode_png(read_bytes(os.path.join(directory, 'd.png')))
        self.assertEqual((width, height, pixels[-3:]), (1536, 1024, bytes([255, 0, 0])))

    def test_compare_refuses_what_cannot_be_an_image_at_once(self):
        # Each row: a file (or a device), and the one line it gets. /dev/zero
        # used to be read whole (24 GB before the kernel killed it).
        directory = tempfile.mkdtemp()
        self.addCleanup(shutil.rmtree, directory, True)
        files = {'huge.ppm': b'P6 100000 100000 255\n' + bytes(300),
                 'minus.ppm': b'P3 1 1 255 0 -1 0\n',
                 'good.ppm': b'P3 1 1 255 0 0 0\n'}
        for name, data in files.items():
            with open(os.path.join(directory, name), 'wb') as out:
                out.write(data)
        rows = [('/dev/zero', b'ray_caster: /dev/zero: not a PPM image (P3 or P6)\n'),
                ('huge.ppm', b'ray_caster: huge.ppm: the image data is short: '
                             b'100000 x 100000 needs 30,000,000,021 bytes or more, '
                             b'the file has 321\n'),
                ('minus.ppm', b"ray_caster: minus.ppm: pixel (0, 0) is not a whole "
                              b"number: '-1'\n"),
                ('missing.ppm', b'ray_caster: cannot read missing.ppm: '
                                b'No such file or directory\n')]
        for name, expected in rows:
            with self.subTest(name=name):
                code, output, errors, peak = self.compare_files(directory, name, 'good.ppm')
                self.assertEqual((code, output, errors), (2, b'', expected))
                self.assertLess(peak, 60)

    def test_compare_of_an_endless_stream_stops_on_a_signal(self):
        # Two FIFOs that go on giving pixels of a vast image: the compare
        # reads them in bounded memory and ends on SIGTERM, as a render
        # does (it used to ignore SIGTERM while it read a file whole).
        directory = tempfile.mkdtemp()
        self.addCleanup(shutil.rmtree, directory, True)
        fifos = [os.path.join(directory, name) for name in ('a.ppm', 'b.ppm')]
        for fifo in fifos:
            os.mkfifo(fifo)
        fed = [0, 0]

        def feed(number):
            with open(fifos[number], 'wb') as out, \
                    contextlib.suppress(BrokenPipeError):
                out.write(b'P6 100000 100000 255\n')
                for _ in range(1 << 16):  # until the reader goes (or 4 GiB)
                    out.write(bytes(1 << 16))
                    fed[number] += 1

        feeders = [threading.Thread(target=feed, args=(number,)) for number in (0, 1)]
        for feeder in feeders:
            feeder.start()
        program = Measured(directory, ['--compare', 'a.ppm', 'b.ppm'])
        while min(fed) < 64:  # 4 MiB each: far past a block
            time.sleep(0.01)
        os.kill(program.pid, signal.SIGTERM)
        code, output, errors, peak = program.finish()
        for feeder in feeders:
            feeder.join(timeout=60)
        self.assertEqual((code, output, errors), (143, b'', b'terminated\n'))
        self.assertLess(peak, 60)

    # Fuzzing: faults at random moments, hostile images.

    def test_fuzz_signals_and_dying_workers(self):
        # Seeded cases: a render of random size with 1 to 4 processes, and
        # at a random moment of it, one of: Ctrl-C to the group, SIGTERM to
        # the parent, a hang-up to the group, SIGKILL or SIGTERM to a
        # worker, nothing. The moment is a random share of the image
        # written, seen in the temporary file's size, so that it falls
        # within the render however fast the machine is. Each case ends
        # with its exit code and at most its one line, no traceback, the
        # previous image or the whole new one (exactly the image, where
        # only workers died), no temporary file, no process left, and
        # under 100 MB at its peak.
        rng = random.Random(77)
        endings = {signum.name: (code, line) for signum, _, code, line in ENDINGS}
        stopped = 0
        for case in range(case_count(10)):
            event = rng.choice(['SIGINT', 'SIGTERM', 'SIGHUP', 'kill worker',
                                'term worker', 'nothing'])
            jobs = rng.randrange(2, 5) if 'worker' in event else rng.randrange(1, 5)
            width, height = rng.choice([(160, 960), (320, 480), (640, 240)])
            share = rng.uniform(0.0, 0.8)
            argv = ['scene.in', '-view', '-10', '10', '-7.5', '7.5', str(width),
                    str(height), '-j', str(jobs)]
            with self.subTest(case=case, event=event, jobs=jobs, share=share):
                directory = self.scene_directory('bunny_small.in')
                program = Measured(directory, argv)
                # Two bytes a channel at the least ("0\n").
                written_enough = share * 6 * width * height
                while program.wrapper.poll() is None:
                    sizes = [os.path.getsize(os.path.join(directory, name))
                             for name in temporaries(directory)
                             if os.path.exists(os.path.join(directory, name))]
                    if sizes and sizes[0] >= written_enough:
                        break
                    time.sleep(0.001)
                workers = children(program.pid)
                with contextlib.suppress(ProcessLookupError):
                    if event in endings:
                        signum = getattr(signal, event)
                        (os.kill if event == 'SIGTERM' else os.killpg)(program.pid, signum)
                    elif 'worker' in event and workers:
                        os.kill(rng.choice(workers),
                                signal.SIGKILL if event == 'kill worker' else signal.SIGTERM)
                code, _, errors, peak = program.finish()
                self.assertNotIn(b'Traceback', errors)
                self.assertLess(peak, 100)
                self.assertEqual(processes_naming(directory), [])
                self.assertEqual(temporaries(directory), [])
                written = read_bytes(os.path.join(directory, 'image.ppm'))
                if event in endings and code != 0:
                    stopped += 1
                    self.assertEqual((code, errors), endings[event])
                    self.assertEqual(written, self.PREVIOUS)
                    continue
                self.assertEqual((code, errors), (0, b''))
                scene = ray_caster.load_scene(os.path.join(directory, 'scene.in'), self.fail)
                self.assertEqual(written.decode(), fast_image(
                    -10.0, 10.0, -7.5, 7.5, width, height, Point(0.0, 0.0, -14.0), scene,
                    Color(1.0, 1.0, 1.0), DEFAULT_LIGHT_AT, jobs=1))
        self.assertGreater(stopped, 0)

    def test_fuzz_compare_on_hostile_images(self):
        # Seeded mutations of a P3 and a P6 image (bytes inserted, cut or
        # changed, headers rewritten, the file cut short), compared with
        # the image and with each other in one process of its own: every
        # case exits 0, 1 or 2, says at most one line on standard error and
        # no traceback, and the whole run stays under 60 MB.
        rng = random.Random(101)
        directory = tempfile.mkdtemp()
        self.addCleanup(shutil.rmtree, directory, True)
        course = read_bytes(sample('casting_test', 'part5_small.ppm'))
        p6 = b'P6\n20 20\n255\n' + ppm_values(sample('casting_test', 'part5_small.ppm'))[2]
        headers = [b'P3\n20 20\n255\n', b'P6 20 20 255 ', b'P3 2000000000 2 255 ',
                   b'P3 20 20 65535 ', b'P3 20 20 0 ', b'P3 -20 20 255 ', b'P7 ',
                   b'P3 20 20 # x\n255 ', b'P6 20 20 255\n']
        names = []
        for number in range(case_count(60)):
            data = bytearray(rng.choice([course, p6]))
            for _ in range(rng.randrange(1, 4)):
                kind, at = rng.randrange(5), rng.randrange(len(data) + 1)
                if kind == 0:
                    data[at:at] = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 9)))
                elif kind == 1:
                    del data[at:at + rng.randrange(1, 50)]
                elif kind == 2 and at < len(data):
                    data[at] = rng.choice(b'0123456789 -#\n\x00')
                elif kind == 3:
                    data = bytearray(rng.choice(headers)) + data[16:]
                else:
                    data = data[:at]
            names.append('case%d.ppm' % number)
            with open(os.path.join(directory, names[-1]), 'wb') as out:
                out.write(data)
        with open(os.path.join(directory, 'course.ppm'), 'wb') as out:
            out.write(course)
        pairs = [(name, 'course.ppm') for name in names] + list(zip(names, names[1:]))
        code, output, errors, peak = Measured(
            directory, [json.dumps(pairs)], script='system_tests.py').finish()
        self.assertEqual((code, errors), (0, b''))
        results = json.loads(output)
        self.assertEqual(len(results), len(pairs))
        for (first, second), (returned, said) in zip(pairs, results):
            with self.subTest(first=first, second=second):
                self.assertIn(returned, (0, 1, 2))
                self.assertNotIn('Traceback', said)
                self.assertLessEqual(said.count('\n'), 1)
                self.assertEqual(returned == 2, said.count('\n') == 1)
        self.assertLess(peak, 60)
        self.assertTrue(any(returned == 2 for returned, _ in results))
        self.assertTrue(any(returned != 2 for returned, _ in results))

    # Output files of every kind.

    def test_a_write_protected_output_is_refused(self):
        # As the shell refuses "> image.ppm": the file stays as it was.
        # (Root may write any file, and so may this program as root.)
        directory = self.scene_directory()
        os.chmod(directory, 0o777)
        path = os.path.join(directory, 'image.ppm')
        os.chmod(path, 0o444)
        if os.geteuid() == 0:
            os.chown(path, NOBODY, NOBODY)
        code, errors = without_privileges(main_in, directory, ['scene.in'] + SMALL_VIEW)
        self.assertEqual((code, errors),
                         (1, 'ray_caster: cannot write image.ppm: Permission denied\n'))
        self.assertEqual(read_bytes(path), self.PREVIOUS)
        self.assertEqual(temporaries(directory), [])

    def test_a_read_only_directory(self):
        # A writable image.ppm there is written in place; a new file cannot
        # be, and the message names the directory, not the file.
        directory = self.scene_directory(os.path.join('casting_test', 'part5.in'))
        path = os.path.join(directory, 'image.ppm')
        if os.geteuid() == 0:
            os.chown(path, NOBODY, NOBODY)
        os.chmod(path, 0o666)
        os.chmod(directory, 0o555)
        self.addCleanup(os.chmod, directory, 0o755)
        argv = ['scene.in'] + SMALL_VIEW
        code, errors = without_privileges(main_in, directory, argv)
        self.assertEqual((code, errors), (0, ''))
        self.assertEqual(read_bytes(path),
                         read_bytes(sample('casting_test', 'part5_small.ppm')))
        code, errors = without_privileges(main_in, directory, argv + ['-o', 'new.ppm'])
        self.assertEqual(code, 1)
        self.assertEqual(errors, 'ray_caster: cannot write new.ppm: cannot create a file '
                                 'in %s: Permission denied\n' % os.path.realpath(directory))
        self.assertEqual(sorted(os.listdir(directory)), ['image.ppm', 'scene.in'])

    def test_hard_links_all_see_the_new_image(self):
        directory = self.scene_directory()
        path = os.path.join(directory, 'image.ppm')
        os.link(path, os.path.join(directory, 'kept.ppm'))
        inode = os.stat(path).st_ino
        code, errors = main_in(directory, [sample('casting_test', 'part5.in')] + SMALL_VIEW)
        self.assertEqual((code, errors), (0, ''))
        expected = read_bytes(sample('casting_test', 'part5_small.ppm'))
        self.assertEqual(read_bytes(path), expected)
        self.assertEqual(read_bytes(os.path.join(directory, 'kept.ppm')), expected)
        self.assertEqual(os.stat(path).st_ino, inode)
        self.assertEqual(temporaries(directory), [])

    def test_the_longest_file_name(self):
        # 255 bytes, the most a name may have here: the temporary file's
        # name is shortened to fit, the output keeps its own.
        directory = self.scene_directory()
        name = 'i' * 251 + '.ppm'
        code, errors = main_in(directory, ['scene.in', '-o', name] + SMALL_VIEW)
        self.assertEqual((code, errors), (0, ''))
        self.assertTrue(read_bytes(os.path.join(directory, name)).startswith(b'P3\n20 20\n'))
        self.assertEqual(temporaries(directory), [])

    def test_file_names_that_are_not_utf8(self):
        # Bytes such as \xff in a name: the messages show them escaped, to
        # standard error and standard output alike, and the files work.
        directory = os.fsencode(self.scene_directory())
        for argv, code, expected in (
                ([b'\xff.in'], 1, b"ray_caster: cannot read \\xff.in: No such file or directory\n"),
                ([b'scene.in', b'-o', b'\xfe\x1b.ppm', b'-view', b'-1', b'1', b'-1', b'1',
                  b'4', b'3'], 0, b'')):
            with self.subTest(argv=argv):
                process = subprocess.Popen([os.fsencode(sys.executable),
                                            os.fsencode(os.path.join(HERE, 'ray_caster.py'))]
                                           + argv, cwd=directory, stdout=subprocess.PIPE,
                                           stderr=subprocess.PIPE)
                _, errors = process.communicate(timeout=60)
                self.assertEqual((process.returncode, errors), (code, expected))
        self.assertTrue(read_bytes(os.path.join(directory, b'\xfe\x1b.ppm'))
                        .startswith(b'P3\n4 3\n'))
        with open(os.path.join(directory, b'\xfd.ppm'), 'wb') as other:
            other.write(b'P3 2 1 255 0 0 0 0 0 0')
        process = subprocess.Popen([sys.executable, os.path.join(HERE, 'ray_caster.py'),
                                    '--compare', b'\xfd.ppm', 'image.ppm'], cwd=directory,
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        output, errors = process.communicate(timeout=60)
        self.assertEqual((process.returncode, output, errors),
                         (1, b'the sizes differ: \\xfd.ppm is 2 x 1, image.ppm is 1 x 1\n', b''))


class TestUserInterface(unittest.TestCase):
    """-o and PNG, --compare, --help, the progress line and the summary."""

    def test_png_output_has_the_course_pixels(self):
        with in_temporary_directory():
            code, errors = run_main([sample('casting_test', 'part5.in'), '-o', 'part5.PNG'])
            self.assertEqual((code, errors), (0, ''))
            self.assertEqual(os.listdir('.'), ['part5.PNG'])
            self.assertEqual(decode_png(read_bytes('part5.PNG')),
                             ppm_values(sample('casting_test', 'part5.ppm')))

    def test_other_names_get_p3(self):
        with in_temporary_directory():
            self.assertEqual(run_main([sample('casting_test', 'part5.in'), '-o',
                                       'part5.txt'] + SMALL_VIEW), (0, ''))
            self.assertEqual(read_bytes('part5.txt'),
                             read_bytes(sample('casting_test', 'part5_small.ppm')))

    def compare(self, first, second, *more):
        """Return (exit code, standard output, standard error) of
        --compare on two images given as bytes."""
        with in_temporary_directory():
            with open('a.ppm', 'wb') as a, open('b.ppm', 'wb') as b:
                a.write(first)
                b.write(second)
            out, errors = io.StringIO(), io.StringIO()
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(errors):
                code = ray_caster.main(['--compare', 'a.ppm', 'b.ppm'] + list(more))
            pictures = {name: read_bytes(name) for name in os.listdir('.')
                        if name not in ('a.ppm', 'b.ppm')}
        return code, out.getvalue(), errors.getvalue(), pictures

    def test_compare_identical(self):
        course = read_bytes(sample('casting_test', 'part5_small.ppm'))
        # the same pixels in P6 and in one line of P3 are still identical
        as_p6 = b'P6 20 20 255\n' + ppm_values(sample('casting_test', 'part5_small.ppm'))[2]
        self.assertEqual(self.compare(course, as_p6)[:3], (0, 'identical: 20 x 20\n', ''))

    def test_compare_off_by_one(self):
        course = read_bytes(sample('casting_test', 'part5_small.ppm'))
        words = course.split(b'\n')
        words[4 + 3 * 45] = b'%d' % (int(words[4 + 3 * 45]) ^ 1)  # one channel, by 1
        code, out, errors, pictures = self.compare(course, b'\n'.join(words), '-o', 'd.png')
        # Pixel 45 is column 5 of row 2; its green channel changed.
        red, green, blue = (int(word) for word in course.split(b'\n')[3 + 3 * 45:6 + 3 * 45])
        self.assertEqual((code, out, errors),
                         (1, '(5, 2): a.ppm has %d %d %d, b.ppm has %d %d %d   [--explain 5 2]\n'
                             '20 x 20: 1 pixel differs, largest channel difference 1\n'
                          % (red, green, blue, red, green ^ 1, blue) + EXPLAIN_HINT, ''))
        width, height, pixels = decode_png(pictures['d.png'])
        self.assertEqual((width, height), (20, 20))
        reds = [i // 3 for i in range(0, len(pixels), 3) if pixels[i + 1] == 0]
        self.assertEqual(reds, [45])

    def test_compare_different_sizes(self):
        code, out, errors, pictures = self.compare(
            read_bytes(sample('casting_test', 'part5_small.ppm')),
            read_bytes(sample('casting_test', 'part4.ppm')))
        self.assertEqual(code, 1)
        self.assertIn('the sizes differ', out)
        self.assertIn('20 x 20', out)
        self.assertIn('512 x 384', out)

    def test_compare_unreadable(self):
        code, out, errors, pictures = self.compare(b'not an image', b'P3 1 1 255 0 0 0')
        self.assertEqual(code, 2)
        self.assertEqual(errors, 'ray_caster: a.ppm: not a PPM image (P3 or P6)\n')
        self.assertEqual(run_main(['--compare', 'only-one.ppm'])[0], 2)

    def test_help(self):
        for flag in ('-h', '--help'):
            with self.subTest(flag=flag):
                out = io.StringIO()
                with contextlib.redirect_stdout(out):
                    code = ray_caster.main([sample('sphere.in'), flag])
                self.assertEqual(code, 0)
                text = out.getvalue()
                self.assertTrue(text.startswith(commandline.USAGE))
                # the first line also names this program's own flags
                self.assertIn('[-o FILE] [-j N] [-q]', text.splitlines()[0])
                for word in ('-eye', '-view', '-light', '-ambient', '-o', '-j', '-q',
                             '--compare', '(0 0 -14)', '(-10 10 -7.5 7.5 512 384)',
                             '(-100 100 -100 1.5 1.5 1.5)', '(1 1 1)', '129', '130',
                             '143'):
                    self.assertIn(word, text)

    # RAY_CASTER_PROGRESS_AFTER=0 shows the progress line from the first
    # block of rows on, however fast the machine renders.
    SHOW_AT_ONCE = dict(os.environ, RAY_CASTER_PROGRESS_AFTER='0')

    def test_no_progress_when_not_a_terminal(self):
        # Progress asked for at once, standard error a pipe: not a byte.
        with tempfile.TemporaryDirectory() as directory:
            done = subprocess.run([sys.executable, os.path.join(HERE, 'ray_caster.py'),
                                   sample('sphere.in'), '-j', '1'],
                                  cwd=directory, stderr=subprocess.PIPE,
                                  env=self.SHOW_AT_ONCE)
        self.assertEqual((done.returncode, done.stderr), (0, b''))

    def on_terminal(self, *flags):
        """Return what a render of sphere.in in 48 blocks of rows, with the
        progress line asked for at once, writes to a terminal."""
        import pty
        master, slave = pty.openpty()
        with tempfile.TemporaryDirectory() as directory:
            process = subprocess.Popen(
                [sys.executable, os.path.join(HERE, 'ray_caster.py'),
                 sample('sphere.in'), '-j', '1'] + list(flags), cwd=directory,
                stderr=slave, env=self.SHOW_AT_ONCE)
            os.close(slave)
            seen = b''
            while True:
                try:
                    more = os.read(master, 4096)
                except OSError:  # the terminal closed: the program ended
                    break
                if not more:
                    break
                seen += more
            process.wait()
            os.close(master)
        self.assertEqual(process.returncode, 0)
        return seen.decode()

    def test_progress_and_summary_on_a_terminal(self):
        seen = self.on_terminal()
        # The first block of 8 rows: 2% of 384.
        self.assertRegex(seen, r'^\rrendering   2%  8/384 rows  0:\d\d elapsed, '
                               r'about \d+:\d\d left')
        # The line is cleared, then one summary line follows.
        last = seen.rsplit('\r\x1b[K', 1)[1]
        self.assertRegex(last, r'^wrote image.ppm: 512 x 384, 2 spheres, '
                               r'[0-9.]+ s\r?\n$')

    def test_progress_after(self):
        # Each row: the setting and the seconds it gives.
        rows = [(None, 0.5), ('0', 0.0), ('2.5', 2.5), ('-1', 0.5), ('soon', 0.5)]
        for setting, expected in rows:
            with self.subTest(setting=setting):
                environment = dict(os.environ)
                environment.pop('RAY_CASTER_PROGRESS_AFTER', None)
                if setting is not None:
                    environment['RAY_CASTER_PROGRESS_AFTER'] = setting
                with unittest.mock.patch.dict(os.environ, environment, clear=True):
                    self.assertEqual(ray_caster.progress_after(), expected)

    def test_quiet_on_a_terminal(self):
        self.assertEqual(self.on_terminal('-q'), '')


# ---------------------------------------------------------------- system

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
        spheres = ray_caster.read_spheres(lines, self.fail)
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
            plan = render.ScenePlan(*args, plane_z=scene.plane_z)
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


# Students the grading tests make: copies of this project's modules with
# one deliberate bug each, as (file, the text, what replaces it).
BUGGY_STUDENTS = {
    'correct': [],
    'dot_sign': [('vector_math.py', '+ vector1.z * vector2.z', '- vector1.z * vector2.z')],
    'far_root': [('collisions.py', '    if near >= 0.0:\n        return near\n', '')],
    'no_shadow': [('cast.py', 'if l_dot_n > 0.0 and not in_shadow(p_e, l_dir, light.pt, '
                              'sphere_list, sphere):', 'if l_dot_n > 0.0:')],
    'eye_not_p_e': [('cast.py', 'specular_highlight(l_dir, l_dot_n, normal, point, p_e,',
                     'specular_highlight(l_dir, l_dot_n, normal, point, point,')],
    'line_from_0': [('ray_caster.py', 'enumerate(lines, 1)', 'enumerate(lines)')],
    'no_length': [('vector_math.py', 'def length_vector(', 'def _length_vector(')],
    'python2': [('cast.py', 'import sys\n', 'import sys\nprint "casting"\n')],
    'loops': [('data.py', '    def __eq__(self, other):\n',
               '    def __eq__(self, other):\n        while True: pass\n')],
    'exits_at_import': [('utility.py', '\nimport math\n', '\nimport math\nimport sys\n'
                                                          'sys.exit(3)\n')],
    'prints_at_import': [('vector_math.py', '\nimport math\n',
                          '\nimport math\nprint("vector_math here")\n')],
    'one_argument': [('vector_math.py', 'def scale_vector(vector, scalar):',
                      'def scale_vector(vector, *, scalar=1.0):')],
    'writes_files': [('collisions.py', '\nimport math\n',
                      '\nimport math\nopen("junk.txt", "w").write("written")\n')],
}


def make_students(root):
    """Make a folder of students in root: BUGGY_STUDENTS, each a copy of
    this project's modules with its bug, and 'subset', only data.py,
    utility.py and vector_math.py; return {name: directory}."""
    modules = sorted(name for name in os.listdir(HERE) if name.endswith('.py'))
    made = {}
    for name, edits in list(BUGGY_STUDENTS.items()) + [('subset', None)]:
        directory = made[name] = os.path.join(root, name)
        os.mkdir(directory)
        for module in (modules if edits is not None
                       else ['data.py', 'utility.py', 'vector_math.py']):
            shutil.copyfile(os.path.join(HERE, module), os.path.join(directory, module))
        for module, old, new in edits or []:
            path = os.path.join(directory, module)
            with open(path) as stream:
                text = stream.read()
            assert old in text, '%s: %r is not in %s' % (name, old, module)
            with open(path, 'w') as stream:
                stream.write(text.replace(old, new, 1))
    return made


def files_of(directory):
    """Return {name: bytes} of the files in directory and below."""
    found = {}
    for top, _, names in os.walk(directory):
        for name in names:
            path = os.path.join(top, name)
            found[os.path.relpath(path, directory)] = read_bytes(path)
    return found


class TestGrade(unittest.TestCase):
    """grade.py on a class of students with one bug each: the exact
    verdict of every check for each, the messages, the reports, the
    pictures, the gradebook, and the students' folders left alone."""

    @classmethod
    def setUpClass(cls):
        cls.directory = tempfile.mkdtemp()
        os.mkdir(os.path.join(cls.directory, 'class'))
        cls.students = make_students(os.path.join(cls.directory, 'class'))
        cls.before = {name: files_of(path) for name, path in cls.students.items()}
        cls.grades = os.path.join(cls.directory, 'grades')
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            # A CPU second for a function check: a hundred times what one
            # takes, and the loops student stops soon.
            cls.code = grade.main([os.path.join(cls.directory, 'class'), '-o', cls.grades,
                                   '-t', '1'])
        cls.output = out.getvalue()
        with open(os.path.join(cls.grades, 'gradebook.csv'), newline='') as stream:
            rows = list(csv.reader(stream))
        cls.header, cls.rows = rows[0], {row[0]: row for row in rows[1:]}

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.directory)

    def verdicts(self, student):
        """Return {check: verdict} of a student's row, the passes left out."""
        row = self.rows[student]
        return {name: verdict for name, verdict in zip(self.header[1:-2], row[1:-2])
                if verdict != 'pass'}

    def report(self, student):
        with open(os.path.join(self.grades, student + '.txt')) as stream:
            return stream.read()

    def detail(self, student, check):
        """Return the detail of the check whose name holds check in a
        student's report (a row: two spaces, the verdict in 10, a space,
        the name in 46, a space, the detail), or None."""
        for line in self.report(student).splitlines():
            if line[2:12].strip() in ('FAIL', 'ERROR', 'MISSING', 'TIMED OUT') \
                    and check in line[13:59]:
                return line[60:]
        return None

    def test_every_verdict(self):
        checks = contract.all_checks()
        every = ['%s %s' % (c.part, c.name) for c in checks]
        functions = [name for name, c in zip(every, checks) if isinstance(c, contract.Check)]
        programs = [name for name, c in zip(every, checks)
                    if isinstance(c, contract.ProgramCheck)]
        casting = [name for name, c in zip(every, checks)
                   if isinstance(c, contract.Check) and 'cast' in c.needs]
        equality = [name for name in every if name.endswith('__eq__')]
        colliding = [name for name, c in zip(every, checks)
                     if isinstance(c, contract.Check) and 'collisions' in c.needs]
        self.assertEqual((len(every), len(functions), len(programs), len(casting),
                          len(equality), len(colliding)), (43, 36, 7, 11, 7, 3))

        def each(names, verdict):
            return dict.fromkeys(names, verdict)
        casting_test = 'E casting_test.py prints Part 5'
        expected = {
            'correct': {},
            'dot_sign': dict(each(casting + [casting_test], 'fail'), **{
                '2 dot_vector': 'fail', '2 length_vector': 'error',
                '2 normalize_vector': 'error', '3 sphere_intersection_point': 'fail',
                '3 find_intersection_points': 'fail', '3 sphere_normal_at_point': 'error'}),
            # Hit from behind, a point is dark on the lit side: only the
            # diffuse and specular parts show it (Parts 1-3 are flat).
            'far_root': each(['3 sphere_intersection_point', '3 find_intersection_points',
                              'D4 cast_ray: diffuse', 'D4 cast_ray: shadow',
                              'D4 cast_all_rays: Part 4, small view', 'D5 cast_ray: specular',
                              'D5 cast_all_rays: Part 5, small view', casting_test], 'fail'),
            # ray_caster.py renders through render.py, which cast.py's bugs
            # do not reach; casting_test.py prints through cast_all_rays.
            'no_shadow': each(['D4 cast_ray: shadow', casting_test], 'fail'),
            'eye_not_p_e': each(['D5 cast_ray: specular', 'D5 cast_all_rays: Part 5, small view',
                                 casting_test], 'fail'),
            'line_from_0': each(['E ray_caster.py: malformed lines'], 'fail'),
            'no_length': dict(each(casting + programs, 'error'), **{
                '2 length_vector': 'missing'}),
            'python2': each(casting + programs, 'error'),
            'loops': each(equality, 'timed out'),
            'exits_at_import': dict(each(functions, 'error'), **each(programs, 'fail')),
            'prints_at_import': each([casting_test], 'fail'),
            'one_argument': each(['2 scale_vector', '2 normalize_vector'] + colliding
                                 + casting + [casting_test], 'error'),
            'writes_files': {},
            'subset': each(colliding + casting + programs, 'missing'),
        }
        self.assertEqual(set(self.rows), set(expected))
        for student, verdicts in expected.items():
            with self.subTest(student=student):
                self.assertEqual(self.verdicts(student), verdicts)
                row = self.rows[student]
                self.assertEqual(row[-2:], [str(43 - len(verdicts)), '43'])

    def test_the_messages(self):
        line_of = {}
        for student, module, text in (('loops', 'data.py', 'while True: pass'),
                                      ('python2', 'cast.py', 'print "casting"'),
                                      ('exits_at_import', 'utility.py', 'sys.exit(3)')):
            with open(os.path.join(self.students[student], module)) as stream:
                line_of[student] = stream.read().split(text)[0].count('\n') + 1
        said = ', '.join('"malformed sphere on line %d ... skipping"' % n for n in (1, 3, 4, 6, 7))
        zero = ', '.join('"malformed sphere on line %d ... skipping"' % n for n in (0, 2, 3, 5, 6))
        cases = [
            ('dot_sign', 'dot_vector',
             'dot_vector(Vector(1, 2, 3), Vector(4, -5, 6)): expected 12, got -24'),
            ('line_from_0', 'malformed lines', 'expected %s, got %s' % (said, zero)),
            ('loops', 'Point.__eq__',
             'over 1 s of CPU time, in data.py line %d (__eq__)' % line_of['loops']),
            ('no_length', 'length_vector', 'vector_math.py defines no length_vector'),
            ('subset', 'cast_ray: shadow', 'no cast.py'),
            ('subset', 'no arguments', 'no ray_caster.py'),
            ('one_argument', 'scale_vector',
             'TypeError: scale_vector() takes 1 positional argument but 2 were given'),
            ('exits_at_import', 'Point',
             'data.py: SystemExit: 3 (utility.py line %d, in <module>)'
             % line_of['exits_at_import']),
            ('prints_at_import', 'casting_test.py',
             'the output does not start with P3: vector_math'),
            ('far_root', 'sphere_intersection_point',
             'sphere_intersection_point(Ray((0, 0, -5), <0, 0, 1>), sphere at (0, 0, 0) '
             'radius 1) [in front: the near point]: expected the Point (0, 0, -1), got '
             '(0, 0, 1)'),
            ('no_shadow', 'cast_ray: shadow',
             'cast_ray(a sphere between p_e and the light): expected Color(0.1, 0.08, 0.04), '
             'got Color(0.3, 0.32, 0.2)'),
            ('eye_not_p_e', 'cast_ray: specular',
             'cast_ray(specular 0.5, roughness 0.5, R . V_dir = 0.8): expected '
             'Color(0.62, 0.8, 0.84), got Color(0.3, 0.32, 0.2)'),
        ]
        for student, check, detail in cases:
            with self.subTest(student=student, check=check):
                self.assertEqual(self.detail(student, check), detail)
        # A syntax error names the file and the line (its wording is the
        # interpreter's own, which changes between versions).
        python2 = self.detail('python2', 'cast_ray: hit or miss')
        self.assertTrue(python2.startswith('cast.py: SyntaxError: '), python2)
        self.assertTrue(python2.endswith('(cast.py line %d)' % line_of['python2']), python2)
        missing = self.detail('no_length', 'cast_ray: hit or miss')
        self.assertTrue(missing.startswith("cast.py: ImportError: cannot import name "
                                           "'length_vector' from 'vector_math' "
                                           "(vector_math.py)"), missing)

    def test_images_that_differ_come_with_explanations_and_pictures(self):
        report = self.report('eye_not_p_e')
        lines = report.splitlines()
        at = next(i for i, line in enumerate(lines) if 'cast_all_rays: Part 5' in line)
        self.assertRegex(lines[at], r'FAIL +cast_all_rays: Part 5, small view +cast_all_rays'
                                    r'\(Part 5.s scene, the small view\): \d+ of 400 pixels '
                                    r'differ, largest difference \d+; \(\d+, \d+\): got ')
        explained = [line.split('explain ', 1)[1] for line in lines[at + 1:at + 4]]
        for text in explained:
            column, row, program = re.match(r'\((\d+), (\d+)\): python (\S+) ', text).groups()
            # The project's ray_caster.py, as it can be typed from here.
            self.assertTrue(os.path.samefile(program, os.path.join(HERE, 'ray_caster.py')))
            self.assertTrue(text.endswith('samples/casting_test/part5.in -view 0.05859357 '
                                          '0.44921857 2.03125 2.421875 20 20 --explain %s %s'
                                          % (column, row)), text)
        picture = lines[at + 4].split('difference picture: ')[1]
        self.assertEqual(picture, os.path.join(self.grades, 'eye_not_p_e',
                                               'd5-cast-all-rays-part-5-small-view.png'))
        width, height, pixels = decode_png(read_bytes(picture))
        differing = int(re.search(r'(\d+) of 400 pixels differ', lines[at]).group(1))
        reds = sum(1 for i in range(0, len(pixels), 3)
                   if pixels[i + 1] == 0 and pixels[i + 2] == 0)
        self.assertEqual((width, height, reds), (20, 20, differing))
        # Passing images get no picture; only failing ones do.
        self.assertEqual(sorted(os.listdir(os.path.join(self.grades, 'eye_not_p_e'))),
                         ['d5-cast-all-rays-part-5-small-view.png',
                          'e-casting-test-py-prints-part-5.png'])
        self.assertFalse(os.path.exists(os.path.join(self.grades, 'correct')))

    def test_the_class_summary_and_gradebook(self):
        self.assertEqual(self.code, 1)
        lines = self.output.splitlines()
        self.assertEqual(lines[:2], ['correct: 43 of 43 checks pass',
                                     'dot_sign: 25 of 43 checks pass: 15 fail, 3 error'])
        self.assertEqual(lines[-1], '14 students, 2 passing every check; gradebook: %s, '
                                    'reports beside it'
                         % os.path.join(self.grades, 'gradebook.csv'))
        self.assertEqual(self.header[0], 'student')
        self.assertEqual(self.header[-2:], ['passed', 'checks'])
        self.assertEqual(self.header[1:4], ['1 Point', '1 Vector', '1 Ray'])
        self.assertEqual(sorted(name for name in os.listdir(self.grades)
                                if name.endswith('.txt')),
                         sorted(name + '.txt' for name in self.rows))

    def test_the_students_folders_are_left_as_they_were(self):
        # writes_files wrote junk.txt where it ran: in a copy, not here.
        for name, path in self.students.items():
            with self.subTest(student=name):
                self.assertEqual(files_of(path), self.before[name])

    def test_one_student(self):
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            code = grade.main([self.students['subset']])
        lines = out.getvalue().splitlines()
        self.assertEqual(code, 1)
        self.assertEqual(lines[0], 'subset (%s): 3 of the 8 assignment files'
                         % self.students['subset'])
        self.assertEqual(lines[2:4], ['Part 1: the data classes', '  pass       Point'])
        self.assertIn('  MISSING    sphere_intersection_point                      '
                      'no collisions.py', lines)
        self.assertEqual(lines[-1], '22 of 43 checks pass: 21 missing')

    def test_usage(self):
        empty = os.path.join(self.directory, 'empty')
        os.makedirs(empty, exist_ok=True)
        cases = [([], 'usage: python grade.py'),
                 ([os.path.join(self.directory, 'nowhere')], 'grade: %s is not a directory'
                  % os.path.join(self.directory, 'nowhere')),
                 ([empty], 'grade: %s holds none of the assignment\'s files' % empty),
                 ([empty, '-t', '0'], 'grade: -t takes a whole number from 1, not 0'),
                 ([empty, '--fast'], "grade: unknown argument --fast")]
        for argv, message in cases:
            with self.subTest(argv=argv):
                errors = io.StringIO()
                with contextlib.redirect_stderr(errors):
                    code = grade.main(argv)
                self.assertEqual(code, 2)
                self.assertTrue(errors.getvalue().startswith(message), errors.getvalue())

    def test_help(self):
        for flag in ('-h', '--help'):
            with self.subTest(flag=flag):
                out, errors = io.StringIO(), io.StringIO()
                with contextlib.redirect_stdout(out), contextlib.redirect_stderr(errors):
                    code = grade.main([flag])
                self.assertEqual((code, errors.getvalue()), (0, ''))
                text = out.getvalue()
                self.assertTrue(text.startswith("Check a student's implementation"), text)
                self.assertIn('Exit codes: 0 every check passes', text)
                self.assertTrue(text.endswith(grade.USAGE + '\n'), text)

    def test_the_limits_of_one_check(self):
        # One check (Point) on a data.py that misbehaves as it is
        # imported: waiting, ending the process, taking too much memory.
        options = grade.Options()
        options.time_limit, options.memory_mb = 1, 256
        runner = grade.Runner(options)
        index = [c.name for c in contract.all_checks()].index('Point')
        # Each case: what data.py does, the wall clock's factor (a second
        # for the one that sleeps; for the one that computes, far more
        # than its two CPU seconds can take however busy the machine),
        # and the outcome.
        cases = [
            ('import time\ntime.sleep(120)\n', 1,
             ('timed out', 'over 1 s of wall-clock time (it waited rather than computed: '
                           'input(), sleep?)')),
            # one C call that never looks for signals: killed at the hard limit
            ('total = sum(range(10 ** 12))\n', 60, ('timed out', 'over 1 s of CPU time')),
            ('while True: pass\n', 60,
             ('timed out', 'over 1 s of CPU time, in data.py line 1 (<module>)')),
            ('import os\nos._exit(5)\n', 60,
             ('error', "the check's process ended without a verdict (exit code 5)")),
            ('import os\nos.kill(os.getpid(), 9)\n', 60,
             ('error', "the check's process ended without a verdict (killed by signal "
                       "SIGKILL)")),
            ('hoard = bytearray(512 << 20)\n', 60,
             ('error', 'data.py: MemoryError (data.py line 1, in <module>)')),
            ('name = input()\n', 60,
             ('error', 'data.py: EOFError: EOF when reading a line (data.py line 1, in '
                       '<module>)')),
        ]
        for text, factor, expected in cases:
            with self.subTest(data=text), tempfile.TemporaryDirectory() as copy, \
                    unittest.mock.patch.object(grade, 'WALL_FACTOR', factor), \
                    unittest.mock.patch.object(grade, 'WALL_SPARE', 0):
                with open(os.path.join(copy, 'data.py'), 'w') as stream:
                    stream.write(text)
                work = os.path.join(copy, 'work')
                os.mkdir(work)
                verdict, detail, _ = runner.function_check(index, copy, work)
                self.assertEqual((verdict, detail), expected)

    def test_a_signal_ends_every_check_and_leaves_nothing(self):
        # The loops student's checks run until their CPU time is up: a
        # signal meanwhile ends them all and removes the copies.
        for signum, code, said in ((signal.SIGINT, 130, 'interrupted'),
                                   (signal.SIGTERM, 143, 'terminated')):
            with self.subTest(signal=signum), tempfile.TemporaryDirectory() as scratch:
                environment = dict(os.environ, TMPDIR=scratch)
                process = subprocess.Popen(
                    [sys.executable, os.path.join(HERE, 'grade.py'), self.students['loops'],
                     '-t', '60'], env=environment, stdout=subprocess.DEVNULL,
                    stderr=subprocess.PIPE)
                self.assertTrue(wait_for_child(process))
                started = children(process.pid)
                process.send_signal(signum)
                try:
                    _, errors = process.communicate(timeout=60)
                except subprocess.TimeoutExpired:
                    process.kill()  # its checks end at their CPU limit
                    process.communicate()
                    self.fail('grade.py still runs a minute after the signal')
                self.assertEqual((process.returncode, errors),
                                 (code, ('grade: %s\n' % said).encode()))
                self.assertEqual(os.listdir(scratch), [])
                for pid in started:
                    self.assertFalse(os.path.exists('/proc/%d' % pid)
                                     and b'contract.py' in _command_line(pid))


class TestSystem(unittest.TestCase):
    """The programs as a user runs them, byte for byte against the course's
    reference images in samples/."""

    def run_program(self, *argv):
        """Run a program of this package in a new directory; return its
        exit code, standard output, standard error and image.ppm (or None)."""
        with tempfile.TemporaryDirectory() as directory:
            done = subprocess.run([sys.executable, os.path.join(HERE, argv[0])]
                                  + list(argv[1:]), cwd=directory,
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE)
            image = os.path.join(directory, 'image.ppm')
            written = read_bytes(image) if os.path.exists(image) else None
        return done.returncode, done.stdout, done.stderr, written

    def assertRendersReference(self, reference, *argv):
        code, _, errors, image = self.run_program('ray_caster.py', *argv)
        self.assertEqual((code, errors), (0, b''))
        self.assertTrue(image == read_bytes(sample(reference)),
                        '%s differs from %s' % (' '.join(argv), reference))

    def test_the_textbook_baseline_gives_the_course_images(self):
        # bench.py's yardstick does the whole assignment: Part 5 at the
        # course's small and full views, byte for byte.
        spheres = textbook.read_spheres(sample('casting_test', 'part5.in'))
        for view, name in ((contract.SMALL_VIEW, 'part5_small.ppm'),
                           (textbook.VIEW, 'part5.ppm')):
            with self.subTest(name=name):
                self.assertTrue(textbook.render(spheres, view).encode()
                                == read_bytes(sample('casting_test', name)))

    def test_casting_test_prints_part5(self):
        code, output, errors, _ = self.run_program('casting_test.py')
        self.assertEqual((code, errors), (0, b''))
        self.assertTrue(output == read_bytes(sample('casting_test', 'part5.ppm')))

    def test_sphere_light_ambient(self):
        self.assertRendersReference(
            'sphere_light_ambient.ppm', sample('sphere.in'),
            '-light', '-100', '100', '-100', '0.8', '1.5', '0.8',
            '-ambient', '0.2', '1.0', '0.2')

    def test_casting_test_parts_through_ray_caster(self):
        # Parts 1 to 4 are Part 5's scene with the later terms switched off
        # in the finish (part1.in .. part4.in); part5.in is Part 5's scene.
        for part in range(1, 6):
            scene = sample('casting_test', 'part%d.in' % part)
            with self.subTest(part=part):
                self.assertRendersReference(
                    os.path.join('casting_test', 'part%d.ppm' % part), scene)
                self.assertRendersReference(
                    os.path.join('casting_test', 'part%d_small.ppm' % part),
                    scene, *SMALL_VIEW)

    def test_independent_references(self):
        self.assertRendersReference(os.path.join('independent', 'sphere.ppm'),
                                    sample('sphere.in'))
        self.assertRendersReference(os.path.join('independent', 'bunny_small.ppm'),
                                    sample('bunny_small.in'))


def compare_pairs(pairs):
    """Run ray_caster --compare on each pair of file names in this directory
    and print, as JSON, each one's exit code and standard error (for
    test_fuzz_compare_on_hostile_images, in a process of its own)."""
    results = []
    for first, second in pairs:
        with contextlib.redirect_stdout(io.StringIO()):
            code, errors = run_main(['--compare', first, second])
        results.append((code, errors))
    print(json.dumps(results))


if __name__ == '__main__':
    if len(sys.argv) == 2 and sys.argv[1].startswith('[['):
        compare_pairs(json.loads(sys.argv[1]))
    else:
        unittest.main()
