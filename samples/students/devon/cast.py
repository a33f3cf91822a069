from data import *
from collisions import *
from vector_math import *


def squared(p, q):
    v = vector_from_to(p, q)
    return dot_vector(v, v)


def first_hit(ray, spheres):
    hits = find_intersection_points(spheres, ray)
    if not hits:
        return None
    return min(hits, key=lambda hit: squared(ray.pt, hit[1]))


def cast_ray(ray, sphere_list, color, light, point):
    hit = first_hit(ray, sphere_list)
    if hit is None:
        return Color(1.0, 1.0, 1.0)
    s, p = hit
    f = s.finish
    r = s.color.r * f.ambient * color.r
    g = s.color.g * f.ambient * color.g
    b = s.color.b * f.ambient * color.b
    n = sphere_normal_at_point(s, p)
    pe = translate_point(p, scale_vector(n, 0.01))
    l_dir = normalize_vector(vector_from_to(pe, light.pt))
    l_dot_n = dot_vector(n, l_dir)
    if l_dot_n <= 0:
        return Color(r, g, b)
    block = first_hit(Ray(pe, l_dir), sphere_list)
    if block is not None and squared(pe, block[1]) < squared(pe, light.pt):
        return Color(r, g, b)
    r += l_dot_n * light.color.r * s.color.r * f.diffuse
    g += l_dot_n * light.color.g * s.color.g * f.diffuse
    b += l_dot_n * light.color.b * s.color.b * f.diffuse
    reflect = difference_vector(l_dir, scale_vector(n, 2 * l_dot_n))
    v_dir = normalize_vector(vector_from_to(point, pe))
    spec = dot_vector(reflect, v_dir)
    if spec > 0:
        k = f.specular * spec ** (1 / f.roughness)
        r += light.color.r * k
        g += light.color.g * k
        b += light.color.b * k
    return Color(r, g, b)


def channel(value):
    return int(min(1.0, value) * 255)


def cast_all_rays(min_x, max_x, min_y, max_y, width, height, eye_point, sphere_list,
                  color, light):
    dx = (max_x - min_x) / width
    dy = (max_y - min_y) / height
    for row in range(height):
        line = []
        for col in range(width):
            target = Point(min_x + col * dx, max_y - row * dy, 0)
            c = cast_ray(Ray(eye_point, vector_from_to(eye_point, target)), sphere_list,
                         color, light, eye_point)
            line.append('%d %d %d' % (channel(c.r), channel(c.g), channel(c.b)))
        print(' '.join(line))
