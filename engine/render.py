"""The fast renderer: the image the assignment defines, many times faster
than cast.cast_all_rays.

ScenePlan compiles a scene once into flat tuples of floats, with what is
the same for every primary ray (eye - centre, its squared length less the
radius squared, the ambient term) computed once per sphere, the error
bounds of decide.py for each sphere, and the culling structures of
culling.py. fast_rows renders rows with the float operations cast.cast_ray
does, in its order, straight into an image encoding (image.P3_TEXT or
image.PNG_DATA), and settles every decision on the way: where a value lies
within its error bound of a decision (decide.py), the pixel is made
exactly from the scene's text instead (decide.pixel). The tests check that
it gives the teaching path's bytes on many rays and whole images of
ordinary scenes, and the exact path's on stiff ones. cast_chunks spreads
blocks of rows over worker processes.

Besides settling the decisions, the fast path leaves out only work that
provably changes no pixel: the spheres culling.py rules out, the highlight
where there is none, the rest of a shadow test whose ray leaves a sphere
from outside.

Key: d = (dx, dy, dz) is a primary ray's direction, f = origin - centre, a,
b, c the intersection's coefficients (collisions.py), u = (ux, uy, uz) is
L_dir, n = (nx, ny, nz) is N, pe = p_e, red/green/blue the colour's sums
(their channels times 255, plus half a slot: see NUDGE).
"""

from collections import namedtuple
from math import copysign, floor, inf, isfinite, sqrt

from cast import SURFACE_OFFSET, cast_ray, channel_integer
from collisions import nearest_root
from data import Ray, Vector
from vector_math import SMALLEST_SAFE_SQUARE, length_vector, normalize_vector

from . import decide, processes
from .decide import SLOTS, blocker_bounds_at, within_colour_range
from .culling import (AWAY_LEAST_B, BOX_RANGE, NO_CONE, ScreenBins, is_plain, light_cone,
                      plain_sphere)
from .image import CAPTURE, P3_TEXT, p3_header
from .scene import FIELDS, SphereArray, plan_bytes, rows, teaching

# A colour's value times SCALE is its place in slots (decide.SLOTS a
# channel), and NUDGE, added to the ambient term, is half a slot: each slot
# then holds the values within half a slot of its middle. The pixel loop
# takes a channel times 255 (SCALE / SLOTS, a power of two apart, so that
# each is the other scaled exactly); one in [k, EDGES[k]) is in the slot
# that holds the integer k, within half a slot of it, and is looked at
# again (no slot of 0: a value about 0 is 0 either way).
SCALE = 255.0 * SLOTS
NUDGE = 0.5 / SCALE
EDGES = (0.0,) + tuple(k + 1.0 / SLOTS for k in range(1, 256))


# ---------------------------------------------------------------- the plan
#
# The plan's tuples. Each layout is named once, here: _compile_sphere writes
# its tuples out from variables of these names and fast_rows unpacks them
# into these names, in this order (the tests check both against the
# layouts). They are plain tuples, which the interpreter builds and unpacks
# fastest.

# For each primary ray's test of a sphere: f = eye - centre, radius**2,
# low, below which the ray's discriminant certainly misses the sphere, and
# the Rest: c = f.f - radius**2, high, above which the ray meets it far
# enough from grazing for the hit's bounds (decide.sphere_bounds; -inf
# and inf for a stiff sphere: neither), and the sphere's Shading.
Primary = namedtuple('Primary', 'fx fy fz radius_squared low rest')
# What a Primary's test needs only once the ray does not certainly miss.
Rest = namedtuple('Rest', 'c high shading')

# For a lit point: the centre, the ambient term plus NUDGE (where each
# channel's sum starts), the surface colour, the diffuse fraction, the
# light colour times the specular fraction, 1/roughness (None: no
# highlight), the sphere's own Shadow (which its shadow rays do not test),
# in a scene without a light buffer the Shadows its shadow rays do test,
# every other sphere's, as a tuple of one group (None: the light buffer
# gives them), the three integers of an unlit point, and the largest
# error of a hit's distance from the eye (for two hits about as near).
Shading = namedtuple('Shading', 'cx cy cz ambient_red ambient_green '
                     'ambient_blue surface_red surface_green surface_blue '
                     'diffuse specular_red specular_green specular_blue '
                     'exponent own casters unlit error')
_ERROR_AT = len(Shading._fields) - 1

# For each shadow ray's test of a sphere: the centre, radius**2, the least
# f.f for the test's early out, the sphere's culling.light_cone, and the
# bounds that settle the rest (decide.blocker_bounds' band, graze, c_error,
# b_error and f's rounding, as a tuple).
Shadow = namedtuple('Shadow', 'sx sy sz radius_squared away mx my mz limit_cone '
                    'reach settle')

# With this many spheres or fewer, trying them all beats a light buffer.
_FEW_SPHERES = 4

