"""Casting rays into a scene of spheres: the assignment's light model.

cast_ray returns the colour seen along one ray: white where it meets no
sphere, else the nearest sphere's colour in the ambient light, plus the
point light's diffuse term unless another sphere shadows the point, plus
its specular highlight. cast_all_rays casts a ray from the eye through each
pixel of the view and prints the image in P3.

cast_ray is written as the assignment's steps, each a small function of
its own (the nearest hit, p_e, the ambient, diffuse and specular terms, the
shadow test), so that what explains a pixel step by step can call the very
same functions. This is the readable path, one Point and Vector at a time,
in floats; the program renders through a faster path that does these
float operations in this order on plain floats, so that both give the
same bytes, and that decides exactly from the scene's text where floats
cannot tell (a ray that grazes a sphere to within its rounding, a channel
within its rounding of an integer).

Key: N is the unit normal at the hit, p_e the hit moved 0.01 along N,
L_dir the unit vector from p_e to the light, V_dir the unit vector from the
eye to p_e. Colours are floats; they become 0..255 only as the image is
written (channel_integer).
"""

import sys

from collisions import (find_intersection_points, sphere_intersection_point,
                        sphere_normal_at_point)
from data import Color, Point, Ray
from vector_math import (difference_vector, dot_vector, length_vector,
                         normalize_vector, scale_vector, translate_point,
                         vector_from_to)

# How far p_e sits off the surface, so that the shadow ray does not hit the
# sphere it starts on.
SURFACE_OFFSET = 0.01

BACKGROUND = (1.0, 1.0, 1.0)


def cast_ray(ray, sphere_list, color, light, point):
    """Return the Color seen along ray: white when it meets no sphere,
    otherwise the nearest sphere lit by the ambient color, the light and
    the eye at point."""
    hit = nearest_intersection(find_intersection_points(sphere_list, ray),
                               ray.pt)
    if hit is None:
        return Color(*BACKGROUND)
    sphere, hit_point = hit
    normal = sphere_normal_at_point(sphere, hit_point)
    p_e = off_surface(hit_point, normal)
    seen = ambient_term(sphere, color)
    l_dir = light_direction(p_e, light)
    l_dot_n = dot_vector(normal, l_dir)
    if l_dot_n > 0.0 and not in_shadow(p_e, l_dir, light.pt, sphere_list, sphere):
        seen = add_colors(seen, diffuse_term(l_dot_n, light, sphere))
        highlight = specular_highlight(l_dir, l_dot_n, normal, point, p_e,
                                       sphere.finish.roughness)
        if highlight > 0.0:
            seen = add_colors(seen, specular_term(light, sphere.finish, highlight))
    return seen


def cast_all_rays(min_x, max_x, min_y, max_y, width, height, eye_point,
                  sphere_list, color, light, output=None):
    """Cast a ray from eye_point through every pixel of the view rectangle
    (at z = 0) and print the image in P3 to output (standard output by
    default): the header, then each row's pixels from the top left."""
    output = sys.stdout if output is None else output
    output.write('P3\n%d %d\n255\n' % (width, height))
    for row in cast_rows(min_x, max_x, min_y, max_y, width, height, eye_point,
                         sphere_list, color, light):
        output.write(''.join(['%d\n' % channel_integer(value)
                              for pixel in row for value in pixel]))


# ---------------------------------------------------------------- the steps

def nearest_intersection(intersections, origin):
    """Return the (sphere, point) pair whose point is nearest to origin (the
    first such pair on a tie), or None for an empty list."""
    nearest, nearest_distance = None, None
    for sphere, point in intersections:
        distance = length_vector(vector_from_to(origin, point))
        if nearest is None or distance < nearest_distance:
            nearest, nearest_distance = (sphere, point), distance
    return nearest


def off_surface(hit_point, normal):
    """Return p_e: hit_point moved SURFACE_OFFSET along the unit normal."""
    return translate_point(hit_point, scale_vector(normal, SURFACE_OFFSET))


def ambient_term(sphere, color):
    """Return the ambient light the sphere reflects: its colour times its
    finish's ambient fraction times the ambient light color, by channel."""
    finish = sphere.finish
    return Color(sphere.color.r * finish.ambient * color.r,
                 sphere.color.g * finish.ambient * color.g,
                 sphere.color.b * finish.ambient * color.b)


def light_direction(p_e, light):
    """Return L_dir, the unit Vector from p_e to the light."""
    return normalize_vector(vector_from_to(p_e, light.pt))


def diffuse_term(l_dot_n, light, sphere):
    """Return the light's diffuse contribution: L_dot_N times the light's
    colour times the sphere's colour times the finish's diffuse fraction."""
    finish = sphere.finish
    return Color(l_dot_n * light.color.r * sphere.color.r * finish.diffuse,
                 l_dot_n * light.color.g * sphere.color.g * finish.diffuse,
                 l_dot_n * light.color.b * sphere.color.b * finish.diffuse)


