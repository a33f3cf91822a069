"""One pixel, explained: the assignment's steps for it, in its own words,
with the numbers this program computes.

    python ray_caster.py SCENE [flags] --explain COLUMN ROW

explain_pixel returns the lines: the ray, every sphere it meets (t and
the point), the nearest, N, p_e, the ambient term, L_dir and L_dot_N, the
shadow test (and the sphere that blocks), the diffuse and specular terms,
the colour, and the three integers the image holds for the pixel. It
follows cast.cast_ray step by step, through the same teaching functions in
the same order, so that its colour is cast_ray's to the last bit and its
integers are the renderer's bytes (a test checks every pixel of small
images). Numbers are printed as Python prints them (repr): the shortest
text that reads back as the same double.

Key: N is the unit normal at the hit, p_e the hit moved 0.01 along N, L_dir
the unit vector from p_e to the light, V_dir the unit vector from the eye
to p_e, R the reflected light.
"""

import cast
from cast import SURFACE_OFFSET, blocks, nearest_intersection, specular_highlight
from collisions import (find_intersection_points, sphere_intersection_t,
                        sphere_normal_at_point)
from data import Color, Light, Point, Ray
from .image import channel_byte
from utility import like, product
from vector_math import (difference_vector, dot_vector, length_vector,
                         normalize_vector, scale_vector, translate_point,
                         vector_from_to)


def explain_pixel(scene, column, row, moved=False):
    """Return the lines that explain pixel (column, row) of scene (an
    exact.Scene: the scene as both renderers take it); moved: the scene
    was rebuilt from its decimal text (exact.prepare), which the lines
    say. column and row count from 0 at the top left and lie in the
    view."""
    min_x, max_x, min_y, max_y, width, height = scene.view
    eye = Point(*scene.eye)
    x, y, z, r, g, b = scene.light
    light = Light(Point(x, y, z), Color(r, g, b))
    ambient = Color(*scene.ambient)
    # cast_ray tells a point's own sphere by identity: the Spheres are made
    # once (a SphereArray makes a new one each time it is asked).
    spheres = list(scene.spheres)
    numbers = {id(sphere): index for index, sphere in enumerate(spheres, 1)}
    lines = ['Pixel (%d, %d): column %d of 0..%d, row %d of 0..%d (from the top left).'
             % (column, row, column, width - 1, row, height - 1)]
    if moved:
        lines.append('The scene was rebuilt from its decimal text (exact.py: moved so that the '
                     'eye is at the origin, the view plane at z = %s, or its colours brought '
                     'near 1): the numbers below are the rebuilt scene\'s.'
                     % _number(scene.plane_z))

    # 1. The ray (cast_all_rays)
    xs, ys = cast.pixel_points(min_x, max_x, min_y, max_y, width, height)
    on_view = Point(xs[column], ys[row], like(scene.plane_z, xs[column]))
    ray = Ray(eye, vector_from_to(eye, on_view))
    lines.append('1. The ray: from the eye %s through the view point %s '
                 '(min_x + %d dx, max_y - %d dy, dx = %s, dy = %s): '
                 'ray.dir = vector_from_to(eye, point) = %s.'
                 % (_point(eye), _point(on_view), column, row,
                    _number((max_x - min_x) / width), _number((max_y - min_y) / height),
                    _vector(ray.dir)))

    # 2. The intersections (find_intersection_points)
    met = find_intersection_points(spheres, ray)
    lines.append('2. The spheres it meets (sphere_intersection_point): %d of %d.'
                 % (len(met), len(spheres)))
    for sphere, point in met:
        lines.append('   sphere %d, centre %s, radius %s: t = %s, at %s.'
                     % (numbers[id(sphere)], _point(sphere.center), _number(sphere.radius),
                        _number(sphere_intersection_t(ray, sphere)), _point(point)))
    hit = nearest_intersection(met, ray.pt)
    if hit is None:
        seen = Color(*cast.BACKGROUND)
        lines.append('3. It meets no sphere: the background, white %s.' % _color(seen))
        return lines + _written(seen)

    # 3. The nearest, N and p_e (cast_ray)
    sphere, hit_point = hit
    finish = sphere.finish
    lines.append('3. The nearest: sphere %d, at %s, %s from the eye.'
                 % (numbers[id(sphere)], _point(hit_point),
                    _number(length_vector(vector_from_to(ray.pt, hit_point)))))
    normal = sphere_normal_at_point(sphere, hit_point)
    offset = like(SURFACE_OFFSET, normal.x)
    p_e = translate_point(hit_point, scale_vector(normal, offset))
    lines.append('4. N = sphere_normal_at_point(sphere, point) = %s; '
                 'p_e = point + 0.01 N = %s.' % (_vector(normal), _point(p_e)))

    # 5. Ambient
    red = product(sphere.color.r, finish.ambient, ambient.r)
    green = product(sphere.color.g, finish.ambient, ambient.g)
    blue = product(sphere.color.b, finish.ambient, ambient.b)
    lines.append('5. Ambient: sphere colour %s x finish ambient %s x ambient light %s = %s.'
                 % (_color(sphere.color), _number(finish.ambient), _color(ambient),
                    _triple(red, green, blue)))

    # 6. The light's side
    l_dir = normalize_vector(vector_from_to(p_e, light.pt))
    l_dot_n = dot_vector(normal, l_dir)
    lines.append('6. L_dir = normalize(vector_from_to(p_e, light)) = %s; L_dot_N = N . L_dir = %s.'
                 % (_vector(l_dir), _number(l_dot_n)))
    lit = l_dot_n > 0.0
    if not lit:
        lines.append('   L_dot_N is not positive: the light is on the other side of the '
                     'surface, so no diffuse or specular light.')
    else:
        # 7. The shadow test (in_shadow)
        lit, shadow_lines = _shadow(p_e, l_dir, light.pt, spheres, sphere, numbers)
        lines += shadow_lines
    if lit:
        # 8. Diffuse
        diffuse = (product(l_dot_n, light.color.r, sphere.color.r, finish.diffuse),
                   product(l_dot_n, light.color.g, sphere.color.g, finish.diffuse),
                   product(l_dot_n, light.color.b, sphere.color.b, finish.diffuse))
        red, green, blue = red + diffuse[0], green + diffuse[1], blue + diffuse[2]
        lines.append('8. Diffuse: L_dot_N %s x light colour %s x sphere colour %s x '
                     'finish diffuse %s = %s.'
                     % (_number(l_dot_n), _color(light.color), _color(sphere.color),
                        _number(finish.diffuse), _triple(*diffuse)))
        # 9. Specular
        highlight = specular_highlight(l_dir, l_dot_n, normal, eye, p_e, finish.roughness)
        lines += _specular_lines(l_dir, l_dot_n, normal, eye, p_e, finish, highlight)
        if highlight > 0.0:
            specular = (product(light.color.r, finish.specular, highlight),
                        product(light.color.g, finish.specular, highlight),
                        product(light.color.b, finish.specular, highlight))
            red, green, blue = red + specular[0], green + specular[1], blue + specular[2]
            lines.append('   light colour %s x finish specular %s x %s = %s.'
                         % (_color(light.color), _number(finish.specular),
                            _number(highlight), _triple(*specular)))
    seen = Color(red, green, blue)
    lines.append('10. The colour: ambient%s = %s.'
                 % (' + diffuse + specular' if lit else '', _color(seen)))
    return lines + _written(seen)


