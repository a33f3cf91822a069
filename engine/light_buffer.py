"""The light buffer (Haines and Greenberg): for shadow rays, the spheres
that may lie between a point and the light, from each sphere's angular
extent seen from the light, on a grid. Part of the culling (culling.py,
whose guarantees it keeps: it may name a sphere a shadow ray misses, never
leave out one it meets); a module of its own, since a scene of a few
spheres needs none (render.py then tries the other spheres in full).

Key: u, v are coordinates across a direction, w along it; a slope is U/V
for a direction (U, V).
"""

import bisect
import math
from array import array
from itertools import compress, repeat
from operator import add, mul, sub, truediv

from .culling import MARGIN, slope_range

# The grid has at most this many cells a side, and holds at most this many
# entries a sphere on average; where _GRID_SIDE a side would hold more than
# _CROWDED spheres a cell (10^6 small spheres: 3.8), up to _CROWDED_SIDE.
# (At 10^6 spheres of samples/large_scene.py, 1024 a side takes a shadow
# ray's spheres from 6.67 to 2.93, and the run from 8.3-11.2 s to
# 8.5-8.8 s; at 10^5, 633 a side instead of 512 took 7% longer.)
_GRID_SIDE = 512
_CROWDED = 2
_CROWDED_SIDE = 1024
_CELLS_PER_SPHERE = 32


def _grid_side(count):
    """Return the side of the grid of count boxes before any coarsening:
    about four cells a box, within _GRID_SIDE (_CROWDED_SIDE where
    crowded)."""
    most = _CROWDED_SIDE if count > _CROWDED * _GRID_SIDE ** 2 else _GRID_SIDE
    return max(1, min(most, int(math.sqrt(count) * 2)))


def _packed(*arrays):
    """Return arrays (array.array, or lists of ints) as one bytes: their
    lengths, then their bytes."""
    arrays = [part if isinstance(part, array) else array('q', part) for part in arrays]
    return array('q', [len(part) for part in arrays]).tobytes() + b''.join(
        part.tobytes() for part in arrays)


def _unpacked(data, *kinds):
    """Return the arrays of _packed data, of these type codes."""
    lengths = array('q')
    lengths.frombytes(data[:8 * len(kinds)])
    found, at = [], 8 * len(kinds)
    for kind, length in zip(kinds, lengths):
        part = array(kind)
        part.frombytes(data[at:at + length * part.itemsize])
        found.append(part)
        at += length * part.itemsize
    return found



