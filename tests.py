"""The tests of the ray caster.

    python tests.py            # every test, of every package
    python tests.py --unit     # only the assignment's functions, in seconds
    python tests.py TestExact  # one TestCase, of any package

This file holds one TestCase per module of the assignment (utility, data,
vector_math, collisions, cast, commandline), each on values worked out by
hand (the comments show the arithmetic). It loads the tests of the
packages beside it: engine/tests/ (the image formats, the fast renderer
and culling, the exact preparation, --explain, the program, its faults)
and classroom/tests/ (the contract and the grader). Expected values are
worked out by hand, with fractions or decimals, or are the course's own
reference images in samples/, never taken from the code under test.
"""

import importlib
import io
import math
import re
import sys
import unittest

import cast
import collisions
import commandline
from data import Color, Finish, Light, Point, Ray, Sphere, Vector
from engine.tests.support import (VectorAssertions, plain_sphere, read_bytes,
                                  sample)
from utility import epsilon_equal
from vector_math import (difference_point, difference_vector, dot_vector,
                         length_vector, normalize_vector, scale_vector,
                         translate_point, vector_from_to)

# The packages' test modules, loaded after this file's own tests.
PACKAGE_TESTS = ('engine.tests.test_image', 'engine.tests.test_render',
                 'engine.tests.test_exact', 'engine.tests.test_decide',
                 'engine.tests.test_explain',
                 'engine.tests.test_program', 'engine.tests.test_faults',
                 'classroom.tests.test_contract', 'classroom.tests.test_judge',
                 'classroom.tests.test_images', 'classroom.tests.test_corpus',
                 'classroom.tests.test_grade', 'classroom.tests.test_sandbox',
                 'classroom.tests.test_gradescope')


class TestUtility(unittest.TestCase):
    """epsilon_equal: within 0.00001 is equal, beyond is not."""

    def test_epsilon_equal(self):
        cases = [
            (1.0, 1.0, True),            # identical
            (1.0, 1.000009, True),       # inside the tolerance
            (1.0, 1.00002, False),       # outside it
            (-3.0, -2.999991, True),     # negative, inside the tolerance
            (math.inf, math.inf, True),  # the same infinity
            (math.nan, math.nan, False),  # nan equals nothing
        ]
        for n, m, expected in cases:
            with self.subTest(n=n, m=m):
                self.assertIs(epsilon_equal(n, m), expected)

    def test_epsilon_equal_custom_epsilon(self):
        self.assertTrue(epsilon_equal(1.0, 1.4, 0.5))
        self.assertFalse(epsilon_equal(1.0, 1.6, 0.5))


class TestData(unittest.TestCase):
    """Each class keeps its arguments in order, compares every attribute,
    refuses foreign types and has a repr that reads back."""

    def test_point(self):
        p = Point(1.0, -2.5, 3.25)
        self.assertEqual((p.x, p.y, p.z), (1.0, -2.5, 3.25))

    def test_vector(self):
        v = Vector(0.5, 0.0, -7.0)
        self.assertEqual((v.x, v.y, v.z), (0.5, 0.0, -7.0))

    def test_ray(self):
        r = Ray(Point(1.0, 2.0, 3.0), Vector(4.0, 5.0, 6.0))
        self.assertEqual((r.pt.x, r.pt.y, r.pt.z), (1.0, 2.0, 3.0))
        self.assertEqual((r.dir.x, r.dir.y, r.dir.z), (4.0, 5.0, 6.0))

    def test_sphere(self):
        s = Sphere(Point(1.0, 1.0, 0.0), 2.0, Color(0.0, 0.0, 1.0),
                   Finish(0.2, 0.4, 0.5, 0.05))
        self.assertEqual((s.center.x, s.center.y, s.center.z), (1.0, 1.0, 0.0))
        self.assertEqual(s.radius, 2.0)
        self.assertEqual((s.color.r, s.color.g, s.color.b), (0.0, 0.0, 1.0))
        self.assertEqual(s.finish.ambient, 0.2)

    def test_color(self):
        c = Color(0.25, 0.5, 0.75)
        self.assertEqual((c.r, c.g, c.b), (0.25, 0.5, 0.75))

    def test_finish(self):
        f = Finish(0.2, 0.4, 0.5, 0.05)
        self.assertEqual((f.ambient, f.diffuse, f.specular, f.roughness),
                         (0.2, 0.4, 0.5, 0.05))

    def test_light(self):
        light = Light(Point(-100.0, 100.0, -100.0), Color(1.5, 1.5, 1.5))
        self.assertEqual(light.pt.x, -100.0)
        self.assertEqual(light.color.g, 1.5)

    def test_eq_every_attribute(self):
        # Each row: a value, one equal to it within epsilon, and one that
        # differs in a single attribute.
        base_sphere = plain_sphere(1.0, 2.0, 3.0, 4.0)
        rows = [
            (Point(1.0, 2.0, 3.0), Point(1.000001, 2.0, 3.0), Point(1.0, 2.0, 3.1)),
            (Vector(1.0, 2.0, 3.0), Vector(1.0, 2.000001, 3.0), Vector(1.0, 2.0, -3.0)),
            (Ray(Point(0.0, 0.0, 0.0), Vector(1.0, 0.0, 0.0)),
             Ray(Point(0.0, 0.0, 0.000001), Vector(1.0, 0.0, 0.0)),
             Ray(Point(0.0, 0.0, 0.0), Vector(0.0, 1.0, 0.0))),
            (Color(0.1, 0.2, 0.3), Color(0.1, 0.2, 0.300001), Color(0.1, 0.25, 0.3)),
            (Finish(0.1, 0.2, 0.3, 0.4), Finish(0.1, 0.2, 0.3, 0.400001),
             Finish(0.1, 0.2, 0.3, 0.5)),
            (Light(Point(1.0, 1.0, 1.0), Color(1.0, 1.0, 1.0)),
             Light(Point(1.0, 1.0, 1.0), Color(1.0, 1.0, 1.000001)),
             Light(Point(1.0, 1.0, 1.0), Color(1.0, 0.0, 1.0))),
            (base_sphere, plain_sphere(1.0, 2.0, 3.0, 4.000001),
             plain_sphere(1.0, 2.0, 3.0, 4.0, finish=(0.2, 0.4, 0.5, 0.06))),
            (base_sphere, base_sphere,
             plain_sphere(1.0, 2.0, 3.0, 4.0, color=(1.0, 0.0, 1.0))),
            (base_sphere, base_sphere, plain_sphere(1.0, 2.0, 3.5, 4.0)),
            (base_sphere, base_sphere, plain_sphere(1.0, 2.0, 3.0, 4.5)),
        ]
        for value, same, different in rows:
            with self.subTest(value=value):
                self.assertTrue(value == same)
                self.assertFalse(value == different)
                self.assertTrue(value != different)

    def test_eq_foreign_type_is_not_implemented(self):
        self.assertIs(Point(1.0, 2.0, 3.0).__eq__(Vector(1.0, 2.0, 3.0)),
                      NotImplemented)
        self.assertFalse(Point(1.0, 2.0, 3.0) == (1.0, 2.0, 3.0))
        self.assertFalse(Color(1.0, 1.0, 1.0) == 'white')

    def test_repr_reads_back(self):
        values = [Point(1.0, 2.0, 3.0), Vector(-1.5, 0.0, 2.0),
                  Ray(Point(0.0, 0.0, -14.0), Vector(0.0, 0.0, 1.0)),
                  plain_sphere(1.0, 1.0, 0.0, 2.0), Color(0.2, 0.4, 0.6),
                  Finish(0.2, 0.4, 0.5, 0.05),
                  Light(Point(-100.0, 100.0, -100.0), Color(1.5, 1.5, 1.5))]
        self.assertEqual(repr(Vector(1.0, 2.0, 3.0)), 'Vector(1.0, 2.0, 3.0)')
        for value in values:
            with self.subTest(value=value):
                self.assertEqual(eval(repr(value)), value)

    def test_slots_refuse_new_attributes(self):
        with self.assertRaises(AttributeError):
            Point(1.0, 2.0, 3.0).w = 4.0


