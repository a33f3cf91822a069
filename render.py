"""The fast renderer: the same image as cast.cast_all_rays, many times faster.

ScenePlan compiles a scene once into flat tuples of floats, with what is
the same for every primary ray (eye - centre, its squared length less the
radius squared, the ambient term) computed once per sphere and the culling
structures of culling.py built. fast_rows renders rows with the very float
operations cast.cast_ray does, in the same order, straight into an image
encoding (image.P3_TEXT or image.PNG_DATA); tests.py checks that it gives
the teaching path's bytes on many rays and whole images. cast_chunks
spreads blocks of rows over forked worker processes.

The fast path differs from cast_ray in one way only: it leaves out work
that provably changes no pixel (the spheres culling.py rules out, the
highlight where there is none, the shadow test of a point's own sphere
where own_clearance shows it cannot hit). Where a colour could overflow
into nan (inf * 0), the pixel is handed to cast_ray itself.

Ranges: any finite scene. Culling is used where culling.within_culling_range
holds (coordinates and radii within 1e75, the eye off the view plane), the
own-sphere clearance for spheres within 1e9; elsewhere every ray tries
every sphere, as cast_ray does.

Key: d = (dx, dy, dz) is a primary ray's direction, f = origin - centre, a,
b, c the intersection's coefficients (collisions.py), u = (ux, uy, uz) is
L_dir, n = (nx, ny, nz) is N, pe = p_e, red/green/blue the colour's sums.
"""

import contextlib
import gc
import os
import signal
from collections import namedtuple
from math import floor, inf, sqrt

from cast import BACKGROUND, SURFACE_OFFSET, cast_ray, pixel_points
from collisions import nearest_root
from culling import (AWAY_LEAST_B, AWAY_LEAST_C, NO_CONE, LightBuffer,
                     ScreenBins, light_cone, own_clearance,
                     within_culling_range)
from data import Ray, Vector
from image import P3_TEXT, channel_byte, p3_header
from vector_math import SMALLEST_SAFE_SQUARE, length_vector, normalize_vector

# ---------------------------------------------------------------- the plan
#
# The plan's tuples. Each layout is named once, here: _compile_sphere writes
# its tuples out from variables of these names and fast_rows unpacks them
# into these names, in this order (system_tests.py checks both against the
# layouts). They are plain tuples, which the interpreter builds and unpacks
# fastest.

# For each primary ray's test of a sphere: f = eye - centre, radius**2,
# c = f.f - radius**2, and the sphere's Shading.
Primary = namedtuple('Primary', 'fx fy fz radius_squared c shading')

# For a lit point: the centre, the ambient term (where each channel's sum
# starts), the surface colour, the diffuse fraction, the light colour times
# the specular fraction, 1/roughness (None: no highlight), the sphere's own
# Shadow and the two bounds of culling.own_clearance.
Shading = namedtuple('Shading', 'cx cy cz ambient_red ambient_green '
                     'ambient_blue surface_red surface_green surface_blue '
                     'diffuse specular_red specular_green specular_blue '
                     'exponent own least_square least_slope')

# For each shadow ray's test of a sphere: the centre, radius**2 and the
# sphere's culling.light_cone.
Shadow = namedtuple('Shadow', 'sx sy sz radius_squared mx my mz limit reach')

# With this many spheres or fewer, trying them all beats a light buffer.
_FEW_SPHERES = 4

# Colour products can reach nan (inf * 0) only with factors beyond this.
_COLOUR_RANGE = 1e100


class ScenePlan:
    """A scene compiled for the fast renderer: the view, the eye, the light,
    for each sphere a Primary and a Shadow tuple, and the culling
    structures. With cull=False every ray tries every sphere (to check the
    culling)."""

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
            bounds = [(s.center.x, s.center.y, s.center.z, s.radius)
                      for s in kept]
            tame = within_culling_range(
                (min_x, max_x, min_y, max_y) + self.eye + self.light, bounds,
                eye_point.z)
            cull = cull and tame
            # The shadow test's early out is taken only where its
            # thresholds are proven (see culling.AWAY_LEAST_B).
            self.heading_away = ((AWAY_LEAST_B, AWAY_LEAST_C) if tame
                                 else (inf, inf))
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
            self.bins = ScreenBins(self.eye, self.xs, self.ys, bounds,
                                   self.primary, cull)
            few = len(kept) <= _FEW_SPHERES
            self.light_buffer = (LightBuffer(self.light, bounds, self.shadow)
                                 if cull and not few else None)


