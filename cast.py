"""Casting rays into a scene of spheres and writing the image.

cast_ray is the readable teaching path: it follows the assignment's light
model (ambient, diffuse with shadows, specular) one Point and Vector at a
time. cast_all_rays casts one ray per pixel and writes a P3 image.

Key: N is the unit normal at the hit, p_e the hit moved 0.01 along N,
L_dir the unit vector from p_e to the light, V_dir the unit vector from the
eye to p_e. Colours are floats; they become 0..255 only in the image writer.
"""

import sys

from collisions import find_intersection_points, sphere_normal_at_point
from data import Color, Point, Ray
from vector_math import (difference_vector, dot_vector, length_vector,
                         normalize_vector, scale_vector, translate_point,
                         vector_from_to)

# How far p_e sits off the surface, so that the shadow ray does not hit the
# sphere it starts on.
SURFACE_OFFSET = 0.01

BACKGROUND = (1.0, 1.0, 1.0)


# ---------------------------------------------------------------- teaching path

def cast_ray(ray, sphere_list, color, light, point):
    """Return the Color seen along ray: white when it meets no sphere,
    otherwise the nearest sphere lit by the ambient color, the light and
    the eye at point."""
    hit = nearest_intersection(find_intersection_points(sphere_list, ray),
                               ray.pt)
    if hit is None:
        return Color(*BACKGROUND)
    sphere, hit_point = hit
    finish = sphere.finish
    normal = sphere_normal_at_point(sphere, hit_point)
    p_e = translate_point(hit_point, scale_vector(normal, SURFACE_OFFSET))
    r = sphere.color.r * finish.ambient * color.r
    g = sphere.color.g * finish.ambient * color.g
    b = sphere.color.b * finish.ambient * color.b
    l_dir = normalize_vector(vector_from_to(p_e, light.pt))
    l_dot_n = dot_vector(normal, l_dir)
    if l_dot_n > 0.0 and not in_shadow(p_e, l_dir, light.pt, sphere_list):
        r += l_dot_n * light.color.r * sphere.color.r * finish.diffuse
        g += l_dot_n * light.color.g * sphere.color.g * finish.diffuse
        b += l_dot_n * light.color.b * sphere.color.b * finish.diffuse
        highlight = specular_highlight(l_dir, l_dot_n, normal, point, p_e,
                                       finish.roughness)
        if highlight > 0.0:
            r += light.color.r * finish.specular * highlight
            g += light.color.g * finish.specular * highlight
            b += light.color.b * finish.specular * highlight
    return Color(r, g, b)


def nearest_intersection(intersections, origin):
    """Return the (sphere, point) pair whose point is nearest to origin (the
    first such pair on a tie), or None for an empty list."""
    nearest, nearest_distance = None, None
    for sphere, point in intersections:
        distance = length_vector(vector_from_to(origin, point))
        if nearest is None or distance < nearest_distance:
            nearest, nearest_distance = (sphere, point), distance
    return nearest


def in_shadow(p_e, l_dir, light_point, sphere_list):
    """Return True when a sphere lies on the way from p_e to light_point."""
    light_distance = length_vector(vector_from_to(p_e, light_point))
    for _, point in find_intersection_points(sphere_list, Ray(p_e, l_dir)):
        if length_vector(vector_from_to(p_e, point)) < light_distance:
            return True
    return False


def specular_highlight(l_dir, l_dot_n, normal, eye_point, p_e, roughness):
    """Return the specular intensity raised to 1/roughness, or 0.0 when the
    reflected light points away from the eye or roughness is not positive
    (a highlight of no area)."""
    if not roughness > 0.0:
        return 0.0
    reflection = difference_vector(l_dir, scale_vector(normal, 2 * l_dot_n))
    v_dir = normalize_vector(vector_from_to(eye_point, p_e))
    intensity = dot_vector(reflection, v_dir)
    if not intensity > 0.0:
        return 0.0
    if intensity >= 1.0:  # rounding past 1 must not overflow a huge power
        return 1.0
    return intensity ** (1.0 / roughness)


# ---------------------------------------------------------------- the image

# The image as the course writes it: "P3", "width height", "255", then one
# integer per line, r g b for each pixel, top row first.
_CHANNEL_TEXT = ['%d\n' % value for value in range(256)]


def channel_byte(value):
    """Return value * 255 truncated to an int and capped to 0..255 (nan
    gives 0)."""
    scaled = value * 255
    if scaled >= 255:
        return 255
    if scaled > 0:
        return int(scaled)
    return 0


def p3_header(width, height):
    """Return the P3 header for an image of width x height."""
    return 'P3\n%d %d\n255\n' % (width, height)


def row_text(row):
    """Return the P3 text of a row of (r, g, b) float triples."""
    text = _CHANNEL_TEXT
    return ''.join([text[channel_byte(r)] + text[channel_byte(g)]
                    + text[channel_byte(b)] for r, g, b in row])


def pixel_points(min_x, max_x, min_y, max_y, width, height):
    """Return the x coordinates and the y coordinates of the pixel centres,
    each computed from its index: x = min_x + i*dx, y = max_y - j*dy."""
    dx = (max_x - min_x) / width
    dy = (max_y - min_y) / height
    return ([min_x + i * dx for i in range(width)],
            [max_y - j * dy for j in range(height)])


def teaching_rows(min_x, max_x, min_y, max_y, width, height, eye_point,
                  sphere_list, color, light):
    """Yield each row of the image as a list of (r, g, b) from cast_ray."""
    xs, ys = pixel_points(min_x, max_x, min_y, max_y, width, height)
    for y in ys:
        row = []
        for x in xs:
            ray = Ray(eye_point, vector_from_to(eye_point, Point(x, y, 0.0)))
            seen = cast_ray(ray, sphere_list, color, light, eye_point)
            row.append((seen.r, seen.g, seen.b))
        yield row


def cast_all_rays(min_x, max_x, min_y, max_y, width, height, eye_point,
                  sphere_list, color, light, output=None):
    """Cast a ray from eye_point through every pixel of the view rectangle
    and write the P3 image to output (standard output by default)."""
    output = sys.stdout if output is None else output
    output.write(p3_header(width, height))
    for row in teaching_rows(min_x, max_x, min_y, max_y, width, height,
                             eye_point, sphere_list, color, light):
        output.write(row_text(row))
