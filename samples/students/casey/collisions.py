"""Ray-sphere intersections."""
import math
from vector_math import (dot_vector, difference_point, translate_point, scale_vector,
                         normalize_vector, vector_from_to)


def sphere_intersection_point(ray, sphere):
    to_ray = difference_point(ray.pt, sphere.center)
    a = dot_vector(ray.dir, ray.dir)
    b = 2.0 * dot_vector(to_ray, ray.dir)
    c = dot_vector(to_ray, to_ray) - sphere.radius * sphere.radius
    discriminant = b * b - 4.0 * a * c
    if discriminant < 0.0:
        return None
    root = math.sqrt(discriminant)
    for t in sorted([(-b - root) / (2.0 * a), (-b + root) / (2.0 * a)]):
        if t >= 0.0:
            return translate_point(ray.pt, scale_vector(ray.dir, t))
    return None


def find_intersection_points(sphere_list, ray):
    found = []
    for sphere in sphere_list:
        point = sphere_intersection_point(ray, sphere)
        if point is not None:
            found.append((sphere, point))
    return found


def sphere_normal_at_point(sphere, point):
    return normalize_vector(vector_from_to(sphere.center, point))