def _compile_sphere(sphere, eye_point, color, light, cull, tame):
    """Return the Primary and the Shadow tuple of sphere (the light cone
    only where the plan culls, own_clearance only where it is tame). Each
    tuple is written out from variables named as its layout's fields."""
    center, finish, surface = sphere.center, sphere.finish, sphere.color
    sx, sy, sz = center.x, center.y, center.z
    radius_squared = sphere.radius * sphere.radius
    mx, my, mz, limit, reach = (
        light_cone((light.pt.x, light.pt.y, light.pt.z), (sx, sy, sz),
                   sphere.radius) if cull else NO_CONE)
    shadow = (sx, sy, sz, radius_squared, mx, my, mz, limit, reach)

    cx, cy, cz = center.x, center.y, center.z
    ambient_red = surface.r * finish.ambient * color.r
    ambient_green = surface.g * finish.ambient * color.g
    ambient_blue = surface.b * finish.ambient * color.b
    surface_red, surface_green, surface_blue = surface.r, surface.g, surface.b
    diffuse = finish.diffuse
    specular_red = light.color.r * finish.specular
    specular_green = light.color.g * finish.specular
    specular_blue = light.color.b * finish.specular
    has_highlight = finish.roughness > 0.0 and finish.specular != 0.0
    exponent = 1.0 / finish.roughness if has_highlight else None
    own = shadow
    least_square, least_slope = own_clearance(sphere) if tame else (inf, inf)
    shading = (cx, cy, cz, ambient_red, ambient_green, ambient_blue,
               surface_red, surface_green, surface_blue, diffuse,
               specular_red, specular_green, specular_blue, exponent, own,
               least_square, least_slope)

    fx = eye_point.x - center.x
    fy = eye_point.y - center.y
    fz = eye_point.z - center.z
    c = (fx * fx + fy * fy + fz * fz) - radius_squared
    primary = (fx, fy, fz, radius_squared, c, shading)
    return primary, shadow


# ---------------------------------------------------------------- the rows

