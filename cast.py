"""Casting rays into a scene of spheres and writing the image.

cast_ray is the readable teaching path: it follows the assignment's light
model (ambient, diffuse with shadows, specular) one Point and Vector at a
time. cast_all_rays casts one ray per pixel and writes a P3 image.

Beside it, the fast path: ScenePlan compiles a scene once into flat tuples,
fast_rows renders rows with the very float operations of cast_ray, straight
into an image encoding, and cast_chunks spreads blocks of rows over forked
worker processes.

Key: N is the unit normal at the hit, p_e the hit moved 0.01 along N,
L_dir the unit vector from p_e to the light, V_dir the unit vector from the
eye to p_e. Colours are floats; they become 0..255 only in the image writer.
"""

import contextlib
import os
import signal
import sys
from math import floor, inf, sqrt

from collisions import (LightBuffer, ScreenBins, find_intersection_points,
                        light_cone, nearest_root, sphere_normal_at_point)
from data import Color, Point, Ray, Vector
from image import P3_TEXT, p3_header, rows_text
from utility import collector_paused, like, product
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
    offset = like(SURFACE_OFFSET, normal.x)
    p_e = translate_point(hit_point, scale_vector(normal, offset))
    # Each term is a product of factors, as the assignment lists them;
    # utility.product gives 0 where an overflow meets a zero factor.
    r = product(sphere.color.r, finish.ambient, color.r)
    g = product(sphere.color.g, finish.ambient, color.g)
    b = product(sphere.color.b, finish.ambient, color.b)
    l_dir = normalize_vector(vector_from_to(p_e, light.pt))
    l_dot_n = dot_vector(normal, l_dir)
    if l_dot_n > 0.0 and not in_shadow(p_e, l_dir, light.pt, sphere_list):
        r += product(l_dot_n, light.color.r, sphere.color.r, finish.diffuse)
        g += product(l_dot_n, light.color.g, sphere.color.g, finish.diffuse)
        b += product(l_dot_n, light.color.b, sphere.color.b, finish.diffuse)
        highlight = specular_highlight(l_dir, l_dot_n, normal, point, p_e,
                                       finish.roughness)
        if highlight > 0.0:
            r += product(light.color.r, finish.specular, highlight)
            g += product(light.color.g, finish.specular, highlight)
            b += product(light.color.b, finish.specular, highlight)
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
    """Return the specular intensity raised to 1/roughness, or 0 when the
    reflected light points away from the eye or roughness is not positive
    (a highlight of no area)."""
    if not roughness > 0.0:
        return 0
    reflection = difference_vector(l_dir, scale_vector(normal, 2 * l_dot_n))
    v_dir = normalize_vector(vector_from_to(eye_point, p_e))
    intensity = dot_vector(reflection, v_dir)
    if not intensity > 0.0:
        return 0
    if intensity >= 1.0:  # rounding past 1 must not overflow a huge power
        return 1
    return intensity ** (1 / roughness)


# ---------------------------------------------------------------- the image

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
            on_view = Point(x, y, like(0.0, x))
            ray = Ray(eye_point, vector_from_to(eye_point, on_view))
            seen = cast_ray(ray, sphere_list, color, light, eye_point)
            row.append((seen.r, seen.g, seen.b))
        yield row


# ---------------------------------------------------------------- fast path
#
# The same computation as cast_ray, on plain floats: the scene is compiled
# once into a plan of flat tuples, whatever is the same for every primary ray
# (eye - centre and its squared length minus radius**2, the ambient term) is
# computed once per sphere, and ScreenBins, LightBuffer and light_cone leave
# out the spheres a ray cannot meet. Every float operation that reaches a pixel is the
# one cast_ray does, in the same order, so the bytes are the same; tests.py
# checks that on many rays and on whole images.

_SAFE_SQUARE = 2.2250738585072014e-308  # as in vector_math

_FEW_SPHERES = 4

# Colour products can reach nan (inf * 0) only with factors beyond this.
_COLOUR_RANGE = 1e100


