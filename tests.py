"""Tests for the ray caster: one TestCase per module, then the system tests.

    python tests.py

Expected values are worked out by hand (the comments show the arithmetic),
with fractions, or are the course's own reference images in samples/.
"""

import contextlib
import decimal
import errno
import gc
import io
import math
import os
import random
import signal
import subprocess
import sys
import struct
import tempfile
import time
import unittest
import zlib
from fractions import Fraction

import cast
import collisions
import commandline
import image
import ray_caster
import utility
from data import Color, Finish, Light, Point, Ray, Sphere, Vector
from utility import epsilon_equal
from vector_math import (difference_point, difference_vector, dot_vector,
                         length_vector, normalize_vector, scale_vector,
                         translate_point, vector_from_to)

HERE = os.path.dirname(os.path.abspath(__file__))
SAMPLES = os.path.join(HERE, 'samples')
SMALL_VIEW = ['-view', '0.05859357', '0.44921857', '2.03125', '2.421875',
              '20', '20']


def sample(*parts):
    """Return the path of a file in samples/."""
    return os.path.join(SAMPLES, *parts)


def read_bytes(path):
    """Return the contents of a file as bytes."""
    with open(path, 'rb') as stream:
        return stream.read()


class VectorAssertions:
    """assertVectorAlmostEqual and friends for the data classes."""

    def assertVectorAlmostEqual(self, actual, x, y, z, places=7):
        self.assertAlmostEqual(actual.x, x, places=places)
        self.assertAlmostEqual(actual.y, y, places=places)
        self.assertAlmostEqual(actual.z, z, places=places)

    def assertColorAlmostEqual(self, actual, r, g, b, places=7):
        self.assertIsInstance(actual, Color)
        self.assertAlmostEqual(actual.r, r, places=places)
        self.assertAlmostEqual(actual.g, g, places=places)
        self.assertAlmostEqual(actual.b, b, places=places)


def plain_sphere(x, y, z, radius, color=(1.0, 1.0, 1.0),
                 finish=(0.2, 0.4, 0.5, 0.05)):
    """Return a Sphere from plain numbers."""
    return Sphere(Point(x, y, z), radius, Color(*color), Finish(*finish))


def random_unit(rng):
    """Return a random unit Vector, every direction alike."""
    return normalize_vector(Vector(rng.gauss(0, 1), rng.gauss(0, 1), rng.gauss(0, 1)))


# ---------------------------------------------------------------- utility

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

    def test_product(self):
        # Each row: factors and their product.
        rows = [((2.0, 3.0, 4.0), 24.0),
                ((0.1, 3.0), 0.30000000000000004),   # as plain * rounds
                ((1e308, 10.0), math.inf),           # overflow stays inf
                ((1e308, 1e308, 0.0), 0.0),          # inf * 0: exactly 0
                ((0.0, 1e308, 1e308), 0.0),
                ((-1e308, 1e308, 0.0), 0.0)]
        for factors, expected in rows:
            with self.subTest(factors=factors):
                self.assertEqual(utility.product(*factors), expected)
        self.assertTrue(math.isnan(utility.product(math.nan, 0.0)))

    def test_square_root_keeps_the_kind(self):
        self.assertEqual(utility.square_root(2.25), 1.5)
        with decimal.localcontext() as context:
            context.prec = 50
            root = utility.square_root(decimal.Decimal(2))
        self.assertIsInstance(root, decimal.Decimal)
        self.assertEqual(str(root), '1.4142135623730950488016887242096980785696718753769')

    def test_like(self):
        self.assertEqual(utility.like(0.01, 3.0), 0.01)
        self.assertEqual(utility.like(0.01, decimal.Decimal(3)), decimal.Decimal('0.01'))

    def test_collector_paused_leaves_the_collector_as_it_was(self):
        # Off inside; afterwards on or off as before, also after an error.
        was_enabled = gc.isenabled()
        try:
            for before in (True, False):
                (gc.enable if before else gc.disable)()
                with utility.collector_paused():
                    self.assertFalse(gc.isenabled())
                self.assertIs(gc.isenabled(), before)
                with self.assertRaises(KeyError):
                    with utility.collector_paused():
                        raise KeyError('inside')
                self.assertIs(gc.isenabled(), before)
        finally:
            (gc.enable if was_enabled else gc.disable)()


# ---------------------------------------------------------------- data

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


# ---------------------------------------------------------------- vector_math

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


# ---------------------------------------------------------------- collisions