# A scene of more spheres makes a sphere's Primary, colouring and bounds
# only when a row first asks for it (large.py); one of this
# many or fewer makes every one at once, before the rows are shared out.
_EAGER_MOST = 1 << 15



class ScenePlan:
    """A scene compiled for the fast renderer, from a scene.Scene: the view
    (on the plane z = plane_z), the eye, the light, for each sphere a
    Primary and a Shadow tuple, the culling structures, and the exact scene
    (exactly.ExactScene) that the pixels the floats cannot settle are made
    from. With cull=False every ray tries every sphere in full (to check
    the culling). A large scene's screen boxes and light buffer are found
    by jobs processes (None: one a core).

    A sphere whose error bounds are too wide to settle its decisions often
    (decide.sphere_bounds: numbers beyond plain ones, the eye or the light
    near its surface, a far sphere of a small radius) is stiff: every pixel
    whose ray may meet it is made exactly."""

    # Spheres share the floats of this many colourings (colour and finish)
    # at most: a scene of as many colours as spheres would gain nothing by
    # more.
    SHARED_MOST = 1 << 12

    def __init__(self, scene, cull=True, jobs=1):
        min_x, max_x, min_y, max_y, width, height = scene.view
        plane_z = scene.plane_z
        with processes.collector_paused():  # many objects, no cycles
            self.width, self.height, self.plane_z = width, height, plane_z
            self.xs = _Pixels(min_x, (max_x - min_x) / width, width, 1.0)
            self.ys = _Pixels(max_y, (max_y - min_y) / height, height, -1.0)
            self.scene, self.teaching = scene, None  # (see _float_channels)
            self._exact = scene.exact  # (see exact)
            source = scene.exact.spheres if scene.exact is not None else scene.spheres
            self.source_texts = getattr(source, 'texts', {})
            self.eye = tuple(scene.eye)
            self.light = tuple(scene.light[:3])
            self.light_color = tuple(scene.light[3:])
            self.bounds = decide.PlanBounds(scene.view, plane_z, self.eye, scene.light,
                                            scene.texts)
            culls = cull and is_plain(min_x, max_x, min_y, max_y, plane_z, *self.eye)
            light_plain = culls and is_plain(*self.light)
            self.colour_careful = not within_colour_range(
                tuple(scene.ambient) + self.light_color)
            self.positive = min(tuple(scene.ambient) + self.light_color) >= 0.0
            if (light_plain and isinstance(scene.spheres, SphereArray)
                    and scene.exact is None and len(scene.spheres) > _EAGER_MOST):
                from . import large  # (a scene of the course's size needs none of it)
                large.compile_plan(self, scene, culls, light_plain,
                                   processes.available_cores() if jobs is None else jobs)
            else:
                self._compile(scene, culls, light_plain)
            # The shadow test's early out is proven for plain spheres.
            self.away_b = AWAY_LEAST_B if culls else inf
            # No channel of a lit point is below NUDGE where no colour
            # factor is below 0 (and none overflows): see _cast.
            self.positive = self.positive and not self.colour_careful

    def _compile(self, scene, culls, light_plain):
        """Make every sphere's tuples (a sphere of radius 0 is never hit),
        the bins and the light buffer: first each sphere's colouring and
        decide.SphereBounds, which give the plan's largest errors, then
        its tuples, whose shadow bounds take those."""
        kept, shared = [], {}  # kept: [index, numbers, f, c, size, colouring, bounds]
        ex, ey, ez = self.eye
        texts = self.source_texts
        gaps, groups = self._gaps(scene), {}
        for index, numbers in enumerate(rows(scene.spheres)):
            x, y, z, radius = numbers[:4]
            if not radius * radius > 0.0 and plain_sphere(x, y, z, radius):
                continue
            fx, fy, fz = ex - x, ey - y, ez - z
            c = (fx * fx + fy * fy + fz * fz) - radius * radius
            size = max(abs(x), abs(y), abs(z))
            colouring = shared.get(numbers[4:]) if index not in texts else None
            if colouring is None:  # once a colouring, for all its spheres
                colouring = self._colouring(index, numbers, shared)
                self.colour_careful = (self.colour_careful
                                       or not within_colour_range(numbers[4:10]))
                self.positive = self.positive and min(numbers[4:10]) >= 0.0
            entry = [index, numbers, (fx, fy, fz), c, size, colouring, None]
            kept.append(entry)
            # The spheres of a radius, on one side of the eye, share the
            # bounds of the worst of them (with their own colourings).
            key = (radius, c > 0.0)
            group = groups.get(key)
            if group is None:
                groups[key] = [size, abs(c), [entry]]
            else:
                if size > group[0]:
                    group[0] = size
                if abs(c) < group[1]:
                    group[1] = abs(c)
                group[2].append(entry)
        self._bound(groups, gaps, scene)
        own = {id(entry[6]): entry[6] for entry in kept if not entry[6].stiff}.values()
        self.bounds.own_p_e = max((b.p_e for b in own), default=0.0)
        self.bounds.own_direction = max((b.direction for b in own), default=0.0)
        self.channel_error = max((b.channel for b in own), default=0.0)
        self.indices = [entry[0] for entry in kept]
        self.kept_bounds = [entry[6] for entry in kept]
        self.primary, self.shadow = [], []
        boxes, everywhere, blockers = [], [], {}
        for (radius, _), (size, _, _) in groups.items():  # the largest size a radius
            blockers[radius] = max(blockers.get(radius, 0.0), size)
        for radius, size in blockers.items():  # one for the spheres of a radius
            made = decide.blocker_bounds(self.bounds, radius, size)
            blockers[radius] = (made[0], made[1:])
        for index, numbers, f, c, size, colouring, bounds in kept:
            x, y, z, radius = numbers[:4]
            coned = light_plain and plain_sphere(x, y, z, radius)
            settle = blockers[radius]
            primary, shadow = self._compile_sphere(numbers, f, c, bounds, coned, shared,
                                                   settle, colouring)
            self.primary.append(primary)
            self.shadow.append(shadow)
            boxes.append((x, y, z, radius))
            everywhere.append(not (size <= BOX_RANGE and abs(radius) <= BOX_RANGE))
        buffered = light_plain and len(self.shadow) > _FEW_SPHERES
        if not buffered:
            self.primary = with_casters(self.primary, self.shadow)
        self.bins = ScreenBins(self.eye, self.xs, self.ys, boxes, self.primary, culls,
                               everywhere, self.plane_z)
        self.light_buffer = None
        if buffered:  # (a scene of a few spheres compiles no light buffer)
            from .light_buffer import LightBuffer
            self.light_buffer = LightBuffer(self.light, boxes, self.shadow)

    def _bound(self, groups, gaps, scene):
        """Give each sphere of groups ({key: [largest size, least |c|,
        entries]}) its decide.SphereBounds: its group's, taken at the
        group's worst (the gaps to the light and the eye of the scene's box,
        or the least of the group's own) with its own colouring, or where
        those make it stiff, its own."""
        for (radius, outside), (size, least_c, entries) in groups.items():
            if gaps is None:
                light_gap = min(decide.shell_gap(self.light, e[1], radius) for e in entries)
                view_gap = min(decide.shell_gap(self.eye, e[1], radius) for e in entries)
            else:
                light_gap, view_gap = gaps
            geometries, made = {}, {}  # the group's geometry; bounds by colouring
            for entry in entries:
                bounds = made.get(id(entry[5]))
                if bounds is None:
                    bounds = made[id(entry[5])] = decide.sphere_bounds(
                        self.bounds, radius, size, least_c if outside else -least_c,
                        entry[1][4:], scene.ambient, self.light_color, light_gap, view_gap,
                        geometries)
                if bounds.stiff and len(entries) > 1:
                    numbers = entry[1]
                    bounds = decide.sphere_bounds(
                        self.bounds, radius, entry[4], entry[3], numbers[4:], scene.ambient,
                        self.light_color, decide.shell_gap(self.light, numbers, radius),
                        decide.shell_gap(self.eye, numbers, radius))
                entry[6] = bounds

    def _gaps(self, scene):
        """Return (the light's, the eye's) distance from the box that holds
        every sphere's shell (the sphere grown by 0.01), and set the
        scene's extent (for shadow rays); None when either lies in the box
        (each sphere then takes its own)."""
        if isinstance(scene.spheres, SphereArray):  # its columns, read in C
            numbers = scene.spheres.numbers
            columns = [numbers[k::FIELDS] for k in range(4)]
        else:
            columns = list(zip(*[n[:4] for n in rows(scene.spheres)])) or [()] * 4
        if not columns[0]:
            self.bounds.extent = 0.0
            return None
        grown = max(map(abs, columns[3])) + 0.01
        low = [min(column) - grown for column in columns[:3]]
        high = [max(column) + grown for column in columns[:3]]
        self.bounds.extent = 1.8 * max(map(abs, low + high)) + 0.01
        gaps = (decide.box_gap(self.light, low, high), decide.box_gap(self.eye, low, high))
        return gaps if gaps[0] > 0.0 and gaps[1] > 0.0 else None

    @property
    def exact(self):
        """The scene's exact numbers (exactly.ExactScene), made when first
        asked for (only a pixel made exactly asks)."""
        if self._exact is None:
            scene = self.scene
            self._exact = decide.exact_scene(scene.view, scene.eye, scene.light,
                                             scene.ambient, scene.spheres, scene.texts)
        return self._exact

    @property
    def index_of(self):
        """{id of a Primary, Shadow or Shading: the sphere's index in the
        scene}, made when first asked for (only the pixels made exactly
        ask)."""
        if getattr(self, '_made_index', None) is not None:  # a large plan: kept as made
            return self._made_index
        if getattr(self, '_index_of', None) is None:
            found = {}
            for primary, shadow, index in zip(self.primary, self.shadow, self.indices):
                found[id(primary)] = found[id(shadow)] = found[id(primary[-1][-1])] = index
            self._index_of = found
        return self._index_of

    @property
    def bounds_of(self):
        """{id of a Shading: its sphere's decide.SphereBounds}."""
        if getattr(self, '_bounds_of', None) is None:  # (a lazy plan keeps its own)
            self._bounds_of = {id(primary[-1][-1]): bounds for primary, bounds
                               in zip(self.primary, self.kept_bounds)}
        return self._bounds_of

    def _colouring(self, index, numbers, shared):
        """Return the floats a sphere's shading shares with the spheres of
        its colour and finish (shared, a dict, keeps them): the ambient term
        plus NUDGE (or, where no light changes a channel, its integer's
        middle), the surface colour, the diffuse fraction, the light colour
        times the specular fraction, 1/roughness (None: no highlight) and
        the integers of an unlit point."""
        key = numbers[4:]  # the colour and the finish
        if 0.0 in key:  # -0.0 == 0.0: keep their signs apart
            key += tuple(copysign(1.0, value) for value in key)
        texts = self.source_texts
        colouring = None if index in texts else shared.get(key)
        if colouring is not None:
            return colouring
        (surface_r, surface_g, surface_b, ambient, diffuse, specular,
         roughness) = numbers[4:]
        light_r, light_g, light_b = self.light_color
        has_highlight = roughness > 0.0 and specular != 0.0
        unlit = self._unlit(index, numbers)
        starts = []
        for surface, ambient_light, light, k in zip(
                (surface_r, surface_g, surface_b), self.scene.ambient,
                (light_r, light_g, light_b), unlit):
            if light * surface * diffuse == 0.0 and (
                    not has_highlight or light * specular == 0.0):
                starts.append((k + 0.5) / 255.0)  # lit or not, the same integer
            else:
                starts.append(surface * ambient * ambient_light + NUDGE)
        colouring = (
            starts[0], starts[1], starts[2], surface_r, surface_g, surface_b,
            diffuse, light_r * specular, light_g * specular,
            light_b * specular, 1.0 / roughness if has_highlight else None, unlit)
        if len(shared) < self.SHARED_MOST and index not in texts:
            shared[key] = colouring
        return colouring

    def _compile_sphere(self, numbers, f, c, bounds, coned, shared, settle, colouring,
                        shadow=None):
        """Return the Primary and the Shadow tuple of a sphere (its numbers,
        f = eye - centre, c, its decide.SphereBounds; the light cone only
        where coned; settle its decide.blocker_bounds; its colouring; its
        Shadow, where made already: bounds, f, c and colouring are then
        not needed). Each tuple is written out from variables named as its
        layout's fields; spheres of one radius share its square's float
        (shared keeps it)."""
        x, y, z, radius = numbers[:4]
        if shadow is None:
            lx, ly, lz = self.light
            sx, sy, sz = x, y, z
            radius_squared = shared.setdefault(radius * radius, radius * radius)
            mx, my, mz, limit_cone, reach = (light_cone((lx, ly, lz), (sx, sy, sz), radius)
                                             if coned else NO_CONE)
            away, settle = settle
            shadow = (sx, sy, sz, radius_squared, away, mx, my, mz, limit_cone, reach, settle)
            if bounds is None:
                return None, shadow
        radius_squared = shadow[3]

        cx, cy, cz = x, y, z
        (ambient_red, ambient_green, ambient_blue, surface_red, surface_green,
         surface_blue, diffuse, specular_red, specular_green, specular_blue,
         exponent, unlit) = colouring
        own = shadow
        casters = None  # see with_casters
        error = bounds.distance
        shading = (cx, cy, cz, ambient_red, ambient_green, ambient_blue,
                   surface_red, surface_green, surface_blue, diffuse,
                   specular_red, specular_green, specular_blue, exponent, own,
                   casters, unlit, error)

        fx, fy, fz = f
        # certainly missed below low; met, and far enough from grazing for
        # the hit's bounds, above high
        low, high = -bounds.band, bounds.graze
        rest = (c, high, shading)
        primary = (fx, fy, fz, radius_squared, low, rest)
        return primary, shadow

    def _unlit(self, index, numbers):
        """Return the three integers of an unlit point of sphere index: its
        ambient term, truncated, each settled in floats when it is more
        than its rounding from an integer, else exactly from the text."""
        channels = []
        for surface, ambient_light in zip(numbers[4:7], self.scene.ambient):
            value = surface * numbers[7] * ambient_light * 255.0
            fraction = value % 1.0  # (nan for inf and nan: not settled)
            if min(fraction, 1.0 - fraction) > 1e-13 * abs(value) + 1e-300:
                # its truncation, capped: channel_integer's, value being
                # further from an integer than its rounding
                channels.append(255 if value >= 255.0 else int(value) if value > 0.0 else 0)
            else:
                channels = None
                break
        if channels is not None:
            return tuple(channels)
        # an integer, or near one: the text says
        if self.scene.exact is not None:  # rebuilt from its text
            _, _, colour, finish = self.exact.sphere(index)
            return tuple(_truncated(s * finish[0] * a * 255)
                         for s, a in zip(colour, self.exact.ambient))
        words = self.source_texts.get(index) or [None] * 11
        ambient_words = (self.scene.texts or {}).get('ambient') or [None] * 3
        return decide.exact_ambient(
            [(s, numbers[7], a) for s, a in zip(numbers[4:7], self.scene.ambient)],
            [(w, words[7], a) for w, a in zip(words[4:7], ambient_words)])