class ScenePlan:
    """A scene compiled for the fast renderer: the view, the eye, the light,
    and for each sphere two tuples of floats (see _compile_sphere), with the
    culling structures. With cull=False every ray tries every sphere (to
    check the culling)."""

    def __init__(self, min_x, max_x, min_y, max_y, width, height, eye_point,
                 sphere_list, color, light, cull=True):
        with collector_paused():  # many objects, no cycles
            self.width, self.height = width, height
            self.xs, self.ys = pixel_points(min_x, max_x, min_y, max_y, width,
                                            height)
            self.scene = (eye_point, sphere_list, color, light)
            self.eye = (eye_point.x, eye_point.y, eye_point.z)
            self.light = (light.pt.x, light.pt.y, light.pt.z)
            self.light_color = (light.color.r, light.color.g, light.color.b)
            # A sphere of radius 0 is never hit: it is left out here.
            kept = [s for s in sphere_list if s.radius * s.radius > 0.0]
            tame = _within_culling_range(
                (min_x, max_x, min_y, max_y) + self.eye + self.light, kept)
            cull = cull and tame
            # Shadow rays: in a tame scene |q| <= 1e76 and a is 1 (L_dir is a
            # unit vector), so b > 1e-300 and c > 1e-150 keep q/a and c/q off
            # zero; elsewhere the early out is not taken.
            self.heading_away = (1e-300, 1e-150) if tame else (inf, inf)
            # Where a colour could overflow, a pixel that comes out nan is
            # handed to cast_ray.
            factors = [color.r, color.g, color.b,
                       light.color.r, light.color.g, light.color.b]
            for s in kept:
                factors += (s.color.r, s.color.g, s.color.b, s.finish.ambient,
                            s.finish.diffuse, s.finish.specular)
            self.careful = not all(abs(v) <= _COLOUR_RANGE for v in factors)
            compiled = [_compile_sphere(s, eye_point, color, light, cull, tame)
                        for s in kept]
            self.primary = [p for p, _ in compiled]
            self.shadow = [s for _, s in compiled]
            bounds = [(s.center.x, s.center.y, s.center.z, s.radius)
                      for s in kept]
            self.bins = ScreenBins(self.eye, self.xs, self.ys, bounds,
                                   self.primary, cull)
            # Below a few spheres, trying them all beats looking them up.
            few = len(kept) <= _FEW_SPHERES
            self.light_buffer = (LightBuffer(self.light, bounds, self.shadow)
                                 if cull and not few else None)


# Culling is exact only where the intersection's rounding stays tiny beside
# the culling margin: with every coordinate and radius within this bound no
# product in sphere_intersection_t (the largest, a * discriminant, is of the
# fourth power) can overflow, and with the eye this far off the view plane
# none of the primary rays' squared lengths can underflow.
_CULLING_RANGE = 1e75


def _within_culling_range(numbers, spheres):
    """Return True when the view, eye, light and spheres lie within the
    range where culling leaves out no sphere that the floats would hit."""
    limit = _CULLING_RANGE
    return (all(abs(number) <= limit for number in numbers)
            and abs(numbers[6]) >= 1 / limit  # the eye's z
            and all(abs(s.center.x) <= limit and abs(s.center.y) <= limit
                    and abs(s.center.z) <= limit and abs(s.radius) <= limit
                    for s in spheres))


def _compile_sphere(sphere, eye_point, color, light, cull, tame):
    """Return the two tuples the fast renderer uses for sphere.

    For primary rays: f = eye - centre, radius**2, f.f - radius**2 and the
    shading tuple: centre, the ambient term, the colour, the diffuse
    fraction, the light colour times the specular fraction, 1/roughness
    (None: no highlight), the shadow tuple and the two bounds of
    own_clearance. For shadow rays: the centre, radius**2 and, where the
    plan culls, the sphere's light_cone (else one that culls nothing)."""
    center, finish, surface = sphere.center, sphere.finish, sphere.color
    radius_squared = sphere.radius * sphere.radius
    fx = eye_point.x - center.x
    fy = eye_point.y - center.y
    fz = eye_point.z - center.z
    has_highlight = finish.roughness > 0.0 and finish.specular != 0.0
    shading = (center.x, center.y, center.z,
               surface.r * finish.ambient * color.r,
               surface.g * finish.ambient * color.g,
               surface.b * finish.ambient * color.b,
               surface.r, surface.g, surface.b, finish.diffuse,
               light.color.r * finish.specular,
               light.color.g * finish.specular,
               light.color.b * finish.specular,
               1.0 / finish.roughness if has_highlight else None)
    light_point = (light.pt.x, light.pt.y, light.pt.z)
    cone = (light_cone(light_point, (center.x, center.y, center.z), sphere.radius)
            if cull else (0.0, 0.0, 0.0, inf, 0.0))
    shadow = (center.x, center.y, center.z, radius_squared) + cone
    clearance = own_clearance(sphere) if tame else (inf, inf)
    return ((fx, fy, fz, radius_squared,
             (fx * fx + fy * fy + fz * fz) - radius_squared,
             shading + (shadow,) + clearance),
            shadow)


