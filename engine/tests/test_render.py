"""Tests of the fast renderer (engine/render.py) and its culling
(engine/culling.py, engine/light_buffer.py) against the teaching path,
and of numerical stability on stiff and extreme scenes."""

import ast
import gc
import inspect
import io
import math
from fractions import Fraction
import random
import textwrap
import unittest
import unittest.mock

import cast
import collisions
from engine import culling, image, large, light_buffer, processes, render
from engine.scene import Scene, from_objects, load_scene, read_spheres, sphere_from_line
from data import Color, Finish, Light, Point, Ray, Sphere, Vector
from vector_math import normalize_vector, vector_from_to

from engine.tests.support import (random_scene, case_count, DEFAULT_LIGHT_AT, fast_image,
                                  plain_sphere, sample, VectorAssertions)
import exact_reference  # noqa: E402  (samples/, put on the path by support)
import large_scene  # noqa: E402


def teaching_image(*scene):
    """Return the P3 text cast.cast_all_rays prints for scene, its
    arguments (view, eye, spheres, ambient colour and light)."""
    out = io.StringIO()
    cast.cast_all_rays(*scene, out)
    return out.getvalue()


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

    def test_screen_boxes_are_slope_range_and_span(self):
        # ScreenBins finds its boxes with slope_range and span written out:
        # every box is the one they give, sphere by sphere, for spheres in
        # front, beside and behind the eye, around it, far, tiny, of
        # negative radius, and with both axes running either way.
        rng = random.Random(11)
        spheres = [(rng.uniform(-30, 30), rng.uniform(-30, 30), rng.uniform(-40, 60),
                    rng.choice([1.0, -1.0]) * 10 ** rng.uniform(-4, 1.5)) for _ in range(3000)]
        spheres += [(0.0, 0.0, -14.0, 1.0), (0.3, 0.2, -13.0, 2.0), (1e300, 0.0, 5.0, 1.0),
                    (0.0, 0.0, 5.0, 0.0)]
        for view in ((-10.0, 10.0, -7.5, 7.5, 64, 48), (10.0, -10.0, 7.5, -7.5, 50, 30)):
            with self.subTest(view=view):
                plan = render.ScenePlan(from_objects(*view, Point(0.0, 0.0, -14.0), [
                    Sphere(Point(x, y, z), r, Color(1.0, 1.0, 1.0), Finish(0.2, 0.4, 0.5, 0.05))
                    for x, y, z, r in spheres], Color(1.0, 1.0, 1.0), DEFAULT_LIGHT_AT))
                columns = culling._Monotone(culling._slopes(plan.xs, 0.0, 14.0))
                rows = culling._Monotone(culling._slopes(plan.ys, 0.0, 14.0))
                expected = []
                for index, (x, y, z, r) in enumerate(spheres[:-1]):  # (the last: radius 0)
                    if not max(abs(x), abs(y), abs(z), abs(r)) <= culling.BOX_RANGE:
                        expected.append((index, 0, view[4] - 1, 0, view[5] - 1))  # every pixel
                        continue
                    x_range = culling.slope_range(x, z + 14.0, r)
                    y_range = culling.slope_range(y, z + 14.0, r)
                    if x_range is None or y_range is None:
                        continue
                    (i0, i1), (j0, j1) = columns.span(*x_range), rows.span(*y_range)
                    if i0 <= i1 and j0 <= j1:
                        expected.append((index, i0, i1, j0, j1))
                self.assertEqual(plan.bins.boxes, expected)
                self.assertGreater(len(expected), 500)

    def test_a_lazy_light_buffer_holds_the_same_cells(self):
        # A lazy light buffer finds its boxes' cells a column at a time and
        # keeps them as sorted keys: the grid and every cell are the eager
        # buffer's, and so are the spheres every way tried: small spheres,
        # fifty on one another, and a huge one (always tried).
        rng = random.Random(12)
        spheres = [(rng.uniform(-20, 20), rng.uniform(-15, 15), rng.uniform(0, 30),
                    10 ** rng.uniform(-3, 0)) for _ in range(4000)]
        spheres += [(0.0, 0.0, 10.0, 0.5)] * 50 + [(0.0, -10010.0, 10.0, 10000.0)]
        light = (-100.0, 100.0, -100.0)
        eager = light_buffer.LightBuffer(light, spheres)
        lazy = light_buffer.LightBuffer(light, spheres, lazy=True)
        self.assertEqual((lazy.origin, lazy.cell_size, lazy.side),
                         (eager.origin, eager.cell_size, eager.side))
        self.assertGreater(eager.side, 10)
        self.assertEqual(lazy.always, eager.always)
        self.assertIn(len(spheres) - 1, eager.always)
        for cell in range(eager.side * eager.side):
            self.assertEqual(list(lazy._cell(cell)), eager.cells[cell] or [])
        for _ in range(500):
            point = (rng.uniform(-20, 20), rng.uniform(-15, 15), rng.uniform(0, 30))
            found = lazy.candidates(*point)
            self.assertEqual([list(group) for group in found],
                             [list(group) for group in eager.candidates(*point)])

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
                self.assertIs(culling.is_plain(*numbers), plain)
                self.assertIs(culling.within_box_range(*numbers), boxed)

    def test_hiding_bounds_hold_exactly(self):
        # Where the bins let the nearer spheres hide the farther, a
        # sphere's near is at most the distance from the eye to any point
        # of it, and each pixel of its inner box has a ray that meets it
        # (from outside, in front) no farther than far: checked in
        # fractions, from the floats as exact numbers, on seeded scenes
        # seen from both sides of the view.
        rng = random.Random(11)
        rays = inner_boxes = 0
        for _ in range(case_count(6)):
            eye = (rng.uniform(-3, 3), rng.uniform(-3, 3), rng.choice([-14.0, -6.0, 14.0]))
            view = (-10.0, 10.0, -7.5, 7.5, 40, 30)
            xs = [cast.pixel_point(*view, column, 0)[0] for column in range(40)]
            ys = [cast.pixel_point(*view, 0, row)[1] for row in range(30)]
            spheres = [(rng.uniform(-8, 8), rng.uniform(-6, 6), rng.uniform(-6, 20),
                        rng.uniform(0.2, 3)) for _ in range(40)]
            bins = culling.ScreenBins(eye, xs, ys, spheres, deep=0)
            self.assertTrue(bins.hiding)
            ex, ey, ez = map(Fraction, eye)
            for index, i0, i1, j0, j1 in bins.boxes:
                near, _, _, _, _, _, far, k0, k1, kj0, kj1 = bins._hiding.box(
                    index, i0, i1, j0, j1)
                x, y, z, radius = map(Fraction, spheres[index])
                fx, fy, fz = x - ex, y - ey, z - ez  # the centre from the eye
                f_f = fx * fx + fy * fy + fz * fz
                if near + radius > 0:  # near <= |f| - radius
                    self.assertLessEqual((Fraction(near) + radius) ** 2, f_f)
                inner_boxes += k0 <= k1 and kj0 <= kj1
                for j in range(kj0, kj1 + 1):
                    for i in range(k0, k1 + 1):
                        dx, dy, dz = Fraction(xs[i]) - ex, Fraction(ys[j]) - ey, -ez
                        a = dx * dx + dy * dy + dz * dz
                        b = dx * fx + dy * fy + dz * fz  # a t**2 - 2 b t + c = 0
                        c = f_f - radius * radius
                        self.assertGreater(c, 0)      # from outside
                        self.assertGreater(b, 0)      # in front: both roots > 0
                        self.assertGreater(b * b - a * c, 0)  # met
                        # the nearer root's distance, t sqrt(a), is at most
                        # b / sqrt(a)
                        self.assertLessEqual(b * b, Fraction(far) ** 2 * a)
                        rays += 1
        self.assertGreater(inner_boxes, 100)
        self.assertGreater(rays, 2000)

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
            view = (-10.0, 10.0, -7.5, 7.5, 40, 30)
            xs = [cast.pixel_point(*view, column, 0)[0] for column in range(40)]
            ys = [cast.pixel_point(*view, 0, row)[1] for row in range(30)]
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
            buffer = light_buffer.LightBuffer(light, bounds)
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

    def test_fast_path_matches_teaching_path_on_random_scenes(self):
        rng = random.Random(7)
        for trial in range(case_count(5)):
            spheres = random_scene(rng, 12)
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
        spheres = random_scene(rng, 10)
        light = Light(Point(30.0, 60.0, -40.0), Color(1.0, 1.0, 1.0))
        for _ in range(case_count(40)):
            eye = Point(rng.uniform(-8, 8), rng.uniform(-6, 6), rng.uniform(-20, 5))
            view = (-10.0, 10.0, -7.5, 7.5, 6, 5)
            self.assertEqual(self.render(spheres, view=view, eye=eye, light=light),
                             self.render(spheres, view=view, eye=eye, light=light,
                                         teaching=True))

    def test_the_fast_path_writes_a_channel_exactly_from_its_text(self):
        # A sphere filling a one-pixel view, its ambient term v x 1 x 1 = v
        # and the light behind it: the pixel's channels are v exactly, and
        # the fast path's conversion must give the truncation of the exact
        # v x 255 (v's shortest text, as a scene without text has it, in
        # fractions), in P3 and in PNG; cast.channel_integer, in doubles,
        # gives the same but where v x 255 lies within rounding of an
        # integer. The values: each k/255 and the doubles a unit in the
        # last place either side (where truncation turns), both ends, beyond.
        values = [0.0, -0.0, 5e-324, -1.0, 1.0, 2.0, 1e308, -1e308]
        for k in range(1, 256):
            edge = k / 255
            step = math.ldexp(1.0, math.frexp(edge)[1] - 53)
            values += [edge, edge - step, edge + step]
        parted = 0
        for v in values:
            sphere = plain_sphere(0.0, 0.0, 0.0, 5.0, color=(v, v / 2, -v),
                                  finish=(1.0, 0.4, 0.5, 0.05))
            scene = from_objects(-0.1, 0.1, -0.1, 0.1, 1, 1, Point(0.0, 0.0, -14.0),
                                 [sphere], Color(1.0, 1.0, 1.0),
                                 Light(Point(0.0, 0.0, 100.0), Color(1.5, 1.5, 1.5)))
            plan = render.ScenePlan(scene)
            channels = (v, v / 2, -v)
            expected = [min(max(math.floor(Fraction(repr(c)) * 255), 0), 255)
                        for c in channels]
            with self.subTest(value=v):
                text = render.fast_rows(plan, 0, 1)
                self.assertEqual([int(word) for word in text.split()], expected)
                self.assertEqual(list(render.fast_rows(plan, 0, 1, encoding=image.PNG_DATA)),
                                 [0] + expected)
                for c, exact in zip(channels, expected):
                    if cast.channel_integer(c) != exact:
                        parted += 1
                        scaled = Fraction(repr(c)) * 255
                        self.assertLess(abs(scaled - round(scaled)), Fraction(1, 10 ** 12))
        self.assertGreater(parted, 0)  # the doubles' truncation turns early somewhere

    def test_a_lazy_plan_gives_the_same_bytes(self):
        # A scene of more than _EAGER_MOST spheres makes a sphere's Primary
        # only when a row first asks for it, and its Shadow when a cell
        # first holds it, by each process for itself: the bytes of an eager
        # plan, of one process and of two, and of brute force (every ray trying every sphere). The scene (made here
        # with the bound lowered to 64) is samples/large_scene.py's, with
        # exact twins of some spheres (a tie the first in the file wins,
        # through the lazy plan's index_of) and a sphere inside another.
        lines = list(large_scene.sphere_lines(1500, seed=3))
        view = (-10.0, 10.0, -7.5, 7.5, 40, 30)

        def plan(**options):
            return render.ScenePlan(Scene(view, 0.0, (0.0, 0.0, -14.0), read_spheres(
                lines, self.fail), (1.0, 1.0, 1.0), (-100.0, 100.0, -100.0, 1.5, 1.5, 1.5)),
                **options)
        seen = plan().bins.boxed()[10:14]  # (the floor is the first line)
        lines += [lines[index] for index in seen] + [
            '%s %s %s 0.001 1 0 0 0.2 0.4 0.5 0.05' % tuple(lines[seen[0]].split()[:3])]
        eager = render.image_text(plan(), 1)
        ties = unittest.mock.patch.object(render, '_one_place', wraps=render._one_place)
        with unittest.mock.patch.object(render, '_EAGER_MOST', 64), ties as one_place:
            lazy = plan()
            self.assertIsInstance(lazy.primary, large.Made)
            self.assertEqual(render.image_text(lazy, 1), eager)
            made = sum(primary is not None for primary in lazy._primaries)
            self.assertLess(made, len(lines) // 2)  # few of them have a screen box
            self.assertGreater(made, 0)
            self.assertEqual(render.image_text(plan(), 2), eager)
            self.assertEqual(render.image_text(plan(cull=False), 1), eager)
            # Built by two processes (its light buffer by a worker, sent
            # back as bytes): the same boxes and cells.
            shared = plan(jobs=2)
            self.assertEqual(shared.bins.boxes, lazy.bins.boxes)
            self.assertEqual(shared.light_buffer._keys, lazy.light_buffer._keys)
            self.assertEqual(shared.light_buffer.always, lazy.light_buffer.always)
            self.assertEqual(render.image_text(shared, 2), eager)
        self.assertGreater(one_place.call_count, 0)

    def test_hiding_moves_no_pixel(self):
        # A deep scene (samples/large_scene.py's at a fixed radius, whose
        # boxes pile 7 deep): the plan lets the nearer spheres hide the
        # farther, which leaves out most of what the pixels held, and gives
        # the bytes of the plan without hiding, of two processes and of
        # brute force, eager and lazy. The course's scenes pile less than
        # one deep: their plans keep every sphere a box holds.
        lines = list(large_scene.sphere_lines(800, seed=5, radius=1.2))
        view = (-10.0, 10.0, -7.5, 7.5, 48, 36)

        def plan(**options):
            return render.ScenePlan(Scene(view, 0.0, (0.0, 0.0, -14.0), read_spheres(
                lines, self.fail), (1.0, 1.0, 1.0), (-100.0, 100.0, -100.0, 1.5, 1.5, 1.5)),
                **options)

        def held(made):
            return sum(len(pixel) for pixels in made.bins.rows(0, 36)
                       for pixel in pixels if pixel)
        hiding = plan()
        self.assertTrue(hiding.bins.hiding)
        with unittest.mock.patch.object(culling, 'DEEP', math.inf):
            kept = plan()
        self.assertFalse(kept.bins.hiding)
        self.assertLess(held(hiding), held(kept) / 2)
        expected = render.image_text(kept, 1)
        self.assertEqual(render.image_text(hiding, 1), expected)
        self.assertEqual(render.image_text(plan(), 2), expected)
        self.assertEqual(render.image_text(plan(cull=False), 1), expected)
        with unittest.mock.patch.object(render, '_EAGER_MOST', 64):
            lazy = plan()
            self.assertIsInstance(lazy.primary, large.Made)
            self.assertTrue(lazy.bins.hiding)
            self.assertEqual(render.image_text(lazy, 1), expected)
            self.assertEqual(render.image_text(plan(jobs=2), 2), expected)
        for name in ('sphere.in', 'bunny_small.in', 'bunny_large.in', 'dragon.in'):
            course = render.ScenePlan(Scene(
                (-10.0, 10.0, -7.5, 7.5, 512, 384), 0.0, (0.0, 0.0, -14.0),
                load_scene(sample(name), self.fail), (1.0, 1.0, 1.0),
                (-100.0, 100.0, -100.0, 1.5, 1.5, 1.5)))
            self.assertFalse(course.bins.hiding, name)

    def test_fast_path_same_bytes_for_any_number_of_processes(self):
        rng = random.Random(3)
        spheres = random_scene(rng, 30)
        view = (-10.0, 10.0, -7.5, 7.5, 160, 120)
        one = self.render(spheres, view=view, jobs=1)
        self.assertEqual(one, self.render(spheres, view=view, jobs=2))
        self.assertEqual(one, self.render(spheres, view=view, jobs=3))

    def test_the_test_against_0_is_left_out_only_where_no_channel_falls_below_it(self):
        # Where no colour factor, ambient light or light colour is below 0
        # (and none may overflow), each channel of a lit point starts at its
        # ambient term plus NUDGE and only grows: the pixel loop tests it
        # against 256 only (ScenePlan.positive). One factor below 0 anywhere,
        # in an eager plan or a lazy one, keeps the test; and channels that
        # fall below 0 still give the teaching path's bytes.
        def plan(spheres, ambient=(1.0, 1.0, 1.0), light_color=(1.5, 1.5, 1.5)):
            return render.ScenePlan(from_objects(
                -10.0, 10.0, -7.5, 7.5, 24, 18, Point(0.0, 0.0, -14.0), spheres,
                Color(*ambient), Light(Point(-100.0, 100.0, -100.0), Color(*light_color))))
        ordinary = [plain_sphere(1.0, 1.0, 0.0, 2.0, (1.0, 0.0, 1.0), (0.2, 0.4, 0.5, 0.05)),
                    plain_sphere(8.0, -10.0, 110.0, 100.0, (0.2, 0.2, 0.6), (0.4, 0.8, 0.0, 0.05))]
        self.assertTrue(plan(ordinary).positive)
        below = [plain_sphere(1.0, 1.0, 0.0, 2.0, (1.0, 0.0, 1.0), (0.2, -0.4, 0.5, 0.05)),
                 ordinary[1]]
        for case, made in [('a diffuse of -0.4', plan(below)),
                           ('an ambient light of -0.1', plan(ordinary, ambient=(1.0, -0.1, 1.0))),
                           ('a light colour of -1', plan(ordinary, light_color=(1.5, -1.0, 1.5))),
                           ('a colour of 1e200', plan([plain_sphere(
                               1.0, 1.0, 0.0, 2.0, (1e200, 0.0, 1.0), (0.2, 0.4, 0.5, 0.05))]))]:
            with self.subTest(case):
                self.assertFalse(made.positive)
        self.assertEqual(self.render(below), self.render(below, teaching=True))
        lines = list(large_scene.sphere_lines(100, seed=5))
        scene = Scene((-10.0, 10.0, -7.5, 7.5, 24, 18), 0.0, (0.0, 0.0, -14.0), None,
                      (1.0, 1.0, 1.0), (-100.0, 100.0, -100.0, 1.5, 1.5, 1.5))
        with unittest.mock.patch.object(render, '_EAGER_MOST', 64):
            lazy = render.ScenePlan(scene._replace(spheres=read_spheres(lines, self.fail)))
            self.assertIsInstance(lazy.primary, large.Made)
            self.assertTrue(lazy.positive)
            words = lines[50].split()
            words[8] = '-0.4'  # its diffuse
            lines[50] = ' '.join(words) + '\n'
            lazy = render.ScenePlan(scene._replace(spheres=read_spheres(lines, self.fail)))
            self.assertFalse(lazy.positive)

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
                spheres = [sphere_from_line(line) for line in lines]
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
        plan = render.ScenePlan(from_objects(-10.0, 10.0, -7.5, 7.5, 32, 24,
                                             Point(0.0, 0.0, -14.0), spheres,
                                             Color(1.0, 1.0, 1.0),
                                             Light(Point(*light_at), Color(1.0, 1.0, 1.0))))
        first = render.Primary(*plan.primary[0])
        rest = render.Rest(*first.rest)
        shading = render.Shading(*rest.shading)
        own = tuple(render.Shadow(*shading.own)._replace(sx=_Watched(shading.own[0], counter)))
        rest = tuple(rest._replace(shading=tuple(shading._replace(own=own))))
        plan.primary[0] = tuple(first._replace(rest=rest))
        plan.shadow[0] = own
        plan.primary = render.with_casters(plan.primary, plan.shadow)
        plan.bins = culling.ScreenBins(plan.eye, plan.xs, plan.ys,
                                       [(s.center.x, s.center.y, s.center.z, s.radius)
                                        for s in spheres], plan.primary)
        return plan

    def test_one_far_sphere_costs_one_sphere(self):
        # A sphere at 1e76, beyond plain numbers, used to turn culling off
        # for the whole scene (the estimate said 14 minutes for the bunny).
        # Now its screen box leaves it out of sight, the light buffer culls
        # the rest as before, and the image is the teaching path's.
        spheres = list(load_scene(sample('bunny_small.in'), self.fail))
        far = plain_sphere(1e76, 0.0, 0.0, 1.0)
        scene = (-10.0, 10.0, -7.5, 7.5, 24, 18, Point(0.0, 0.0, -14.0),
                 spheres + [far], Color(1.0, 1.0, 1.0), DEFAULT_LIGHT_AT)
        plan = render.ScenePlan(from_objects(*scene))
        self.assertIsNotNone(plan.light_buffer)
        self.assertEqual(plan.shadow[len(spheres)][:3], (1e76, 0.0, 0.0))
        near = spheres[0].center
        groups = plan.light_buffer.candidates(near.x, near.y, near.z)
        self.assertLess(sum(map(len, groups)), len(spheres) // 2)  # the rest culled
        boxes = plan.bins.boxes
        self.assertNotIn(len(spheres), [box[0] for box in boxes])  # out of sight
        self.assertLess(len(boxes), len(spheres))  # spheres out of sight: no box
        self.assertEqual(render.image_text(plan), teaching_image(*scene))
        # In sight, it is in the pixels it covers, which cast_ray renders.
        seen = plain_sphere(0.0, 0.0, 1e76, 5e74)
        scene = scene[:7] + (spheres + [seen],) + scene[8:]
        plan = render.ScenePlan(from_objects(*scene))
        covered = [box for box in plan.bins.boxes if box[0] == len(spheres)]
        self.assertEqual(len(covered), 1)
        _, i0, i1, j0, j1 = covered[0]
        self.assertLess((i1 - i0 + 1) * (j1 - j0 + 1), 24 * 18)
        self.assertEqual(render.image_text(plan), teaching_image(*scene))

    def test_an_eye_on_the_view_plane_still_culls(self):
        # -eye 0 0 0: every primary ray lies in the plane z = 0, so only the
        # spheres that cross it can be hit (the rest were tried by every
        # ray); the image is the teaching path's.
        spheres = load_scene(sample('bunny_small.in'), self.fail)
        scene = (-10.0, 10.0, -7.5, 7.5, 16, 12, Point(0.0, 0.0, 0.0), spheres,
                 Color(1.0, 1.0, 1.0), DEFAULT_LIGHT_AT)
        plan = render.ScenePlan(from_objects(*scene))
        crossing = [s for s in spheres if abs(s.center.z) <= s.radius]
        self.assertEqual(len(plan.bins.boxes), len(crossing))
        self.assertLess(len(crossing), len(spheres) // 2)
        self.assertEqual(render.image_text(plan), teaching_image(*scene))

    def test_rows_wider_than_a_block_render_in_spans(self):
        # 5,000 columns: each row is rendered in two spans of columns,
        # which together give the teaching path's bytes; and every span
        # count the same.
        spheres = random_scene(random.Random(13), 8)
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
        spheres = load_scene(sample('bunny_small.in'), self.fail)
        scene = (-10.0, 10.0, -7.5, 7.5, 128, 96, Point(0.0, 0.0, -14.0),
                 spheres, Color(1.0, 1.0, 1.0), DEFAULT_LIGHT_AT)
        culled = render.ScenePlan(from_objects(*scene))
        self.assertIn(None, next(culled.bins.rows(0, 1)))  # it does cull
        self.assertIsNotNone(culled.light_buffer)
        self.assertEqual(render.image_text(culled, 1),
                         fast_image(*scene, jobs=1, cull=False))

    def tuple_names(self, function, layouts):
        """Return {variable: names} for each tuple of plain names in
        function's source that is assigned to, or unpacked from, a variable
        named in layouts (a for loop's target counts as unpacked)."""
        found = {}
        for node in ast.walk(ast.parse(textwrap.dedent(inspect.getsource(function)))):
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
        # fields of its layout, and the pixel loop unpacks it into those
        # names in that order: the candidates of a primary ray into Primary
        # and its Rest, the hit into Shading, each shadow candidate into
        # Shadow.
        layouts = {'primary': render.Primary, 'rest': render.Rest,
                   'shading': render.Shading, 'shadow': render.Shadow}
        built = self.tuple_names(render.ScenePlan._compile_sphere, layouts)
        self.assertEqual(built, {name: [layout._fields]
                                 for name, layout in layouts.items()})
        layouts = {'candidates': render.Primary, 'rest': render.Rest,
                   'hit': render.Shading, 'shadow': render.Shadow}
        unpacked = self.tuple_names(render._cast, layouts)
        self.assertEqual(unpacked, {name: [layout._fields]
                                    for name, layout in layouts.items()})

    def test_collector_paused_leaves_the_collector_as_it_was(self):
        # Off inside; afterwards on or off as before, also after an error.
        was_enabled = gc.isenabled()
        try:
            for before in (True, False):
                (gc.enable if before else gc.disable)()
                with processes.collector_paused():
                    self.assertFalse(gc.isenabled())
                self.assertIs(gc.isenabled(), before)
                with self.assertRaises(KeyError):
                    with processes.collector_paused():
                        raise KeyError('inside')
                self.assertIs(gc.isenabled(), before)
        finally:
            (gc.enable if was_enabled else gc.disable)()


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
        """Return the image of both paths after checking they agree, and
        that the fast path's is the exact image of the numbers' text
        (samples/exact_reference.py)."""
        fast, teaching = self.render_apart(spheres, view, eye, ambient, light)
        self.assertEqual(fast, teaching)
        return self.assertValidImage(fast, view[4], view[5])

    def render_apart(self, spheres, view, eye, ambient, light):
        """Return the fast path's image and the teaching path's, after
        checking that the fast path's is the exact image of the numbers'
        text (samples/exact_reference.py)."""
        scene = [s if isinstance(s, Sphere) else sphere_from_line(s)
                 for s in spheres]
        args = view + (Point(*eye), scene, Color(*ambient),
                       Light(Point(*light[:3]), Color(*light[3:])))
        fast = fast_image(*args)
        words = [[repr(v) for v in (s.center.x, s.center.y, s.center.z, s.radius, s.color.r,
                                    s.color.g, s.color.b, s.finish.ambient, s.finish.diffuse,
                                    s.finish.specular, s.finish.roughness)] for s in scene]
        self.assertEqual(fast, exact_reference.exact_image(
            [repr(v) for v in view[:4]] + list(view[4:]), [repr(v) for v in eye], words,
            [repr(v) for v in ambient], [repr(v) for v in light]))
        return fast, teaching_image(*args)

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
        # The fast path is exact; the teaching path's products overflow
        # (1e308 x 1e308 is inf, and inf x 0 nan), and it parts from the
        # exact image on those scenes where a channel's sum meets inf - inf.
        parted = 0
        for spheres in scenes:
            for light in lights:
                for ambient in ((1e308, 1e308, 1e308), (-1.0, 0.0, 1e308)):
                    with self.subTest(spheres=spheres, light=light, ambient=ambient):
                        fast, teaching = self.render_apart(
                            spheres, (-4.0, 4.0, -4.0, 4.0, 6, 6), (0.0, 0.0, -14.0),
                            ambient, light)
                        self.assertValidImage(fast, 6, 6)
                        parted += fast != teaching
        self.assertEqual(parted, 2)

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
        # left out. Beyond the culling range every ray tries every sphere;
        # the exact image is white.
        spheres = [Sphere(Point(-3.9, -1.0, -1.0), 9.5, Color(1.0, 0.5, 0.2),
                          Finish(0.2, 0.4, 0.5, 0.05))]
        args = (1e154, -3.8, -19.0, 1e8, 4, 1, Point(10.75, 1.0, 1.0), spheres,
                Color(1.0, 1.0, 1.0),
                Light(Point(0.0, 14.0, 0.0), Color(1.5, 1.5, 1.5)))
        fast, teaching = self.render_apart(spheres, args[:6], (10.75, 1.0, 1.0),
                                           (1.0, 1.0, 1.0), (0.0, 14.0, 0.0, 1.5, 1.5, 1.5))
        self.assertEqual(fast, 'P3\n4 1\n255\n' + '255\n' * 12)  # every ray leaves it
        # collisions.py, in doubles, still meets a * discriminant = inf and
        # takes the root -0 as t >= 0: the teaching path parts here.
        self.assertEqual(teaching.split()[4:7], ['51', '25', '10'])
        self.assertEqual(render.ScenePlan(from_objects(*args)).bins.boxes, [(0, 0, 3, 0, 0)])

    def test_fast_path_is_exact_on_extreme_values(self):
        # Random scenes whose numbers are often extreme (1e308, 5e-324,
        # -0.0, 1e154 whose square is near the top of the range): the fast
        # path, culling included where it culls, must give the exact image
        # of the numbers' text (samples/exact_reference.py, in decimals),
        # and never raise. The teaching path, in doubles, parts from it on
        # some (an overflowed product, a square that underflows, a rounding
        # at a decision's edge).
        rng = random.Random(31)
        extremes = [0.0, -0.0, 1.0, -1.0, 0.5, 1e308, -1e308, 1e-308, 5e-324,
                    -5e-324, 1e154, 1e-160, 1e8, -1e8, 14.0, 100.0]

        def number():
            return rng.choice(extremes) if rng.random() < 0.3 else rng.uniform(-20, 20)

        def text(*values):
            return [repr(v) for v in values]

        parted = 0
        for _ in range(case_count(100)):
            spheres = [Sphere(Point(number(), number(), number()), number(),
                              Color(number(), number(), number()),
                              Finish(number(), number(), number(), number()))
                       for _ in range(rng.randrange(1, 9))]
            args = ([number() for _ in range(4)] + [rng.randrange(1, 6), rng.randrange(1, 6)]
                    + [Point(number(), number(), number()), spheres,
                       Color(number(), number(), number()),
                       Light(Point(number(), number(), number()),
                             Color(number(), number(), number()))])
            eye, ambient, light = args[6], args[8], args[9]
            exact = exact_reference.exact_image(
                text(*args[:4]) + args[4:6], text(eye.x, eye.y, eye.z),
                [text(s.center.x, s.center.y, s.center.z, s.radius, s.color.r, s.color.g,
                      s.color.b, s.finish.ambient, s.finish.diffuse, s.finish.specular,
                      s.finish.roughness) for s in spheres],
                text(ambient.r, ambient.g, ambient.b),
                text(light.pt.x, light.pt.y, light.pt.z, light.color.r, light.color.g,
                     light.color.b))
            self.assertEqual(fast_image(*args, jobs=1), exact, args)
            parted += teaching_image(*args) != exact
        self.assertGreater(parted, 0)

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