def _truncated(value):
    """Return an exact value (times 255) truncated and capped to 0..255."""
    return 255 if value >= 255 else 0 if value <= 0 else int(value)


def with_casters(primaries, shadows):
    """Return the Primary tuples with each Shading's casters: the Shadows
    of shadows other than its own, as one group. (Without it each lit point
    would try its own sphere only to pass over it: 2% of sphere.in.)"""
    own_at, casters_at = Shading._fields.index('own'), Shading._fields.index('casters')
    made = []
    for primary in primaries:
        *start, rest = primary
        *within, shading = rest
        own = shading[own_at]
        casters = (tuple(shadow for shadow in shadows if shadow is not own),)
        shading = shading[:casters_at] + (casters,) + shading[casters_at + 1:]
        made.append(tuple(start) + (tuple(within) + (shading,),))
    return made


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


# ---------------------------------------------------------------- the rows

class Careful(Exception):
    """A decision of the pixel lies within its error bound: it is made
    exactly (decide.pixel)."""


def fast_rows(plan, start, stop, first=0, last=None, encoding=P3_TEXT):
    """Return the rows start..stop-1 of the image, or of them the columns
    first..last-1, in encoding (image.P3_TEXT or image.PNG_DATA): the image
    the assignment defines, rendered by the fast path, every decision
    settled (see the module)."""
    last = plan.width if last is None else last
    ex = plan.eye[0]
    dxs = [x - ex for x in plan.xs.span(first, last)]
    dx_dxs = [dx * dx for dx in dxs]
    pixels = list(plan.bins.rows(start, stop, first, last))
    out, marked = _cast(plan, [(j, zip(dxs, dx_dxs, row)) for j, row in
                               zip(range(start, stop), pixels)],
                        encoding, encoding.row_start if first == 0 else None, first, dxs)
    if marked:
        _settled(plan, out, marked, first, dxs, encoding)
    return encoding.finish(encoding.join(out))


