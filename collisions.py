"""Where rays meet spheres.

sphere_intersection_point finds the nearest point (t >= 0) at which a ray
meets a sphere, find_intersection_points does so for a list of spheres, and
sphere_normal_at_point gives the outward unit normal there.

The intersection uses one numerically stable formulation (Haines, Guenther
and Akenine-Moeller, "Precision Improvements for Ray/Sphere Intersection",
Ray Tracing Gems, 2019, ch. 7). With the ray pt + t*dir and f = pt - center:

    a = dir.dir        b = f.dir   (half the textbook B)
    c = f.f - radius**2
    the discriminant, divided by 4a:   radius**2 - |f - (b/a) dir|**2

The textbook discriminant B*B - 4*A*C subtracts two nearly equal large
numbers when the sphere is small and far away; the form above does not.
The two roots are then t = c/q and t = q/a, q = -(b + sign(b) sqrt(a disc)),
which avoids the cancellation of -B + sqrt(B*B - 4AC) for the nearer root.

Key: a, b, c as above; t is the distance along the ray in units of |dir|.
"""

import bisect
import math

from utility import square_root
from vector_math import (difference_point, difference_vector, dot_vector,
                         normalize_vector, scale_vector, translate_point,
                         vector_from_to)


def sphere_intersection_t(ray, sphere):
    """Return the smallest t >= 0 at which ray meets sphere, or None when
    it does not (also for a zero direction or a sphere of radius 0)."""
    a = dot_vector(ray.dir, ray.dir)
    radius_squared = sphere.radius * sphere.radius
    if not a > 0.0 or not radius_squared > 0.0:
        return None
    f = difference_point(ray.pt, sphere.center)
    b = dot_vector(f, ray.dir)
    closest = difference_vector(f, scale_vector(ray.dir, b / a))
    discriminant = radius_squared - dot_vector(closest, closest)
    if discriminant < 0.0:
        return None
    c = dot_vector(f, f) - radius_squared
    return nearest_root(a, b, c, discriminant)


def nearest_root(a, b, c, discriminant):
    """Return the smallest root t >= 0 of a t**2 + 2 b t + c = 0 given its
    discriminant divided by 4a (>= 0), or None when both roots are
    negative; by the stable q-form, t = c/q and t = q/a."""
    root = square_root(a * discriminant)
    q = -(b + root) if b >= 0.0 else root - b
    if q == 0.0:  # b and the discriminant are both 0: a double root at 0
        return abs(q)  # that 0, as a number of the ray's own kind
    near, far = c / q, q / a
    if far < near:
        near, far = far, near
    if near >= 0.0:
        return near
    if far >= 0.0:
        return far
    return None


def sphere_intersection_point(ray, sphere):
    """Return the Point nearest to ray.pt (t >= 0) where ray meets sphere,
    or None when it does not meet it."""
    t = sphere_intersection_t(ray, sphere)
    if t is None:
        return None
    return translate_point(ray.pt, scale_vector(ray.dir, t))


def find_intersection_points(sphere_list, ray):
    """Return a list of (sphere, point) pairs, one for each sphere that ray
    meets, in the order of sphere_list; an empty list when it meets none."""
    result = []
    for sphere in sphere_list:
        point = sphere_intersection_point(ray, sphere)
        if point is not None:
            result.append((sphere, point))
    return result


def sphere_normal_at_point(sphere, point):
    """Return the unit Vector from the centre of sphere out through point."""
    return normalize_vector(vector_from_to(sphere.center, point))


# ------------------------------------------------- which spheres can a ray meet
#
# Both structures below answer that question conservatively: they may name a
# sphere the ray misses, never leave out one it meets (as computed by
# sphere_intersection_t, rounding and all), so the renderer that uses them
# gives the same bytes as the one that tries every sphere.

# Widening of every angular bound, far beyond the rounding error of the
# intersection test, so that culling never drops a sphere the test would hit.
_MARGIN = 1e-9

