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

This is the assignment's answer in floats. Where floats cannot tell (a ray
that grazes a sphere to within its rounding, a sphere of radius 1e-200
whose square underflows), the program decides exactly from the scene's text
instead (engine/decide.py); these functions answer as the floats do.

Key: a, b, c as above; t is the distance along the ray in units of |dir|.
"""

import math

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
    it does not (also for a zero direction or a sphere of radius 0)."""
    f, direction = difference_point(ray.pt, sphere.center), ray.dir
    a = dot_vector(direction, direction)
    radius_squared = sphere.radius * sphere.radius
    if not a > 0.0 or not radius_squared > 0.0:
        return None
    b = dot_vector(f, direction)
    closest = difference_vector(f, scale_vector(direction, b / a))
    discriminant = radius_squared - dot_vector(closest, closest)
    if discriminant < 0.0:
        return None
    c = dot_vector(f, f) - radius_squared
    return nearest_root(a, b, c, discriminant)


def nearest_root(a, b, c, discriminant):
    """Return the smallest root t >= 0 of a t**2 + 2 b t + c = 0 given its
    discriminant divided by 4a (>= 0), or None when both roots are
    negative; by the stable q-form, t = c/q and t = q/a."""
    root = math.sqrt(a * discriminant)
    q = -(b + root) if b >= 0.0 else root - b
    if q == 0.0:  # b and the discriminant are both 0: a double root at 0
        return 0.0
    near, far = c / q, q / a
    if far < near:
        near, far = far, near
    if near >= 0.0:
        return near
    if far >= 0.0:
        return far
    return None
