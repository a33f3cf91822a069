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
highlight where there is none, the rest of a shadow test whose ray leaves
a sphere from outside). Where a colour could overflow into nan (inf * 0),
and where a sphere's or the eye's numbers are beyond plain ones
(PLAIN_RANGE), the pixel is handed to cast_ray itself.

Ranges: any finite scene. Screen boxes are used for spheres within
culling.BOX_RANGE, the light buffer, cones and early out for plain
spheres, eye, view and light (see ScenePlan); elsewhere every ray tries
every sphere, as cast_ray does.

Key: d = (dx, dy, dz) is a primary ray's direction, f = origin - centre, a,
b, c the intersection's coefficients (collisions.py), u = (ux, uy, uz) is
L_dir, n = (nx, ny, nz) is N, pe = p_e, red/green/blue the colour's sums.
"""

from collections import namedtuple
from math import copysign, floor, inf, sqrt

from cast import BACKGROUND, SURFACE_OFFSET, blocks, cast_ray
from collisions import (CANCELLATION, SURFACE_TOLERANCE, cancels, exact_c,
                        nearest_root, on_surface)
from data import Point, Ray, Vector
from vector_math import SMALLEST_SAFE_SQUARE, length_vector, normalize_vector

from . import processes
from .culling import (AWAY_LEAST_B, AWAY_LEAST_C, BOX_RANGE, CAREFUL, NO_CONE,
                      LightBuffer, ScreenBins, light_cone)
from .image import P3_TEXT, channel_byte, p3_header
from .scene import plan_bytes, rows, sphere_of, teaching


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
# the specular fraction, 1/roughness (None: no highlight), the sphere's
# own Shadow (which its shadow rays do not test) and, in a scene without a
# light buffer, the Shadows its shadow rays do test, every other sphere's,
# as a tuple of one group (None: the light buffer gives them).
Shading = namedtuple('Shading', 'cx cy cz ambient_red ambient_green '
                     'ambient_blue surface_red surface_green surface_blue '
                     'diffuse specular_red specular_green specular_blue '
                     'exponent own casters')

# For each shadow ray's test of a sphere: the centre, radius**2, the least
# c for the test's early out (see _early_c), the sphere's culling.light_cone,
# and the radius (for an exact c).
Shadow = namedtuple('Shadow', 'sx sy sz radius_squared away_c mx my mz limit '
                    'reach radius')

# A scene whose numbers are 0 or within this (or nearer 0 than its inverse)
# never needs collisions' rescaling: every f, radius and direction then stays
# within collisions.RESCALE_RANGE (a difference of such numbers is 0 or a
# multiple of 2**-152).
PLAIN_RANGE = 2.0 ** 100


def is_plain(*numbers):
    """Return True when every one of the numbers is 0 or lies within
    PLAIN_RANGE of 1 (between 2**-100 and 2**100 in size)."""
    return all(number == 0.0 or 1 / PLAIN_RANGE <= abs(number) <= PLAIN_RANGE
               for number in numbers)


# With this many spheres or fewer, trying them all beats a light buffer.
_FEW_SPHERES = 4

# Colour products can reach nan (inf * 0) only with factors beyond this.
_COLOUR_RANGE = 1e100

# Spheres share the floats of this many colourings (colour and finish) at
# most: a scene of as many colours as spheres would gain nothing by more.
_SHARED_MOST = 1 << 12


class ScenePlan:
    """A scene compiled for the fast renderer: the view (on the plane z =
    plane_z), the eye, the light, for each sphere a Primary and a Shadow
    tuple, and the culling structures, from a scene.Scene. With
    cull=False every ray tries every sphere in full (to check the
    culling).

    Each sphere is one of three kinds:
    - plain (PLAIN_RANGE): its tests written out inline, culled;
    - plain, with the light exactly on its surface (collisions.on_surface):
      shadow rays ask cast.blocks about it, which decides the tie exactly;
    - beyond plain numbers (as far as 1e76, as small as 1e-300): the
      pixels its screen box covers are rendered by cast_ray itself, and
      shadow rays ask cast.blocks about it.
    An eye or view beyond plain numbers leaves every pixel to cast_ray."""

    def __init__(self, scene, cull=True):
        min_x, max_x, min_y, max_y, width, height = scene.view
        plane_z = scene.plane_z
        with processes.collector_paused():  # many objects, no cycles
            self.width, self.height, self.plane_z = width, height, plane_z
            self.xs = _Pixels(min_x, (max_x - min_x) / width, width, 1.0)
            self.ys = _Pixels(max_y, (max_y - min_y) / height, height, -1.0)
            self.scene, self.teaching = scene, None  # (see _cast_ray_pixel)
            self.eye = tuple(scene.eye)
            self.light = tuple(scene.light[:3])
            self.light_color = tuple(scene.light[3:])
            # An eye or view beyond plain numbers: every pixel is cast_ray's.
            self.cast_every_pixel = not is_plain(min_x, max_x, min_y, max_y,
                                                 plane_z, *self.eye)
            culls = cull and not self.cast_every_pixel
            light_plain = culls and is_plain(*self.light)
            # Where a colour could overflow, a pixel that comes out nan is
            # handed to cast_ray.
            self.colour_careful = not within_colour_range(
                tuple(scene.ambient) + self.light_color)
            # shadow: the plain spheres' Shadow tuples, culled; in_full: the
            # others, (data.Sphere, Shadow) for cast.blocks.
            self.primary, self.shadow, self.in_full = [], [], []
            bounds, everywhere, careful, near, shared = [], [], [], [], {}
            lx, ly, lz = self.light
            light_point = Point(*self.light)
            for numbers in rows(scene.spheres):
                x, y, z, radius = numbers[:4]
                plain = _plain(x, y, z, radius)
                if plain and not radius * radius > 0.0:
                    continue  # a sphere of radius 0 is never hit
                self.colour_careful = (self.colour_careful
                                       or not within_colour_range(numbers[4:10]))
                # collisions.on_surface's first look, as it takes it
                light_squared = ((lx - x) * (lx - x) + (ly - y) * (ly - y)
                                 + (lz - z) * (lz - z))
                ordinary = plain and not (abs(light_squared - radius * radius) <= (
                    SURFACE_TOLERANCE * (light_squared + radius * radius))
                    and on_surface(light_point, sphere_of(numbers)))
                primary, shadow = _compile_sphere(
                    numbers, scene, ordinary and light_plain, culls, shared)
                self.primary.append(primary)
                if ordinary:
                    self.shadow.append(shadow)
                    near.append((x, y, z, radius))
                else:
                    self.in_full.append((sphere_of(numbers), shadow))
                bounds.append((x, y, z, radius))
                everywhere.append(not plain and not max(abs(x), abs(y), abs(z), abs(radius))
                                  <= BOX_RANGE)
                careful.append(not plain)
            buffered = light_plain and len(near) > _FEW_SPHERES
            if not buffered:
                self.primary = with_casters(self.primary, self.shadow)
            self.bins = ScreenBins(self.eye, self.xs, self.ys, bounds,
                                   self.primary, culls, everywhere, careful,
                                   plane_z)
            self.light_buffer = (LightBuffer(self.light, near, self.shadow)
                                 if buffered else None)
            # The shadow test's early out is proven for plain spheres.
            self.away_b = AWAY_LEAST_B if culls else inf


def with_casters(primaries, shadows):
    """Return the Primary tuples with each Shading's casters: the Shadows
    of shadows other than its own, as one group. (Without it each lit point
    would try its own sphere only to pass over it: 2% of sphere.in.)"""
    own_at, casters_at = Shading._fields.index('own'), Shading._fields.index('casters')
    shading_at = Primary._fields.index('shading')
    made = []
    for primary in primaries:
        shading = primary[shading_at]
        own = shading[own_at]
        casters = (tuple(shadow for shadow in shadows if shadow is not own),)
        made.append(primary[:shading_at] + (shading[:casters_at] + (casters,),)
                    + primary[shading_at + 1:])
    return made


def _early_c(radius_squared):
    """Return the least c, as computed, for which the shadow test's early
    out holds: above AWAY_LEAST_C (see culling), and high enough that
    collisions.cancels(c, f.f, radius**2) is False, where the teaching path
    keeps the plain c. With K = CANCELLATION and u the unit roundoff, c's
    rounding gives f.f <= c/(1 - u) + radius**2, so cancels' K * (f.f +
    radius**2) stays below K (1 + u)**2 (c/(1 - u) + 2 radius**2), which
    c exceeds once c (1 - 2K) > 2K (1 + 2**-20) radius**2 (_EARLY_C, two
    roundings, far inside the 2**-20)."""
    return max(AWAY_LEAST_C, _EARLY_C * radius_squared)


_EARLY_C = 2.0 * CANCELLATION * (1.0 + 2.0 ** -20) / (1.0 - 2.0 * CANCELLATION)


def _plain(x, y, z, radius):
    """Return is_plain(x, y, z, radius), written out."""
    most, least = PLAIN_RANGE, 1 / PLAIN_RANGE
    x, y, z, radius = abs(x), abs(y), abs(z), abs(radius)
    return (x <= most and y <= most and z <= most and radius <= most
            and (x >= least or x == 0.0) and (y >= least or y == 0.0)
            and (z >= least or z == 0.0) and (radius >= least or radius == 0.0))


def within_colour_range(factors):
    """Return True when no product of the colour factors can overflow into
    nan (inf * 0): all of them within _COLOUR_RANGE."""
    return max(map(abs, factors)) <= _COLOUR_RANGE


class _Pixels:
    """The pixel centres' coordinates along one axis, computed when asked
    for exactly as cast.pixel_point computes them: start + i * step
    across a row (sign 1), start - i * step down a column (sign -1)."""

    def __init__(self, start, step, count, sign):
        self.start, self.step, self.count, self.sign = start, step, count, sign

    def __len__(self):
        return self.count

    def __getitem__(self, index):
        if index < 0:
            index += self.count
        if not 0 <= index < self.count:
            raise IndexError('pixel index out of range')
        if self.sign > 0:
            return self.start + index * self.step
        return self.start - index * self.step

    def span(self, first, last):
        """Return the coordinates of pixels first..last-1 as a list."""
        start, step = self.start, self.step
        if self.sign > 0:
            return [start + index * step for index in range(first, last)]
        return [start - index * step for index in range(first, last)]


def _compile_sphere(numbers, scene, coned, early, shared):
    """Return the Primary and the Shadow tuple of the sphere of numbers in
    the scene (the light cone only where coned, the shadow test's early out
    only where early). Each tuple is written out from variables
    named as its layout's fields. Spheres of the same colour and finish
    share the float objects of their shading (shared, a dict, keeps them)."""
    (x, y, z, radius, surface_r, surface_g, surface_b, ambient, diffuse,
     specular, roughness) = numbers
    ex, ey, ez = scene.eye
    ambient_r, ambient_g, ambient_b = scene.ambient
    lx, ly, lz, light_r, light_g, light_b = scene.light
    sx, sy, sz = x, y, z
    radius_squared = shared.get(radius * radius, radius * radius)
    mx, my, mz, limit, reach = (
        light_cone((lx, ly, lz), (sx, sy, sz), radius)
        if coned else NO_CONE)
    away_c = _early_c(radius_squared) if early else inf
    shadow = (sx, sy, sz, radius_squared, away_c, mx, my, mz, limit, reach,
              radius)

    key = numbers[4:]  # the colour and the finish
    if 0.0 in key:  # -0.0 == 0.0: keep their signs apart
        key += tuple(copysign(1.0, value) for value in key)
    colouring = shared.get(key)
    if colouring is None:
        has_highlight = roughness > 0.0 and specular != 0.0
        colouring = (
            surface_r * ambient * ambient_r, surface_g * ambient * ambient_g,
            surface_b * ambient * ambient_b, surface_r, surface_g, surface_b,
            diffuse, light_r * specular, light_g * specular,
            light_b * specular, 1.0 / roughness if has_highlight else None)
        if len(shared) < _SHARED_MOST:
            shared[key] = colouring
            shared.setdefault(radius_squared, radius_squared)
    cx, cy, cz = x, y, z
    (ambient_red, ambient_green, ambient_blue, surface_red, surface_green,
     surface_blue, diffuse, specular_red, specular_green, specular_blue,
     exponent) = colouring
    own = shadow
    casters = None  # see with_casters
    shading = (cx, cy, cz, ambient_red, ambient_green, ambient_blue,
               surface_red, surface_green, surface_blue, diffuse,
               specular_red, specular_green, specular_blue, exponent, own,
               casters)

    fx = ex - x
    fy = ey - y
    fz = ez - z
    f_squared = fx * fx + fy * fy + fz * fz
    c = f_squared - radius_squared
    if cancels(c, f_squared, radius_squared):
        c = exact_c(Vector(fx, fy, fz), radius)
    primary = (fx, fy, fz, radius_squared, c, shading)
    return primary, shadow


# ---------------------------------------------------------------- the rows

def fast_rows(plan, start, stop, first=0, last=None, encoding=P3_TEXT):
    """Return the rows start..stop-1 of the image, or of them the columns
    first..last-1, in encoding (image.P3_TEXT or image.PNG_DATA): the bytes
    cast.cast_all_rays gives, rendered by the fast path.

    This mirrors cast_ray with sphere_intersection_t, nearest_intersection
    and in_shadow written out inline: a function call per pixel or per
    sphere costs as much as the arithmetic it would save (6% on sphere.in
    for the nearest hit). Each block names the function it mirrors, and
    vector_math's length and normalize are called only where a squared
    length leaves the range of their fast branch. Each channel becomes a
    byte as image.channel_byte makes it, as the pixel is done."""
    last = plan.width if last is None else last
    if plan.cast_every_pixel:
        return _cast_ray_rows(plan, start, stop, first, last, encoding)
    ex, ey, ez = plan.eye
    dz = plan.plane_z - ez
    dz_dz = dz * dz
    light_buffer = plan.light_buffer
    every_sphere = (plan.shadow,)
    in_full = plan.in_full
    away_b = plan.away_b
    colour_careful = plan.colour_careful
    lx, ly, lz = plan.light
    light_red, light_green, light_blue = plan.light_color
    tokens = encoding.tokens
    top, bottom = tokens[255], tokens[0]
    white = encoding.join([tokens[channel_byte(value)] for value in BACKGROUND])
    dxs = [x - ex for x in plan.xs.span(first, last)]
    dx_dxs = [dx * dx for dx in dxs]
    row_start = encoding.row_start if first == 0 else None
    # The module's names the pixel loop reads, as locals (faster to load: 1%
    # of sphere.in).
    smallest, offset, infinity = SMALLEST_SAFE_SQUARE, SURFACE_OFFSET, inf
    root_of, floor_of = sqrt, floor
    out = []
    append = out.append
    for j, pixels in zip(range(start, stop), plan.bins.rows(start, stop, first, last)):
        if row_start is not None:
            append(row_start)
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
                root = root_of(a * discriminant)  # collisions.nearest_root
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
                if candidates is CAREFUL:  # see ScenePlan: cast_ray's own
                    append(_encoded(encoding, *_cast_ray_pixel(plan, dx, dy, dz)))
                else:
                    append(white)
                continue
            (cx, cy, cz, ambient_red, ambient_green, ambient_blue,
             surface_red, surface_green, surface_blue, diffuse,
             specular_red, specular_green, specular_blue, exponent, own,
             casters) = hit
            red, green, blue = ambient_red, ambient_green, ambient_blue
            # sphere_normal_at_point, then p_e
            nx, ny, nz = hx - cx, hy - cy, hz - cz
            normal_square = nx * nx + ny * ny + nz * nz
            if smallest <= normal_square < infinity:
                inverse = 1.0 / root_of(normal_square)
                nx, ny, nz = nx * inverse, ny * inverse, nz * inverse
            else:
                nx, ny, nz = _unit(nx, ny, nz)
            pex = hx + nx * offset
            pey = hy + ny * offset
            pez = hz + nz * offset
            # L_dir and the distance to the light
            tx, ty, tz = lx - pex, ly - pey, lz - pez
            square = tx * tx + ty * ty + tz * tz
            if smallest <= square < infinity:
                light_distance = root_of(square)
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
                groups = (casters if light_buffer is None else
                          light_buffer.candidates(pex, pey, pez) or every_sphere)
                for group in groups:
                    for shadow in group:
                        (sx, sy, sz, radius_squared, away_c,
                         mx, my, mz, limit, reach, radius) = shadow
                        if shadow is own:
                            continue  # in_shadow tests other spheres only
                        if (light_distance < reach
                                and ux * mx + uy * my + uz * mz > limit):
                            # Outside the sphere's light_cone (p_e lies on
                            # its own sphere, so inside that one's cone).
                            continue
                        fx, fy, fz = pex - sx, pey - sy, pez - sz
                        shadow_b = fx * ux + fy * uy + fz * uz
                        f_squared = fx * fx + fy * fy + fz * fz
                        shadow_c = f_squared - radius_squared
                        if shadow_b > away_b and shadow_c > away_c:
                            # From outside (c > 0, and as computed, not
                            # cancelled: see _early_c), heading away from
                            # the centre (b > 0): both roots are negative,
                            # and the thresholds keep c/q and q/a from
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
                        if not (abs(shadow_c) > CANCELLATION * (f_squared + radius_squared)
                                or not f_squared < infinity):
                            # collisions.cancels: c computed exactly
                            shadow_c = exact_c(Vector(fx, fy, fz), radius)
                        t = nearest_root(a, shadow_b, shadow_c, discriminant)
                        if t is None:
                            continue
                        if _distance((pex + ux * t) - pex, (pey + uy * t) - pey,
                                     (pez + uz * t) - pez) < light_distance:
                            blocked = True
                            break
                    if blocked:
                        break
                if in_full and not blocked:
                    blocked = _blocked_in_full(in_full, own, pex, pey, pez, ux, uy,
                                               uz, plan.light, light_distance)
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
            if colour_careful and (red != red or green != green or blue != blue):
                # A colour overflowed into nan (inf * 0): cast_ray's
                # utility.product knows better, and so few pixels go there
                # that its cost does not matter.
                red, green, blue = _cast_ray_pixel(plan, dx, dy, dz)
            # image.channel_byte. Float constants and math.floor keep each
            # step on the interpreter's fast float paths, where a float met
            # with an int, and int(), take slow general ones (floor is int
            # for these positive values).
            red, green, blue = red * 255.0, green * 255.0, blue * 255.0
            append(tokens[floor_of(red)] if 0.0 < red < 255.0
                   else top if red >= 255.0 else bottom)
            append(tokens[floor_of(green)] if 0.0 < green < 255.0
                   else top if green >= 255.0 else bottom)
            append(tokens[floor_of(blue)] if 0.0 < blue < 255.0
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


def _blocked_in_full(in_full, own, pex, pey, pez, ux, uy, uz, light,
                     light_distance):
    """Return True when one of the spheres of in_full ((data.Sphere, Shadow)
    pairs), other than the one whose Shadow is own, blocks the light for
    p_e along L_dir = u, as cast.in_shadow finds it: cast.blocks itself."""
    p_e, l_dir, light_point = Point(pex, pey, pez), Vector(ux, uy, uz), Point(*light)
    return any(blocks(sphere, p_e, l_dir, light_point, light_distance)
               for sphere, shadow in in_full if shadow is not own)


def _cast_ray_rows(plan, start, stop, first, last, encoding):
    """fast_rows where every pixel is cast_ray's (ScenePlan says when)."""
    ex, ey, ez = plan.eye
    out = []
    for j in range(start, stop):
        if first == 0 and encoding.row_start is not None:
            out.append(encoding.row_start)
        dy, dz = plan.ys[j] - ey, plan.plane_z - ez
        for x in plan.xs.span(first, last):
            out.append(_encoded(encoding, *_cast_ray_pixel(plan, x - ex, dy, dz)))
    return encoding.join(out)