# Below this half-angle, cos(angle + _MARGIN) and cos(angle) are too close
# for a float to tell apart safely: such cones are not used.
_NARROWEST_CONE = 1e-4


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
        low, high = (low - _MARGIN * (1.0 + low * low),
                     high + _MARGIN * (1.0 + high * high))
        if low <= high:
            return low, high
        return -math.inf, math.inf  # overflow: nothing can be left out
    distance = math.hypot(u, v)
    if not (distance > radius * (1.0 + _MARGIN) and distance < math.inf):
        return -math.inf, math.inf  # inside, or beyond what floats hold
    centre = math.atan2(u, v)
    spread = math.asin(radius / distance) + _MARGIN
    low, high = centre - spread, centre + spread
    if low >= math.pi / 2 or high <= -math.pi / 2:
        return None
    low = -math.inf if low <= -math.pi / 2 else math.tan(low)
    high = math.inf if high >= math.pi / 2 else math.tan(high)
    return (low - _MARGIN * (1.0 + abs(low)), high + _MARGIN * (1.0 + abs(high)))


def light_cone(light, center, radius):
    """Return (mx, my, mz, limit, reach) for a sphere seen from a light: m
    the unit vector from the light to the centre, and a shadow ray of unit
    direction u (from a point toward the light) cannot meet the sphere on
    its way when u.m > limit and the light is nearer than reach.

    The cone is widened by the margin. reach keeps the sphere far from the
    light beside the way's length (gap > 1e-4 (way + distance)), so that
    neither the rounding of u, which bends the way by about 1e-16 of its
    length near the light, nor that of the intersection test can carry a
    hit across the margin. Every ray is tried (limit inf) where the cone is
    too narrow for the widening to show in a cosine (under 1e-4 radians) or
    the light is inside or on the sphere."""
    mx, my, mz = center[0] - light[0], center[1] - light[1], center[2] - light[2]
    distance = math.sqrt(mx * mx + my * my + mz * mz)
    radius = abs(radius)
    if not (distance > radius * (1.0 + _MARGIN) and distance < math.inf):
        return 0.0, 0.0, 0.0, math.inf, 0.0
    spread = math.asin(radius / distance)
    if spread < _NARROWEST_CONE:
        return 0.0, 0.0, 0.0, math.inf, 0.0
    # The way to the light runs from the light along -u, inside the cone
    # when (-u).m >= cos(spread + margin).
    gap = distance * (1.0 - _MARGIN) - radius
    return (mx / distance, my / distance, mz / distance,
            -math.cos(spread + _MARGIN), gap * 1e4 - distance)


# Rows with at most this many spheres' spans are cut at the span edges.
_FEW_SPANS = 8
# Each block of this many rows keeps the boxes that reach into it.
_BLOCK_ROWS = 8