class TestCollisions(unittest.TestCase, VectorAssertions):
    """Ray/sphere hits on easy and skewed cases, the edge cases the
    assignment names, and the culling structures."""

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

    def test_intersection_in_decimals_is_exact(self):
        # The same functions on decimal.Decimal: from (1, 2, -5) along
        # <0, 0, 1/4> to a sphere at (1, 2, 3) of radius 0.5, the point
        # (1, 2, 2.5), exactly.
        number = decimal.Decimal
        ray = Ray(Point(number(1), number(2), number(-5)),
                  Vector(number(0), number(0), number('0.25')))
        sphere = Sphere(Point(number(1), number(2), number(3)), number('0.5'),
                        Color(1, 1, 1), Finish(0, 0, 0, 1))
        point = collisions.sphere_intersection_point(ray, sphere)
        self.assertEqual((point.x, point.y, point.z), (1, 2, number('2.5')))
        self.assertIsInstance(point.z, number)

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

    def test_slope_range(self):
        # A circle of radius 1 at distance 2 straight ahead: the tangents
        # are at 30 degrees, slopes +-tan(30) = +-1/sqrt(3).
        low, high = collisions.slope_range(0.0, 2.0, 1.0)
        self.assertAlmostEqual(low, -1 / math.sqrt(3))
        self.assertAlmostEqual(high, 1 / math.sqrt(3))
        # Wholly behind: no ray with V > 0 meets it.
        self.assertIsNone(collisions.slope_range(0.0, -2.0, 1.0))
        # Beside the origin, crossing V = 0: unbounded on one side.
        low, high = collisions.slope_range(2.0, 0.0, 1.0)
        self.assertEqual(high, math.inf)
        self.assertAlmostEqual(low, math.tan(math.pi / 2 - math.pi / 6))
        # The origin inside: every slope.
        self.assertEqual(collisions.slope_range(0.1, 0.1, 1.0),
                         (-math.inf, math.inf))

    def test_light_cone(self):
        # From a light at the origin, a sphere at (0, 0, 10) of radius 5
        # spans asin(5/10) = 30 degrees: limit -cos(30 degrees) (widened by
        # 1e-9), reach (10 - 5) * 1e4 - 10 = 49990.
        mx, my, mz, limit, reach = collisions.light_cone((0.0, 0.0, 0.0),
                                                         (0.0, 0.0, 10.0), 5.0)
        self.assertEqual((mx, my, mz), (0.0, 0.0, 1.0))
        self.assertAlmostEqual(limit, -math.sqrt(3) / 2)
        self.assertGreater(limit, -math.sqrt(3) / 2)  # widened: fewer rays left out
        self.assertAlmostEqual(reach, 49990.0, places=3)
        # the light inside the sphere, or a cone too narrow: every ray
        for center, radius in (((0.0, 0.0, 10.0), 20.0), ((0.0, 0.0, 10.0), 1e-6)):
            with self.subTest(radius=radius):
                self.assertEqual(collisions.light_cone((0.0, 0.0, 0.0), center,
                                                       radius)[3], math.inf)

    def test_culling_never_drops_a_sphere_that_is_hit(self):
        # Random spheres and rays: every sphere the intersection test hits
        # is among the candidates the screen bins and the light buffer give.
        rng = random.Random(101)
        for trial in range(6):
            spheres = [plain_sphere(rng.uniform(-6, 6), rng.uniform(-5, 5),
                                    rng.uniform(-4, 12), rng.uniform(0.05, 2.5))
                       for _ in range(25)]
            bounds = [(s.center.x, s.center.y, s.center.z, s.radius) for s in spheres]
            eye = (rng.uniform(-3, 3), rng.uniform(-3, 3),
                   rng.choice([-14.0, -6.0, 14.0]))
            xs, ys = cast.pixel_points(-10.0, 10.0, -7.5, 7.5, 40, 30)
            bins = collisions.ScreenBins(eye, xs, ys, bounds)
            for j, pixels in enumerate(bins.rows(0, len(ys))):
                for i, candidates in enumerate(pixels):
                    ray = Ray(Point(*eye), Vector(xs[i] - eye[0], ys[j] - eye[1],
                                                  0.0 - eye[2]))
                    for index, sphere in enumerate(spheres):
                        if collisions.sphere_intersection_point(ray, sphere):
                            self.assertIn(index, candidates or ())
            light = (rng.uniform(-100, 100), rng.uniform(-100, 100),
                     rng.uniform(-100, 100))
            buffer = collisions.LightBuffer(light, bounds)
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


# ---------------------------------------------------------------- cast

