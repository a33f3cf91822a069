"""Casting rays into a scene of spheres and writing the image.

cast_ray is the readable teaching path: it follows the assignment's light
model (ambient, diffuse with shadows, specular) one Point and Vector at a
time. cast_all_rays casts one ray per pixel and writes a P3 image.

Key: N is the unit normal at the hit, p_e the hit moved 0.01 along N,
L_dir the unit vector from p_e to the light, V_dir the unit vector from the
eye to p_e. Colours are floats; they become 0..255 only in the image writer.
"""

import multiprocessing
import os
import signal
import sys
from math import inf, sqrt

from collisions import (LightBuffer, ScreenBins, find_intersection_points,
                        sphere_normal_at_point)
from data import Color, Point, Ray, Vector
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


# ---------------------------------------------------------------- fast path
#
# The same computation as cast_ray, on plain floats: the scene is compiled
# once into a plan of flat tuples, whatever is the same for every primary ray
# (eye - centre and its squared length minus radius**2, the ambient term) is
# computed once per sphere, and ScreenBins and LightBuffer leave out the
# spheres a ray cannot meet. Every float operation that reaches a pixel is the
# one cast_ray does, in the same order, so the bytes are the same; tests.py
# checks that on many rays and on whole images.

_SAFE_SQUARE = 2.2250738585072014e-308  # as in vector_math


class ScenePlan:
    """A scene compiled for the fast renderer: the view, the eye, the light
    and for each sphere a tuple of floats (see _compile_sphere). With
    cull=False every ray tries every sphere (to check the culling)."""

    def __init__(self, min_x, max_x, min_y, max_y, width, height, eye_point,
                 sphere_list, color, light, cull=True):
        self.width, self.height = width, height
        self.xs, self.ys = pixel_points(min_x, max_x, min_y, max_y, width,
                                        height)
        self.eye = (eye_point.x, eye_point.y, eye_point.z)
        self.light = (light.pt.x, light.pt.y, light.pt.z)
        self.light_color = (light.color.r, light.color.g, light.color.b)
        # A sphere of radius 0 is never hit: it is left out here.
        kept = [s for s in sphere_list if s.radius * s.radius > 0.0]
        self.spheres = [_compile_sphere(s, eye_point, color, light)
                        for s in kept]
        bounds = [(s.center.x, s.center.y, s.center.z, s.radius) for s in kept]
        self.bins = ScreenBins(self.eye, self.xs, self.ys, bounds, cull)
        self.light_buffer = LightBuffer(self.light, bounds) if cull else None


def _compile_sphere(sphere, eye_point, color, light):
    """Return the tuple of floats the fast renderer uses for sphere:
    centre, radius**2, f = eye - centre, f.f - radius**2, the ambient
    term, the colour, the diffuse fraction, the light colour times the
    specular fraction and 1/roughness (None: no highlight)."""
    center, finish, surface = sphere.center, sphere.finish, sphere.color
    radius_squared = sphere.radius * sphere.radius
    fx = eye_point.x - center.x
    fy = eye_point.y - center.y
    fz = eye_point.z - center.z
    has_highlight = finish.roughness > 0.0 and finish.specular != 0.0
    return (center.x, center.y, center.z, radius_squared, fx, fy, fz,
            (fx * fx + fy * fy + fz * fz) - radius_squared,
            surface.r * finish.ambient * color.r,
            surface.g * finish.ambient * color.g,
            surface.b * finish.ambient * color.b,
            surface.r, surface.g, surface.b, finish.diffuse,
            light.color.r * finish.specular, light.color.g * finish.specular,
            light.color.b * finish.specular,
            1.0 / finish.roughness if has_highlight else None)


