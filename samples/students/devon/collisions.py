from math import sqrt
from vector_math import *


def sphere_intersection_point(ray, sphere):
    oc = difference_point(ray.pt, sphere.center)
    a = dot_vector(ray.dir, ray.dir)
    b = 2 * dot_vector(oc, ray.dir)
    c = dot_vector(oc, oc) - sphere.radius ** 2
    d = b ** 2 - 4 * a * c
    if d < 0:
        return None
    near = (-b - sqrt(d)) / (2 * a)
    far = (-b + sqrt(d)) / (2 * a)
    if near < 0:
        near = far
    if near < 0:
        return None
    return translate_point(ray.pt, scale_vector(ray.dir, near))


def find_intersection_points(sphere_list, ray):
    hits = []
    for s in sphere_list:
        p = sphere_intersection_point(ray, s)
        if p is not None:
            hits.append((s, p))
    return hits


def sphere_normal_at_point(sphere, point):
    return normalize_vector(difference_point(point, sphere.center))