# Spheres whose centre coordinates and radius lie within this bound get an
# own_clearance: there every rounding error below stays under a millionth.
_CLEARANCE_RANGE = 1e9
_UNIT_ROUNDOFF = 2.0 ** -53


def own_clearance(sphere):
    """Return (least_square, least_slope) for sphere: where a point hit on
    it has |hit - centre|**2, as the fast path computes it, of at least
    least_square, and L_dir . N of at least least_slope, the shadow ray
    from p_e starts outside the sphere heading away from it. As computed,
    f . L_dir > 1e-300 and f . f - radius**2 > 1e-150 (f = p_e - centre),
    so in_shadow's test of the point's own sphere finds no hit and need
    not be made. (inf, inf): never (a centre or radius beyond 1e9).

    Why, with u the unit roundoff, s = SURFACE_OFFSET, rho = |hit - centre|
    and M the largest centre coordinate: f = (rho + s) * (unit normal) + G,
    the rounding in the normal, p_e and f giving |G| <= u (4 rho + 2 M +
    20 s). least_square makes rho >= radius - s/2, so |f| >= radius + 0.4 s
    and f . f - radius**2 >= 0.8 s radius + 0.16 s**2, beside rounding of
    at most 5u (radius + 0.4 s)**2. least_slope = 2e-14 + 5u (M + 1) / s
    makes (rho + s)(L_dir . N - 12u), the least f . L_dir, exceed 1.01 |G|."""
    center, radius = sphere.center, abs(sphere.radius)
    largest = max(abs(center.x), abs(center.y), abs(center.z))
    if not (largest <= _CLEARANCE_RANGE and radius <= _CLEARANCE_RANGE):
        return inf, inf
    least_radius = max(0.0, radius - SURFACE_OFFSET / 2)
    least_square = max(least_radius * least_radius * (1.0 + 1e-12),
                       _SAFE_SQUARE)
    return (least_square,
            2e-14 + 5.0 * _UNIT_ROUNDOFF * (largest + 1.0) / SURFACE_OFFSET)