class LightBuffer:
    """The spheres that may lie between a point and a light (Haines and
    Greenberg's light buffer): each sphere's angular extent seen from the
    light, on a grid over the plane one unit along the axis from the light
    to the scene."""

    def __init__(self, light, spheres, items=None, lazy=False):
        """Build the buffer for light (x, y, z) and spheres, a sequence of
        (x, y, z, radius) tuples; it names items[index] for each sphere (by
        default its index): where lazy, only the first time a point asks
        for a cell that holds it (items may make it then)."""
        self.light = light
        items = list(range(len(spheres))) if items is None else items
        named = items
        if lazy:  # the cells hold indices until asked for
            items = range(len(spheres))
        self.always = []
        lx, ly, lz = light
        if not spheres:
            self.axis = None
            return
        columns = getattr(spheres, 'columns', None)  # (the same sums, read in C)
        sx = sum(columns[0] if columns else (s[0] for s in spheres)) / len(spheres) - lx
        sy = sum(columns[1] if columns else (s[1] for s in spheres)) / len(spheres) - ly
        sz = sum(columns[2] if columns else (s[2] for s in spheres)) / len(spheres) - lz
        self.axis = _orthonormal_basis(sx, sy, sz)
        boxed, ranges, self.always = self._extents(items, spheres)
        if lazy:
            self._count = len(spheres)
            self._lazy_grid(boxed, ranges)
            self._always_at = array('q', self.always)
            self.always = [named[index] for index in self.always]
            self.items, self.candidates = named, self._lazy_candidates
        else:
            self._grid(boxed, ranges)

    def parts(self):
        """Return a lazy buffer as bytes, which from_parts makes it again
        of (in another process)."""
        numbers = array('d', [number for vector in self.axis for number in vector])
        numbers += array('d', list(self.origin) + [self.cell_size, self.side, self._count,
                                                   len(self.cells)])
        return _packed(numbers, self._keys, self._always_at)

    @classmethod
    def from_parts(cls, light, data, items):
        """Return the lazy buffer for light whose parts() are data, naming
        items[index] for each sphere."""
        numbers, keys, always = _unpacked(data, 'd', 'd', 'q')
        made = cls.__new__(cls)
        made.light = light
        made.axis = tuple(tuple(numbers[at:at + 3]) for at in (0, 3, 6))
        made.origin, made.cell_size = (numbers[9], numbers[10]), numbers[11]
        made.side, made._count, cells = int(numbers[12]), int(numbers[13]), int(numbers[14])
        made._keys, made._always_at = keys, always
        made.cells = [_UNSEEN] * cells if made.side else [None]
        made.always = [items[index] for index in always]
        made.items, made.candidates = items, made._lazy_candidates
        return made

    def _extents(self, items, spheres):
        """Return (boxed, ranges, always) for spheres, named items: the
        items of the spheres with a box, their u and v ranges (slope_range
        of the centre's u and v against w) four floats each, and the items
        of those that may block any way; a sphere wholly behind the light
        is in neither."""
        (e1x, e1y, e1z), (e2x, e2y, e2z), (ax, ay, az) = self.axis
        lx, ly, lz = self.light
        # Each box: its item, and its u and v ranges kept flat (4 floats).
        # (slope_range's branch for a circle wholly in front, with its
        # widening, is written out: see _boxes.)
        boxed, ranges, always = [], array('d'), []
        margin, root, infinity, finite = MARGIN, math.sqrt, math.inf, math.isfinite
        for item, (x, y, z, radius) in zip(items, spheres):
            x, y, z = x - lx, y - ly, z - lz
            w = x * ax + y * ay + z * az
            u, v = x * e1x + y * e1y + z * e1z, x * e2x + y * e2y + z * e2z
            if not finite(u + v + w):
                always.append(item)  # beyond what floats hold
                continue
            r = abs(radius)
            if w > r * 2.0:
                depth = w * w - r * r
                spread = r * root(u * u + depth)
                ul, uh = (u * w - spread) / depth, (u * w + spread) / depth
                ul = (ul - margin) / (1.0 + ul * margin) if 1.0 + ul * margin > 0.0 else -infinity
                uh = (uh + margin) / (1.0 - uh * margin) if 1.0 - uh * margin > 0.0 else infinity
                if not ul <= uh:
                    ul, uh = -infinity, infinity
                spread = r * root(v * v + depth)
                vl, vh = (v * w - spread) / depth, (v * w + spread) / depth
                vl = (vl - margin) / (1.0 + vl * margin) if 1.0 + vl * margin > 0.0 else -infinity
                vh = (vh + margin) / (1.0 - vh * margin) if 1.0 - vh * margin > 0.0 else infinity
                if not vl <= vh:
                    vl, vh = -infinity, infinity
            else:
                u_range = slope_range(u, w, radius)
                v_range = slope_range(v, w, radius)
                if u_range is None or v_range is None:
                    continue  # wholly behind the light: it blocks nothing ahead
                (ul, uh), (vl, vh) = u_range, v_range
            if ul == -infinity or uh == infinity or vl == -infinity or vh == infinity:
                always.append(item)
            else:
                boxed.append(item)
                ranges.extend((ul, uh, vl, vh))
        return boxed, ranges, always

    def coordinates(self, x, y, z):
        """Return the (u, v, w) components of a vector along the axes."""
        e1, e2, a = self.axis
        return (x * e1[0] + y * e1[1] + z * e1[2],
                x * e2[0] + y * e2[1] + z * e2[2],
                x * a[0] + y * a[1] + z * a[2])

    def _grid(self, boxed, ranges):
        """Spread the boxes (the items boxed, with their u and v ranges four
        floats each in ranges) over a square grid of about four cells per
        box, kept as one flat list of (side + 1) ** 2 cells (None when
        empty)."""
        self.origin, self.cell_size, self.side = (0.0, 0.0), 1.0, 0
        self.cells = [None]
        if not boxed:
            return
        u0, v0 = min(ranges[0::4]), min(ranges[2::4])
        extent = max(max(ranges[1::4]) - u0, max(ranges[3::4]) - v0)
        if not (extent / _GRID_SIDE) < math.inf:  # more than floats hold
            self.always.extend(boxed)
            return
        side = _grid_side(len(boxed))
        # Spheres crowded on one another (copies of one scene) would fill
        # many cells each: a coarser grid keeps the entries in bounds.
        while side > 1 and (sum(area for area in self._areas(side, extent, ranges))
                            > _CELLS_PER_SPHERE * len(boxed)):
            side //= 2
        size = (extent / side) or 1.0
        self.origin, self.cell_size, self.side = (u0, v0), size, side + 1
        cells = self.cells = [None] * (side + 1) ** 2
        crowded = side * side // 4 + 4
        floor = math.floor
        for number, item in enumerate(boxed):
            ul, uh, vl, vh = ranges[4 * number:4 * number + 4]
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

    def _lazy_grid(self, boxed, ranges):
        """_grid for a lazy buffer (boxed: the spheres' indices): the same
        grid and the same cells, each box's cells found a column at a time
        (the same operations, passes in C), kept as one sorted array of
        keys, cell * the spheres' count + index, 8 bytes an entry; a cell's
        items are made the first time a point asks for it (_cell)."""
        self.origin, self.cell_size, self.side = (0.0, 0.0), 1.0, 0
        self.cells, self._keys = [None], array('d')
        if not boxed:
            return
        # (strided views of ranges, not copies)
        u_lows, u_highs, v_lows, v_highs = (memoryview(ranges)[k::4] for k in range(4))
        u0, v0 = min(u_lows), min(v_lows)
        extent = max(max(u_highs) - u0, max(v_highs) - v0)
        if not (extent / _GRID_SIDE) < math.inf:  # more than floats hold
            self.always.extend(boxed)
            return
        side = _grid_side(len(boxed))
        floor = math.floor

        def cells_along(lows, highs, origin, size, side):
            """Each box's first and last cell along an axis, as arrays (8
            bytes an entry, where a list holds an int of 28 more)."""
            first = array('q', list(map(floor, map(truediv, map(sub, lows, repeat(origin)),
                                                   repeat(size)))))
            last = list(map(floor, map(truediv, map(sub, highs, repeat(origin)), repeat(size))))
            if max(last) > side:  # (min(side, ...) of each, where one needs it)
                last = [min(side, cell) for cell in last]
            return first, array('q', last)
        while True:  # (as _grid: see there)
            size = (extent / side) or 1.0
            i0s, i1s = cells_along(u_lows, u_highs, u0, size, side)
            j0s, j1s = cells_along(v_lows, v_highs, v0, size, side)
            areas = array('q', list(map(mul, map(sub, map(add, i1s, repeat(1)), i0s),
                                        map(sub, map(add, j1s, repeat(1)), j0s))))
            crowded = side * side // 4 + 4
            if side > 1 and (sum(filter(crowded.__ge__, areas))
                             > _CELLS_PER_SPHERE * len(boxed)):
                side //= 2
                continue
            break
        self.origin, self.cell_size, self.side = (u0, v0), size, side + 1
        row, count = side + 1, float(self._count)
        # The keys as floats (exact: under 2**53), which sort fastest. A box
        # of one cell has its key made at C speed; a larger one, a cell at a
        # time; a crowded one is always tried.
        keys = list(compress(map(add, map(mul, map(float, map(add, map(mul, i0s, repeat(row)),
                                                          j0s)), repeat(count)), boxed),
                             map((1).__eq__, areas)))
        append = keys.append
        for index, i0, i1, j0, j1, area in compress(zip(boxed, i0s, i1s, j0s, j1s, areas),
                                                    map((1).__ne__, areas)):
            if area == 2:  # (the most common after one: its two corners)
                append((i0 * row + j0) * count + index)
                append((i1 * row + j1) * count + index)
                continue
            if area > crowded:
                self.always.append(index)
                continue
            for i in range(i0, i1 + 1):
                for cell in range(i * row + j0, i * row + j1 + 1):
                    append(cell * count + index)
        keys.sort()
        self._keys = array('d', keys)
        self.cells = [_UNSEEN] * (row * row)

    def _cell(self, at):
        """Return the items of cell at of a lazy buffer, in scene order."""
        keys, count = self._keys, float(self._count)
        start = at * count
        low = bisect.bisect_left(keys, start)
        high = bisect.bisect_left(keys, start + count, low)
        items = self.items
        return tuple([items[int(key - start)] for key in keys[low:high]])

    @staticmethod
    def _areas(side, extent, ranges):
        """Yield the cells each box would take on a grid of side cells a
        side over extent (those a crowded box would not take count 0)."""
        u0, v0 = min(ranges[0::4]), min(ranges[2::4])
        size = (extent / side) or 1.0
        crowded = side * side // 4 + 4
        floor = math.floor
        for start in range(0, len(ranges), 4):
            ul, uh, vl, vh = ranges[start:start + 4]
            area = ((min(side, floor((uh - u0) / size)) - floor((ul - u0) / size) + 1)
                    * (min(side, floor((vh - v0) / size)) - floor((vl - v0) / size) + 1))
            yield area if area <= crowded else 0

    def _lazy_candidates(self, x, y, z):
        """candidates, for a lazy buffer: a cell's indices become its items
        the first time a point asks for it."""
        if self.axis is None:
            return (), self.always
        lx, ly, lz = self.light
        u, v, w = self.coordinates(x - lx, y - ly, z - lz)
        if not w > 0.0:
            return None
        i = (u / w - self.origin[0]) / self.cell_size
        j = (v / w - self.origin[1]) / self.cell_size
        if 0.0 <= i < self.side and 0.0 <= j < self.side:
            at = int(i) * self.side + int(j)
            cell = self.cells[at]
            if cell is _UNSEEN:
                cell = self.cells[at] = self._cell(at)
            return cell or (), self.always
        if i == i and j == j:  # off the grid: in no sphere's box
            return (), self.always
        return None  # beyond what floats hold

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


# A lazy light buffer's cell not yet asked for.
_UNSEEN = object()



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