class TestVectorMath(unittest.TestCase, VectorAssertions):
    """The eight functions, on values worked out by hand."""

    def test_scale_vector(self):
        # <1, 2, 3> * 1.5 = <1.5, 3, 4.5> (the assignment's example)
        self.assertVectorAlmostEqual(scale_vector(Vector(1.0, 2.0, 3.0), 1.5),
                                     1.5, 3.0, 4.5)
        self.assertVectorAlmostEqual(scale_vector(Vector(1.0, -2.0, 0.5), -2.0),
                                     -2.0, 4.0, -1.0)

    def test_scale_vector_returns_new_object(self):
        v = Vector(1.0, 2.0, 3.0)
        self.assertIsNot(scale_vector(v, 1.0), v)
        self.assertEqual((v.x, v.y, v.z), (1.0, 2.0, 3.0))

    def test_dot_vector(self):
        # 1*4 + 2*-5 + 3*6 = 4 - 10 + 18 = 12
        self.assertAlmostEqual(dot_vector(Vector(1.0, 2.0, 3.0),
                                          Vector(4.0, -5.0, 6.0)), 12.0)
        self.assertAlmostEqual(dot_vector(Vector(1.0, 0.0, 0.0),
                                          Vector(0.0, 1.0, 0.0)), 0.0)

    def test_length_vector(self):
        self.assertAlmostEqual(length_vector(Vector(3.0, 4.0, 0.0)), 5.0)
        # sqrt(4 + 16 + 16) = 6
        self.assertAlmostEqual(length_vector(Vector(2.0, -4.0, 4.0)), 6.0)

    def test_length_vector_beyond_float_squares(self):
        # 3e200 and 4e200 have squares past the float range, and 3e-200,
        # 4e-200 squares below it; the length is still 5e200 and 5e-200.
        self.assertAlmostEqual(length_vector(Vector(3e200, 4e200, 0.0)) / 5e200, 1.0)
        self.assertAlmostEqual(length_vector(Vector(3e-200, 0.0, 4e-200)) / 5e-200, 1.0)
        self.assertEqual(length_vector(Vector(0.0, 0.0, 0.0)), 0.0)
        self.assertEqual(length_vector(Vector(5e-324, 0.0, 0.0)), 5e-324)

    def test_normalize_vector(self):
        # <3, 0, 4> / 5
        self.assertVectorAlmostEqual(normalize_vector(Vector(3.0, 0.0, 4.0)),
                                     0.6, 0.0, 0.8)
        # <1, 1, 1> / sqrt(3)
        k = 1 / math.sqrt(3)
        self.assertVectorAlmostEqual(normalize_vector(Vector(2.0, 2.0, 2.0)), k, k, k)

    def test_normalize_zero_and_extreme_vectors(self):
        # Each row: a vector and its direction. The zero vector and vectors
        # that are not finite have none and give the zero vector.
        rows = [
            (Vector(0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
            (Vector(5e-324, 0.0, 0.0), (1.0, 0.0, 0.0)),        # subnormal
            (Vector(0.0, -5e-324, 5e-324), (0.0, -math.sqrt(0.5), math.sqrt(0.5))),
            (Vector(3e-170, 4e-170, 0.0), (0.6, 0.8, 0.0)),     # square underflows
            (Vector(3e300, 0.0, -4e300), (0.6, 0.0, -0.8)),     # square overflows
            (Vector(math.inf, 0.0, 0.0), (0.0, 0.0, 0.0)),
            (Vector(math.nan, 1.0, 0.0), (0.0, 0.0, 0.0)),
        ]
        for vector, expected in rows:
            with self.subTest(vector=vector):
                self.assertVectorAlmostEqual(normalize_vector(vector), *expected)

    def test_difference_point(self):
        # <4, 5, 6> - <1, 7, -2> = <3, -2, 8>
        self.assertVectorAlmostEqual(difference_point(Point(4.0, 5.0, 6.0),
                                                      Point(1.0, 7.0, -2.0)),
                                     3.0, -2.0, 8.0)
        self.assertIsInstance(difference_point(Point(0, 0, 0), Point(0, 0, 0)), Vector)

    def test_difference_vector(self):
        self.assertVectorAlmostEqual(difference_vector(Vector(1.0, 1.0, 1.0),
                                                       Vector(0.5, -1.0, 3.0)),
                                     0.5, 2.0, -2.0)

    def test_translate_point(self):
        # <9, 0, 1> + <1, 2, 3> = <10, 2, 4> (the assignment's example)
        moved = translate_point(Point(9.0, 0.0, 1.0), Vector(1.0, 2.0, 3.0))
        self.assertIsInstance(moved, Point)
        self.assertVectorAlmostEqual(moved, 10.0, 2.0, 4.0)

    def test_vector_from_to(self):
        # to - from = <1, 1, 1> - <0, 2, -1> = <1, -1, 2>
        self.assertVectorAlmostEqual(vector_from_to(Point(0.0, 2.0, -1.0),
                                                    Point(1.0, 1.0, 1.0)),
                                     1.0, -1.0, 2.0)


class TestCollisions(unittest.TestCase, VectorAssertions):
    """Ray/sphere hits on easy and skewed cases and the edge cases the
    assignment names."""

    def hit(self, origin, direction, center, radius):
        ray = Ray(Point(*origin), Vector(*direction))
        return collisions.sphere_intersection_point(
            ray, plain_sphere(*center, radius))

    def test_intersection_cases(self):
        # Each row: ray origin, direction, sphere centre, radius, expected
        # point (None for no hit), with the reason.
        rows = [
            # along z into a unit sphere at the origin: enters at z = -1
            ((0, 0, -5), (0, 0, 1), (0, 0, 0), 1.0, (0, 0, -1)),
            # along x, direction not unit: still the near side, x = 3 - 2
            ((-10, 0, 0), (4, 0, 0), (3, 0, 0), 2.0, (1, 0, 0)),
            # skewed: from the origin along <1,1,1> to a sphere at (3,3,3)
            # of radius sqrt(3): 3(t-3)^2 = 3 gives t = 2, the point (2,2,2)
            ((0, 0, 0), (1, 1, 1), (3, 3, 3), math.sqrt(3), (2, 2, 2)),
            # skewed and off-centre: from (0,-3,0) along <0,3,4> (length 5)
            # to a sphere at (0,0,4) of radius 3: |(0,3t-3,4t-4)|^2 = 9
            # gives 25(t-1)^2 = 9, t = 2/5, the point (0, -1.8, 1.6)
            ((0, -3, 0), (0, 3, 4), (0, 0, 4), 3.0, (0, -1.8, 1.6)),
            # starting inside: the way out, z = +1
            ((0, 0, 0), (0, 0, 1), (0, 0, 0), 1.0, (0, 0, 1)),
            # starting on the surface going in: t = 0 counts
            ((0, 0, -1), (0, 0, 1), (0, 0, 0), 1.0, (0, 0, -1)),
            # starting on the surface going out: t = 0 is the only root >= 0
            ((0, 0, 1), (0, 0, 1), (0, 0, 0), 1.0, (0, 0, 1)),
            # the sphere is behind the ray: both roots negative
            ((0, 0, 5), (0, 0, 1), (0, 0, 0), 1.0, None),
            # glancing: touches the sphere at one point (1, 0, 0)
            ((1, 0, -5), (0, 0, 1), (0, 0, 0), 1.0, (1, 0, 0)),
            # passes just beside it
            ((1.001, 0, -5), (0, 0, 1), (0, 0, 0), 1.0, None),
            # a zero direction meets nothing
            ((0, 0, -5), (0, 0, 0), (0, 0, 0), 1.0, None),
            # a sphere of radius 0 is never hit, even straight on
            ((0, 0, -5), (0, 0, 1), (0, 0, 0), 0.0, None),
        ]
        for origin, direction, center, radius, expected in rows:
            with self.subTest(origin=origin, direction=direction):
                point = self.hit(origin, direction, center, radius)
                if expected is None:
                    self.assertIsNone(point)
                else:
                    self.assertIsInstance(point, Point)
                    self.assertVectorAlmostEqual(point, *expected)

    def test_intersection_far_away_is_accurate(self):
        # A unit sphere 1e8 away straight ahead: the textbook formula loses
        # every digit of c here and puts the hit at the centre; the hit is
        # the near pole, z = -1, to within the spacing of floats at 1e8.
        for distance in (1e7, 1e8, 1e12):
            with self.subTest(distance=distance):
                point = self.hit((0, 0, -distance), (0, 0, distance - 0.5),
                                 (0, 0, 0), 1.0)
                self.assertIsNotNone(point)
                self.assertAlmostEqual(point.z, -1.0,
                                       delta=4 * distance * sys.float_info.epsilon)

    def test_sphere_intersection_t(self):
        # The parameter itself: from (0, 0, -5) along <0, 0, 2> the unit
        # sphere is met at z = -1, t = 2; from inside at t = 0.5 (z = +1).
        sphere = plain_sphere(0.0, 0.0, 0.0, 1.0)
        t = collisions.sphere_intersection_t(
            Ray(Point(0.0, 0.0, -5.0), Vector(0.0, 0.0, 2.0)), sphere)
        self.assertAlmostEqual(t, 2.0)
        t = collisions.sphere_intersection_t(
            Ray(Point(0.0, 0.0, 0.0), Vector(0.0, 0.0, 2.0)), sphere)
        self.assertAlmostEqual(t, 0.5)
        # a double root at 0: starting on the surface, grazing it
        t = collisions.sphere_intersection_t(
            Ray(Point(1.0, 0.0, 0.0), Vector(0.0, 0.0, 1.0)), sphere)
        self.assertEqual(t, 0.0)

    def test_find_intersection_points_in_list_order(self):
        near = plain_sphere(0.0, 0.0, 0.0, 1.0)
        far = plain_sphere(0.0, 0.0, 10.0, 1.0)
        missed = plain_sphere(5.0, 5.0, 5.0, 1.0)
        ray = Ray(Point(0.0, 0.0, -5.0), Vector(0.0, 0.0, 1.0))
        found = collisions.find_intersection_points([far, missed, near], ray)
        self.assertEqual(found, [(far, Point(0.0, 0.0, 9.0)),
                                 (near, Point(0.0, 0.0, -1.0))])
        self.assertEqual(collisions.find_intersection_points([missed], ray), [])
        self.assertEqual(collisions.find_intersection_points([], ray), [])

    def test_sphere_normal_at_point(self):
        sphere = plain_sphere(1.0, 2.0, 3.0, 5.0)
        # (4, 6, 3) - (1, 2, 3) = <3, 4, 0>, over its length 5
        normal = collisions.sphere_normal_at_point(sphere, Point(4.0, 6.0, 3.0))
        self.assertVectorAlmostEqual(normal, 0.6, 0.8, 0.0)
        normal = collisions.sphere_normal_at_point(sphere, Point(1.0, 2.0, -2.0))
        self.assertVectorAlmostEqual(normal, 0.0, 0.0, -1.0)

    def test_intersection_at_any_scale(self):
        # The unit sphere at the origin from (0, 0, -5) along <0, 0, 1>: t = 4.
        # Scaled by a power of two, every number is the same but for its
        # exponent, and so is t: 4 exactly, as long as a * discriminant (the
        # fourth power of the scale) stays a normal float.
        for power in (-250, -100, -1, 0, 1, 100, 250):
            with self.subTest(power=power):
                scale = 2.0 ** power
                ray = Ray(Point(0.0, 0.0, -5.0 * scale), Vector(0.0, 0.0, scale))
                sphere = plain_sphere(0.0, 0.0, 0.0, scale)
                self.assertEqual(collisions.sphere_intersection_t(ray, sphere), 4.0)
        # A direction longer than the distances: t shrinks to match.
        ray = Ray(Point(0.0, 0.0, -5.0), Vector(0.0, 0.0, 2.0 ** 200))
        self.assertEqual(collisions.sphere_intersection_t(ray, plain_sphere(0.0, 0.0, 0.0, 1.0)),
                         4.0 * 2.0 ** -200)

    def test_nearest_root(self):
        # t**2 - 6t + 8 = (t - 2)(t - 4): a = 1, b = -3, c = 8, the
        # discriminant over 4a is b*b - a*c = 1. Both roots ahead: 2; one
        # behind (t**2 - 2t - 8 = (t + 2)(t - 4)): 4; both behind
        # ((t + 2)(t + 4)): None.
        self.assertEqual(collisions.nearest_root(1.0, -3.0, 8.0, 1.0), 2.0)
        self.assertEqual(collisions.nearest_root(1.0, -1.0, -8.0, 9.0), 4.0)
        self.assertIsNone(collisions.nearest_root(1.0, 3.0, 8.0, 1.0))
        # a double root at 0 (b = c = 0): 0, not 0/0
        self.assertEqual(collisions.nearest_root(1.0, 0.0, 0.0, 0.0), 0.0)


class TestCast(unittest.TestCase, VectorAssertions):
    """cast_ray's light model on scenes worked out by hand, and
    cast_all_rays' P3."""

    # A unit sphere at the origin seen from (0, 0, -5) straight on: the hit
    # is (0, 0, -1), N = <0, 0, -1>, p_e = (0, 0, -1.01). The light sits at
    # p_e + <0, 3, -4>, so L_dir = <0, 0.6, -0.8> and N.L_dir = 0.8. The
    # reflection L_dir - 2(0.8)N = <0, 0.6, 0.8>, V_dir = <0, 0, 1>, so the
    # specular intensity is 0.8.
    RAY = Ray(Point(0.0, 0.0, -5.0), Vector(0.0, 0.0, 1.0))
    EYE = Point(0.0, 0.0, -5.0)
    LIGHT = Light(Point(0.0, 3.0, -5.01), Color(1.0, 1.0, 1.0))
    AMBIENT = Color(1.0, 1.0, 1.0)

    def sphere(self, specular=0.5, roughness=0.5):
        return plain_sphere(0.0, 0.0, 0.0, 1.0, color=(0.8, 0.4, 0.2),
                            finish=(0.5, 0.25, specular, roughness))

    def test_nearest_intersection(self):
        a, b = plain_sphere(0.0, 0.0, 0.0, 1.0), plain_sphere(0.0, 0.0, 5.0, 1.0)
        origin = Point(0.0, 0.0, -5.0)
        # distances 4 and 9: the first; in the other order, still a
        pairs = [(a, Point(0.0, 0.0, -1.0)), (b, Point(0.0, 0.0, 4.0))]
        self.assertIs(cast.nearest_intersection(pairs, origin)[0], a)
        self.assertIs(cast.nearest_intersection(pairs[::-1], origin)[0], a)
        # equal distances: the first in the list
        tie = [(b, Point(0.0, 3.0, -1.0)), (a, Point(0.0, -3.0, -1.0))]
        self.assertIs(cast.nearest_intersection(tie, origin)[0], b)
        self.assertIsNone(cast.nearest_intersection([], origin))

    def test_in_shadow(self):
        # From (0, 0, -1.01) toward the light 5 away along <0, 0.6, -0.8>:
        # a sphere at t = 2.5 blocks, one at t = 7.5 (past the light) or
        # beside the path does not.
        p_e, l_dir = Point(0.0, 0.0, -1.01), Vector(0.0, 0.6, -0.8)
        light = Point(0.0, 3.0, -5.01)
        rows = [([plain_sphere(0.0, 1.5, -3.01, 0.5)], True),
                ([plain_sphere(0.0, 4.5, -7.01, 0.5)], False),
                ([plain_sphere(3.0, 1.5, -3.01, 0.5)], False),
                ([], False)]
        for spheres, expected in rows:
            with self.subTest(spheres=spheres):
                self.assertIs(cast.in_shadow(p_e, l_dir, light, spheres), expected)

    def test_in_shadow_tests_other_spheres_only(self):
        # p_e at the centre of its own sphere would meet it on the way out;
        # the sphere p_e lies on is never tested.
        own = plain_sphere(0.0, 0.0, 0.0, 1.0)
        p_e, l_dir, light = Point(0.0, 0.0, 0.0), Vector(0.0, 1.0, 0.0), Point(0.0, 5.0, 0.0)
        self.assertTrue(cast.in_shadow(p_e, l_dir, light, [own]))
        self.assertFalse(cast.in_shadow(p_e, l_dir, light, [own], own))

    def test_a_light_on_a_surface_is_no_shadow_at_the_tie(self):
        # The light on top of a sphere of radius 2 at the origin, (0, 2, 0),
        # and p_e straight above it: the way meets the sphere only at the
        # light itself, as far away as the light: not closer, no shadow,
        # however the float distances round. From straight below, the way
        # crosses the sphere first: a shadow.
        sphere, light = plain_sphere(0.0, 0.0, 0.0, 2.0), Point(0.0, 2.0, 0.0)
        for height in (8.99, 3.0, 2.0000001, 1e6):
            with self.subTest(height=height):
                self.assertFalse(cast.in_shadow(Point(0.0, height, 0.0), Vector(0.0, -1.0, 0.0),
                                                light, [sphere]))
        self.assertTrue(cast.in_shadow(Point(0.0, -8.99, 0.0), Vector(0.0, 1.0, 0.0),
                                       light, [sphere]))

    def test_specular_highlight(self):
        # The scene of the class comment: intensity 0.8; roughness 0.5
        # gives 0.8 ** 2 = 0.64, roughness 0.25 gives 0.8 ** 4 = 0.4096.
        normal, l_dir = Vector(0.0, 0.0, -1.0), Vector(0.0, 0.6, -0.8)
        p_e = Point(0.0, 0.0, -1.01)
        for roughness, expected in ((0.5, 0.64), (0.25, 0.4096), (0.0, 0.0)):
            with self.subTest(roughness=roughness):
                self.assertAlmostEqual(cast.specular_highlight(
                    l_dir, 0.8, normal, self.EYE, p_e, roughness), expected)
        # seen from behind the surface: intensity -0.8, no highlight
        self.assertEqual(cast.specular_highlight(l_dir, 0.8, normal, Point(0.0, 0.0, 5.0),
                                                 p_e, 0.5), 0)

    def test_miss_is_white(self):
        ray = Ray(Point(0.0, 0.0, -5.0), Vector(0.0, 1.0, 0.0))
        self.assertColorAlmostEqual(
            cast.cast_ray(ray, [self.sphere()], self.AMBIENT, self.LIGHT, self.EYE),
            1.0, 1.0, 1.0)
        self.assertColorAlmostEqual(
            cast.cast_ray(ray, [], self.AMBIENT, self.LIGHT, self.EYE),
            1.0, 1.0, 1.0)

    def test_ambient_diffuse_and_specular(self):
        # ambient: colour * 0.5 * 1 = (0.4, 0.2, 0.1)
        # diffuse: 0.8 * 1 * colour * 0.25 = (0.16, 0.08, 0.04)
        # specular: 1 * 0.5 * 0.8 ** (1 / 0.5) = 0.5 * 0.64 = 0.32
        seen = cast.cast_ray(self.RAY, [self.sphere()], self.AMBIENT, self.LIGHT,
                             self.EYE)
        self.assertColorAlmostEqual(seen, 0.4 + 0.16 + 0.32, 0.2 + 0.08 + 0.32,
                                    0.1 + 0.04 + 0.32)

    def test_ambient_uses_ambient_color(self):
        # ambient light (0.5, 1, 2): colour * 0.5 * it = (0.2, 0.2, 0.2)
        seen = cast.cast_ray(self.RAY, [self.sphere()], Color(0.5, 1.0, 2.0),
                             self.LIGHT, self.EYE)
        self.assertColorAlmostEqual(seen, 0.2 + 0.16 + 0.32, 0.2 + 0.08 + 0.32,
                                    0.2 + 0.04 + 0.32)

    def test_shadowed_point_has_only_ambient(self):
        # A small sphere at p_e + 2.5 L_dir = (0, 1.5, -3.01) blocks the light.
        blocker = plain_sphere(0.0, 1.5, -3.01, 0.5)
        seen = cast.cast_ray(self.RAY, [self.sphere(), blocker], self.AMBIENT,
                             self.LIGHT, self.EYE)
        self.assertColorAlmostEqual(seen, 0.4, 0.2, 0.1)

    def test_sphere_beyond_the_light_casts_no_shadow(self):
        # The same sphere on the same line but past the light (t = 7.5 > 5).
        beyond = plain_sphere(0.0, 4.5, -7.01, 0.5)
        seen = cast.cast_ray(self.RAY, [self.sphere(), beyond], self.AMBIENT,
                             self.LIGHT, self.EYE)
        self.assertColorAlmostEqual(seen, 0.88, 0.6, 0.46)

    def test_light_behind_the_surface_adds_nothing(self):
        light = Light(Point(0.0, 0.0, 10.0), Color(1.0, 1.0, 1.0))
        seen = cast.cast_ray(self.RAY, [self.sphere()], self.AMBIENT, light,
                             self.EYE)
        self.assertColorAlmostEqual(seen, 0.4, 0.2, 0.1)

    def test_specular_absent_when_reflection_points_away(self):
        # With the eye at (0, 0, 5), V_dir = <0, 0, -1>: intensity -0.8.
        seen = cast.cast_ray(self.RAY, [self.sphere()], self.AMBIENT, self.LIGHT,
                             Point(0.0, 0.0, 5.0))
        self.assertColorAlmostEqual(seen, 0.56, 0.28, 0.14)

    def test_specular_absent_for_zero_specular_or_roughness(self):
        # specular 0, roughness 0 (a highlight of no area), roughness < 0
        for specular, roughness in ((0.0, 0.5), (0.5, 0.0), (0.5, -1.0)):
            with self.subTest(specular=specular, roughness=roughness):
                seen = cast.cast_ray(self.RAY, [self.sphere(specular, roughness)],
                                     self.AMBIENT, self.LIGHT, self.EYE)
                self.assertColorAlmostEqual(seen, 0.56, 0.28, 0.14)

    def test_tiny_roughness_does_not_overflow(self):
        # 1/1e-320 overflows to inf: 0.8 ** inf = 0, no highlight, no error.
        seen = cast.cast_ray(self.RAY, [self.sphere(0.5, 1e-320)], self.AMBIENT,
                             self.LIGHT, self.EYE)
        self.assertColorAlmostEqual(seen, 0.56, 0.28, 0.14)

    def test_nearest_sphere_whatever_the_order(self):
        near = plain_sphere(0.0, 0.0, 0.0, 1.0, color=(1.0, 0.0, 0.0),
                            finish=(1.0, 0.0, 0.0, 0.5))
        far = plain_sphere(0.0, 0.0, 4.0, 2.0, color=(0.0, 0.0, 1.0),
                           finish=(1.0, 0.0, 0.0, 0.5))
        for spheres in ([near, far], [far, near]):
            with self.subTest(order=spheres):
                self.assertColorAlmostEqual(
                    cast.cast_ray(self.RAY, spheres, self.AMBIENT, self.LIGHT,
                                  self.EYE), 1.0, 0.0, 0.0)

    def test_tie_goes_to_the_first_sphere(self):
        red = plain_sphere(0.0, 0.0, 0.0, 1.0, color=(1.0, 0.0, 0.0),
                           finish=(1.0, 0.0, 0.0, 0.5))
        blue = plain_sphere(0.0, 0.0, 0.0, 1.0, color=(0.0, 0.0, 1.0),
                            finish=(1.0, 0.0, 0.0, 0.5))
        seen = cast.cast_ray(self.RAY, [blue, red], self.AMBIENT, self.LIGHT,
                             self.EYE)
        self.assertColorAlmostEqual(seen, 0.0, 0.0, 1.0)

    def test_pixel_point_from_the_index(self):
        # The assignment's example, in its order: <-4, 2> <-2, 2> <0, 2>
        # <2, 2> <-4, 0> <-2, 0> <0, 0> <2, 0>.
        points = [cast.pixel_point(-4, 4, -2, 2, 4, 2, column, row)
                  for row in range(2) for column in range(4)]
        self.assertEqual(points, [(-4.0, 2.0), (-2.0, 2.0), (0.0, 2.0), (2.0, 2.0),
                                  (-4.0, 0.0), (-2.0, 0.0), (0.0, 0.0), (2.0, 0.0)])
        # min_x + i*dx, never a running sum: with dx = 0.1, 8 * 0.1 is 0.8
        # while adding 0.1 eight times gives 0.7999999999999999.
        self.assertEqual(cast.pixel_point(0.0, 1.0, 0.0, 1.0, 10, 1, 8, 0)[0], 0.8)

    def test_cast_all_rays_writes_p3(self):
        out = io.StringIO()
        sphere = plain_sphere(0.0, 0.0, 0.0, 1.0, color=(1.0, 0.0, 0.0),
                              finish=(1.0, 0.0, 0.0, 0.5))
        # 2 x 1 pixels at x = -4 (misses) and x = 0 (hits straight on)
        cast.cast_all_rays(-4.0, 4.0, -1.0, 0.0, 2, 1, Point(0.0, 0.0, -14.0),
                           [sphere], Color(1.0, 1.0, 1.0), self.LIGHT, out)
        self.assertEqual(out.getvalue(),
                         'P3\n2 1\n255\n255\n255\n255\n255\n0\n0\n')

    def test_cast_all_rays_gives_the_course_image(self):
        # Part 5's scene in the small view: the course's part5_small.ppm.
        spheres = [plain_sphere(1.0, 1.0, 0.0, 2.0, color=(0.0, 0.0, 1.0),
                                finish=(0.2, 0.4, 0.5, 0.05)),
                   plain_sphere(0.5, 1.5, -3.0, 0.5, color=(1.0, 0.0, 0.0),
                                finish=(0.4, 0.4, 0.5, 0.05))]
        out = io.StringIO()
        cast.cast_all_rays(0.05859357, 0.44921857, 2.03125, 2.421875, 20, 20,
                           Point(0.0, 0.0, -14.0), spheres, Color(1.0, 1.0, 1.0),
                           Light(Point(-100.0, 100.0, -100.0), Color(1.5, 1.5, 1.5)),
                           out)
        self.assertEqual(out.getvalue().encode(),
                         read_bytes(sample('casting_test', 'part5_small.ppm')))


class TestCommandline(unittest.TestCase):
    """Each rule of Part E's flags."""

    def parse(self, text):
        return commandline.parse_arguments(text.split())

    def test_defaults(self):
        settings = self.parse('scene.in')
        self.assertEqual(settings.filename, 'scene.in')
        self.assertEqual(settings.eye, (0.0, 0.0, -14.0))
        self.assertEqual(settings.view, (-10.0, 10.0, -7.5, 7.5, 512, 384))
        self.assertEqual(settings.light, (-100.0, 100.0, -100.0, 1.5, 1.5, 1.5))
        self.assertEqual(settings.ambient, (1.0, 1.0, 1.0))
        self.assertEqual(settings.warnings, [])

    def test_flags_in_any_order(self):
        settings = self.parse('s.in -ambient 0.2 1 0.2 -eye 1 2 3 '
                              '-light 1 2 3 0.5 0.6 0.7 -view -1 1 -2 2 30 20')
        self.assertEqual(settings.eye, (1.0, 2.0, 3.0))
        self.assertEqual(settings.view, (-1.0, 1.0, -2.0, 2.0, 30, 20))
        self.assertEqual(settings.light, (1.0, 2.0, 3.0, 0.5, 0.6, 0.7))
        self.assertEqual(settings.ambient, (0.2, 1.0, 0.2))

    def test_repeated_flag_last_wins(self):
        self.assertEqual(self.parse('s.in -eye 1 2 3 -eye 4 5 6').eye,
                         (4.0, 5.0, 6.0))

    def test_flag_name_ends_the_values_before_it(self):
        settings = self.parse('s.in -eye 1 -view -5 5 -5 5 10 10')
        self.assertEqual(settings.eye, (1.0, 0.0, -14.0))
        self.assertEqual(settings.view, (-5.0, 5.0, -5.0, 5.0, 10, 10))

    def test_bad_value_takes_its_default(self):
        # Each row: the words after -eye and the eye they give.
        rows = [('1 bob', (1.0, 0.0, -14.0)), ('nan 2 3', (0.0, 2.0, 3.0)),
                ('1 inf 3', (1.0, 0.0, 3.0)), ('1e400 2 3', (0.0, 2.0, 3.0)),
                ('1 2 0x10', (1.0, 2.0, -14.0)), ('1_0 2 3', (0.0, 2.0, 3.0)),
                ('-1.5e1 .5 -.25', (-15.0, 0.5, -0.25)), ('', (0.0, 0.0, -14.0))]
        for words, expected in rows:
            with self.subTest(words=words):
                settings = self.parse('s.in -eye ' + words)
                self.assertEqual(settings.eye, expected)

    def test_bad_value_is_warned_about(self):
        warnings = self.parse('s.in -eye 1 bob 3').warnings
        self.assertEqual(warnings, ["-eye: 'bob' is not a usable value, using 0.0"])

    def test_every_warning_says_what_is_used(self):
        # Each row: a command line and its warnings, word for word.
        rows = [
            ('s.in -j 0', ["-j: '0' is not a usable value, using one process per core"]),
            ('s.in -j abc', ["-j: 'abc' is not a usable value, using one process per core"]),
            ('s.in -eye 1', ['-eye: 2 of its 3 values are missing, using 0.0 -14.0']),
            ('s.in -view 1 2 -q', ['-view: 4 of its 6 values are missing, '
                                   'using -7.5 7.5 512 384']),
            ('s.in -o', ['-o: its value is missing, using image.ppm']),
            ('--compare a b -o', ['-o: its value is missing, using none '
                                  '(no difference picture)']),
            ('--compare a b -eye 1 2 3 -q', ['ignoring -eye and its values: --compare '
                                             'takes only -o',
                                             'ignoring -q: --compare takes only -o']),
            ('s.in -fish', ["ignoring unknown argument '-fish'"]),
        ]
        for line, expected in rows:
            with self.subTest(line=line):
                self.assertEqual(self.parse(line).warnings, expected)

    def test_compare_mode_writes_no_picture_unless_asked(self):
        self.assertIsNone(self.parse('--compare a b').output)
        self.assertIsNone(self.parse('--compare a b -o').output)
        self.assertEqual(self.parse('--compare a b -o d.png').output, 'd.png')

    def test_compare_comes_first(self):
        # A scene file and --compare after it would have rendered the scene.
        with self.assertRaises(commandline.UsageError) as raised:
            self.parse('scene.in --compare a.ppm b.ppm')
        self.assertEqual(str(raised.exception),
                         '--compare comes first: python ray_caster.py --compare '
                         '<a.ppm> <b.ppm> [-o difference.png]')

    def test_shown_escapes_what_would_not_print(self):
        # Each row: a name (from argv, bytes that are not UTF-8 decoded as
        # surrogates) and how messages show it.
        rows = [('image.ppm', 'image.ppm'), ('caf\u00e9.ppm', 'caf\u00e9.ppm'),
                ('\udcff.in', '\\xff.in'), ('a\nb', 'a\\nb'),
                ('\x1b[2J', '\\x1b[2J'), ('a\x00b', 'a\\x00b')]
        for name, expected in rows:
            with self.subTest(name=name):
                self.assertEqual(commandline.shown(name), expected)

    def test_width_and_height_must_be_positive_whole_numbers(self):
        # Each row: the width and height words and the sizes they give.
        rows = [('640 480', (640, 480)), ('512.0 1e2', (512, 100)),
                ('0 480', (512, 480)), ('-640 480', (512, 480)),
                ('64.5 48', (512, 48)), ('64 bob', (64, 384)),
                ('64', (64, 384))]
        for words, expected in rows:
            with self.subTest(words=words):
                view = self.parse('s.in -view -1 1 -1 1 ' + words).view
                self.assertEqual(view[4:], expected)
                self.assertIsInstance(view[4], int)

    def test_jobs(self):
        # Each row: the words after -j and the number of processes (None:
        # one per core).
        rows = [('2', 2), ('1', 1), ('0', None), ('-3', None), ('two', None),
                ('', None)]
        for words, expected in rows:
            with self.subTest(words=words):
                self.assertEqual(self.parse('s.in -j ' + words).jobs, expected)
        self.assertIsNone(self.parse('s.in').jobs)

    def test_unknown_word_is_ignored_with_a_warning(self):
        settings = self.parse('s.in -fish 3 -eye 1 2 3')
        self.assertEqual(settings.eye, (1.0, 2.0, 3.0))
        self.assertEqual(len(settings.warnings), 2)
        self.assertIn("'-fish'", settings.warnings[0])

    def test_no_file_is_a_usage_error(self):
        for argv in ([], ['-eye', '1', '2', '3']):
            with self.subTest(argv=argv):
                with self.assertRaises(commandline.UsageError) as raised:
                    commandline.parse_arguments(argv)
                self.assertEqual(str(raised.exception), commandline.USAGE)

    def test_parse_number(self):
        rows = [('1', 1.0), ('-2.5', -2.5), ('+.5', 0.5), ('1e3', 1000.0),
                ('5.', 5.0), ('1e400', None), ('nan', None), ('inf', None),
                ('-infinity', None), ('1,5', None), ('', None), ('٣', None),
                ('1 2', None), ('--1', None), ('e5', None), ('.', None)]
        for text, expected in rows:
            with self.subTest(text=text):
                self.assertEqual(commandline.parse_number(text), expected)

    def test_number_characters_give_exactly_the_plain_numbers(self):
        # Every string of up to four characters over the number alphabet
        # (and digits 0 and 1 standing for all): float() takes it exactly
        # when it is a plain decimal number by this pattern, written from
        # the syntax (sign, digits with an optional point, exponent), so
        # that the characters alone can tell a line of numbers.
        plain = re.compile(r'[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?')
        alphabet = '01eE+-.'
        words = ['']
        checked = 0
        for _ in range(4):
            words = [word + letter for word in words for letter in alphabet]
            for word in words:
                checked += 1
                with self.subTest(word=word):
                    self.assertIsNotNone(commandline.NUMBER.fullmatch(word))
                    self.assertEqual(commandline.parse_number(word) is not None,
                                     plain.fullmatch(word) is not None)
        self.assertEqual(checked, 7 + 7 ** 2 + 7 ** 3 + 7 ** 4)
        self.assertIsNotNone(commandline.NUMBERS_LINE.fullmatch('1 -2.5\t.5 1e3\r\n'))
        self.assertIsNone(commandline.NUMBERS_LINE.fullmatch('1 2 nan'))


# ---------------------------------------------------------------- all

def load_tests(loader, tests, pattern):
    """Add the packages' tests to this module's, unless only the unit
    tests were asked for (python tests.py --unit)."""
    if not UNIT_ONLY:
        for name in PACKAGE_TESTS:
            tests.addTests(loader.loadTestsFromModule(importlib.import_module(name)))
    return tests


UNIT_ONLY = False


def with_package_names(argv):
    """Make each TestCase of the packages that argv names (python tests.py
    TestExact, or TestExact.test_one) one of this module's names too, so
    that unittest finds it here; return argv."""
    wanted = {word.split('.')[0] for index, word in enumerate(argv)
              if index and not word.startswith('-')
              and argv[index - 1] not in ('-k', '--durations')}
    for name in PACKAGE_TESTS:
        if not wanted - set(globals()):
            break
        module = importlib.import_module(name)
        for found in wanted & set(vars(module)):
            globals().setdefault(found, getattr(module, found))
    return argv


if __name__ == '__main__':
    if '--unit' in sys.argv[1:]:
        sys.argv.remove('--unit')
        UNIT_ONLY = True
    unittest.main(argv=with_package_names(sys.argv))
