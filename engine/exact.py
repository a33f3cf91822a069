"""The scene from its decimal text: the doubles that hold it best.

A scene's numbers are read as doubles, and for most scenes that is all they
need. Two kinds of scene lose what matters in that first rounding, before
any ray is cast:

- far from the origin: at 1e15, a double's step is 1/8, so the pixels, the
  hit points and the 0.01 of p_e are rounded to it; at 1e30, "1e30 + 1"
  is read as 1e30. The differences that matter are the ones to the eye:
  taken exactly from the decimal text, then rounded, they keep every
  digit. The scene is moved so that the eye is at the origin, and the view
  plane (z = 0) with it, to z = -eye z;
- colour factors a double cannot hold: 1e-322 is a subnormal, 1.2% off
  already, and 1e160 * 1e160 overflows. Each product of the light model
  (colour, finish, ambient and point light) keeps its value when a factor
  is multiplied by a power of two and another divided by it: the colours
  and lights are brought near 1 that way, exactly from the text, and the
  finishes take the inverse powers.

prepare() returns the scene to render; needs_preparing() tells, cheaply,
whether there is anything to do (for the course scenes there is not, and
they are rendered as read, byte for byte). Both renderers, cast_ray and
render.py's, take the prepared scene alike. Lengths beyond 2**+-100 need
no text: collisions rescales them by powers of two as it goes.

A module of its own because its job lies before either renderer's: the
scene it returns is what cast_ray (through cast.cast_rows) and render.py's
plan both take, so it belongs to neither the teaching path nor the fast
one, and ray_caster.py, which calls it, holds no numeric work.

Key: a scene's numbers are kept as exact Fractions while they are moved or
scaled, and rounded to doubles once; texts are the decimal words as read.
"""

from math import inf

from . import decide
from .scene import TEXT_ABOVE, Scene, SphereArray

# A scene is moved to its eye where a coordinate is beyond this many times
# the smallest feature (0.01, the smallest radius): there a double's step
# exceeds 2**-30 of that feature.
FAR = 2.0 ** 30

# Colour factors are brought near 1 where one is beyond this (or nonzero
# and nearer 0 than its inverse): products of four then stay doubles.
COLOUR_SPAN = 2.0 ** 200

def needs_preparing(view, eye, light, ambient, spheres):
    """Return True when the scene is far from the origin against its
    features, or has colour factors beyond COLOUR_SPAN (see the module):
    then prepare() gives other doubles than the ones read."""
    return _far(view, eye, light, spheres) or _colours_far(light, ambient, spheres)


def _far(view, eye, light, spheres):
    """Return True when a coordinate is beyond FAR times the smallest
    feature of the scene."""
    radii = spheres.numbers[3::SphereArray.FIELDS]
    least = min(radii, default=inf)
    feature = min(0.01, least if least > 0.0 else _least(radii))
    farthest = max(map(abs, list(view[:4]) + list(eye) + list(light[:3])))
    if farthest > FAR * feature:
        return True
    if spheres.moderate and TEXT_ABOVE <= FAR * feature:
        return False  # (see scene.MODERATE_LENGTH)
    return any(_largest(column) > FAR * feature for column in _columns(spheres, 0, 3))


def _colours_far(light, ambient, spheres):
    """Return True when a colour factor is beyond COLOUR_SPAN."""
    columns = [list(light[3:]) + list(ambient)]
    if not spheres.moderate:  # (see scene.MODERATE_LENGTH)
        columns += _columns(spheres, 4, 10)
    return any(_largest(column) > COLOUR_SPAN or _least(column) < 1 / COLOUR_SPAN
               for column in columns)


def _columns(spheres, first, last):
    """Return the spheres' numbers first..last-1 (of the eleven of a scene
    line), a column of floats each: scanned in C, the test is cheap for
    any number of spheres."""
    numbers, step = spheres.numbers, SphereArray.FIELDS
    return [numbers[k::step] for k in range(first, last)]