class ScreenBins:
    """The spheres each primary ray may meet: the rays from eye through the
    points (xs[i], ys[j], 0) of the view. Each sphere gets the box of pixel
    columns i0..i1 and rows j0..j1 that its silhouette may cover, from its
    extent in the xz and yz planes; a sphere no primary ray can reach gets
    none. Each block of _BLOCK_ROWS rows lists the boxes that reach into
    it, so that a row looks only at those."""

    def __init__(self, eye, xs, ys, spheres, items=None, cull=True):
        """Build the bins for eye (x, y, z), the pixel coordinates xs and ys
        and spheres, a list of (x, y, z, radius) tuples; the pixels list
        items[index] for each sphere (by default its index); cull=False puts
        every sphere in every pixel."""
        self.width = len(xs)
        self.items = list(range(len(spheres))) if items is None else items
        ex, ey, ez = eye
        depth = 0.0 - ez  # the z component of every primary ray
        self.boxes = []
        if depth == 0.0 or not cull:  # rays parallel to the view plane
            self.boxes = [(index, 0, len(xs) - 1, 0, len(ys) - 1)
                          for index in range(len(spheres))]
            self._block_boxes(len(ys), every=True)
            return
        side = 1.0 if depth > 0.0 else -1.0
        columns = _Monotone([(x - ex) / abs(depth) for x in xs])
        rows = _Monotone([(y - ey) / abs(depth) for y in ys])
        for index, (x, y, z, radius) in enumerate(spheres):
            # An overflowing difference makes slope_range give every slope.
            x_range = slope_range(x - ex, (z - ez) * side, radius)
            y_range = slope_range(y - ey, (z - ez) * side, radius)
            if x_range is None or y_range is None:
                continue
            i0, i1 = columns.span(*x_range)
            j0, j1 = rows.span(*y_range)
            if i0 <= i1 and j0 <= j1:
                self.boxes.append((index, i0, i1, j0, j1))
        self._block_boxes(len(ys))

    def _block_boxes(self, height, every=False):
        """Fill self.blocks: for each block of rows, the boxes (with their
        items) that reach into it, in scene order; every=True: all boxes
        reach every row, and all blocks share one list."""
        count = (height + _BLOCK_ROWS - 1) // _BLOCK_ROWS
        if every:
            shared = [(self.items[index], i0, i1, j0, j1)
                      for index, i0, i1, j0, j1 in self.boxes]
            self.blocks = [shared] * count
            return
        self.blocks = [[] for _ in range(count)]
        for index, i0, i1, j0, j1 in self.boxes:
            box = (self.items[index], i0, i1, j0, j1)
            for block in range(j0 // _BLOCK_ROWS, j1 // _BLOCK_ROWS + 1):
                self.blocks[block].append(box)

    def rows(self, start, stop):
        """Yield, for each row from start to stop, a list holding for each
        pixel None or the items of the spheres its ray may meet, in scene
        order (pixels may share one list: it is not to be changed)."""
        for j in range(start, stop):
            pixels = [None] * self.width
            spans = [(item, i0, i1)
                     for item, i0, i1, j0, j1 in self.blocks[j // _BLOCK_ROWS]
                     if j0 <= j <= j1]
            if len(spans) <= _FEW_SPANS:
                # Few wide spans (sphere.in's floor covers whole rows): the
                # pixels between two span edges share one list.
                edges = sorted({i0 for _, i0, _ in spans}
                               | {i1 + 1 for _, _, i1 in spans})
                for left, right in zip(edges, edges[1:]):
                    items = [item for item, i0, i1 in spans if i0 <= left <= i1]
                    if items:
                        pixels[left:right] = [items] * (right - left)
            else:
                for item, i0, i1 in spans:
                    for i in range(i0, i1 + 1):
                        if pixels[i] is None:
                            pixels[i] = [item]
                        else:
                            pixels[i].append(item)
            yield pixels


class _Monotone:
    """A list of values sorted up or down, searched for the indices whose
    values lie in a range."""

    def __init__(self, values):
        self.descending = len(values) > 1 and values[0] > values[-1]
        self.keys = [-v for v in values] if self.descending else values

    def span(self, low, high):
        """Return (first, last), the indices whose values lie in
        [low, high]; first > last when none do."""
        if self.descending:
            low, high = -high, -low
        first = bisect.bisect_left(self.keys, low)
        return first, bisect.bisect_right(self.keys, high) - 1


class LightBuffer:
    """The spheres that may lie between a point and a light (Haines and
    Greenberg's light buffer): each sphere's angular extent seen from the
    light, on a grid over the plane one unit along the axis from the light
    to the scene. Key: u, v are coordinates on that plane."""

    def __init__(self, light, spheres, items=None):
        """Build the buffer for light (x, y, z) and spheres, a list of
        (x, y, z, radius) tuples; it names items[index] for each sphere (by
        default its index)."""
        self.light = light
        items = list(range(len(spheres))) if items is None else items
        self.always = []
        lx, ly, lz = light
        if not spheres:
            self.axis = None
            return
        sx = sum(s[0] for s in spheres) / len(spheres) - lx
        sy = sum(s[1] for s in spheres) / len(spheres) - ly
        sz = sum(s[2] for s in spheres) / len(spheres) - lz
        self.axis = _orthonormal_basis(sx, sy, sz)
        (e1x, e1y, e1z), (e2x, e2y, e2z), (ax, ay, az) = self.axis
        boxes = []
        for item, (x, y, z, radius) in zip(items, spheres):
            x, y, z = x - lx, y - ly, z - lz
            w = x * ax + y * ay + z * az
            u, v = x * e1x + y * e1y + z * e1z, x * e2x + y * e2y + z * e2z
            if not math.isfinite(u + v + w):
                self.always.append(item)  # beyond what floats hold
                continue
            u_range = slope_range(u, w, radius)
            v_range = slope_range(v, w, radius)
            if u_range is None or v_range is None:
                continue  # wholly behind the light: it blocks nothing ahead
            if math.inf in (-u_range[0], u_range[1], -v_range[0], v_range[1]):
                self.always.append(item)
            else:
                boxes.append((item, u_range, v_range))
        self._grid(boxes)

    def coordinates(self, x, y, z):
        """Return the (u, v, w) components of a vector along the axes."""
        e1, e2, a = self.axis
        return (x * e1[0] + y * e1[1] + z * e1[2],
                x * e2[0] + y * e2[1] + z * e2[2],
                x * a[0] + y * a[1] + z * a[2])

    def _grid(self, boxes):
        """Spread the boxes over a square grid of about four cells per box,
        kept as one flat list of (side + 1) ** 2 cells (None when empty)."""
        self.origin, self.cell_size, self.side = (0.0, 0.0), 1.0, 0
        self.cells = [None]
        if not boxes:
            return
        u0 = min(b[1][0] for b in boxes)
        v0 = min(b[2][0] for b in boxes)
        extent = max(max(b[1][1] for b in boxes) - u0,
                     max(b[2][1] for b in boxes) - v0)
        side = max(1, min(512, int(math.sqrt(len(boxes)) * 2)))
        size = (extent / side) or 1.0
        if not size < math.inf:  # the boxes span more than floats hold
            self.always.extend(b[0] for b in boxes)
            return
        self.origin, self.cell_size, self.side = (u0, v0), size, side + 1
        cells = self.cells = [None] * (side + 1) ** 2
        crowded = side * side // 4 + 4
        floor = math.floor
        for item, (ul, uh), (vl, vh) in boxes:
            i0, i1 = floor((ul - u0) / size), min(side, floor((uh - u0) / size))
            j0, j1 = floor((vl - v0) / size), min(side, floor((vh - v0) / size))
            if (i1 - i0 + 1) * (j1 - j0 + 1) > crowded:
                self.always.append(item)
                continue
            for i in range(i0, i1 + 1):
                for cell in range(i * (side + 1) + j0, i * (side + 1) + j1 + 1):
                    if cells[cell] is None:
                        cells[cell] = [item]
                    else:
                        cells[cell].append(item)

    def candidates(self, x, y, z):
        """Return two lists that together name the spheres that may block
        the way from the point (x, y, z) to the light, or None when every
        sphere may."""
        if self.axis is None:
            return (), self.always
        lx, ly, lz = self.light
        u, v, w = self.coordinates(x - lx, y - ly, z - lz)
        if not w > 0.0:
            return None
        i = (u / w - self.origin[0]) / self.cell_size
        j = (v / w - self.origin[1]) / self.cell_size
        if 0.0 <= i < self.side and 0.0 <= j < self.side:
            return self.cells[int(i) * self.side + int(j)] or (), self.always
        if i == i and j == j:  # off the grid: in no sphere's box
            return (), self.always
        return None  # beyond what floats hold


def _orthonormal_basis(x, y, z):
    """Return unit vectors (e1, e2, a) at right angles, a along (x, y, z)
    (or along z when that is zero or not finite)."""
    largest = max(abs(x), abs(y), abs(z))
    if not 0.0 < largest < math.inf:
        x, y, z, largest = 0.0, 0.0, 1.0, 1.0
    x, y, z = x / largest, y / largest, z / largest
    length = math.sqrt(x * x + y * y + z * z)
    a = (x / length, y / length, z / length)
    helper = (1.0, 0.0, 0.0) if abs(a[0]) < 0.9 else (0.0, 1.0, 0.0)
    e1 = _cross(a, helper)
    n = math.sqrt(e1[0] ** 2 + e1[1] ** 2 + e1[2] ** 2)
    e1 = (e1[0] / n, e1[1] / n, e1[2] / n)
    return e1, _cross(a, e1), a


def _cross(p, q):
    """Return the cross product of two 3-tuples."""
    return (p[1] * q[2] - p[2] * q[1], p[2] * q[0] - p[0] * q[2],
            p[0] * q[1] - p[1] * q[0])