def fast_rows(plan, start, stop, encoding):
    """Return the rows start..stop-1 of the image in encoding (image.P3_TEXT
    or image.PNG_DATA): the bytes teaching_rows gives, rendered by the fast
    path.

    This mirrors cast_ray with sphere_intersection_t, nearest_intersection
    and specular_highlight written out inline (a function call costs as much
    as the arithmetic it would save); each block names the function it
    mirrors, and vector_math's length and normalize are called only where a
    squared length leaves the range of their fast branch. Each channel
    becomes a byte as image.channel_byte makes it, as the pixel is done."""
    ex, ey, ez = plan.eye
    dz = 0.0 - ez
    dz_dz = dz * dz
    light_buffer = plan.light_buffer
    every_sphere = (plan.shadow,)
    away_b, away_c = plan.heading_away
    careful = plan.careful
    lx, ly, lz = plan.light
    light_r, light_g, light_b = plan.light_color
    tokens = encoding.tokens
    top, bottom = tokens[255], tokens[0]
    white = top * 3
    dxs = [x - ex for x in plan.xs]
    dx_dxs = [dx * dx for dx in dxs]
    out = []
    append = out.append
    for j, pixels in zip(range(start, stop), plan.bins.rows(start, stop)):
        if encoding.row_start is not None:
            append(encoding.row_start)
        dy = plan.ys[j] - ey
        dy_dy = dy * dy
        for dx, dx_dx, candidates in zip(dxs, dx_dxs, pixels):
            if candidates is None:
                append(white)
                continue
            a = dx_dx + dy_dy + dz_dz
            if not a > 0.0:
                append(white)
                continue
            # nearest_intersection over sphere_intersection_t
            hit = None
            for fx, fy, fz, radius_squared, c, s in candidates:
                b = fx * dx + fy * dy + fz * dz
                k = b / a
                qx, qy, qz = fx - dx * k, fy - dy * k, fz - dz * k
                discriminant = radius_squared - (qx * qx + qy * qy + qz * qz)
                if discriminant < 0.0:
                    continue
                root = sqrt(a * discriminant)  # collisions.nearest_root
                q = -(b + root) if b >= 0.0 else root - b
                if q == 0.0:
                    t = 0.0
                else:
                    near, far = c / q, q / a
                    if far < near:
                        near, far = far, near
                    if near >= 0.0:
                        t = near
                    elif far >= 0.0:
                        t = far
                    else:
                        continue
                px, py, pz = ex + dx * t, ey + dy * t, ez + dz * t
                if hit is None:
                    # The first hit needs no distance unless another follows.
                    hit, hit_distance = s, None
                    hx, hy, hz = px, py, pz
                    continue
                if hit_distance is None:
                    hit_distance = _distance(hx - ex, hy - ey, hz - ez)
                distance = _distance(px - ex, py - ey, pz - ez)
                if distance < hit_distance:
                    hit, hit_distance = s, distance
                    hx, hy, hz = px, py, pz
            if hit is None:
                append(white)
                continue
            (cx, cy, cz, r, g, b, surface_r, surface_g, surface_b, diffuse,
             specular_r, specular_g, specular_b, exponent, own,
             least_square, least_slope) = hit
            # sphere_normal_at_point, then p_e
            nx, ny, nz = hx - cx, hy - cy, hz - cz
            normal_square = nx * nx + ny * ny + nz * nz
            if _SAFE_SQUARE <= normal_square < inf:
                inverse = 1.0 / sqrt(normal_square)
                nx, ny, nz = nx * inverse, ny * inverse, nz * inverse
            else:
                nx, ny, nz = _unit(nx, ny, nz)
            pex = hx + nx * SURFACE_OFFSET
            pey = hy + ny * SURFACE_OFFSET
            pez = hz + nz * SURFACE_OFFSET
            # L_dir and the distance to the light
            tx, ty, tz = lx - pex, ly - pey, lz - pez
            square = tx * tx + ty * ty + tz * tz
            if _SAFE_SQUARE <= square < inf:
                light_distance = sqrt(square)
                inverse = 1.0 / light_distance
                ux, uy, uz = tx * inverse, ty * inverse, tz * inverse
            else:
                light_distance = length_vector(Vector(tx, ty, tz))
                ux, uy, uz = _unit(tx, ty, tz)
            l_dot_n = nx * ux + ny * uy + nz * uz
            # in_shadow over sphere_intersection_t. (Each test is written
            # so that its jump is short: a float comparison before a long
            # jump is not specialized, and costs several times as much.)
            if not l_dot_n > 0.0:
                blocked = True
            else:
                blocked = False
                a = None  # L_dir . L_dir, once a test needs it
                groups = (every_sphere if light_buffer is None else
                          light_buffer.candidates(pex, pey, pez) or every_sphere)
                for group in groups:
                    for shadow in group:
                        (sx, sy, sz, radius_squared,
                         mx, my, mz, limit, reach) = shadow
                        if shadow is own:
                            if (l_dot_n >= least_slope
                                    and least_square <= normal_square < inf):
                                continue  # see own_clearance
                        elif (light_distance < reach
                                and ux * mx + uy * my + uz * mz > limit):
                            # Outside the sphere's light_cone (p_e lies on
                            # its own sphere, so inside that one's cone).
                            continue
                        fx, fy, fz = pex - sx, pey - sy, pez - sz
                        b_s = fx * ux + fy * uy + fz * uz
                        c_s = (fx * fx + fy * fy + fz * fz) - radius_squared
                        if b_s > away_b and c_s > away_c:
                            # From outside (c > 0), heading away from the
                            # centre (b > 0): both roots are negative, and
                            # the plan's thresholds keep c/q and q/a from
                            # rounding to zero. As computed, no hit.
                            continue
                        if a is None:
                            a = ux * ux + uy * uy + uz * uz
                        if not a > 0.0:
                            continue  # no direction: in_shadow finds nothing
                        k = b_s / a
                        qx, qy, qz = fx - ux * k, fy - uy * k, fz - uz * k
                        discriminant = radius_squared - (qx * qx + qy * qy
                                                         + qz * qz)
                        if discriminant < 0.0:
                            continue
                        t = nearest_root(a, b_s, c_s, discriminant)
                        if t is None:
                            continue
                        if _distance((pex + ux * t) - pex, (pey + uy * t) - pey,
                                     (pez + uz * t) - pez) < light_distance:
                            blocked = True
                            break
                    if blocked:
                        break
            if not blocked:
                r += l_dot_n * light_r * surface_r * diffuse
                g += l_dot_n * light_g * surface_g * diffuse
                b += l_dot_n * light_b * surface_b * diffuse
                if exponent is not None:
                    # specular_highlight
                    twice = 2.0 * l_dot_n
                    vx, vy, vz = pex - ex, pey - ey, pez - ez
                    square = vx * vx + vy * vy + vz * vz
                    if _SAFE_SQUARE <= square < inf:
                        inverse = 1.0 / sqrt(square)
                        vx, vy, vz = vx * inverse, vy * inverse, vz * inverse
                    else:
                        vx, vy, vz = _unit(vx, vy, vz)
                    intensity = ((ux - nx * twice) * vx + (uy - ny * twice) * vy
                                 + (uz - nz * twice) * vz)
                    if intensity > 0.0:
                        highlight = (1.0 if intensity >= 1.0
                                     else intensity ** exponent)
                        r += specular_r * highlight
                        g += specular_g * highlight
                        b += specular_b * highlight
            if careful and (r != r or g != g or b != b):
                # A colour overflowed into nan (inf * 0): cast_ray's
                # utility.product knows better, and so few pixels go there
                # that its cost does not matter.
                r, g, b = _cast_ray_pixel(plan, dx, dy, dz)
            # image.channel_byte. Float constants and math.floor keep each
            # step on the interpreter's fast float paths, where a float met
            # with an int, and int(), take slow general ones (floor is int
            # for these positive values).
            r, g, b = r * 255.0, g * 255.0, b * 255.0
            append(tokens[floor(r)] if 0.0 < r < 255.0
                   else top if r >= 255.0 else bottom)
            append(tokens[floor(g)] if 0.0 < g < 255.0
                   else top if g >= 255.0 else bottom)
            append(tokens[floor(b)] if 0.0 < b < 255.0
                   else top if b >= 255.0 else bottom)
    return encoding.join(out)