class TestCast(unittest.TestCase, VectorAssertions):
    """cast_ray's light model on scenes worked out by hand, the conversion
    to bytes, and the fast path against the teaching path."""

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

    def test_omissions_move_no_pixel(self):
        # Each scene exercises one thing the plan leaves out: a sphere no
        # primary ray reaches (behind the eye), specular 0 (no highlight
        # computed), roughness 0, radius 0, few spheres (no light buffer),
        # many (light buffer), the shadow early out and the own sphere's
        # clearance (every lit point; test_own_clearance_holds_where_it_is_claimed
        # tries the clearance near its bounds).
        scenes = {
            'behind the eye': ['0 0 -30 3 1 0 0 0.2 0.4 0.5 0.05', '0 0 5 3 0 1 0 0.2 0.4 0.5 0.05'],
            'specular 0': ['0 0 0 3 1 1 1 0.2 0.4 0 0.05'],
            'roughness 0': ['0 0 0 3 1 1 1 0.2 0.4 0.5 0'],
            'radius 0': ['0 0 0 0 1 1 1 0.2 0.4 0.5 0.05', '0 1 0 2 1 1 1 0.2 0.4 0.5 0.05'],
            'many spheres': ['%d %d %d 0.8 0.5 0.5 1 0.2 0.4 0.5 0.05' % (x, y, z)
                             for x in (-4, 0, 4) for y in (-3, 0, 3) for z in (0, 6)],
        }
        for name, lines in scenes.items():
            with self.subTest(scene=name):
                spheres = [ray_caster.sphere_from_line(line) for line in lines]
                self.assertEqual(self.render(spheres, view=(-10.0, 10.0, -7.5, 7.5, 64, 48)),
                                 self.render(spheres, view=(-10.0, 10.0, -7.5, 7.5, 64, 48),
                                             teaching=True))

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

    def test_pixel_points_from_the_index(self):
        # The assignment's example: x -4 -2 0 2, y 2 0.
        xs, ys = cast.pixel_points(-4, 4, -2, 2, 4, 2)
        self.assertEqual(xs, [-4.0, -2.0, 0.0, 2.0])
        self.assertEqual(ys, [2.0, 0.0])
        # min_x + i*dx, never a running sum: with dx = 0.1, 8 * 0.1 is 0.8
        # while adding 0.1 eight times gives 0.7999999999999999.
        xs, _ = cast.pixel_points(0.0, 1.0, 0.0, 1.0, 10, 1)
        self.assertEqual(xs[8], 0.8)

    def test_cast_all_rays_writes_p3(self):
        out = io.StringIO()
        sphere = plain_sphere(0.0, 0.0, 0.0, 1.0, color=(1.0, 0.0, 0.0),
                              finish=(1.0, 0.0, 0.0, 0.5))
        # 2 x 1 pixels at x = -4 (misses) and x = 0 (hits straight on)
        cast.cast_all_rays(-4.0, 4.0, -1.0, 0.0, 2, 1, Point(0.0, 0.0, -14.0),
                           [sphere], Color(1.0, 1.0, 1.0), self.LIGHT, out)
        self.assertEqual(out.getvalue(),
                         'P3\n2 1\n255\n255\n255\n255\n255\n0\n0\n')

    def render(self, spheres, view=(-10.0, 10.0, -7.5, 7.5, 48, 36),
               eye=Point(0.0, 0.0, -14.0), light=None, **options):
        light = light or Light(Point(-100.0, 100.0, -100.0), Color(1.5, 1.5, 1.5))
        out = io.StringIO()
        cast.cast_all_rays(*view, eye, spheres, Color(1.0, 1.0, 1.0), light,
                           out, **options)
        return out.getvalue()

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
        for trial in range(5):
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
        for _ in range(40):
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

    def test_own_clearance_holds_where_it_is_claimed(self):
        # Wherever own_clearance lets the fast path skip a point's own
        # sphere, the teaching functions find the shadow ray heading out:
        # b = f . L_dir > 1e-300 and c = f . f - r**2 > 1e-150, and no hit.
        # Spheres of radius 1e-4 to 1e9 anywhere within 1e9, hit from eyes
        # up to 1e16 away (hit points off the surface by up to about 1),
        # lights nearly at the horizon (L_dir . N a few times least_slope)
        # or anywhere above it. A least_square that let rho fall to
        # radius - 2 s, or a least_slope of 0, fails here.
        rng = random.Random(17)
        claimed = near_horizon = 0
        for _ in range(3000):
            center = Point(*(rng.choice((-1, 1)) * 10 ** rng.uniform(-3, 9)
                             for _ in range(3)))
            sphere = plain_sphere(center.x, center.y, center.z,
                                  10 ** rng.uniform(-4, 9))
            least_square, least_slope = cast.own_clearance(sphere)
            radius = sphere.radius
            away = random_unit(rng)
            distance = (radius * (1 + 10 ** rng.uniform(-6, 4)) if rng.random() < 0.5
                        else radius + 10 ** rng.uniform(9, 16))
            eye = translate_point(center, scale_vector(away, distance))
            aim = translate_point(center, scale_vector(
                random_unit(rng), radius * rng.uniform(0.0, 0.999)))
            hit = collisions.sphere_intersection_point(
                Ray(eye, vector_from_to(eye, aim)), sphere)
            if hit is None:
                continue
            to_hit = difference_point(hit, center)
            normal = collisions.sphere_normal_at_point(sphere, hit)
            p_e = translate_point(hit, scale_vector(normal, cast.SURFACE_OFFSET))
            slope = (least_slope * 10 ** rng.uniform(0, 3) if rng.random() < 0.5
                     else rng.random())
            other = random_unit(rng)  # less its part along the normal
            sideways = normalize_vector(difference_vector(
                other, scale_vector(normal, dot_vector(other, normal))))
            along, across = slope, math.sqrt(max(0.0, 1 - slope * slope))
            toward = Vector(normal.x * along + sideways.x * across,
                            normal.y * along + sideways.y * across,
                            normal.z * along + sideways.z * across)
            light = translate_point(p_e, scale_vector(toward, 10 ** rng.uniform(-2, 6)))
            l_dir = normalize_vector(vector_from_to(p_e, light))
            l_dot_n = dot_vector(normal, l_dir)
            if not (l_dot_n >= least_slope
                    and least_square <= dot_vector(to_hit, to_hit) < math.inf):
                continue
            claimed += 1
            near_horizon += l_dot_n < 1e-6
            f = difference_point(p_e, center)
            with self.subTest(sphere=sphere, eye=eye, light=light):
                self.assertGreater(dot_vector(f, l_dir), 1e-300)
                self.assertGreater(dot_vector(f, f) - radius * radius, 1e-150)
                self.assertIsNone(collisions.sphere_intersection_t(Ray(p_e, l_dir), sphere))
        self.assertGreater(claimed, 1000)
        self.assertGreater(near_horizon, 200)
        # Beyond 1e9 nothing is claimed.
        self.assertEqual(cast.own_clearance(plain_sphere(2e9, 0.0, 0.0, 1.0)),
                         (math.inf, math.inf))
        self.assertEqual(cast.own_clearance(plain_sphere(0.0, 0.0, 0.0, 2e9)),
                         (math.inf, math.inf))

    def test_culling_moves_no_pixel(self):
        # The plan with its bins and light buffer against the same plan
        # trying every sphere for every ray, on the bunny at low resolution.
        spheres = ray_caster.load_scene(sample('bunny_small.in'), self.fail)
        args = (-10.0, 10.0, -7.5, 7.5, 128, 96, Point(0.0, 0.0, -14.0),
                spheres, Color(1.0, 1.0, 1.0),
                Light(Point(-100.0, 100.0, -100.0), Color(1.5, 1.5, 1.5)))
        culled = cast.ScenePlan(*args)
        brute = cast.ScenePlan(*args, cull=False)
        self.assertIn(None, next(culled.bins.rows(0, 1)))  # it does cull
        self.assertEqual(''.join(text for _, text in cast.cast_chunks(culled, image.P3_TEXT, 1)),
                         ''.join(text for _, text in cast.cast_chunks(brute, image.P3_TEXT, 1)))


