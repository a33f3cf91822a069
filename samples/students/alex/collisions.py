import math
from data import *
from vector_math import *

def sphere_intersection_point(ray, sphere):
    A = dot_vector(ray.dir, ray.dir)
    B = 2 * dot_vector(difference_point(ray.pt, sphere.center), ray.dir)
    C = dot_vector(difference_point(ray.pt, sphere.center),
                   difference_point(ray.pt, sphere.center)) - sphere.radius ** 2
    disc = B ** 2 - 4 * A * C
    if disc < 0:
        return None
    t1 = (-B - math.sqrt(disc)) / (2 * A)
    t2 = (-B + math.sqrt(disc)) / (2 * A)
    if t1 >= 0:
        return translate_point(ray.pt, scale_vector(ray.dir, t1))
    elif t2 >= 0:
        return translate_point(ray.pt, scale_vector(ray.dir, t2))
    return None

def find_intersection_points(sphere_list, ray):
    result = []
    for sphere in sphere_list:
        point = sphere_intersection_point(ray, sphere)
        if point is not None:
            result.append((sphere, point))
    return result

def sphere_normal_at_point(sphere, point):
    return normalize_vector(vector_from_to(sphere.center, point))