def _cast_ray_pixel(plan, dx, dy, dz):
    """Return what cast_ray gives as (r, g, b) for the primary ray with
    direction (dx, dy, dz)."""
    eye_point, sphere_list, color, light = plan.scene
    seen = cast_ray(Ray(eye_point, Vector(dx, dy, dz)), sphere_list, color,
                    light, eye_point)
    return seen.r, seen.g, seen.b


def _distance(x, y, z):
    """Return vector_math.length_vector of (x, y, z)."""
    square = x * x + y * y + z * z
    if _SAFE_SQUARE <= square < inf:
        return sqrt(square)
    return length_vector(Vector(x, y, z))


def _unit(x, y, z):
    """Return vector_math.normalize_vector of (x, y, z) as a tuple."""
    unit = normalize_vector(Vector(x, y, z))
    return unit.x, unit.y, unit.z


# ---------------------------------------------------------------- all rays

# Rows go to worker processes in chunks of about this many pixels; an image
# smaller than two chunks is rendered in this process.
_CHUNK_PIXELS = 4096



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
            output.write(rows_text([row]))
        return
    plan = ScenePlan(min_x, max_x, min_y, max_y, width, height, eye_point,
                     sphere_list, color, light)
    for _, text in cast_chunks(plan, P3_TEXT, jobs):
        output.write(text)