# ---------------------------------------------------------------- image

def decode_png(data):
    """Return (width, height, pixels) of an 8-bit RGB PNG, checking the
    signature, every chunk's CRC and every row's filter byte (0): a small
    reader written from the PNG specification for these tests."""
    assert data[:8] == b'\x89PNG\r\n\x1a\n', 'signature'
    position, chunks = 8, []
    while position < len(data):
        length, = struct.unpack('>I', data[position:position + 4])
        kind = data[position + 4:position + 8]
        body = data[position + 8:position + 8 + length]
        crc, = struct.unpack('>I', data[position + 8 + length:position + 12 + length])
        assert zlib.crc32(kind + body) & 0xffffffff == crc, 'CRC of %r' % kind
        chunks.append((kind, body))
        position += 12 + length
    assert chunks[0][0] == b'IHDR' and chunks[-1] == (b'IEND', b'')
    width, height, depth, colour, _, _, interlace = struct.unpack('>IIBBBBB',
                                                                  chunks[0][1])
    assert (depth, colour, interlace) == (8, 2, 0)
    raw = zlib.decompress(b''.join(body for kind, body in chunks if kind == b'IDAT'))
    stride = 1 + 3 * width
    assert len(raw) == stride * height
    assert all(raw[y * stride] == 0 for y in range(height)), 'filter bytes'
    pixels = b''.join(raw[y * stride + 1:(y + 1) * stride] for y in range(height))
    return width, height, pixels


def ppm_values(path):
    """Return (width, height, values) of a P3 file in the course layout."""
    words = read_bytes(path).split()
    return int(words[1]), int(words[2]), bytes(int(w) for w in words[4:])