def fast_rows(plan, start, stop, encoding):
    """Return the rows start..stop-1 of the image in encoding (image.P3_TEXT
    or image.PNG_DATA): the bytes cast.cast_all_rays gives, rendered by the
    fast path.

    This mirrors cast_ray with sphere_intersection_t, nearest_intersection
    and in_shadow written out inline: a function call per pixel or per
    sphere costs as much as the arithmetic it would save (6% on sphere.in
    for the nearest hit). Each block names the function it mirrors, and
    vector_math's length and normalize are called only where a squared
    length leaves the range of their fast branch. Each channel becomes a
    byte as image.channel_byte makes it, as the pixel is done."""
    ex, ey, ez = plan.eye
    dz = 0.0 - ez
    dz_dz = dz * dz
    light_buffer = plan.light_buffer
    every_sphere = (plan.shadow,)
    away_b, away_c = plan.heading_away
    careful = plan.careful
    lx, ly, lz = plan.light
    light_red, light_green, light_blue = plan.light_color
    tokens = encoding.tokens
    top, bottom = tokens[255], tokens[0]
    white = encoding.join([tokens[channel_byte(value)] for value in BACKGROUND])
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
            for fx, fy, fz, radius_squared, c, shading in candidates:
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
                    hit, hit_distance = shading, None
                    hx, hy, hz = px, py, pz
                    continue
                if hit_distance is None:
                    hit_distance = _distance(hx - ex, hy - ey, hz - ez)
                distance = _distance(px - ex, py - ey, pz - ez)
                if distance < hit_distance:
                    hit, hit_distance = shading, distance
                    hx, hy, hz = px, py, pz
            if hit is None:
                append(white)
                continue
            (cx, cy, cz, ambient_red, ambient_green, ambient_blue,
             surface_red, surface_green, surface_blue, diffuse,
             specular_red, specular_green, specular_blue, exponent, own,
             least_square, least_slope) = hit
            red, green, blue = ambient_red, ambient_green, ambient_blue
            # sphere_normal_at_point, then p_e
            nx, ny, nz = hx - cx, hy - cy, hz - cz
            normal_square = nx * nx + ny * ny + nz * nz
            if SMALLEST_SAFE_SQUARE <= normal_square < inf:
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
            if SMALLEST_SAFE_SQUARE <= square < inf:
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
                                continue  # see culling.own_clearance
                        elif (light_distance < reach
                                and ux * mx + uy * my + uz * mz > limit):
                            # Outside the sphere's light_cone (p_e lies on
                            # its own sphere, so inside that one's cone).
                            continue
                        fx, fy, fz = pex - sx, pey - sy, pez - sz
                        shadow_b = fx * ux + fy * uy + fz * uz
                        shadow_c = (fx * fx + fy * fy + fz * fz) - radius_squared
                        if shadow_b > away_b and shadow_c > away_c:
                            # From outside (c > 0), heading away from the
                            # centre (b > 0): both roots are negative, and
                            # the plan's thresholds keep c/q and q/a from
                            # rounding to zero. As computed, no hit.
                            continue
                        if a is None:
                            a = ux * ux + uy * uy + uz * uz
                        if not a > 0.0:
                            continue  # no direction: in_shadow finds nothing
                        k = shadow_b / a
                        qx, qy, qz = fx - ux * k, fy - uy * k, fz - uz * k
                        discriminant = radius_squared - (qx * qx + qy * qy
                                                         + qz * qz)
                        if discriminant < 0.0:
                            continue
                        t = nearest_root(a, shadow_b, shadow_c, discriminant)
                        if t is None:
                            continue
                        if _distance((pex + ux * t) - pex, (pey + uy * t) - pey,
                                     (pez + uz * t) - pez) < light_distance:
                            blocked = True
                            break
                    if blocked:
                        break
            if not blocked:
                red += l_dot_n * light_red * surface_red * diffuse
                green += l_dot_n * light_green * surface_green * diffuse
                blue += l_dot_n * light_blue * surface_blue * diffuse
                if exponent is not None:
                    highlight = _specular_highlight(
                        nx, ny, nz, ux, uy, uz, l_dot_n, pex - ex, pey - ey,
                        pez - ez, exponent)
                    if highlight > 0.0:
                        red += specular_red * highlight
                        green += specular_green * highlight
                        blue += specular_blue * highlight
            if careful and (red != red or green != green or blue != blue):
                # A colour overflowed into nan (inf * 0): cast_ray's
                # utility.product knows better, and so few pixels go there
                # that its cost does not matter.
                red, green, blue = _cast_ray_pixel(plan, dx, dy, dz)
            # image.channel_byte. Float constants and math.floor keep each
            # step on the interpreter's fast float paths, where a float met
            # with an int, and int(), take slow general ones (floor is int
            # for these positive values).
            red, green, blue = red * 255.0, green * 255.0, blue * 255.0
            append(tokens[floor(red)] if 0.0 < red < 255.0
                   else top if red >= 255.0 else bottom)
            append(tokens[floor(green)] if 0.0 < green < 255.0
                   else top if green >= 255.0 else bottom)
            append(tokens[floor(blue)] if 0.0 < blue < 255.0
                   else top if blue >= 255.0 else bottom)
    return encoding.join(out)