def specular_term(light, finish, highlight):
    """Return the highlight's contribution: the light's colour times the
    finish's specular fraction times highlight (specular_highlight's)."""
    return Color(light.color.r * finish.specular * highlight,
                 light.color.g * finish.specular * highlight,
                 light.color.b * finish.specular * highlight)


def add_colors(color1, color2):
    """Return the Color whose channels are the sums of the two colours'."""
    return Color(color1.r + color2.r, color1.g + color2.g, color1.b + color2.b)


def in_shadow(p_e, l_dir, light_point, sphere_list, own=None):
    """Return True when a sphere of sphere_list other than own (the sphere
    p_e lies on) is on the way from p_e to light_point, along l_dir."""
    return blocker(p_e, l_dir, light_point, sphere_list, own) is not None


def blocker(p_e, l_dir, light_point, sphere_list, own=None):
    """Return the first sphere of sphere_list, other than own, that the ray
    from p_e along l_dir meets closer than light_point; None when no
    sphere does.

    own is never tested: the assignment asks for "another sphere", and a
    ray that leaves own's surface outward, as every shadow ray does, cannot
    meet own again (as rounding might have it do)."""
    distance = light_distance(p_e, light_point)
    for sphere in sphere_list:
        if sphere is not own and blocks(sphere, p_e, l_dir, light_point, distance):
            return sphere
    return None


def light_distance(p_e, light_point):
    """Return how far the light is from p_e."""
    return length_vector(vector_from_to(p_e, light_point))


def blocks(sphere, p_e, l_dir, light_point, light_distance):
    """Return True when the ray from p_e along l_dir meets sphere closer than
    the light, light_distance away (the assignment's test is strict)."""
    point = sphere_intersection_point(Ray(p_e, l_dir), sphere)
    return (point is not None
            and length_vector(vector_from_to(p_e, point)) < light_distance)


def specular_highlight(l_dir, l_dot_n, normal, eye_point, p_e, roughness):
    """Return the specular intensity raised to 1/roughness, or 0 when the
    reflected light points away from the eye or roughness is not positive
    (a highlight of no area)."""
    if not roughness > 0.0:
        return 0
    intensity = dot_vector(reflection(l_dir, l_dot_n, normal),
                           view_direction(eye_point, p_e))
    if not intensity > 0.0:
        return 0
    if intensity >= 1.0:  # rounding past 1 must not overflow a huge power
        return 1
    return intensity ** (1 / roughness)


def reflection(l_dir, l_dot_n, normal):
    """Return the direction the light is reflected in: L_dir - (2 L_dot_N) N."""
    return difference_vector(l_dir, scale_vector(normal, 2 * l_dot_n))


def view_direction(eye_point, p_e):
    """Return V_dir, the unit Vector from the eye to p_e."""
    return normalize_vector(vector_from_to(eye_point, p_e))


# ---------------------------------------------------------------- the image

def pixel_point(min_x, max_x, min_y, max_y, width, height, column, row):
    """Return the (x, y) of the pixel centre at column and row, computed
    from the indices: x = min_x + column*dx, y = max_y - row*dy."""
    dx = (max_x - min_x) / width
    dy = (max_y - min_y) / height
    return min_x + column * dx, max_y - row * dy


def view_point(x, y, plane_z=0.0):
    """Return the Point (x, y) of the view rectangle, which lies on the
    plane z = plane_z."""
    return Point(x, y, plane_z)


def eye_ray(eye_point, on_view):
    """Return the Ray from eye_point through the Point on_view."""
    return Ray(eye_point, vector_from_to(eye_point, on_view))


def cast_rows(min_x, max_x, min_y, max_y, width, height, eye_point,
              sphere_list, color, light, plane_z=0.0):
    """Yield each row of the image, top row first, as a list of (r, g, b)
    from cast_ray; the view rectangle lies on the plane z = plane_z (the
    assignment's is z = 0; a scene moved to its eye moves it)."""
    view = (min_x, max_x, min_y, max_y, width, height)
    xs = [pixel_point(*view, column, 0)[0] for column in range(width)]
    for row in range(height):
        y = pixel_point(*view, 0, row)[1]
        seen = [cast_ray(eye_ray(eye_point, view_point(x, y, plane_z)), sphere_list,
                         color, light, eye_point) for x in xs]
        yield [(color_seen.r, color_seen.g, color_seen.b) for color_seen in seen]


def channel_integer(value):
    """Return a colour channel as the image file holds it: value * 255,
    truncated to an int and capped to 0..255 (nan gives 0)."""
    scaled = value * 255
    if scaled >= 255:
        return 255
    if scaled > 0:
        return int(scaled)
    return 0