def _cast(plan, rows, encoding, row_start, first, dxs):
    """Return (the pieces of rows, marked): rows each (j, pixels) with
    pixels (dx, dx * dx, candidates) of row j, in encoding, row_start
    before each row (or None); the columns' dx are dxs, from column first
    on (a pixel made exactly finds its column there). marked lists the
    pixels with a channel within half a slot of an integer, each (the place
    of its first piece, j, dx, candidates), for _settled.

    This mirrors cast_ray with sphere_intersection_t, nearest_intersection
    and in_shadow written out inline: a function call per pixel or per
    sphere costs as much as the arithmetic it would save (6% on sphere.in
    for the nearest hit). Each block names the function it mirrors, and
    vector_math's length and normalize are called only where a squared
    length leaves the range of their fast branch. Each decision is tested
    against its bound on the way (decide.py), and each channel becomes its
    piece of the encoding as the pixel is done; a pixel any of whose
    decisions the floats cannot settle is made exactly (Careful)."""
    ex, ey, ez = plan.eye
    dz = plan.plane_z - ez
    dz_dz = dz * dz
    light_buffer = plan.light_buffer
    every_sphere = (plan.shadow,)
    away_b = plan.away_b
    colour_careful = plan.colour_careful
    lx, ly, lz = plan.light
    light_red, light_green, light_blue = plan.light_color
    base = encoding.base
    top, bottom = base[255], base[0]
    white = encoding.join([top] * 3)
    capture = encoding is CAPTURE
    colour_careful = colour_careful or capture  # (capture: see _settled)
    # The bounds the decisions are tested against (decide.py).
    margin, unit, error_at = decide.MARGIN, decide.UNIT, _ERROR_AT
    # the light's distance from p_e: off by at most this
    light_error = plan.bounds.own_p_e + 4 * decide.UNIT * (plan.bounds.light + plan.bounds.extent)
    # The module's names the pixel loop reads, as locals (faster to load: 1%
    # of sphere.in).
    smallest, offset, infinity, scale = SMALLEST_SAFE_SQUARE, SURFACE_OFFSET, inf, SCALE
    root_of, floor_of, edges = sqrt, floor, EDGES
    # where positive, no channel of a lit point is below 0: each sum starts
    # at its ambient term plus NUDGE and adds terms of factors at least 0
    positive = plan.positive
    out, marked = [], []
    append = out.append
    for j, pixels in rows:
        if row_start is not None:
            append(row_start)
        dy = plan.ys[j] - ey
        dy_dy = dy * dy
        for dx, dx_dx, candidates in pixels:
            if candidates is None:
                append(white)
                continue
            a = dx_dx + dy_dy + dz_dz
            try:
                if not a > 0.0:  # a ray of no direction meets nothing
                    if dx or dy or dz:
                        raise Careful  # its squares underflowed: it has one
                    append(white)
                    continue
                # nearest_intersection over sphere_intersection_t
                hit = None
                for fx, fy, fz, radius_squared, low, rest in candidates:
                    b = fx * dx + fy * dy + fz * dz
                    k = b / a
                    qx, qy, qz = fx - dx * k, fy - dy * k, fz - dz * k
                    discriminant = radius_squared - (qx * qx + qy * qy + qz * qz)
                    if discriminant < low:
                        continue  # certainly missed
                    c, high, shading = rest
                    if not discriminant > high:
                        raise Careful  # grazed, or missed by less than rounding
                    root = root_of(a * discriminant)  # collisions.nearest_root
                    q = -(b + root) if b >= 0.0 else root - b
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
                        hit, hit_distance, hit_discriminant = shading, None, discriminant
                        hx, hy, hz = px, py, pz
                        continue
                    if hit_distance is None:
                        hit_distance = _distance(hx - ex, hy - ey, hz - ez)
                    distance = _distance(px - ex, py - ey, pz - ez)
                    tie = shading[error_at] + hit[error_at]
                    if distance < hit_distance - tie:
                        hit, hit_distance, hit_discriminant = shading, distance, discriminant
                        hx, hy, hz = px, py, pz
                    elif distance <= hit_distance + tie:
                        if not _one_place(plan, hit, shading):
                            raise Careful  # a tie, within the distances' errors
                        if plan.index_of[id(shading)] < plan.index_of[id(hit)]:
                            hit = shading  # the same sphere twice: the first in the file
                if hit is None:
                    append(white)
                    continue
                (cx, cy, cz, ambient_red, ambient_green, ambient_blue,
                 surface_red, surface_green, surface_blue, diffuse,
                 specular_red, specular_green, specular_blue, exponent, own,
                 casters, unlit, error) = hit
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
                if not l_dot_n > margin:
                    if l_dot_n >= -margin:
                        raise Careful  # the light about on the surface's plane
                    blocked = True
                else:
                    blocked = False
                    a = None  # L_dir . L_dir, once a test needs it
                    groups = (casters if light_buffer is None else
                              light_buffer.candidates(pex, pey, pez) or every_sphere)
                    for group in groups:
                        for shadow in group:
                            (sx, sy, sz, radius_squared, away, mx, my, mz, limit_cone,
                             reach, settle) = shadow
                            if shadow is own:
                                continue  # in_shadow tests other spheres only
                            if (light_distance < reach
                                    and ux * mx + uy * my + uz * mz > limit_cone):
                                # Outside the sphere's light_cone (p_e lies on
                                # its own sphere, so inside that one's cone).
                                continue
                            fx, fy, fz = pex - sx, pey - sy, pez - sz
                            shadow_b = fx * ux + fy * uy + fz * uz
                            f_squared = fx * fx + fy * fy + fz * fz
                            if shadow_b > away_b and f_squared > away:
                                # From outside, with room to spare, heading
                                # away from the centre: both roots negative.
                                continue
                            if a is None:
                                a = ux * ux + uy * uy + uz * uz
                            k = shadow_b / a
                            qx, qy, qz = fx - ux * k, fy - uy * k, fz - uz * k
                            discriminant = radius_squared - (qx * qx + qy * qy
                                                             + qz * qz)
                            band, graze, c_error, b_error, rounding = settle
                            if discriminant < -band:
                                continue  # certainly missed
                            shadow_c = f_squared - radius_squared
                            if not (discriminant > band + band and abs(shadow_c) > c_error):
                                # The bounds hold for the scene's farthest
                                # p_e and its largest errors; this one's f
                                # and its sphere's errors are known.
                                band, c_error, b_error = blocker_bounds_at(
                                    f_squared, radius_squared, rounding,
                                    plan.bounds_of[id(hit)])
                                if discriminant < -band:
                                    continue  # certainly missed
                                if (not discriminant > band + band
                                        or not abs(shadow_c) > c_error):
                                    raise Careful  # grazed, or p_e about on its surface
                            if shadow_c > 0.0:  # from outside: roots of the sign of -b
                                if not abs(shadow_b) > b_error:
                                    raise Careful
                                if shadow_b > 0.0:
                                    continue
                            t = nearest_root(a, shadow_b, shadow_c, discriminant)
                            if t is None:
                                continue
                            distance = _distance((pex + ux * t) - pex, (pey + uy * t) - pey,
                                                 (pez + uz * t) - pez)
                            # t's error: c's, and q's by b's and the
                            # discriminant's (graze / sqrt(discriminant))
                            tie = ((c_error / abs(shadow_c) + (b_error + graze / root_of(
                                discriminant)) / root_of(abs(shadow_c)) + 8 * unit)
                                * distance + light_error)
                            if abs(distance - light_distance) <= tie:
                                raise Careful  # about at the light
                            if distance < light_distance:
                                blocked = True
                                break
                        if blocked:
                            break
                if blocked:
                    append(base[unlit[0]])
                    append(base[unlit[1]])
                    append(base[unlit[2]])
                    continue
                red = ambient_red + l_dot_n * light_red * surface_red * diffuse
                green = ambient_green + l_dot_n * light_green * surface_green * diffuse
                blue = ambient_blue + l_dot_n * light_blue * surface_blue * diffuse
                if exponent is not None:
                    highlight = _specular_highlight(
                        nx, ny, nz, ux, uy, uz, l_dot_n, pex - ex, pey - ey,
                        pez - ez, exponent)
                    if highlight > 0.0:
                        red += specular_red * highlight
                        green += specular_green * highlight
                        blue += specular_blue * highlight
                    elif highlight:
                        raise Careful  # R . V_dir about 0
                if colour_careful:
                    if not isfinite(red + green + blue):  # a colour overflowed
                        red, green, blue = _overflowed(plan, hit, red, green, blue)
                    if capture:  # what _settled needs to bound the channels
                        append((hit, hit_discriminant, light_distance,
                                0.0 if exponent is None or not highlight > 0.0 else highlight,
                                pex - ex, pey - ey, pez - ez))
                        for value in (red * scale, green * scale, blue * scale):
                            append(value if 0.0 < value < infinity else 0.0)
                        continue
                # cast.channel_integer, each channel's integer its piece,
                # the pixel marked where a channel lies in its integer's
                # own slot (EDGES). Float constants and math.floor keep
                # each step on the interpreter's fast float paths, where a
                # float met with an int, and int(), take slow general ones;
                # an integer below 256 is one the interpreter keeps made.
                red, green, blue = red * 255.0, green * 255.0, blue * 255.0
                if (red < 256.0 and green < 256.0 and blue < 256.0
                        and (positive or 0.0 < red and 0.0 < green and 0.0 < blue)):
                    kr, kg, kb = floor_of(red), floor_of(green), floor_of(blue)
                    if red < edges[kr] or green < edges[kg] or blue < edges[kb]:
                        marked.append((len(out), j, dx, candidates))
                    append(base[kr])
                    append(base[kg])
                    append(base[kb])
                    continue
                start = len(out)  # a channel below 0 or past 255
                for value in (red, green, blue):
                    if 0.0 < value < 256.0:
                        k = floor_of(value)
                        append(base[k])
                        if value < edges[k]:
                            marked.append((start, j, dx, candidates))
                    else:
                        append(top if value >= 256.0 else bottom)
            except Careful:
                for channel in _exact_pixel(plan, first + dxs.index(dx), j, candidates):
                    append(base[channel])
    return out, marked