def _specular_highlight(nx, ny, nz, ux, uy, uz, l_dot_n, vx, vy, vz,
                        exponent):
    """Return cast.specular_highlight for the normal n, L_dir u, their dot
    product, the vector v from the eye to p_e (normalized here, as
    V_dir) and exponent = 1/roughness. (Called only for lit points with a
    highlight, this costs under 1% as a function.)"""
    twice = 2.0 * l_dot_n
    square = vx * vx + vy * vy + vz * vz
    if SMALLEST_SAFE_SQUARE <= square < inf:
        inverse = 1.0 / sqrt(square)
        vx, vy, vz = vx * inverse, vy * inverse, vz * inverse
    else:
        vx, vy, vz = _unit(vx, vy, vz)
    intensity = ((ux - nx * twice) * vx + (uy - ny * twice) * vy
                 + (uz - nz * twice) * vz)
    if not intensity > 0.0:
        return 0.0
    if intensity >= 1.0:  # rounding past 1 must not overflow a huge power
        return 1.0
    return intensity ** exponent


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
    if SMALLEST_SAFE_SQUARE <= square < inf:
        return sqrt(square)
    return length_vector(Vector(x, y, z))


def _unit(x, y, z):
    """Return vector_math.normalize_vector of (x, y, z) as a tuple."""
    unit = normalize_vector(Vector(x, y, z))
    return unit.x, unit.y, unit.z


# ---------------------------------------------------------------- processes

# Rows go to worker processes in chunks of about this many pixels; an image
# smaller than two chunks is rendered in this process.
_CHUNK_PIXELS = 4096