def _largest(column):
    """Return the largest size among numbers (0 for none)."""
    return max(map(abs, column), default=0.0)


def _least(column):
    """Return the least size among the numbers that are not 0 (inf for
    none)."""
    return min(filter(None, map(abs, column)), default=inf)


def prepare(view, eye, light, ambient, spheres, texts=None):
    """Return the Scene to render for the view, eye, light and ambient
    colour (floats) and the spheres (a SphereArray, with the texts of the
    lines that keep them); texts: the decimal words of view, eye, light
    and ambient, where they were read from text (by default their floats).
    Where needs_preparing is False this is the scene as read, with texts;
    else the Scene carries the exact scene (exactly.ExactScene), the text
    that every pixel the floats cannot settle is made from."""
    if not needs_preparing(view, eye, light, ambient, spheres):
        return Scene(tuple(view), 0.0, tuple(eye), spheres, tuple(ambient),
                     tuple(light), None, texts or {})
    exact = decide.exact_scene(view, eye, light, ambient, spheres, texts)
    eye_at = list(exact.eye)
    view_at = [exact.min_x, exact.max_x, exact.min_y, exact.max_y]
    light_at, ambient_at = list(exact.light + exact.light_color), list(exact.ambient)
    rows = []
    for index in range(len(spheres)):
        center, radius, color, finish = exact.sphere(index)
        rows.append(list(center) + [radius] + list(color) + list(finish))
    if _far(view, eye, light, spheres):
        # The eye to the origin, and everything with it.
        ex, ey, ez = eye_at
        view_at = [view_at[0] - ex, view_at[1] - ex, view_at[2] - ey, view_at[3] - ey]
        light_at = [light_at[0] - ex, light_at[1] - ey, light_at[2] - ez] + light_at[3:]
        rows = [[row[0] - ex, row[1] - ey, row[2] - ez] + row[3:] for row in rows]
        plane_z, eye_at = -ez, [0, 0, 0]
    else:
        plane_z = 0
    if _colours_far(light, ambient, spheres):
        ambient_at, light_at, rows = _balanced_colours(ambient_at, light_at, rows)
    prepared = SphereArray()
    for row in rows:
        prepared.extend([_double(number) for number in row])
    return Scene(tuple(map(_double, view_at)) + tuple(view[4:]), _double(plane_z),
                 tuple(map(_double, eye_at)), prepared, tuple(map(_double, ambient_at)),
                 tuple(map(_double, light_at)), exact)


def _double(number):
    """Return the double nearest an exact number; one too large for a
    double is an infinity of its sign (the renderer's bounds then leave
    every decision it takes part in to the exact arithmetic)."""
    try:
        return float(number)
    except OverflowError:
        return inf if number > 0 else -inf


def _balanced_colours(ambient, light, rows):
    """Return the ambient colour, the light and the sphere rows with each
    colour group (the ambient light, the point light's colour, each
    sphere's colour) brought near 1 by a power of two, and the finishes
    divided by the powers that keep every product of the light model:
    ambient * colour * ambient light, diffuse * light * colour, specular *
    light."""
    from fractions import Fraction
    ambient_power = _power_to_one(ambient)
    light_power = _power_to_one(light[3:])
    two = Fraction(2)
    ambient = [a * two ** ambient_power for a in ambient]
    light = light[:3] + [c * two ** light_power for c in light[3:]]
    balanced = []
    for row in rows:
        power = _power_to_one(row[4:7])
        ka, kd, ks, roughness = row[7:]
        balanced.append(row[:4] + [c * two ** power for c in row[4:7]]
                        + [ka * two ** -(power + ambient_power),
                           kd * two ** -(power + light_power),
                           ks * two ** -light_power, roughness])
    return ambient, light, balanced


def _power_to_one(values):
    """Return the power of two that brings the largest of values (exact
    Fractions) near 1 (within a factor of 2): 0 for all zeros."""
    largest = max(abs(v) for v in values)
    if not largest:
        return 0
    return largest.denominator.bit_length() - largest.numerator.bit_length()