def _encoded(encoding, red, green, blue):
    """Return the pixel of channels red, green, blue in encoding, each
    channel as image.channel_byte makes it."""
    tokens = encoding.tokens
    return encoding.join([tokens[channel_byte(red)], tokens[channel_byte(green)],
                          tokens[channel_byte(blue)]])


def _cast_ray_pixel(plan, dx, dy, dz):
    """Return what cast_ray gives as (r, g, b) for the primary ray with
    direction (dx, dy, dz)."""
    if plan.teaching is None:  # made once, for every pixel that needs it
        plan.teaching = teaching(plan.scene)
    eye_point, sphere_list, color, light = plan.teaching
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
    of rows, in order, rendered by jobs processes (None: one per core; see
    processes.in_order). A worker shares the plan's memory until it touches
    it (a reference count is a write): as many start as could each copy it
    all."""
    chunks = _chunks(plan.width, plan.height)
    jobs = processes.available_cores() if jobs is None else jobs
    room = processes.memory_available()
    if room is not None:
        jobs = min(jobs, 1 + room // max(1, plan_bytes(len(plan.primary))))
    blocks = processes.in_order(
        chunks, lambda chunk: fast_rows(plan, *chunk, encoding=encoding), jobs)
    try:
        for (start, stop, _, last), data in zip(chunks, blocks):
            yield (stop if last == plan.width else start), data
    finally:
        blocks.close()


def _chunks(width, height):
    """Return the blocks an image is rendered in, in order, each of about
    _CHUNK_PIXELS pixels: (first row, stop row, first column, stop
    column), whole rows or, where a row is wider, spans of one row."""
    if width <= _CHUNK_PIXELS:
        rows = _CHUNK_PIXELS // width
        return [(start, min(start + rows, height), 0, width)
                for start in range(0, height, rows)]
    return [(row, row + 1, first, min(first + _CHUNK_PIXELS, width))
            for row in range(height) for first in range(0, width, _CHUNK_PIXELS)]


def image_text(plan, jobs=None):
    """Return the plan's whole image as P3 text, as cast.cast_all_rays
    prints it."""
    return p3_header(plan.width, plan.height) + ''.join(
        text for _, text in cast_chunks(plan, P3_TEXT, jobs))