class TestImage(unittest.TestCase):
    """Bytes of channels, the P3 text, PNG, reading PPM and comparing."""

    def test_channel_byte_clamps_both_ends(self):
        # Each row: a channel value and its byte (value * 255, truncated).
        rows = [(0.0, 0), (1.0, 255), (0.5, 127), (1.1, 255), (-0.5, 0),
                (0.999, 254), (math.inf, 255), (-math.inf, 0), (math.nan, 0),
                (1e308, 255)]
        for value, expected in rows:
            with self.subTest(value=value):
                self.assertEqual(image.channel_byte(value), expected)

    def test_header_and_row_text(self):
        self.assertEqual(image.p3_header(512, 384), 'P3\n512 384\n255\n')
        self.assertEqual(image.row_text([(1.0, 0.5, 0.0), (2.0, -1.0, 0.2)]),
                         '255\n127\n0\n255\n0\n51\n')

    def test_png_writer_decodes_to_the_same_bytes(self):
        # Two rows of two pixels, written in two pieces, each row behind
        # its filter byte 0.
        out = io.BytesIO()
        writer = image.PngWriter(out, 2, 2)
        writer.write(bytes([0, 255, 127, 0, 255, 0, 51]))
        writer.write(bytes([0, 0, 0, 0, 0, 255, 254]))
        writer.close()
        self.assertEqual(decode_png(out.getvalue()),
                         (2, 2, bytes([255, 127, 0, 255, 0, 51, 0, 0, 0, 0, 255, 254])))

    def test_png_spans_several_idat_chunks(self):
        # Noise does not compress: 200 x 200 x 3 bytes need two 64 KiB chunks.
        rng = random.Random(5)
        pixels = bytes(rng.randrange(256) for _ in range(200 * 200 * 3))
        out = io.BytesIO()
        writer = image.PngWriter(out, 200, 200)
        writer.write(b''.join(b'\x00' + pixels[y * 600:(y + 1) * 600] for y in range(200)))
        writer.close()
        self.assertGreater(out.getvalue().count(b'IDAT'), 1)
        self.assertEqual(decode_png(out.getvalue()), (200, 200, pixels))
        self.assertEqual(decode_png(image.png_bytes(200, 200, pixels)), (200, 200, pixels))

    def test_encodings(self):
        # The fast renderer's tokens are the bytes channel_byte makes.
        self.assertEqual(image.P3_TEXT.tokens[51], '51\n')
        self.assertEqual(image.PNG_DATA.tokens[51], b'3')
        self.assertEqual((image.P3_TEXT.row_start, image.PNG_DATA.row_start), (None, b'\x00'))

    def test_read_ppm_any_layout(self):
        # Each row: the bytes of a file, its width and height, its pixels.
        rows = [
            (b'P3\n2 1\n255\n1\n2\n3\n4\n5\n6\n', 2, 1, [1, 2, 3, 4, 5, 6]),
            (b'P3 1 2 255 1 2 3 4 5 6', 1, 2, [1, 2, 3, 4, 5, 6]),      # one line
            (b'P3\n# made by hand\n2 1 # size\n255\n1 2 3\t4 5 6\n', 2, 1,
             [1, 2, 3, 4, 5, 6]),                                       # comments
            (b'P3\n1 1\n15\n15 0 1\n', 1, 1, [255, 0, 17]),          # max 15
            (b'P6\n2 1\n255\n' + bytes([9, 8, 7, 6, 5, 4]), 2, 1, [9, 8, 7, 6, 5, 4]),
            (b'P6\n1 1\n65535\n' + bytes([255, 255, 0, 0, 128, 0]), 1, 1,
             [255, 0, 128]),                                            # 16 bits
        ]
        for data, width, height, pixels in rows:
            with self.subTest(data=data):
                self.assertEqual(image.read_ppm(data), (width, height, bytes(pixels)))

    def test_read_ppm_refuses_what_is_not_an_image(self):
        for data in (b'', b'hello', b'P3\n2 2\n255\n1 2 3\n', b'P3\n1 1\n255\n1 2 x\n',
                     b'P3\n1 1\n255\n1 2 300\n', b'P6\n2 2\n255\n\x00',
                     b'P3\n1 1\n0\n0 0 0\n', b'P5\n1 1\n255\n\x00'):
            with self.subTest(data=data):
                with self.assertRaises(image.ImageError):
                    image.read_ppm(data)

    def test_compare(self):
        same = bytes([1, 2, 3, 4, 5, 6])
        self.assertEqual(image.compare(same, same), (0, 0))
        self.assertEqual(image.compare(same, bytes([1, 2, 3, 4, 5, 7])), (1, 1))
        self.assertEqual(image.compare(same, bytes([0, 2, 3, 4, 9, 6])), (2, 4))

    def test_difference_pixels(self):
        # Equal pixels fade to light grey (192 + sum // 12); a differing one
        # is red, 255 - difference // 2.
        picture = image.difference_pixels(bytes([12, 12, 12, 0, 0, 0]),
                                          bytes([12, 12, 12, 0, 100, 0]))
        self.assertEqual(picture, bytes([195, 195, 195, 205, 0, 0]))


# ---------------------------------------------------------------- stability

