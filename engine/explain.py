"""One pixel, explained: the assignment's steps for it, in its own words,
with the numbers this program computes.

    python ray_caster.py SCENE [flags] --explain COLUMN ROW

explain_pixel returns the lines: the ray, every sphere it meets (t and
the point), the nearest, N, p_e, the ambient term, L_dir and L_dot_N, the
shadow test (and the sphere that blocks), the diffuse and specular terms,
the colour, and the three integers the image holds for the pixel. Each
number is computed by the function of cast.py that cast_ray calls for that
step (nearest_intersection, off_surface, ambient_term, light_direction,
blocker, diffuse_term, specular_highlight, specular_term, add_colors), in
cast_ray's order, so that its colour is cast_ray's by construction and its
integers are the renderer's bytes (a test checks every pixel of small
images). Numbers are printed as Python prints them (repr): the shortest
text that reads back as the same double.

Key: N is the unit normal at the hit, p_e the hit moved 0.01 along N, L_dir
the unit vector from p_e to the light, V_dir the unit vector from the eye
to p_e, R the reflected light.
"""

import cast
from collisions import (find_intersection_points, sphere_intersection_t,
                        sphere_normal_at_point)
from data import Color
from vector_math import dot_vector, length_vector, vector_from_to

from .scene import teaching


def explain_pixel(scene, column, row, moved=False, made=None):
    """Return the lines that explain pixel (column, row) of scene (a
    scene.Scene: the scene as both renderers take it); moved: the scene
    was rebuilt from its decimal text (exact.prepare), which the lines
    say; made: the three integers the program's image holds for the pixel
    (render.pixel_channels), which a last line gives where they are not
    cast.py's (a decision its doubles cannot settle, decided exactly).
    column and row count from 0 at the top left and lie in the view."""
    width, height = scene.view[4:]
    eye, spheres, ambient, light = teaching(scene)
    numbers = {id(sphere): index for index, sphere in enumerate(spheres, 1)}
    lines = ['Pixel (%d, %d): column %d of 0..%d, row %d of 0..%d (from the top left).'
             % (column, row, column, width - 1, row, height - 1)]
    if moved:
        lines.append('The scene was rebuilt from its decimal text (exact.py: moved so that the '
                     'eye is at the origin, the view plane at z = %s, or its colours brought '
                     'near 1): the numbers below are the rebuilt scene\'s.'
                     % _number(scene.plane_z))
    ray, hit = _ray_lines(lines, scene.view, column, row, eye, scene.plane_z, spheres,
                          numbers)
    if hit is None:
        seen = Color(*cast.BACKGROUND)
        lines.append('3. It meets no sphere: the background, white %s.' % _color(seen))
    else:
        seen = _light_lines(lines, ray, hit, eye, spheres, ambient, light, numbers)
    lines += _written(seen)
    if made is not None and tuple(made) != written_channels(lines):
        lines.append('12. The program decides this pixel exactly from the scene\'s text '
                     'instead: a decision above lies within the rounding of its doubles '
                     '(engine/decide.py), and exactly it goes the other way. The image '
                     'holds %d %d %d.' % tuple(made))
    return lines


def _ray_lines(lines, view, column, row, eye, plane_z, spheres, numbers):
    """Add the lines of the ray through pixel (column, row) and the spheres
    it meets (steps 1 and 2) to lines; return the ray and the nearest hit
    (None: it meets none), as cast_all_rays and cast_ray find them."""
    min_x, max_x, min_y, max_y, width, height = view
    # 1. The ray (cast_all_rays)
    x, y = cast.pixel_point(*view, column, row)
    on_view = cast.view_point(x, y, plane_z)
    ray = cast.eye_ray(eye, on_view)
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
    return ray, cast.nearest_intersection(met, ray.pt)