def _one_place(plan, first, second):
    """Return True when the spheres of the Shadings first and second are
    one sphere, in place and size, exactly (the same numbers, and the same
    words where a word is kept): every ray meets them at one point."""
    texts, spheres = plan.source_texts, plan.scene.spheres
    places = []
    for shading in (first, second):
        index = plan.index_of[id(shading)]
        numbers = (tuple(spheres.numbers[index * FIELDS:index * FIELDS + 4])
                   if isinstance(spheres, SphereArray) else
                   next(rows(spheres[index:index + 1]))[:4])
        places.append(numbers + tuple((texts.get(index) or [None] * 4)[:4]))
    return places[0] == places[1]


def _overflowed(plan, shading, red, green, blue):
    """Return the channels of a pixel of the sphere of shading whose floats
    overflowed: inf for each channel that is 255 at every point of the
    sphere (decide.saturates); raise Careful where another is not finite
    (inf, or inf * 0), since its sign or its size is then unknown."""
    saturated = plan.bounds_of[id(shading)].saturated
    made = []
    for value, full in zip((red, green, blue), saturated):
        if full:
            value = inf
        elif not isfinite(value):
            raise Careful
        made.append(value)
    return made


def _specular_highlight(nx, ny, nz, ux, uy, uz, l_dot_n, vx, vy, vz,
                        exponent):
    """Return cast.specular_highlight for the normal n, L_dir u, their dot
    product, the vector v from the eye to p_e (normalized here, as
    V_dir) and exponent = 1/roughness; -1.0 where R . V_dir lies within
    decide.MARGIN of 0. (Called only for lit points with a highlight, this
    costs under 1% as a function.)"""
    twice = 2.0 * l_dot_n
    square = vx * vx + vy * vy + vz * vz
    if SMALLEST_SAFE_SQUARE <= square < inf:
        inverse = 1.0 / sqrt(square)
        vx, vy, vz = vx * inverse, vy * inverse, vz * inverse
    else:
        vx, vy, vz = _unit(vx, vy, vz)
    intensity = ((ux - nx * twice) * vx + (uy - ny * twice) * vy
                 + (uz - nz * twice) * vz)
    if not intensity > decide.MARGIN:
        return 0.0 if intensity < -decide.MARGIN else -1.0
    if intensity >= 1.0:  # rounding past 1 must not overflow a huge power
        return 1.0
    return intensity ** exponent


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