def decimal_image(view, eye, spheres, ambient, light):
    """Return the teaching path's image of a scene given as text numbers,
    computed with decimal.Decimal at 50 digits: the exact image, to the
    last pixel that rounding at 50 digits cannot reach.

    view is (min_x, max_x, min_y, max_y, width, height), eye and ambient
    three numbers, light six, spheres a list of eleven-number lines."""
    with decimal.localcontext() as context:
        context.prec = 50
        number = decimal.Decimal
        scene = []
        for line in spheres:
            x, y, z, radius, r, g, b, ka, kd, ks, rough = map(number, line.split())
            scene.append(Sphere(Point(x, y, z), radius, Color(r, g, b),
                                Finish(ka, kd, ks, rough)))
        lx, ly, lz, lr, lg, lb = map(number, light)
        out = io.StringIO()
        cast.cast_all_rays(*map(number, view[:4]), view[4], view[5],
                           Point(*map(number, eye)), scene,
                           Color(*map(number, ambient)),
                           Light(Point(lx, ly, lz), Color(lr, lg, lb)),
                           out, teaching=True)
    return out.getvalue()


def float_image(view, eye, spheres, ambient, light, **options):
    """Return the fast path's image of the same scene in floats."""
    scene = [ray_caster.sphere_from_line(line) for line in spheres]
    lx, ly, lz, lr, lg, lb = map(float, light)
    out = io.StringIO()
    cast.cast_all_rays(*map(float, view[:4]), view[4], view[5],
                       Point(*map(float, eye)), scene,
                       Color(*map(float, ambient)),
                       Light(Point(lx, ly, lz), Color(lr, lg, lb)), out, **options)
    return out.getvalue()


def image_difference(first, second):
    """Return (pixels that differ, largest channel difference) of two P3
    texts of the same size."""
    a, b = first.split()[4:], second.split()[4:]
    assert len(a) == len(b)
    channels = [abs(int(x) - int(y)) for x, y in zip(a, b)]
    pixels = sum(1 for i in range(0, len(channels), 3) if any(channels[i:i + 3]))
    return pixels, max(channels, default=0)


UNIT_SPHERE = ['0 0 0 1 1 0.5 0.2 0.2 0.4 0.5 0.05']
DEFAULT_LIGHT = ('-100', '100', '-100', '1.5', '1.5', '1.5')
WHITE_AMBIENT = ('1', '1', '1')