def _nearest_t(fx, fy, fz, dx, dy, dz, a, radius_squared, c):
    """Return what collisions.sphere_intersection_t returns for the ray
    with direction (dx, dy, dz), a = its squared length (a > 0), from a
    point at f from the centre, c = f.f - radius**2 (radius**2 > 0)."""
    b = fx * dx + fy * dy + fz * dz
    k = b / a
    lx = fx - dx * k
    ly = fy - dy * k
    lz = fz - dz * k
    discriminant = radius_squared - (lx * lx + ly * ly + lz * lz)
    if discriminant < 0.0:
        return None
    root = sqrt(a * discriminant)
    q = -(b + root) if b >= 0.0 else root - b
    if q == 0.0:
        return 0.0
    near, far = c / q, q / a
    if far < near:
        near, far = far, near
    if near >= 0.0:
        return near
    if far >= 0.0:
        return far
    return None


def _length(x, y, z):
    """Return vector_math.length_vector of (x, y, z)."""
    square = x * x + y * y + z * z
    if _SAFE_SQUARE <= square < inf:
        return sqrt(square)
    return length_vector(Vector(x, y, z))


def _unit(x, y, z):
    """Return vector_math.normalize_vector of (x, y, z) as a tuple."""
    square = x * x + y * y + z * z
    if _SAFE_SQUARE <= square < inf:
        inverse = 1.0 / sqrt(square)
        return x * inverse, y * inverse, z * inverse
    unit = normalize_vector(Vector(x, y, z))
    return unit.x, unit.y, unit.z


def _blocked(plan, px, py, pz, ux, uy, uz, light_distance):
    """Return what cast.in_shadow returns for p_e = (px, py, pz) and
    l_dir = (ux, uy, uz): whether a sphere lies on the way to the light."""
    a = ux * ux + uy * uy + uz * uz
    if not a > 0.0:
        return False
    candidates = (None if plan.light_buffer is None
                  else plan.light_buffer.candidates(px, py, pz))
    groups = (range(len(plan.spheres)),) if candidates is None else candidates
    spheres = plan.spheres
    for group in groups:
        for index in group:
            s = spheres[index]
            fx, fy, fz = px - s[0], py - s[1], pz - s[2]
            t = _nearest_t(fx, fy, fz, ux, uy, uz, a, s[3],
                           (fx * fx + fy * fy + fz * fz) - s[3])
            if t is not None and _length((px + ux * t) - px, (py + uy * t) - py,
                                         (pz + uz * t) - pz) < light_distance:
                return True
    return False


def _shade(plan, s, px, py, pz):
    """Return what cast_ray returns, as (r, g, b), for the primary hit at
    the point (px, py, pz) on the compiled sphere s."""
    r, g, b = s[8], s[9], s[10]
    nx, ny, nz = _unit(px - s[0], py - s[1], pz - s[2])
    pex = px + nx * SURFACE_OFFSET
    pey = py + ny * SURFACE_OFFSET
    pez = pz + nz * SURFACE_OFFSET
    lx, ly, lz = plan.light
    tx, ty, tz = lx - pex, ly - pey, lz - pez
    ux, uy, uz = _unit(tx, ty, tz)
    l_dot_n = nx * ux + ny * uy + nz * uz
    if not l_dot_n > 0.0:
        return r, g, b
    if _blocked(plan, pex, pey, pez, ux, uy, uz, _length(tx, ty, tz)):
        return r, g, b
    light_r, light_g, light_b = plan.light_color
    r += l_dot_n * light_r * s[11] * s[14]
    g += l_dot_n * light_g * s[12] * s[14]
    b += l_dot_n * light_b * s[13] * s[14]
    exponent = s[18]
    if exponent is None:
        return r, g, b
    twice = 2 * l_dot_n
    ex, ey, ez = plan.eye
    vx, vy, vz = _unit(pex - ex, pey - ey, pez - ez)
    intensity = ((ux - nx * twice) * vx + (uy - ny * twice) * vy
                 + (uz - nz * twice) * vz)
    if not intensity > 0.0:
        return r, g, b
    highlight = 1.0 if intensity >= 1.0 else intensity ** exponent
    return (r + s[15] * highlight, g + s[16] * highlight,
            b + s[17] * highlight)


