"""Which spheres a ray can meet: the structures that let the fast renderer
(render.py) leave out the spheres a ray cannot hit.

- ScreenBins: for the primary rays, from the eye through the view's
  pixels, the box of pixels each sphere's silhouette may cover; where the
  boxes pile deep, walked nearest first, a sphere certainly met in a pixel
  hiding there every sphere wholly beyond its centre (_Hiding);
- light_buffer.LightBuffer (Haines and Greenberg), beside this module:
  for shadow rays, each sphere's angular extent seen from the light, on a
  grid (a module of its own, since a scene of a few spheres needs none);
- light_cone: per sphere, the cone of directions from the light that it
  fills, a cheaper test for one shadow ray and one sphere;
- the early-out thresholds for a shadow ray that leaves a sphere from
  outside (AWAY_LEAST_B, AWAY_LEAST_C).

Every answer is conservative: it may name a sphere the ray misses, never
leave out one it meets as collisions.sphere_intersection_t computes it,
rounding and all (but one that a sphere met certainly nearer hides, which
can be neither the nearest hit nor tie with it), so that the renderer that
uses them gives the same bytes as one that tries every sphere. Every angular bound is widened by MARGIN,
far beyond the rounding error of the intersection test, which keeps the
same relative precision at any scale (it rescales lengths far from 1).

Ranges this guarantees:
- the screen boxes, for spheres and an eye whose numbers lie within
  BOX_RANGE (1e150: every square the bounds take stays a float); a sphere
  beyond is in every pixel;
- the light buffer, the cones and the early out, for plain spheres
  (PLAIN_RANGE: numbers within 2**100) and a plain eye and view
  (they place the points lit) and, for the buffer and cones, a plain light.

Key: u, v are coordinates across a direction, w along it; a slope is U/V
for a direction (U, V); m is the unit vector from the light to a centre.
"""

import bisect
import math
from math import inf


# Widening of every angular bound, far beyond the rounding error of the
# intersection test, so that culling never drops a sphere the test would hit.
MARGIN = 1e-9

# Below this half-angle, cos(angle + MARGIN) and cos(angle) are too close
# for a float to tell apart safely: such cones are not used.
NARROWEST_CONE = 1e-4

# A light cone is trusted only for lights nearer than the sphere's gap to
# the light times this: the rounding of a unit direction, which bends a
# ray by about 1e-16 of its length, stays far inside the margin there.
CONE_REACH = 1e4

# Screen boxes are taken for spheres whose numbers lie within this, where
# the squares their bounds take are floats (beyond: in every pixel).
BOX_RANGE = 1e150

# A shadow ray that starts outside a sphere (c > 0) heading away from its
# centre (b > 0) has two negative roots. For plain numbers |q| <= 2**103
# and a = 1 (L_dir is a unit vector), so b above AWAY_LEAST_B and c above
# AWAY_LEAST_C keep q/a and c/q from rounding to zero: as computed, no hit.
AWAY_LEAST_B = 1e-300
AWAY_LEAST_C = 1e-150

# Where the screen boxes cover the pixels more than this many deep on
# average, the bins let the nearer spheres hide the farther (_Hiding).
# (Measured in instructions at 512x384: hiding costs the course's scenes,
# 0.2 to 1.05 deep, 5 to 7% more; a cloud 2.2 deep 2% more, 4.0 deep 11%
# less, 6.3 deep 25% less time.)
DEEP = 3

# _Hiding's bounds: the share of the sizes the floats are made from taken
# beyond their rounding, the least depth along the view (as a share of
# those sizes) of a sphere whose inner box is taken, and the angle its
# half-angle is narrowed by.
HIDING_PAD = 1e-9
HIDING_REACH = 1e4
HIDING_ANGLE = 1e-7

# Rows with at most this many spheres' spans are cut at the span edges.
_FEW_SPANS = 8
# Rows look for the boxes that reach them a block of this many rows at once.
_BLOCK_ROWS = 8

# A scene whose numbers are 0 or within this (or nearer 0 than its
# inverse) is within what the culling's bounds take (see above).
PLAIN_RANGE = 2.0 ** 100


def is_plain(*numbers):
    """Return True when every one of the numbers is 0 or lies within
    PLAIN_RANGE of 1 (between 2**-100 and 2**100 in size)."""
    return all(number == 0.0 or 1 / PLAIN_RANGE <= abs(number) <= PLAIN_RANGE
               for number in numbers)