class TestStability(unittest.TestCase, VectorAssertions):
    """Stiff and extreme scenes: never a crash, every channel in 0..255, and
    images that agree with the exact (50-digit) image."""

    def assertValidImage(self, text, width, height):
        words = text.split()
        self.assertEqual(words[:4], ['P3', str(width), str(height), '255'])
        values = [int(word) for word in words[4:]]
        self.assertEqual(len(values), width * height * 3)
        self.assertTrue(all(0 <= value <= 255 for value in values))
        return values

    def test_far_away_unit_sphere_agrees_with_exact_image(self):
        # A unit sphere seen from 1e7, 1e8 and 1e12 away in a telephoto
        # view (the textbook discriminant loses every digit here; at 1e8 it
        # puts the hit at the centre and normalizing divides by zero).
        view = ('-2', '2', '-1.5', '1.5', 32, 24)
        for distance in ('1e7', '1e8', '1e12'):
            with self.subTest(distance=distance):
                eye = ('0', '0', '-' + distance)
                fast = float_image(view, eye, UNIT_SPHERE, WHITE_AMBIENT,
                                   DEFAULT_LIGHT)
                exact = decimal_image(view, eye, UNIT_SPHERE, WHITE_AMBIENT,
                                      DEFAULT_LIGHT)
                values = self.assertValidImage(fast, 32, 24)
                pixels, largest = image_difference(fast, exact)
                self.assertLessEqual(pixels, 4)
                self.assertLessEqual(largest, 1)
                # The sphere is there: the centre pixel is not background.
                self.assertNotEqual(fast.split()[4 + 3 * (12 * 32 + 16)], '255')

    def test_scene_moved_by_1e9_agrees_with_exact_image(self):
        # Part 5's scene, its eye, light and view moved by 1e9 in x and y
        # (the view plane stays at z = 0).
        shift = 10 ** 9
        spheres = ['%d %s 0 2 0 0 1 0.2 0.4 0.5 0.05' % (shift + 1, shift + 1),
                   '%s %s -3 0.5 1 0 0 0.4 0.4 0.5 0.05' % (shift + 0.5, shift + 1.5)]
        view = (str(shift - 10), str(shift + 10), str(shift - 7.5),
                str(shift + 7.5), 64, 48)
        eye = (str(shift), str(shift), '-14')
        light = (str(shift - 100), str(shift + 100), '-100', '1.5', '1.5', '1.5')
        fast = float_image(view, eye, spheres, WHITE_AMBIENT, light)
        exact = decimal_image(view, eye, spheres, WHITE_AMBIENT, light)
        pixels, largest = image_difference(fast, exact)
        self.assertLessEqual(pixels, 4)
        self.assertLessEqual(largest, 1)
        # And it is the picture of the scene where it was: moving the
        # scene moves no pixel by more than the same handful.
        home = float_image(('-10', '10', '-7.5', '7.5', 64, 48), ('0', '0', '-14'),
                           ['1 1 0 2 0 0 1 0.2 0.4 0.5 0.05',
                            '0.5 1.5 -3 0.5 1 0 0 0.4 0.4 0.5 0.05'],
                           WHITE_AMBIENT, DEFAULT_LIGHT)
        pixels, largest = image_difference(fast, home)
        self.assertLessEqual(pixels, 4)
        self.assertLessEqual(largest, 1)

    def test_course_image_agrees_with_exact_image(self):
        # The 50-digit image of Part 5's small view is the course's image.
        exact = decimal_image(('0.05859357', '0.44921857', '2.03125', '2.421875',
                               20, 20), ('0', '0', '-14'),
                              ['1 1 0 2 0 0 1 0.2 0.4 0.5 0.05',
                               '0.5 1.5 -3 0.5 1 0 0 0.4 0.4 0.5 0.05'],
                              WHITE_AMBIENT, DEFAULT_LIGHT)
        self.assertEqual(exact.encode(),
                         read_bytes(sample('casting_test', 'part5_small.ppm')))

    def render_both(self, spheres, view=(-1.0, 1.0, -1.0, 1.0, 2, 2),
                    eye=(0.0, 0.0, -14.0), ambient=(1.0, 1.0, 1.0),
                    light=(-100.0, 100.0, -100.0, 1.5, 1.5, 1.5)):
        """Return the image of both paths after checking they agree."""
        scene = [s if isinstance(s, Sphere) else ray_caster.sphere_from_line(s)
                 for s in spheres]
        images = []
        for teaching in (False, True):
            out = io.StringIO()
            cast.cast_all_rays(*view, Point(*eye), scene, Color(*ambient),
                               Light(Point(*light[:3]), Color(*light[3:])), out,
                               teaching=teaching)
            images.append(out.getvalue())
        self.assertEqual(images[0], images[1])
        return self.assertValidImage(images[0], view[4], view[5])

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
        images = []
        for teaching in (False, True):
            out = io.StringIO()
            cast.cast_all_rays(*args, out, teaching=teaching)
            images.append(out.getvalue())
        self.assertEqual(images[0], images[1])
        self.assertEqual(cast.ScenePlan(*args).bins.boxes, [(0, 0, 3, 0, 0)])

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

        deadline = time.monotonic() + 3
        while time.monotonic() < deadline:
            spheres = [Sphere(Point(number(), number(), number()), number(),
                              Color(number(), number(), number()),
                              Finish(number(), number(), number(), number()))
                       for _ in range(rng.randrange(1, 9))]
            args = ([number() for _ in range(4)] + [rng.randrange(1, 6), rng.randrange(1, 6)]
                    + [Point(number(), number(), number()), spheres,
                       Color(number(), number(), number()),
                       Light(Point(number(), number(), number()),
                             Color(number(), number(), number()))])
            images = []
            for teaching in (False, True):
                out = io.StringIO()
                cast.cast_all_rays(*args, out, jobs=1, teaching=teaching)
                images.append(out.getvalue())
            self.assertEqual(images[0], images[1], args)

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


# ---------------------------------------------------------------- commandline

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
        self.assertEqual(len(warnings), 1)
        self.assertIn("'bob'", warnings[0])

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