def cast_chunks(plan, encoding, jobs=None):
    """Yield (rows done, the rows in encoding) for the plan's image in blocks
    of rows, in order, rendered by jobs processes (None: one per core).

    Block n is rendered by process n % jobs: this one renders its share
    while forked workers render theirs and send them back through pipes.
    A worker that dies, or cannot be started, leaves its blocks to this
    process, which renders them itself: the bytes are the same."""
    rows_per_chunk = max(1, _CHUNK_PIXELS // max(1, plan.width))
    chunks = [(start, min(start + rows_per_chunk, plan.height))
              for start in range(0, plan.height, rows_per_chunk)]
    jobs = min(available_cores() if jobs is None else jobs, len(chunks))
    if not hasattr(os, 'fork'):
        jobs = 1
    workers = []
    try:
        for first in range(1, jobs):
            # Signals wait until the worker is in the list, so that the
            # cleanup below finds every process that was started.
            with signals_held():
                worker = _Worker.start(plan, chunks, first, jobs, encoding,
                                       workers)
                if worker is None:  # no more processes: render here
                    break
                workers.append(worker)
        for number, (start, stop) in enumerate(chunks):
            turn = number % jobs  # 0: this process; n: workers[n - 1]
            worker = workers[turn - 1] if 0 < turn <= len(workers) else None
            data = worker.receive() if worker else None
            if data is None:
                data = fast_rows(plan, start, stop, encoding)
            yield stop, data
    finally:
        # A second signal must not cut the cleanup short and leave workers
        # running: they are held until every worker is reaped.
        with signals_held():
            for worker in workers:
                worker.stop()


def image_text(plan, jobs=None):
    """Return the plan's whole image as P3 text, as cast.cast_all_rays
    prints it."""
    return p3_header(plan.width, plan.height) + ''.join(
        text for _, text in cast_chunks(plan, P3_TEXT, jobs))


class _Worker:
    """A forked process that renders every jobs-th block of rows from its
    first and writes each, encoded, to a pipe: a kind byte (b's' for text,
    b'b' for bytes), eight bytes of length, the data."""

    def __init__(self, pid, pipe):
        self.pid, self.pipe = pid, pipe

    @classmethod
    def start(cls, plan, chunks, first, jobs, encoding, others):
        """Fork a worker for blocks first, first + jobs, ... and return it,
        or None when the system has no process or pipe to spare. The caller
        holds the signals (see signals_held) until it has recorded it;
        others are the workers already running."""
        try:
            read_end, write_end = os.pipe()
        except OSError:
            return None
        try:
            pid = os.fork()
        except OSError:
            os.close(read_end)
            os.close(write_end)
            return None
        if pid == 0:  # the worker; it never returns from here
            set_signal_handlers(WORKER_SIGNALS)
            # Only this worker's pipe stays open in it, so that a write
            # fails (and the worker ends) once the parent is gone.
            for other in others:
                os.close(other.pipe.fileno())
            os.close(read_end)
            cls._work(plan, chunks[first::jobs], encoding, write_end)
        os.close(write_end)
        return cls(pid, os.fdopen(read_end, 'rb'))

    @staticmethod
    def _work(plan, chunks, encoding, write_end):
        """Render chunks into the pipe write_end, then end the process: 0
        when all were sent, 1 when the pipe closed or anything failed."""
        status = 1
        try:
            with signals_released(), os.fdopen(write_end, 'wb') as pipe:
                for start, stop in chunks:
                    data = fast_rows(plan, start, stop, encoding)
                    kind = b's' if isinstance(data, str) else b'b'
                    if kind == b's':
                        data = data.encode('ascii')
                    pipe.write(kind + len(data).to_bytes(8, 'big') + data)
            status = 0
        except BaseException:  # the parent is gone, or stopped this worker
            pass
        finally:
            os._exit(status)

    def receive(self):
        """Return the next block, or None when the worker is gone (it is
        then stopped and its blocks are the caller's)."""
        if self.pipe is None:
            return None
        head = self.pipe.read(9)
        size = int.from_bytes(head[1:], 'big') if len(head) == 9 else -1
        data = self.pipe.read(size) if size >= 0 else b''
        if len(data) != size:
            self.stop()
            return None
        return data.decode('ascii') if head[:1] == b's' else data

    def stop(self):
        """End the worker, if it still runs, and reap it; again, nothing."""
        if self.pipe is not None:
            self.pipe.close()
            self.pipe = None
        if self.pid is not None:
            # SIGKILL: the worker holds nothing to clean up, and it ends
            # even if stopped. The process stays a zombie until reaped, so
            # its pid cannot meanwhile name another process.
            with contextlib.suppress(OSError):
                os.kill(self.pid, signal.SIGKILL)
            with contextlib.suppress(ChildProcessError):
                os.waitpid(self.pid, 0)
            self.pid = None


def available_cores():
    """Return the number of cores this process may run on."""
    if hasattr(os, 'sched_getaffinity'):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


# ---------------------------------------------------------------- signals

# The signals that end a run: Ctrl-C, kill's default, the terminal closing.
ENDING_SIGNALS = tuple(getattr(signal, name) for name in
                       ('SIGINT', 'SIGTERM', 'SIGHUP') if hasattr(signal, name))

# A worker leaves Ctrl-C and a closed terminal to its parent, which stops
# it, and ends at once on SIGTERM.
WORKER_SIGNALS = {signum: (signal.SIG_DFL if signum == signal.SIGTERM
                           else signal.SIG_IGN) for signum in ENDING_SIGNALS}


def set_signal_handlers(handlers):
    """Set the handler of each signal in handlers, a dict {signal number:
    handler}, and return a dict of the handlers they had. Outside the main
    thread, where Python cannot set them, set nothing and return {}."""
    previous = {}
    try:
        for signum, handler in handlers.items():
            # None: a handler set outside Python, which cannot be put back.
            previous[signum] = signal.signal(signum, handler or signal.SIG_DFL)
    except ValueError:
        pass
    return previous


@contextlib.contextmanager
def signals_held():
    """Hold back the ENDING_SIGNALS for the block, where the system can:
    one that arrives meanwhile is delivered when the block ends."""
    if not hasattr(signal, 'pthread_sigmask'):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, ENDING_SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


@contextlib.contextmanager
def signals_released():
    """Let the ENDING_SIGNALS through for the block (in a worker forked
    while its parent held them)."""
    if not hasattr(signal, 'pthread_sigmask'):
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_UNBLOCK, ENDING_SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


# ---------------------------------------------------------------- memory

@contextlib.contextmanager
def collector_paused():
    """Run the block with Python's cyclic garbage collector off, and leave
    it as it was (on or off) afterwards.

    For blocks that make many long-lived objects and no reference cycles,
    such as reading a scene and building its plan: there the collector
    walks the objects made so far again and again and finds nothing to
    free (at 100,000 spheres, a tenth of the work)."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()
