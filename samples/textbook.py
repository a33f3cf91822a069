"""A textbook ray caster, the baseline samples/bench.py measures against.

    python samples/textbook.py SCENE     # writes image.ppm, default view

It is written the way the fastest public solutions of the assignment are:
floats, the assignment's steps as functions (the intersection, the
nearest hit, the normal, the shadow test, the colour), vectors as tuples
rather than objects, the textbook quadratic formula, one pixel at a time
into one list of text. It takes the default eye, view, light and ambient,
and nothing of this project, so that its time is a fair yardstick: a
change in the machine's load slows it as it slows the project.
"""

import sys
from math import sqrt

EYE = (0.0, 0.0, -14.0)
VIEW = (-10.0, 10.0, -7.5, 7.5, 512, 384)
LIGHT, LIGHT_COLOR = (-100.0, 100.0, -100.0), (1.5, 1.5, 1.5)
AMBIENT = (1.0, 1.0, 1.0)


def dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def minus(u, v):
    return (u[0] - v[0], u[1] - v[1], u[2] - v[2])


def along(p, d, t):
    return (p[0] + d[0] * t, p[1] + d[1] * t, p[2] + d[2] * t)


def normalize(v):
    length = sqrt(dot(v, v))
    return (v[0] / length, v[1] / length, v[2] / length)


def intersection_t(origin, direction, sphere):
    """The nearest t >= 0 where the ray meets the sphere, or None."""
    center, radius = sphere[0], sphere[1]
    a = dot(direction, direction)
    to_origin = minus(origin, center)
    b = 2.0 * dot(direction, to_origin)
    c = dot(to_origin, to_origin) - radius * radius
    discriminant = b * b - 4.0 * a * c
    if discriminant < 0.0:
        return None
    root = sqrt(discriminant)
    near = (-b - root) / (2.0 * a)
    if near >= 0.0:
        return near
    far = (-b + root) / (2.0 * a)
    return far if far >= 0.0 else None


def nearest(origin, direction, spheres):
    """The nearest sphere the ray meets and the point, or None."""
    found, best = None, None
    for sphere in spheres:
        t = intersection_t(origin, direction, sphere)
        if t is not None:
            point = along(origin, direction, t)
            distance = sqrt(dot(minus(point, origin), minus(point, origin)))
            if best is None or distance < best:
                found, best = (sphere, point), distance
    return found


def in_shadow(p_e, l_dir, light_distance, spheres, own):
    for sphere in spheres:
        if sphere is not own:
            t = intersection_t(p_e, l_dir, sphere)
            if t is not None and t < light_distance:
                return True
    return False


def cast_ray(origin, direction, spheres):
    """The colour the ray sees."""
    found = nearest(origin, direction, spheres)
    if found is None:
        return (1.0, 1.0, 1.0)
    sphere, point = found
    center, radius, color, (ambient, diffuse, specular, roughness) = sphere
    normal = normalize(minus(point, center))
    p_e = along(point, normal, 0.01)
    red = color[0] * ambient * AMBIENT[0]
    green = color[1] * ambient * AMBIENT[1]
    blue = color[2] * ambient * AMBIENT[2]
    to_light = minus(LIGHT, p_e)
    light_distance = sqrt(dot(to_light, to_light))
    l_dir = normalize(to_light)
    l_dot_n = dot(normal, l_dir)
    if l_dot_n > 0.0 and not in_shadow(p_e, l_dir, light_distance, spheres, sphere):
        red += l_dot_n * LIGHT_COLOR[0] * color[0] * diffuse
        green += l_dot_n * LIGHT_COLOR[1] * color[1] * diffuse
        blue += l_dot_n * LIGHT_COLOR[2] * color[2] * diffuse
        reflection = minus(l_dir, along((0.0, 0.0, 0.0), normal, 2.0 * l_dot_n))
        v_dir = normalize(minus(p_e, origin))
        intensity = dot(reflection, v_dir)
        if intensity > 0.0 and roughness > 0.0:
            shine = specular * intensity ** (1.0 / roughness)
            red += LIGHT_COLOR[0] * shine
            green += LIGHT_COLOR[1] * shine
            blue += LIGHT_COLOR[2] * shine
    return (red, green, blue)


def read_spheres(path):
    spheres = []
    with open(path) as stream:
        for line in stream:
            n = [float(word) for word in line.split()]
            if len(n) == 11:
                spheres.append(((n[0], n[1], n[2]), n[3], (n[4], n[5], n[6]),
                                (n[7], n[8], n[9], n[10])))
    return spheres


def render(spheres, view=VIEW):
    """The P3 text of the scene."""
    min_x, max_x, min_y, max_y, width, height = view
    dx, dy = (max_x - min_x) / width, (max_y - min_y) / height
    out = ['P3\n%d %d\n255\n' % (width, height)]
    for j in range(height):
        y = max_y - j * dy
        for i in range(width):
            red, green, blue = cast_ray(EYE, minus((min_x + i * dx, y, 0.0), EYE), spheres)
            red, green, blue = int(red * 255), int(green * 255), int(blue * 255)
            out.append('%d\n%d\n%d\n' % (min(255, red), min(255, green), min(255, blue)))
    return ''.join(out)


if __name__ == '__main__':
    with open('image.ppm', 'w') as image:
        image.write(render(read_spheres(sys.argv[1])))