def plain_column(column):
    """Return True when every number of column is plain (is_plain):
    passes in C."""
    sizes = list(map(abs, column))
    return (math.isfinite(sum(sizes)) and max(sizes, default=0.0) <= PLAIN_RANGE
            and min(filter(None, sizes), default=1.0) >= 1 / PLAIN_RANGE)


def plain_sphere(x, y, z, radius):
    """Return is_plain(x, y, z, radius), written out (once a sphere)."""
    most, least = PLAIN_RANGE, 1 / PLAIN_RANGE
    x, y, z, radius = abs(x), abs(y), abs(z), abs(radius)
    return (x <= most and y <= most and z <= most and radius <= most
            and (x >= least or x == 0.0) and (y >= least or y == 0.0)
            and (z >= least or z == 0.0) and (radius >= least or radius == 0.0))


def within_box_range(*numbers):
    """Return True when every one of the numbers lies within BOX_RANGE."""
    return all(-BOX_RANGE <= number <= BOX_RANGE for number in numbers)


def slope_range(u, v, radius):
    """Return (low, high), the range of slopes U/V over the directions (U, V)
    with V > 0 from the origin of a plane whose rays meet the circle of
    centre (u, v) and this radius, widened by a small margin; either end may
    be infinite; None when no such ray meets it. An origin inside or on the
    circle gives (-inf, inf)."""
    radius = abs(radius)
    if v > radius * 2.0:
        # Wholly in front: the slopes s of the two tangents solve
        # (u - s v)**2 = r**2 (1 + s**2), a quadratic with no angles to take.
        # Its rounding error is far below the margin, which grows with the
        # slope as the angle's derivative 1 + s**2 does.
        depth = v * v - radius * radius
        spread = radius * math.sqrt(u * u + depth)
        low, high = (u * v - spread) / depth, (u * v + spread) / depth
        # _widened, written out
        low = (low - MARGIN) / (1.0 + low * MARGIN) if 1.0 + low * MARGIN > 0.0 else -math.inf
        high = (high + MARGIN) / (1.0 - high * MARGIN) if 1.0 - high * MARGIN > 0.0 else math.inf
        if low <= high:
            return low, high
        return -math.inf, math.inf  # overflow: nothing can be left out
    distance = math.hypot(u, v)
    if not (distance > radius * (1.0 + MARGIN) and distance < math.inf):
        return -math.inf, math.inf  # inside, or beyond what floats hold
    centre = math.atan2(u, v)
    spread = math.asin(radius / distance) + MARGIN
    low, high = centre - spread, centre + spread
    if low >= math.pi / 2 or high <= -math.pi / 2:
        return None
    low = -math.inf if low <= -math.pi / 2 else math.tan(low)
    high = math.inf if high >= math.pi / 2 else math.tan(high)
    return _widened(low, high)


def _widened(low, high):
    """Return the slopes low and high widened by the angle MARGIN each way:
    tan(atan(s) -+ MARGIN) = (s -+ m) / (1 +- s m), m = tan(MARGIN) (near 90
    degrees, where that passes the vertical, without end)."""
    m = MARGIN  # tan(MARGIN), to far better than the margin needs
    low = (low - m) / (1.0 + low * m) if 1.0 + low * m > 0.0 else -math.inf
    high = (high + m) / (1.0 - high * m) if 1.0 - high * m > 0.0 else math.inf
    return low, high


# A cone that culls nothing: every shadow ray tries the sphere.
NO_CONE = (0.0, 0.0, 0.0, math.inf, 0.0)


def light_cone(light, center, radius):
    """Return (mx, my, mz, limit, reach) for a sphere seen from a light: m
    the unit vector from the light to the centre, and a shadow ray of unit
    direction u (from a point toward the light) cannot meet the sphere on
    its way when u.m > limit and the light is nearer than reach.

    The cone is widened by the margin. reach keeps the sphere far from the
    light beside the way's length (gap > (way + distance) / CONE_REACH),
    so that neither the rounding of u, which bends the way by about 1e-16
    of its length near the light, nor that of the intersection test can
    carry a hit across the margin. NO_CONE where the cone is too narrow for
    the widening to show in a cosine (under NARROWEST_CONE radians) or the
    light is inside or on the sphere."""
    mx, my, mz = center[0] - light[0], center[1] - light[1], center[2] - light[2]
    distance = math.sqrt(mx * mx + my * my + mz * mz)
    radius = abs(radius)
    if not (distance > radius * (1.0 + MARGIN) and distance < math.inf):
        return NO_CONE
    spread = math.asin(radius / distance)
    if spread < NARROWEST_CONE:
        return NO_CONE
    # The way to the light runs from the light along -u, inside the cone
    # when (-u).m >= cos(spread + margin).
    gap = distance * (1.0 - MARGIN) - radius
    return (mx / distance, my / distance, mz / distance,
            -math.cos(spread + MARGIN), gap * CONE_REACH - distance)