# ---------------------------------------------------------------- ray_caster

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
        real = cast.cast_chunks

        def filling_up(plan, encoding, jobs=None):
            chunks = real(plan, encoding, jobs)
            yield next(chunks)
            chunks.close()
            raise OSError(errno.ENOSPC, 'No space left on device')

        cast.cast_chunks = filling_up
        try:
            code, errors, files = self.run_in_directory(
                [sample('sphere.in'), '-view', '-10', '10', '-7.5', '7.5', '512', '64'])
        finally:
            cast.cast_chunks = real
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

    def start(self, directory, *argv):
        """Start ray_caster.py in directory as a session of its own."""
        return subprocess.Popen([sys.executable, os.path.join(HERE, 'ray_caster.py')]
                                + list(argv), cwd=directory, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, start_new_session=True)

    def interrupt(self, signum, group, then=None):
        """Start a long render, signal it while its workers run (and again
        with then, a moment later), and return the exit code, standard
        error, the directory's files, image.ppm and the processes left."""
        with tempfile.TemporaryDirectory() as directory:
            with open(os.path.join(directory, 'image.ppm'), 'wb') as previous:
                previous.write(self.PREVIOUS)
            scene = os.path.join(directory, 'bunny.in')
            with open(scene, 'wb') as copy:
                copy.write(read_bytes(sample('bunny_large.in')))
            process = self.start(directory, scene, '-view', '-10', '10', '-7.5',
                                 '7.5', '2048', '1536', '-j', '2')
            time.sleep(1.0)
            self.assertIsNone(process.poll(), 'the render ended too soon')
            (os.killpg if group else os.kill)(process.pid, signum)
            if then is not None:
                time.sleep(0.01)
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(process.pid, then)
            output, errors = process.communicate(timeout=30)
            time.sleep(0.2)
            left = [pid for pid in os.listdir('/proc') if pid.isdigit()
                    and scene.encode() in _command_line(pid)]
            return (process.returncode, errors, os.listdir(directory),
                    read_bytes(os.path.join(directory, 'image.ppm')), left)

    def test_ctrl_c_while_workers_run(self):
        # A terminal sends SIGINT to the whole process group.
        code, errors, names, kept, left = self.interrupt(signal.SIGINT, group=True)
        self.assertEqual((code, errors), (130, b'interrupted\n'))
        self.assertEqual(sorted(names), ['bunny.in', 'image.ppm'])
        self.assertEqual(kept, self.PREVIOUS)
        self.assertEqual(left, [])

    def test_sigterm_while_workers_run(self):
        code, errors, names, kept, left = self.interrupt(signal.SIGTERM, group=False)
        self.assertEqual((code, errors), (143, b'terminated\n'))
        self.assertEqual(sorted(names), ['bunny.in', 'image.ppm'])
        self.assertEqual(kept, self.PREVIOUS)
        self.assertEqual(left, [])

    def test_ctrl_c_then_sigterm_during_the_cleanup(self):
        # A second signal in the middle of the cleanup: still one line, no
        # traceback, the old image and no process left. (The exit code is
        # 130, or the SIGTERM's own if it lands after main has returned.)
        code, errors, names, kept, left = self.interrupt(signal.SIGINT, group=True,
                                                         then=signal.SIGTERM)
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
        deadline = time.monotonic() + 12
        cases = 0
        with in_temporary_directory():
            while time.monotonic() < deadline:
                cases += 1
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
        self.assertGreater(cases, 50)


def _command_line(pid):
    """Return the command line of process pid, or b'' when it is gone."""
    try:
        with open('/proc/%s/cmdline' % pid, 'rb') as stream:
            return stream.read()
    except OSError:
        return b''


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
        self.assertEqual((code, out, errors),
                         (1, '20 x 20: 1 pixel differ, largest channel difference 1\n', ''))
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
                for word in ('-eye', '-view', '-light', '-ambient', '-o', '-j', '-q',
                             '--compare', '(0 0 -14)', '(-10 10 -7.5 7.5 512 384)',
                             '(-100 100 -100 1.5 1.5 1.5)', '(1 1 1)', '130', '143'):
                    self.assertIn(word, text)

    def test_no_progress_when_not_a_terminal(self):
        # A render of over a second with standard error a pipe: not a byte.
        with tempfile.TemporaryDirectory() as directory:
            done = subprocess.run([sys.executable, os.path.join(HERE, 'ray_caster.py'),
                                   sample('bunny_large.in'), '-view', '-10', '10',
                                   '-7.5', '7.5', '1024', '768'],
                                  cwd=directory, stderr=subprocess.PIPE)
        self.assertEqual((done.returncode, done.stderr), (0, b''))

    def on_terminal(self, *flags):
        """Return what a render of over a second writes to a terminal."""
        import pty
        master, slave = pty.openpty()
        with tempfile.TemporaryDirectory() as directory:
            process = subprocess.Popen(
                [sys.executable, os.path.join(HERE, 'ray_caster.py'),
                 sample('bunny_large.in'), '-view', '-10', '10', '-7.5', '7.5',
                 '1400', '1050'] + list(flags), cwd=directory, stderr=slave)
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
        self.assertRegex(seen, r'\rrendering +\d+%  \d+/1050 rows  0:\d\d elapsed, '
                               r'about \d+:\d\d left')
        # The line is cleared, then one summary line follows.
        last = seen.rsplit('\r\x1b[K', 1)[1]
        self.assertRegex(last, r'^wrote image.ppm: 1400 x 1050, 8171 spheres, '
                               r'[0-9.]+ s\r?\n$')

    def test_quiet_on_a_terminal(self):
        self.assertEqual(self.on_terminal('-q'), '')


# ---------------------------------------------------------------- system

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

    def test_teaching_path_renders_part5_small(self):
        spheres = ray_caster.load_scene(sample('casting_test', 'part5.in'), self.fail)
        out = io.StringIO()
        cast.cast_all_rays(0.05859357, 0.44921857, 2.03125, 2.421875, 20, 20,
                           Point(0.0, 0.0, -14.0), spheres, Color(1.0, 1.0, 1.0),
                           Light(Point(-100.0, 100.0, -100.0), Color(1.5, 1.5, 1.5)),
                           out, teaching=True)
        self.assertEqual(out.getvalue().encode(),
                         read_bytes(sample('casting_test', 'part5_small.ppm')))


if __name__ == '__main__':
    unittest.main()