def _light_lines(lines, ray, hit, eye, spheres, ambient, light, numbers):
    """Add the lines of the nearest hit's light (steps 3 to 10) to lines;
    return the colour, as cast_ray makes it."""
    # 3. The nearest, N and p_e (cast_ray)
    sphere, hit_point = hit
    finish = sphere.finish
    lines.append('3. The nearest: sphere %d, at %s, %s from the eye.'
                 % (numbers[id(sphere)], _point(hit_point),
                    _number(length_vector(vector_from_to(ray.pt, hit_point)))))
    normal = sphere_normal_at_point(sphere, hit_point)
    p_e = cast.off_surface(hit_point, normal)
    lines.append('4. N = sphere_normal_at_point(sphere, point) = %s; '
                 'p_e = point + 0.01 N = %s.' % (_vector(normal), _point(p_e)))

    # 5. Ambient
    seen = cast.ambient_term(sphere, ambient)
    lines.append('5. Ambient: sphere colour %s x finish ambient %s x ambient light %s = %s.'
                 % (_color(sphere.color), _number(finish.ambient), _color(ambient),
                    _color(seen)))

    # 6. The light's side
    l_dir = cast.light_direction(p_e, light)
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
        diffuse = cast.diffuse_term(l_dot_n, light, sphere)
        seen = cast.add_colors(seen, diffuse)
        lines.append('8. Diffuse: L_dot_N %s x light colour %s x sphere colour %s x '
                     'finish diffuse %s = %s.'
                     % (_number(l_dot_n), _color(light.color), _color(sphere.color),
                        _number(finish.diffuse), _color(diffuse)))
        # 9. Specular
        highlight = cast.specular_highlight(l_dir, l_dot_n, normal, eye, p_e,
                                            finish.roughness)
        lines += _specular_lines(l_dir, l_dot_n, normal, eye, p_e, finish, highlight)
        if highlight > 0.0:
            specular = cast.specular_term(light, finish, highlight)
            seen = cast.add_colors(seen, specular)
            lines.append('   light colour %s x finish specular %s x %s = %s.'
                         % (_color(light.color), _number(finish.specular),
                            _number(highlight), _color(specular)))
    lines.append('10. The colour: ambient%s = %s.'
                 % (' + diffuse + specular' if lit else '', _color(seen)))
    return seen


def _shadow(p_e, l_dir, light_point, spheres, own, numbers):
    """Return (lit, lines) of the shadow test from p_e towards the light,
    as cast.in_shadow decides it (own, the sphere p_e lies on, is not
    tested): the first sphere that blocks, if any."""
    lines = ['7. Shadow: a ray from p_e along L_dir; the light is %s away. '
             'Another sphere blocks it when the ray meets it closer than that '
             '(the sphere p_e lies on is not tested).'
             % _number(cast.light_distance(p_e, light_point))]
    sphere = cast.blocker(p_e, l_dir, light_point, spheres, own)
    if sphere is None:
        lines.append('   no other sphere blocks it: lit.')
        return True, lines
    lines.append('   sphere %d, centre %s, radius %s, blocks the light: in shadow, so '
                 'no diffuse or specular light.'
                 % (numbers[id(sphere)], _point(sphere.center), _number(sphere.radius)))
    return False, lines


def _specular_lines(l_dir, l_dot_n, normal, eye, p_e, finish, highlight):
    """Return the lines of the specular step, its vectors computed by the
    functions cast.specular_highlight calls."""
    if not finish.roughness > 0.0:
        return ['9. Specular: roughness %s is not positive: no highlight.'
                % _number(finish.roughness)]
    reflected = cast.reflection(l_dir, l_dot_n, normal)
    v_dir = cast.view_direction(eye, p_e)
    intensity = dot_vector(reflected, v_dir)
    lines = ['9. Specular: R = L_dir - (2 L_dot_N) N = %s; V_dir = normalize(vector_from_to(eye, '
             'p_e)) = %s; the specular intensity R . V_dir = %s.'
             % (_vector(reflected), _vector(v_dir), _number(intensity))]
    if not intensity > 0.0:
        lines.append('   The intensity is not positive: no highlight.')
    else:
        lines.append('   intensity ** (1 / roughness %s) = %s.'
                     % (_number(finish.roughness), _number(highlight)))
    return lines


def _written(seen):
    """Return the last line: the integers the image holds for colour seen."""
    channels = [cast.channel_integer(value) for value in (seen.r, seen.g, seen.b)]
    return ['11. Written to the image: each channel x 255, truncated to an integer and '
            'capped to 0..255: %d %d %d.' % tuple(channels)]


def written_channels(lines):
    """Return the three integers of explain_pixel's last line (the image's)."""
    return tuple(int(word) for word in lines[-1].rstrip('.').split()[-3:])


def _number(value):
    """Return a number as Python prints it."""
    return repr(value)


def _point(p):
    return '(%s, %s, %s)' % (_number(p.x), _number(p.y), _number(p.z))


def _vector(v):
    return '<%s, %s, %s>' % (_number(v.x), _number(v.y), _number(v.z))


def _color(c):
    return '(%s, %s, %s)' % (_number(c.r), _number(c.g), _number(c.b))
