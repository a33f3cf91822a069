"""Casting rays: the light model."""
import sys
from data import Color, Point, Ray
from collisions import find_intersection_points, sphere_normal_at_point
from vector_math import (dot_vector, length_vector, normalize_vector, scale_vector,
                         translate_point, vector_from_to, difference_vector)

WHITE = Color(1.0, 1.0, 1.0)


def nearest(ray, sphere_list):
    best = None
    for sphere, point in find_intersection_points(sphere_list, ray):
        distance = length_vector(vector_from_to(ray.pt, point))
        if best is None or distance < best[0]:
            best = (distance, sphere, point)
    return best


def blocked(pe, light_dir, light, sphere_list):
    limit = length_vector(vector_from_to(pe, light.pt))
    hit = nearest(Ray(pe, light_dir), sphere_list)
    return hit is not None and hit[0] < limit


def cast_ray(ray, sphere_list, color, light, eye):
    hit = nearest(ray, sphere_list)
    if hit is None:
        return WHITE
    _, sphere, point = hit
    finish, surface = sphere.finish, sphere.color
    total = [surface.r * finish.ambient * color.r, surface.g * finish.ambient * color.g,
             surface.b * finish.ambient * color.b]
    normal = sphere_normal_at_point(sphere, point)
    pe = translate_point(point, scale_vector(normal, 0.01))
    light_dir = normalize_vector(vector_from_to(pe, light.pt))
    l_dot_n = dot_vector(normal, light_dir)
    if l_dot_n <= 0.0 or blocked(pe, light_dir, light, sphere_list):
        return Color(*total)
    light_rgb = [light.color.r, light.color.g, light.color.b]
    surface_rgb = [surface.r, surface.g, surface.b]
    for k in range(3):
        total[k] += l_dot_n * light_rgb[k] * surface_rgb[k] * finish.diffuse
    reflection = difference_vector(light_dir, scale_vector(normal, 2 * l_dot_n))
    view_dir = normalize_vector(vector_from_to(eye, pe))
    intensity = dot_vector(reflection, view_dir)
    if intensity > 0.0:
        shine = intensity ** (1.0 / finish.roughness)
        for k in range(3):
            total[k] += light_rgb[k] * finish.specular * shine
    return Color(*total)


def to_byte(value):
    if value >= 1.0:
        return 255
    return int(value * 255)


def cast_all_rays(min_x, max_x, min_y, max_y, width, height, eye_point, sphere_list,
                  color, light, output):
    step_x = (max_x - min_x) / float(width)
    step_y = (max_y - min_y) / float(height)
    for row in range(height):
        for col in range(width):
            pixel = Point(min_x + col * step_x, max_y - row * step_y, 0.0)
            c = cast_ray(Ray(eye_point, vector_from_to(eye_point, pixel)), sphere_list,
                         color, light, eye_point)
            output.write('%d %d %d\n' % (to_byte(c.r), to_byte(c.g), to_byte(c.b)))