def cast_chunks(plan, encoding, jobs=None):
    """Yield (rows done, the rows in encoding) for the plan's image in blocks
    of rows, in order, rendered by jobs processes (None: one per core).

    Block n is rendered by process n % jobs: this one renders its share
    while forked workers render theirs and send them back through pipes.
    A worker that dies leaves its blocks to this process."""
    rows_per_chunk = max(1, _CHUNK_PIXELS // max(1, plan.width))
    chunks = [(start, min(start + rows_per_chunk, plan.height))
              for start in range(0, plan.height, rows_per_chunk)]
    jobs = min(available_cores() if jobs is None else jobs, len(chunks))
    if not hasattr(os, 'fork'):
        jobs = 1
    workers = _fork_workers(plan, chunks, jobs, encoding) if jobs > 1 else []
    try:
        for number, (start, stop) in enumerate(chunks):
            worker = workers[number % jobs - 1] if number % jobs else None
            data = worker.receive() if worker else None
            if data is None:
                data = fast_rows(plan, start, stop, encoding)
            yield stop, data
    finally:
        # A second Ctrl-C or SIGTERM must not cut the cleanup short and
        # leave workers running: they wait until every worker is reaped.
        with _signals_held():
            for worker in workers:
                worker.stop()


class _Worker:
    """A forked process that renders every jobs-th block of rows from its
    first and writes each, encoded, to a pipe: a kind byte (b's' for text,
    b'b' for bytes), eight bytes of length, the data."""

    def __init__(self, plan, chunks, first, jobs, encoding):
        read_end, write_end = os.pipe()
        # The worker ignores Ctrl-C (its parent handles it) and dies quietly
        # on SIGTERM; it has these from the fork on.
        previous = _set_signals(signal.SIG_IGN, signal.SIG_DFL)
        self.pid = None
        try:
            self.pid = os.fork()
        finally:
            if self.pid != 0 and previous[0] is not None:
                _set_signals(*previous)
        if self.pid == 0:
            os.close(read_end)
            status = 1
            try:
                with os.fdopen(write_end, 'wb') as pipe:
                    for start, stop in chunks[first::jobs]:
                        data = fast_rows(plan, start, stop, encoding)
                        kind = b's' if isinstance(data, str) else b'b'
                        if kind == b's':
                            data = data.encode('ascii')
                        pipe.write(kind + len(data).to_bytes(8, 'big') + data)
                status = 0
            except BaseException:  # a closed pipe or a signal: just stop
                pass
            finally:
                os._exit(status)
        os.close(write_end)
        self.pipe = os.fdopen(read_end, 'rb')
        self.alive = True

    def receive(self):
        """Return the next block, or None when the worker is gone."""
        if not self.alive:
            return None
        head = self.pipe.read(9)
        size = int.from_bytes(head[1:], 'big') if len(head) == 9 else -1
        data = self.pipe.read(size) if size >= 0 else b''
        if len(data) != size:
            self.stop()
            return None
        return data.decode('ascii') if head[:1] == b's' else data

    def stop(self):
        """End the worker, if it runs, and reap it."""
        if self.alive:
            self.alive = False
            self.pipe.close()
            with contextlib.suppress(OSError):
                os.kill(self.pid, signal.SIGTERM)
        with contextlib.suppress(OSError):
            os.waitpid(self.pid, 0)
            self.pid = None


def _fork_workers(plan, chunks, jobs, encoding):
    """Return jobs - 1 workers for blocks 1.. of every jobs."""
    workers = []
    try:
        for first in range(1, jobs):
            workers.append(_Worker(plan, chunks, first, jobs, encoding))
    except BaseException:
        for worker in workers:
            worker.stop()
        raise
    return workers


@contextlib.contextmanager
def _signals_held():
    """Hold back SIGINT and SIGTERM for the block (where the system can)."""
    held = {signal.SIGINT, signal.SIGTERM}
    if not hasattr(signal, 'pthread_sigmask'):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


def _set_signals(interrupt, terminate):
    """Set the SIGINT and SIGTERM handlers; return the previous ones (None
    outside the main thread, where they cannot be set)."""
    try:
        return (signal.signal(signal.SIGINT, interrupt),
                signal.signal(signal.SIGTERM, terminate))
    except ValueError:
        return None, None


def available_cores():
    """Return the number of cores this process may run on."""
    if hasattr(os, 'sched_getaffinity'):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1
