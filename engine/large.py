"""The plan of a large scene: render.ScenePlan for a SphereArray of more
than render._EAGER_MOST spheres lit from plain numbers, which makes what a
sphere needs only when a ray first asks for it.

The scene stays its array of numbers: the culling structures are built
from its columns (strided views, passes in C), by two processes where the
program renders with more than one; a sphere's Primary, colouring and
bounds are made the first time a row its screen box reaches asks, its
Shadow the first time a shadow ray's cell holds it. A module of its own,
since a scene of the course's size needs none of it. The tests check that
a lazy plan gives the bytes of an eager one (render._compile) and of brute
force.

Key: a position is a sphere's place among the kept ones (those of radius
0 left out), its index its place in the scene.
"""

from array import array
from functools import partial
from itertools import compress, repeat
from math import hypot
from operator import add, mul, sub

from . import decide, processes
from .culling import BOX_RANGE, ScreenBins, plain_column, plain_sphere
from .decide import within_colour_range
from .light_buffer import LightBuffer
from .scene import FIELDS


class Boxes:
    """The centres and radii of a lazy plan's spheres, four columns, as a
    sequence of (x, y, z, radius) tuples for the culling structures (made
    as they are read: no tuple is kept a sphere)."""

    __slots__ = ('columns',)

    def __init__(self, *columns):
        self.columns = columns

    def __len__(self):
        return len(self.columns[0])

    def __iter__(self):
        return zip(*self.columns)

    def __getitem__(self, position):
        return tuple(column[position] for column in self.columns)


class Made:
    """A lazy plan's Primary tuples as a sequence: make(position) gives
    the one at a position, making it the first time."""

    __slots__ = ('make', 'count')

    def __init__(self, make, count):
        self.make, self.count = make, count

    def __len__(self):
        return self.count

    def __getitem__(self, position):
        if not 0 <= position < self.count:
            raise IndexError(position)
        return self.make(position)


def compile_plan(plan, scene, culls, light_plain, jobs):
    """Compile plan (a render.ScenePlan) for a large scene: the screen bins
    and the light buffer, made here; a sphere's Primary, its colouring and
    its decide.SphereBounds only the first time a row its screen box
    reaches asks (primary_of), its Shadow the first time a shadow ray's
    cell holds it, or its Primary is made (shadow_of), by each process for
    itself. The bounds of the spheres of a radius on one side of the eye
    are their group's worst, over the spheres with a screen box (only
    those have a p_e), which also gives the plan's largest errors; a
    sphere stiff at its group's bounds stays stiff."""
    numbers = plan._numbers = scene.spheres.numbers
    # The scene a column at a time (passes in C), a sphere at a time
    # only where a column holds something unusual. (The columns are
    # strided views of the scene's array, not copies.)
    columns = [memoryview(numbers)[k::FIELDS] for k in range(4)]
    xs, ys, zs, radii = columns
    kept = range(len(radii))
    if not min(map(abs, radii), default=1.0) > 1e-150:  # a square may not be > 0
        kept = [index for index, (x, y, z, radius) in enumerate(zip(*columns))
                if radius * radius > 0.0 or not plain_sphere(x, y, z, radius)]
        columns = [array('d', [column[index] for index in kept]) for column in columns]
        xs, ys, zs, radii = columns
    boxes = Boxes(xs, ys, zs, radii)
    plan.indices = kept
    plan._primaries, plan._shared, plan._made_index, plan._bounds_of = (
        [None] * len(kept), {}, {}, {})
    plan.primary = Made(partial(primary_of, plan), len(kept))
    # The light buffer depends on the centres and radii alone: with more
    # than one process, a worker builds it while this one finds the rest
    # (_sizes) and builds the bins and the bounds (processes.in_order: a
    # worker that fails leaves it to this one).
    found = {}

    def built(part):
        if part == 'light':
            return LightBuffer(plan.light, boxes, range(len(boxes)), lazy=True).parts()
        everywhere, found['blockers'] = _sizes(plan, numbers, columns)
        return ScreenBins(plan.eye, plan.xs, plan.ys, boxes, plan.primary, culls,
                          everywhere, plan.plane_z)
    parts = processes.in_order(['bins', 'light'], built, min(jobs, 2))
    try:
        plan.bins = next(parts)
        blockers = found['blockers']
        _bounds(plan, columns, plan._gaps(scene), blockers)
        light_parts = next(parts)
    finally:
        parts.close()
    # Every centre and radius plain (is_plain, a column at a time): no
    # sphere's cone needs its own look.
    plan._coned, plan._blockers = light_plain, blockers
    plan._all_plain = all(plain_column(column) for column in columns)
    plan._shadows = [None] * len(kept)
    plan.shadow = Made(partial(shadow_of, plan), len(kept))
    plan.light_buffer = LightBuffer.from_parts(plan.light, light_parts, plan.shadow)


def _sizes(plan, numbers, columns):
    """Return (everywhere, blockers) for a large plan's kept spheres (their
    columns x, y, z, radius): None, or for each whether its numbers are
    beyond what a screen box takes (culling.BOX_RANGE); {radius: the
    largest size of a centre with it}. Find, from the scene's numbers, where
    its colour factors may overflow (plan.colour_careful) and where one is
    below 0 (then not plan.positive)."""
    xs, ys, zs, radii = columns
    sizes = list(map(max, map(abs, xs), map(abs, ys), map(abs, zs)))
    everywhere = None
    if not (max(sizes, default=0.0) <= BOX_RANGE
            and max(map(abs, radii), default=0.0) <= BOX_RANGE):
        everywhere = [not (size <= BOX_RANGE and abs(radius) <= BOX_RANGE)
                      for size, radius in zip(sizes, radii)]
    blockers = {}
    distinct = set(radii)
    if len(distinct) <= 8:
        for radius in distinct:
            blockers[radius] = max(compress(sizes, map(radius.__eq__, radii)))
    else:
        for radius, size in zip(radii, sizes):
            if size > blockers.get(radius, -1.0):
                blockers[radius] = size
    for k in range(4, 10):  # each colour factor's column: its least and largest
        column = memoryview(numbers)[k::FIELDS]
        least, largest = min(column), max(column)
        if not within_colour_range((least, largest)):
            plan.colour_careful = True
        if least < 0.0:
            plan.positive = False
    return everywhere, blockers