# ---------------------------------------------------------------- what floats cannot settle

def _exact_pixel(plan, column, row, candidates):
    """Return the three integers of pixel (column, row), every decision
    exact (decide.pixel), from the spheres of candidates (every sphere for
    CAREFUL or None) and, for its shadow ray, those the light buffer names;
    where a channel is not settled at any precision decide.py affords, the
    float answer, said once (see unsettled)."""
    index_of = plan.index_of
    if candidates:
        primary = [index_of[id(item)] for item in candidates]
    else:
        primary = list(plan.indices)
    channels, settled = decide.pixel(plan.exact, column, row, primary,
                                     lambda point: _blockers(plan, point))
    if not settled:
        floats = _float_channels(plan, column, row)
        channels = tuple(f if c is None else c for c, f in zip(channels, floats))
        unsettled(plan, column, row)
    return channels


def _blockers(plan, point):
    """Return the indices of the spheres that may block the light for the
    float point (near p_e)."""
    groups = plan.light_buffer.candidates(*point) if plan.light_buffer else None
    if groups is None:
        groups = (plan.shadow,)
    return {plan.index_of[id(shadow)] for group in groups for shadow in group}


def _float_channels(plan, column, row):
    """Return the integers cast_ray gives pixel (column, row)."""
    if plan.teaching is None:  # made once, for every pixel that needs it
        plan.teaching = teaching(plan.scene)
    eye_point, sphere_list, color, light = plan.teaching
    dx = plan.xs[column] - plan.eye[0]
    dy = plan.ys[row] - plan.eye[1]
    dz = plan.plane_z - plan.eye[2]
    seen = cast_ray(Ray(eye_point, Vector(dx, dy, dz)), sphere_list, color, light,
                    eye_point)
    return tuple(channel_integer(value) for value in (seen.r, seen.g, seen.b))