def fast_rows(plan, start, stop):
    """Yield the rows start..stop-1 of the image as lists of (r, g, b),
    equal to those of teaching_rows."""
    ex, ey, ez = plan.eye
    dz = 0.0 - ez
    spheres = plan.spheres
    white = BACKGROUND
    xs = plan.xs
    for j, pixels in zip(range(start, stop), plan.bins.rows(start, stop)):
        dy = plan.ys[j] - ey
        row = []
        for i, candidates in enumerate(pixels):
            if candidates is None:
                row.append(white)
                continue
            dx = xs[i] - ex
            a = dx * dx + dy * dy + dz * dz
            if not a > 0.0:
                row.append(white)
                continue
            best, best_distance = None, None
            for index in candidates:
                s = spheres[index]
                t = _nearest_t(s[4], s[5], s[6], dx, dy, dz, a, s[3], s[7])
                if t is None:
                    continue
                px, py, pz = ex + dx * t, ey + dy * t, ez + dz * t
                distance = _length(px - ex, py - ey, pz - ez)
                if best is None or distance < best_distance:
                    best, best_distance = (s, px, py, pz), distance
            row.append(white if best is None else _shade(plan, *best))
        yield row


# ---------------------------------------------------------------- all rays

# Rows go to worker processes in chunks of about this many pixels; an image
# smaller than two chunks is rendered in this process.
_CHUNK_PIXELS = 8192

_worker_plan = None  # the plan, in a worker process


def cast_all_rays(min_x, max_x, min_y, max_y, width, height, eye_point,
                  sphere_list, color, light, output=None, jobs=None,
                  teaching=False):
    """Cast a ray from eye_point through every pixel of the view rectangle
    and write the P3 image to output (standard output by default).

    jobs is the number of processes (None: one per core); teaching=True
    renders with cast_ray itself instead of the fast path (same bytes)."""
    output = sys.stdout if output is None else output
    output.write(p3_header(width, height))
    if teaching:
        for row in teaching_rows(min_x, max_x, min_y, max_y, width, height,
                                 eye_point, sphere_list, color, light):
            output.write(row_text(row))
        return
    plan = ScenePlan(min_x, max_x, min_y, max_y, width, height, eye_point,
                     sphere_list, color, light)
    for text in image_text(plan, jobs):
        output.write(text)


def image_text(plan, jobs=None):
    """Yield the P3 text of the plan's pixels (no header), in order, in
    blocks of rows, rendered by jobs processes (None: one per core)."""
    rows_per_chunk = max(1, _CHUNK_PIXELS // max(1, plan.width))
    chunks = [(start, min(start + rows_per_chunk, plan.height))
              for start in range(0, plan.height, rows_per_chunk)]
    jobs = available_cores() if jobs is None else jobs
    if jobs <= 1 or len(chunks) < 2:
        for start, stop in chunks:
            yield _chunk_text(plan, start, stop)
        return
    method = 'fork' if 'fork' in multiprocessing.get_all_start_methods() else None
    context = multiprocessing.get_context(method)
    with context.Pool(min(jobs, len(chunks)), initializer=_start_worker,
                      initargs=(plan,)) as pool:
        yield from pool.imap(_worker_chunk_text, chunks)


def available_cores():
    """Return the number of cores this process may run on."""
    if hasattr(os, 'sched_getaffinity'):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def _chunk_text(plan, start, stop):
    """Return the P3 text of rows start..stop-1."""
    return ''.join([row_text(row) for row in fast_rows(plan, start, stop)])


def _start_worker(plan):
    """Keep the plan in a new worker, which leaves Ctrl-C to its parent."""
    global _worker_plan
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _worker_plan = plan


def _worker_chunk_text(chunk):
    """Return the P3 text of a chunk of rows, in a worker."""
    return _chunk_text(_worker_plan, *chunk)