def _shadow(p_e, l_dir, light_point, spheres, own, numbers):
    """Return (lit, lines) of the shadow test from p_e towards the light,
    as cast.in_shadow decides it (own, the sphere p_e lies on, is not
    tested): the first sphere that blocks, if any."""
    distance = length_vector(vector_from_to(p_e, light_point))
    lines = ['7. Shadow: a ray from p_e along L_dir; the light is %s away. '
             'Another sphere blocks it when the ray meets it closer than that '
             '(the sphere p_e lies on is not tested).' % _number(distance)]
    for sphere in spheres:
        if sphere is own or not blocks(sphere, p_e, l_dir, light_point, distance):
            continue
        lines.append('   sphere %d, centre %s, radius %s, blocks the light: in shadow, so '
                     'no diffuse or specular light.'
                     % (numbers[id(sphere)], _point(sphere.center), _number(sphere.radius)))
        return False, lines
    lines.append('   no other sphere blocks it: lit.')
    return True, lines


def _specular_lines(l_dir, l_dot_n, normal, eye, p_e, finish, highlight):
    """Return the lines of the specular step, its vectors computed as
    cast.specular_highlight computes them."""
    if not finish.roughness > 0.0:
        return ['9. Specular: roughness %s is not positive: no highlight.'
                % _number(finish.roughness)]
    reflection = difference_vector(l_dir, scale_vector(normal, 2 * l_dot_n))
    v_dir = normalize_vector(vector_from_to(eye, p_e))
    intensity = dot_vector(reflection, v_dir)
    lines = ['9. Specular: R = L_dir - (2 L_dot_N) N = %s; V_dir = normalize(vector_from_to(eye, '
             'p_e)) = %s; the specular intensity R . V_dir = %s.'
             % (_vector(reflection), _vector(v_dir), _number(intensity))]
    if not intensity > 0.0:
        lines.append('   The intensity is not positive: no highlight.')
    else:
        lines.append('   intensity ** (1 / roughness %s) = %s.'
                     % (_number(finish.roughness), _number(highlight)))
    return lines


def _written(seen):
    """Return the last line: the integers the image holds for colour seen."""
    channels = [channel_byte(value) for value in (seen.r, seen.g, seen.b)]
    return ['11. Written to the image: each channel x 255, truncated to an integer and '
            'capped to 0..255: %d %d %d.' % tuple(channels)]


def written_channels(lines):
    """Return the three integers of explain_pixel's last line."""
    return tuple(int(word) for word in lines[-1].rstrip('.').split()[-3:])


def _number(value):
    """Return a number as Python prints it."""
    return repr(value)


def _point(p):
    return '(%s, %s, %s)' % (_number(p.x), _number(p.y), _number(p.z))


def _vector(v):
    return '<%s, %s, %s>' % (_number(v.x), _number(v.y), _number(v.z))


def _color(c):
    return _triple(c.r, c.g, c.b)


def _triple(r, g, b):
    return '(%s, %s, %s)' % (_number(r), _number(g), _number(b))
