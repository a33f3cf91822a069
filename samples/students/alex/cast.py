from data import *
from vector_math import *
from collisions import *

def distance(p1, p2):
    return length_vector(vector_from_to(p1, p2))

def closest(intersections, point):
    best = intersections[0]
    for pair in intersections:
        if distance(point, pair[1]) < distance(point, best[1]):
            best = pair
    return best

def cast_ray(ray, sphere_list, color, light, point):
    hits = find_intersection_points(sphere_list, ray)
    if hits == []:
        return Color(1.0, 1.0, 1.0)
    sphere, hit = closest(hits, ray.pt)
    r = sphere.color.r * sphere.finish.ambient * color.r
    g = sphere.color.g * sphere.finish.ambient * color.g
    b = sphere.color.b * sphere.finish.ambient * color.b

    N = sphere_normal_at_point(sphere, hit)
    pe = translate_point(hit, scale_vector(N, 0.01))
    L_dir = normalize_vector(vector_from_to(pe, light.pt))
    L_dot_N = dot_vector(N, L_dir)
    if L_dot_N > 0 and not shadowed(pe, L_dir, light, sphere_list):
        r += L_dot_N * light.color.r * sphere.color.r * sphere.finish.diffuse
        g += L_dot_N * light.color.g * sphere.color.g * sphere.finish.diffuse
        b += L_dot_N * light.color.b * sphere.color.b * sphere.finish.diffuse
        reflection = difference_vector(L_dir, scale_vector(N, 2 * L_dot_N))
        V_dir = normalize_vector(vector_from_to(point, pe))
        intensity = dot_vector(reflection, V_dir)
        if intensity > 0:
            amount = intensity ** (1 / sphere.finish.roughness)
            r += light.color.r * sphere.finish.specular * amount
            g += light.color.g * sphere.finish.specular * amount
            b += light.color.b * sphere.finish.specular * amount
    return Color(r, g, b)

def shadowed(pe, L_dir, light, sphere_list):
    to_light = distance(pe, light.pt)
    for sphere, hit in find_intersection_points(sphere_list, Ray(pe, L_dir)):
        if distance(pe, hit) < to_light:
            return True
    return False

def convert(value):
    return min(int(value * 255), 255)

def cast_all_rays(min_x, max_x, min_y, max_y, width, height, eye_point, sphere_list,
                  color, light):
    dx = (max_x - min_x) / float(width)
    dy = (max_y - min_y) / float(height)
    for j in range(height):
        y = max_y - j * dy
        for i in range(width):
            x = min_x + i * dx
            ray = Ray(eye_point, vector_from_to(eye_point, Point(x, y, 0.0)))
            c = cast_ray(ray, sphere_list, color, light, eye_point)
            print(convert(c.r), convert(c.g), convert(c.b))
