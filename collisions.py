"""Where rays meet spheres.

sphere_intersection_point finds the nearest point (t >= 0) at which a ray
meets a sphere, find_intersection_points does so for a list of spheres, and
sphere_normal_at_point gives the outward unit normal there.

The intersection uses one numerically stable formulation (Haines, Guenther
and Akenine-Moeller, "Precision Improvements for Ray/Sphere Intersection",
Ray Tracing Gems, 2019, ch. 7). With the ray pt + t*dir and f = pt - center:

    a = dir.dir        b = f.dir   (half the textbook B)
    c = f.f - radius**2
    the discriminant, divided by 4a:   radius**2 - |f - (b/a) dir|**2

The textbook discriminant B*B - 4*A*C subtracts two nearly equal large
numbers when the sphere is small and far away; the form above does not.
The two roots are then t = c/q and t = q/a, q = -(b + sign(b) sqrt(a disc)),
which avoids the cancellation of -B + sqrt(B*B - 4AC) for the nearer root.

Key: a, b, c as above; t is the distance along the ray in units of |dir|.
"""

import math

from utility import like, square_root
from vector_math import (difference_point, difference_vector, dot_vector,
                         normalize_vector, scale_vector, translate_point,
                         vector_from_to)


def sphere_intersection_point(ray, sphere):
    """Return the Point nearest to ray.pt (t >= 0) where ray meets sphere,
    or None when it does not meet it."""
    t = sphere_intersection_t(ray, sphere)
    if t is None:
        return None
    return translate_point(ray.pt, scale_vector(ray.dir, t))


def find_intersection_points(sphere_list, ray):
    """Return a list of (sphere, point) pairs, one for each sphere that ray
    meets, in the order of sphere_list; an empty list when it meets none."""
    result = []
    for sphere in sphere_list:
        point = sphere_intersection_point(ray, sphere)
        if point is not None:
            result.append((sphere, point))
    return result


def sphere_normal_at_point(sphere, point):
    """Return the unit Vector from the centre of sphere out through point."""
    return normalize_vector(vector_from_to(sphere.center, point))


# ---------------------------------------------------------------- its parts

def sphere_intersection_t(ray, sphere):
    """Return the smallest t >= 0 at which ray meets sphere, or None when
    it does not (also for a zero direction or a sphere of radius 0).

    Two safeguards leave every ordinary ray as it is:
    - where the lengths are far from 1 (beyond RESCALE_RANGE, as in a scene
      shrunk to 1e-300 or blown up to 1e300), f and the radius, and the
      direction, are first brought near 1 by powers of two, which change no
      digit: t comes out as if floats had no limit, with no square
      overflowing or underflowing;
    - where c = f.f - radius**2 would lose most of its digits (the ray
      starts near the surface of a sphere far larger than that nearness),
      c is computed exactly."""
    f, direction, radius = (difference_point(ray.pt, sphere.center), ray.dir,
                            sphere.radius)
    scales = _rescaling(f, direction, radius)
    if scales is None:
        return _nearest_t(f, direction, radius)
    f_scale, direction_scale = scales
    t = _nearest_t(scale_vector(f, f_scale), scale_vector(direction, direction_scale),
                   radius * f_scale)
    return None if t is None else t * direction_scale / f_scale


def _nearest_t(f, direction, radius):
    """Return sphere_intersection_t for f = ray.pt - center, the ray's
    direction and the sphere's radius, as the stable form computes it."""
    a = dot_vector(direction, direction)
    radius_squared = radius * radius
    if not a > 0.0 or not radius_squared > 0.0:
        return None
    b = dot_vector(f, direction)
    closest = difference_vector(f, scale_vector(direction, b / a))
    discriminant = radius_squared - dot_vector(closest, closest)
    if discriminant < 0.0:
        return None
    f_squared = dot_vector(f, f)
    c = f_squared - radius_squared
    if cancels(c, f_squared, radius_squared):
        c = exact_c(f, radius)
    return nearest_root(a, b, c, discriminant)


def nearest_root(a, b, c, discriminant):
    """Return the smallest root t >= 0 of a t**2 + 2 b t + c = 0 given its
    discriminant divided by 4a (>= 0), or None when both roots are
    negative; by the stable q-form, t = c/q and t = q/a."""
    root = square_root(a * discriminant)
    q = -(b + root) if b >= 0.0 else root - b
    if q == 0.0:  # b and the discriminant are both 0: a double root at 0
        return abs(q)  # that 0, as a number of the ray's own kind
    near, far = c / q, q / a
    if far < near:
        near, far = far, near
    if near >= 0.0:
        return near
    if far >= 0.0:
        return far
    return None