# ------------------------------------------------------------ primary rays

class ScreenBins:
    """The spheres each primary ray may meet: the rays from eye through the
    points (xs[i], ys[j], 0) of the view. Each sphere gets the box of pixel
    columns i0..i1 and rows j0..j1 that its silhouette may cover, from its
    extent in the xz and yz planes; a sphere no primary ray can reach gets
    none. Rows are asked for in order (within each process), and a sweep
    keeps the boxes that reach them: memory grows with the spheres, not
    with the size of the image.

    With the eye on the view plane every primary ray lies in the plane
    z = eye z, and a sphere is kept, in every pixel, only where (eye z -
    z)**2 >= radius**2 as computed: elsewhere the ray's q has qz = fz
    exactly (its dz is 0), so the discriminant radius**2 - |q|**2 is
    negative, as the intersection test computes it, for every ray."""

    def __init__(self, eye, xs, ys, spheres, items=None, cull=True,
                 everywhere=None, plane_z=0.0, deep=None):
        """Build the bins for eye (x, y, z), the pixel coordinates xs and ys
        (sequences, computed on demand if need be) on the plane z = plane_z
        and spheres, a list of (x, y, z, radius) tuples; the pixels list
        items[index] for each sphere (by default its index), looked up the
        first time a row its box reaches is asked for (items may make it
        then). cull=False puts every sphere in every pixel, and so does
        everywhere[index] True for one sphere. Where the boxes cover the
        pixels more than deep deep on average (by default DEEP), the
        nearer spheres hide the farther (hiding)."""
        self.width, self.height = len(xs), len(ys)
        self.items = list(range(len(spheres))) if items is None else items
        ex, ey, ez = eye
        depth = plane_z - ez  # the z component of every primary ray
        whole = (0, self.width - 1, 0, self.height - 1)
        boxes = []  # (index, i0, i1, j0, j1)
        if not cull:
            boxes = [(index,) + whole for index in range(len(spheres))]
        elif depth == 0.0:
            for index, (x, y, z, radius) in enumerate(spheres):
                fz = ez - z
                if fz * fz <= radius * radius:
                    boxes.append((index,) + whole)
        else:
            side = 1.0 if depth > 0.0 else -1.0
            columns = _Monotone(_slopes(xs, ex, abs(depth)))
            rows = _Monotone(_slopes(ys, ey, abs(depth)))
            boxes = _boxes(spheres, eye, side, columns, rows, everywhere, whole)
        # In the order of their first rows, for the sweep.
        boxes.sort(key=lambda box: box[3])
        self._by_first_row = boxes
        # Where the boxes pile deep, the nearer spheres hide the farther
        # (see _Hiding): the plan's choice, by the boxes' mean depth.
        self._hiding = None
        deep = DEEP if deep is None else deep
        if depth != 0.0 and cull and len(boxes) > _FEW_SPANS and self.width and self.height:
            covered = sum((i1 - i0 + 1) * (j1 - j0 + 1) for _, i0, i1, j0, j1 in boxes)
            if covered > deep * self.width * self.height:
                self._hiding = _Hiding(eye, side, columns, rows, spheres, everywhere,
                                       xs, ys, plane_z)
        self._restart()

    @property
    def hiding(self):
        """True when the nearer spheres' hits leave the farther spheres
        out of the pixels they hide (the boxes pile deeper than deep)."""
        return self._hiding is not None

    @property
    def boxes(self):
        """Each sphere's box, (index, i0, i1, j0, j1), in scene order."""
        return sorted(self._by_first_row)

    def boxed(self):
        """Return the indices of the spheres with a box, in the order of
        their first rows."""
        return [box[0] for box in self._by_first_row]

    def _restart(self):
        """Begin the sweep over the rows again from the top."""
        self._next = 0       # in _by_first_row, the first box not yet seen
        self._active = []    # the boxes seen that may still reach a row
        self._in_order = []  # the same, in scene order
        self._swept_to = 0   # no row above this is asked for any more

    def _reaching(self, start, stop):
        """Return the boxes (index, item, i0, i1, j0, j1) that reach a row
        from start to stop - 1, in scene order (with hiding, _Hiding.box's
        boxes, nearest first)."""
        if start < self._swept_to:
            self._restart()
        by_first_row, active, items = self._by_first_row, self._active, self.items
        hiding = self._hiding
        added = False
        while self._next < len(by_first_row) and by_first_row[self._next][3] < stop:
            index, i0, i1, j0, j1 = by_first_row[self._next]
            self._next += 1
            if j1 < start:
                continue  # wholly above the rows asked for (another process's)
            if hiding is None:
                active.append((index, items[index], i0, i1, j0, j1))
            else:  # nearest first; its item looked up once a pixel holds it
                active.append(hiding.box(index, i0, i1, j0, j1))
            added = True
        kept = [box for box in active if box[5] >= start]
        if added or len(kept) != len(active):
            self._in_order = sorted(kept)
        self._active, self._swept_to = kept, start
        return self._in_order

    def rows(self, start, stop, first=0, last=None):
        """Yield, for each row from start to stop, a list holding for each
        pixel of the columns first..last-1 (all by default) None or the
        items of the spheres its ray may meet, in scene order (pixels
        may share one list: it is not to be changed); with hiding, those
        of them that may be as near as the nearest hit, nearest first."""
        last = self.width if last is None else last
        whole = first == 0 and last == self.width
        reaching, block, block_start = [], None, start
        for j in range(start, stop):
            if j == start or j % _BLOCK_ROWS == 0:
                # The boxes that reach this row's block of rows.
                block_stop = min(stop, (j // _BLOCK_ROWS + 1) * _BLOCK_ROWS)
                reaching = self._reaching(j, block_stop)
                if self._hiding is not None:
                    block, block_start = self._hidden_rows(reaching, j, block_stop,
                                                           first, last), j
            if block is not None:
                yield block[j - block_start]
                continue
            pixels = [None] * (last - first)
            if whole:
                spans = [(item, i0, i1) for _, item, i0, i1, j0, j1 in reaching
                         if j0 <= j <= j1]
            else:
                spans = [(item, max(i0, first) - first, min(i1, last - 1) - first)
                         for _, item, i0, i1, j0, j1 in reaching
                         if j0 <= j <= j1 and i0 < last and i1 >= first]
            if len(spans) <= _FEW_SPANS:
                # Few wide spans (sphere.in's floor covers whole rows): the
                # pixels between two span edges share one list.
                edges = sorted({i0 for _, i0, _ in spans}
                               | {i1 + 1 for _, _, i1 in spans})
                for left, right in zip(edges, edges[1:]):
                    here = [item for item, i0, i1 in spans if i0 <= left <= i1]
                    if here:
                        pixels[left:right] = [here] * (right - left)
            else:
                for item, i0, i1 in spans:
                    for i in range(i0, i1 + 1):
                        if pixels[i] is None:
                            pixels[i] = [item]
                        else:
                            pixels[i].append(item)
            yield pixels


    def _hidden_rows(self, reaching, start, stop, first, last):
        """Return the pixels of rows start..stop-1 (columns first..last-1)
        from the boxes reaching them (_Hiding.box's, nearest first): each
        pixel's list keeps a sphere only while no sphere before it is
        certainly met nearer than the sphere's nearest point (the least
        far of the inner boxes holding the pixel so far, its depth). A
        sphere hidden in every pixel of a row is not looked at there, and
        one hidden in all its rows is not looked up."""
        pixels = [[None] * (last - first) for _ in range(start, stop)]
        depths = [[inf] * (last - first) for _ in range(start, stop)]
        items = self.items
        for near, index, i0, i1, j0, j1, far, k0, k1, kj0, kj1 in reaching:
            if i1 < first or i0 >= last:
                continue
            low, high = max(i0, first) - first, min(i1, last - 1) - first + 1
            item = None
            for row in range(max(j0, start) - start, min(j1, stop - 1) - start + 1):
                depth = depths[row]
                if near >= max(depth[low:high]):
                    continue  # hidden in every pixel of this row
                if item is None:
                    item = items[index]
                here = pixels[row]
                for i in range(low, high):
                    if near < depth[i]:
                        if here[i] is None:
                            here[i] = [item]
                        else:
                            here[i].append(item)
                if kj0 <= row + start <= kj1:  # certainly met, no farther than far
                    for i in range(max(k0, first) - first, min(k1, last - 1) - first + 1):
                        if far < depth[i]:
                            depth[i] = far
        return pixels


class _Hiding:
    """What lets a nearer sphere hide a farther one from the primary rays
    (a ray's nearest hit is at least as near as any sphere it certainly
    meets): for each sphere with a screen box, near, at most the distance
    from the eye to any point of it, and, where its cone of directions
    from the eye is wide enough, its inner box, the pixels whose rays
    certainly meet it, as the exact numbers of the text have it, at a
    distance of at most far (the distance to its centre). A sphere whose
    near is at least a pixel's depth, the least far of the inner boxes
    that hold the pixel, is strictly farther than that pixel's nearest
    hit, which it cannot be, nor tie with: it is left out there.

    The bounds take HIDING_PAD of the sizes the floats are made from
    beyond their rounding; inner boxes are taken only for spheres wholly
    in front, the sizes within HIDING_REACH of their depth along the view
    and of the view's distance from the eye (where the rounding of the
    rays' slopes stays far inside the margin), their half-angle narrowed
    by HIDING_ANGLE."""

    def __init__(self, eye, side, columns, rows, spheres, everywhere, xs, ys, plane_z):
        self.eye, self.side, self.columns, self.rows = eye, side, columns, rows
        self.spheres, self.everywhere = spheres, everywhere
        self.scale = (sum(map(abs, eye)) + abs(plane_z)
                      + max(abs(xs[0]), abs(xs[-1])) + max(abs(ys[0]), abs(ys[-1])))
        # the pixels' slopes hold HIDING_REACH of their sizes' rounding
        self.inner = self.scale <= HIDING_REACH * abs(plane_z - eye[2])

    def box(self, index, i0, i1, j0, j1):
        """Return the box (near, index, i0, i1, j0, j1, far, k0, k1, kj0,
        kj1) of sphere index, whose screen box is i0..i1, j0..j1 and inner
        box k0..k1, kj0..kj1 (k0 > k1 and kj0 > kj1 where it has none)."""
        x, y, z, radius = self.spheres[index]
        ex, ey, ez = self.eye
        fx, fy, fz = x - ex, y - ey, z - ez
        r = abs(radius)
        distance = math.sqrt(fx * fx + fy * fy + fz * fz)
        scale = self.scale + abs(x) + abs(y) + abs(z) + r + distance
        pad = HIDING_PAD * scale
        near = distance - r - pad
        if not near > -math.inf or (self.everywhere is not None and self.everywhere[index]):
            return (-math.inf, index, i0, i1, j0, j1, math.inf, 1, 0, 1, 0)
        v = fz * self.side  # the centre's depth along the view
        if self.inner and v > 2.0 * r and scale <= HIDING_REACH * v and distance > r + pad:
            half = math.asin(r / distance) * (1.0 - HIDING_PAD) / math.sqrt(2.0) - HIDING_ANGLE
            if half > 0.0:
                # The rays' directions scaled to depth 1 along the view are
                # points of a plane at distance 1 from the eye: two of them
                # make an angle of at most their distance apart, so the
                # square of half-side half about the centre's point lies
                # within the sphere's cone, narrowed by the margins.
                u, w = fx / v, fy / v
                k0, k1 = self.columns.span(u - half, u + half)
                kj0, kj1 = self.rows.span(w - half, w + half)
                if k0 <= k1 and kj0 <= kj1:
                    return (near, index, i0, i1, j0, j1, distance + pad, k0, k1, kj0, kj1)
        return (near, index, i0, i1, j0, j1, math.inf, 1, 0, 1, 0)


# Up to this many pixels along an axis, the primary rays' slopes are listed
# (a list is searched many times faster); beyond, they are computed on
# demand, so that memory does not grow with the image.
_LISTED_SLOPES = 1 << 16


def _slopes(coordinates, origin, depth):
    """Return the sequence (coordinates[i] - origin) / depth: a list, or
    for a long axis a _Slopes that computes each when asked."""
    if len(coordinates) <= _LISTED_SLOPES:
        return [(x - origin) / depth for x in coordinates]
    return _Slopes(coordinates, origin, depth)


class _Slopes:
    """The sequence (coordinates[i] - origin) / depth, computed on demand:
    the slopes of the primary rays across a row or down a column."""

    def __init__(self, coordinates, origin, depth):
        self.coordinates, self.origin, self.depth = coordinates, origin, depth

    def __len__(self):
        return len(self.coordinates)

    def __getitem__(self, index):
        return (self.coordinates[index] - self.origin) / self.depth


class _Negated:
    """The sequence -values[i], computed on demand."""

    def __init__(self, values):
        self.values = values

    def __len__(self):
        return len(self.values)

    def __getitem__(self, index):
        return -self.values[index]


def _boxes(spheres, eye, side, columns, rows, everywhere, whole):
    """Return the screen boxes (index, i0, i1, j0, j1) of spheres that a
    primary ray may meet: the columns.span of slope_range(x - ex, (z - ez)
    * side, radius) and the rows.span of slope_range(y - ey, ...), whole
    for a sphere of everywhere (a list of bools, or None). (An overflowing
    difference makes slope_range give every slope.)

    slope_range's branch for a circle wholly in front, with its widening,
    and span are written out here (the same operations in the same order,
    on the same floats), a sphere's rows only where some column of pixels
    may see it: a call a sphere and axis costs as much as the arithmetic,
    and a large scene has a million of them. A test checks the boxes
    against slope_range and span."""
    ex, ey, ez = eye
    margin, root, infinity = MARGIN, math.sqrt, math.inf
    first_at, last_at = bisect.bisect_left, bisect.bisect_right
    column_keys, row_keys = columns.keys, rows.keys
    column_count, row_count = len(column_keys), len(row_keys)
    columns_down, rows_down = columns.descending, rows.descending
    boxes = []
    append = boxes.append
    for index, (x, y, z, radius) in enumerate(spheres):
        if everywhere is not None and everywhere[index]:
            append((index,) + whole)
            continue
        v = (z - ez) * side
        r = abs(radius)
        if not v > r * 2.0:  # not wholly in front: slope_range itself
            x_range = slope_range(x - ex, v, radius)
            y_range = slope_range(y - ey, v, radius)
            if x_range is not None and y_range is not None:
                i0, i1 = columns.span(*x_range)
                j0, j1 = rows.span(*y_range)
                if i0 <= i1 and j0 <= j1:
                    append((index, i0, i1, j0, j1))
            continue
        depth = v * v - r * r
        # the columns
        u = x - ex
        spread = r * root(u * u + depth)
        low, high = (u * v - spread) / depth, (u * v + spread) / depth
        low = (low - margin) / (1.0 + low * margin) if 1.0 + low * margin > 0.0 else -infinity
        high = (high + margin) / (1.0 - high * margin) if 1.0 - high * margin > 0.0 else infinity
        if not low <= high:
            low, high = -infinity, infinity
        if columns_down:
            low, high = -high, -low
        i0 = first_at(column_keys, low)
        if i0 == column_count or column_keys[i0] > high:
            continue  # between two columns of pixels
        i1 = last_at(column_keys, high, i0) - 1
        # the rows
        u = y - ey
        spread = r * root(u * u + depth)
        low, high = (u * v - spread) / depth, (u * v + spread) / depth
        low = (low - margin) / (1.0 + low * margin) if 1.0 + low * margin > 0.0 else -infinity
        high = (high + margin) / (1.0 - high * margin) if 1.0 - high * margin > 0.0 else infinity
        if not low <= high:
            low, high = -infinity, infinity
        if rows_down:
            low, high = -high, -low
        j0 = first_at(row_keys, low)
        if j0 == row_count or row_keys[j0] > high:
            continue  # between two rows of pixels
        append((index, i0, i1, j0, last_at(row_keys, high, j0) - 1))
    return boxes


class _Monotone:
    """A sequence of values sorted up or down, searched for the indices
    whose values lie in a range."""

    def __init__(self, values):
        self.descending = len(values) > 1 and values[0] > values[-1]
        self.keys = values
        if self.descending:
            self.keys = ([-value for value in values] if isinstance(values, list)
                         else _Negated(values))

    def span(self, low, high):
        """Return (first, last), the indices whose values lie in
        [low, high]; first > last when none do."""
        if self.descending:
            low, high = -high, -low
        first = bisect.bisect_left(self.keys, low)
        return first, bisect.bisect_right(self.keys, high) - 1