def unsettled(plan, column, row):
    """Say, once a plan, that a channel of pixel (column, row) lies closer
    to an integer than exactly.MOST_DIGITS digits tell, and keeps the float
    answer (plan.warn, if the program gave one)."""
    if not getattr(plan, 'warned', False) and getattr(plan, 'warn', None):
        from .exactly import MOST_DIGITS
        plan.warned = True
        plan.warn('pixel (%d, %d): a channel lies within 10**-%d of an integer, closer than '
                  'the exact arithmetic settles; the float answer is used'
                  % (column, row, MOST_DIGITS))


def _settled(plan, out, marked, first, dxs, encoding):
    """Settle in out, the pieces _cast made in encoding, each pixel it
    marked (a channel within half a slot of an integer): the pixel cast
    again for its values, which stand where they are further from the
    integer than the pixel's channels may err (decide.pixel_channel_error),
    else the pixel made exactly."""
    done = set()
    for start, j, dx, candidates in marked:
        if start in done:
            continue  # (two of its channels marked)
        done.add(start)
        found, _ = _cast(plan, [(j, [(dx, dx * dx, candidates)])], CAPTURE, None, first, dxs)
        channels = None
        if len(found) == 4:
            hit, discriminant, light_distance, highlight, vx, vy, vz = found[0]
            error = decide.pixel_channel_error(
                plan.bounds, plan.bounds_of[id(hit)], discriminant, light_distance,
                sqrt(vx * vx + vy * vy + vz * vz), highlight)
            channels = [_near_channel(value, error) for value in found[1:]]
        if channels is None or None in channels:
            channels = _exact_pixel(plan, first + dxs.index(dx), j, candidates)
        out[start:start + 3] = [encoding.base[channel] for channel in channels]


def _near_channel(value, error):
    """Return the integer of a channel cast as a value in slots (see
    SCALE, NUDGE) when it lies further than error (in integers) from an
    integer, else None."""
    if value is None:  # below every slot
        return 0
    exact = (value - 0.5) / SLOTS  # the channel times 255
    nearest = round(exact)
    if nearest > 0 and not abs(exact - nearest) > error:  # (about 0: 0 either way)
        return None
    return 255 if exact >= 255 else 0 if exact <= 0 else int(exact)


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


def pixel_channels(plan, column, row):
    """Return the three integers the image holds at (column, row)."""
    return tuple(int(word) for word in fast_rows(plan, row, row + 1, column, column + 1).split())


def image_text(plan, jobs=None):
    """Return the plan's whole image as P3 text, as cast.cast_all_rays
    prints it."""
    return p3_header(plan.width, plan.height) + ''.join(
        text for _, text in cast_chunks(plan, P3_TEXT, jobs))