# ---------------------------------------------------------------- safeguards

# Lengths beyond this (or nearer 0 than its inverse) are rescaled before
# their squares and fourth powers are taken (see sphere_intersection_t).
RESCALE_RANGE = 2.0 ** 240


def _rescaling(f, direction, radius):
    """Return (f_scale, direction_scale), the powers of two that bring the
    largest of f's components and the radius, and the largest of the
    direction's, near 1, when either lies beyond RESCALE_RANGE; None when
    neither does, or for numbers that are not floats or not finite."""
    lengths = (abs(f.x), abs(f.y), abs(f.z), abs(radius))
    steps = (abs(direction.x), abs(direction.y), abs(direction.z))
    if not all(isinstance(n, float) and n < math.inf for n in lengths + steps):
        return None
    largest, longest = max(lengths), max(steps)
    if all(n == 0.0 or 1 / RESCALE_RANGE <= n <= RESCALE_RANGE
           for n in (largest, longest)):
        return None
    return (math.ldexp(1.0, -math.frexp(largest)[1]) if largest else 1.0,
            math.ldexp(1.0, -math.frexp(longest)[1]) if longest else 1.0)


# c is computed exactly where |c| is within this share of f.f + radius**2:
# there the plain subtraction may have lost 30 of its 53 bits.
CANCELLATION = 2.0 ** -30


def cancels(c, f_squared, radius_squared):
    """Return True when the float c = f_squared - radius_squared may have
    lost most of its digits (see CANCELLATION); False for other kinds of
    number, and where the squares are not finite."""
    return (isinstance(c, float) and f_squared + radius_squared < math.inf
            and not abs(c) > CANCELLATION * (f_squared + radius_squared))


def exact_c(f, radius):
    """Return f.f - radius**2 for the floats of f and radius, exactly
    computed and rounded once."""
    from fractions import Fraction  # only here: it is rarely needed
    return float(Fraction(f.x) ** 2 + Fraction(f.y) ** 2 + Fraction(f.z) ** 2
                 - Fraction(radius) ** 2)


# ---------------------------------------------------------------- exact ties

# Where |point - center|**2 and radius**2, as computed, differ by more than
# this share of their sum, the point is not on the surface, exactly.
SURFACE_TOLERANCE = 2.0 ** -40


def on_surface(point, sphere):
    """Return True when point lies exactly on the surface of sphere:
    |point - center|**2 = radius**2, in exact arithmetic on the numbers
    given (floats, or decimals)."""
    offset = difference_point(point, sphere.center)
    distance_squared = dot_vector(offset, offset)
    radius_squared = sphere.radius * sphere.radius
    if not distance_squared + radius_squared < math.inf:
        return False
    if abs(distance_squared - radius_squared) > (
            like(SURFACE_TOLERANCE, distance_squared) * (distance_squared + radius_squared)):
        return False  # far from equal, as computed: not equal exactly
    from fractions import Fraction  # only here: it is rarely needed
    return (_exact_distance_squared(point, sphere.center)
            == Fraction(sphere.radius) ** 2)


def way_enters(start, end, sphere):
    """Return True when the straight way from start to end, end lying on the
    surface of sphere, meets the sphere before end: at start or between
    (decided exactly). The line through end along w = start - end meets
    the sphere again at end + s w, s = 2 w.(center - end) / w.w, which is
    on the way, before end, for 0 < s <= 1."""
    from fractions import Fraction  # only here: it is rarely needed
    w = [Fraction(a) - Fraction(b) for a, b in zip(_xyz(start), _xyz(end))]
    inward = [Fraction(a) - Fraction(b) for a, b in zip(_xyz(sphere.center), _xyz(end))]
    twice_along = 2 * sum(p * q for p, q in zip(w, inward))
    return 0 < twice_along <= sum(p * p for p in w)


def _exact_distance_squared(point, other):
    """Return |point - other|**2 as an exact Fraction."""
    from fractions import Fraction
    return sum((Fraction(a) - Fraction(b)) ** 2 for a, b in zip(_xyz(point), _xyz(other)))


def _xyz(point):
    """Return a Point's coordinates as a tuple."""
    return point.x, point.y, point.z