def _bounds(plan, columns, gaps, blockers):
    """Find a large plan's groups (the spheres of a radius on one side of
    the eye, over those with a screen box, with their worst size, c and
    gaps), the plan's largest p_e and L_dir errors from them, and each
    radius's blocker bounds (blockers: {radius: largest size}, which
    then holds them)."""
    # The groups, over the spheres with a screen box: their c, size and
    # gaps a column at a time (the operations of primary_of and
    # decide.shell_gap, in C), then the worst of each group.
    boxed = plan.bins.boxed()
    bx, by, bz, br = ([column[position] for position in boxed] for column in columns)
    fx, fy, fz = ([e - v for v in values] for e, values in zip(plan.eye, (bx, by, bz)))
    cs = list(map(sub, map(add, map(add, map(mul, fx, fx), map(mul, fy, fy)),
                           map(mul, fz, fz)), map(mul, br, br)))
    sizes = list(map(max, map(abs, bx), map(abs, by), map(abs, bz)))
    if gaps is None:
        shells = [abs(radius) + 0.01 for radius in br]
        light_gaps, view_gaps = (
            list(map(abs, map(sub, map(hypot, map(sub, repeat(px), bx), map(sub, repeat(py), by),
                                       map(sub, repeat(pz), bz)), shells)))
            for px, py, pz in (plan.light, plan.eye))
    else:
        light_gaps, view_gaps = repeat(gaps[0]), repeat(gaps[1])
    groups = {}
    for radius, c, size, light_gap, view_gap in zip(br, cs, sizes, light_gaps, view_gaps):
        group = groups.get((radius, c > 0.0))
        if group is None:
            groups[radius, c > 0.0] = [size, abs(c), light_gap, view_gap, {}, {}]
            continue
        if size > group[0]:
            group[0] = size
        if abs(c) < group[1]:
            group[1] = abs(c)
        if light_gap < group[2]:
            group[2] = light_gap
        if view_gap < group[3]:
            group[3] = view_gap
    del boxed, bx, by, bz, br, fx, fy, fz, cs, sizes
    plan._groups, p_e, direction = groups, 0.0, 0.0
    for (radius, outside), (size, least_c, light_gap, view_gap, geometries, _) in (
            groups.items()):
        errors = decide.group_errors(plan.bounds, radius, size,
                                     least_c if outside else -least_c,
                                     light_gap, view_gap, geometries)
        p_e, direction = max(p_e, errors[0]), max(direction, errors[1])
    plan.bounds.own_p_e, plan.bounds.own_direction = p_e, direction
    for radius, size in blockers.items():  # one for the spheres of a radius
        made = decide.blocker_bounds(plan.bounds, radius, size)
        blockers[radius] = (made[0], made[1:])

def shadow_of(plan, position):
    """Return the Shadow tuple of the sphere at position among the kept
    ones of a lazy plan, made the first time."""
    shadow = plan._shadows[position]
    if shadow is None:
        index = plan.indices[position]
        x, y, z, radius = plan._numbers[index * FIELDS:index * FIELDS + 4]
        shadow = plan._shadows[position] = plan._compile_sphere(
            (x, y, z, radius), None, None, None,
            plan._coned and (plan._all_plain or plain_sphere(x, y, z, radius)),
            plan._shared, plan._blockers[radius], None)[1]
        plan._made_index[id(shadow)] = index
    return shadow

def primary_of(plan, position):
    """Return the Primary tuple of the sphere at position among the kept
    ones of a large plan (compile_plan), made the first time."""
    primary = plan._primaries[position]
    if primary is not None:
        return primary
    index = plan.indices[position]
    start = index * FIELDS
    numbers = tuple(plan.scene.spheres.numbers[start:start + FIELDS])
    x, y, z, radius = numbers[:4]
    ex, ey, ez = plan.eye
    fx, fy, fz = ex - x, ey - y, ez - z
    c = (fx * fx + fy * fy + fz * fz) - radius * radius
    shared = plan._shared
    colouring = shared.get(numbers[4:]) if index not in plan.source_texts else None
    if colouring is None:
        colouring = plan._colouring(index, numbers, shared)
    size, least_c, light_gap, view_gap, geometries, made = plan._groups[radius, c > 0.0]
    bounds = made.get(id(colouring))
    if bounds is None:
        bounds = decide.sphere_bounds(
            plan.bounds, radius, size, least_c if c > 0.0 else -least_c, numbers[4:],
            plan.scene.ambient, plan.light_color, light_gap, view_gap, geometries)
        if len(made) < plan.SHARED_MOST:
            made[id(colouring)] = bounds
    shadow = shadow_of(plan, position)
    primary = plan._primaries[position] = plan._compile_sphere(
        numbers, (fx, fy, fz), c, bounds, False, shared, None, colouring, shadow)[0]
    shading = primary[-1][-1]
    plan._bounds_of[id(shading)] = bounds
    plan._made_index[id(primary)] = plan._made_index[id(shading)] = index
    return primary
