"""The assignment's contract, as checks any implementation can be put to:
the classes and functions it names, part by part (1, 2, 3, D1-D5, E), and
what its two programs must print and write.

    run_check(check, student)       -> (verdict, detail, image)
    judge_program(check, result)    -> (verdict, detail, image)

The project's own tests run every check against the project (it is its
own first student), and grade.py runs the same checks against a student's
files. Only the contract is checked, never this project's own choices:
floats are compared with the course's epsilon_equal tolerance (1e-5),
images with one level of rounding allowed, messages by their words; where
the assignment is silent (a zero direction, roughness 0) nothing is asked.
Every expected value was worked by hand from the assignment's formulas
(beside each case) or is the course's own image.

This file imports nothing of the project: run as a script, it is the
process one check runs in (grade.py starts it), with the student's files
on the module path under their own names.

Verdicts: 'pass', 'fail' (what was called, what was expected, what came
back), 'error' (the exception's last line), 'missing' (the file or the
name), 'timed out'.
"""

import collections
import importlib
import io
import json
import os
import re
import signal
import sys
import traceback

# utility.epsilon_equal's tolerance, as the course hands it out.
EPSILON = 0.00001

# The assignment's parts, in order.
PARTS = ('1', '2', '3', 'D1', 'D2', 'D3', 'D4', 'D5', 'E')

# The files a student hands in.
FILES = ('data.py', 'utility.py', 'vector_math.py', 'collisions.py', 'cast.py',
         'commandline.py', 'ray_caster.py', 'casting_test.py')

# Part 5's small view, and the scene every casting test uses.
SMALL_VIEW = (0.05859357, 0.44921857, 2.03125, 2.421875, 20, 20)
SMALL_VIEW_WORDS = ('0.05859357', '0.44921857', '2.03125', '2.421875', '20', '20')

# The course's usage line (ray_caster.py with no arguments).
USAGE = ('usage: python ray_caster.py <filename> [-eye x y z] '
         '[-view min_x max_x min_y max_y width height] [-light x y z r g b] '
         '[-ambient r g b]')

# A function check: part, name, the modules it needs, the function that
# runs it on a Student. A program check: part, name, the program, its
# arguments (words; 'samples/...' names a file of the project's samples),
# and the judge of its result.
Check = collections.namedtuple('Check', 'part name needs run')
ProgramCheck = collections.namedtuple('ProgramCheck', 'part name program args judge')


class Failed(Exception):
    """A check's expectation not met: the message says what was called,
    what was expected and what came back, in one line."""


class Missing(Exception):
    """A file or a name the check needs is not there."""


class Unavailable(Exception):
    """A module the check needs cannot be imported: the message is the
    file and the exception's last line."""


class TimedOut(BaseException):
    """The check's process used up its CPU time (raised by the SIGXCPU
    handler; a BaseException, so that the student's except Exception does
    not swallow it)."""


# ---------------------------------------------------------------- a student

class Student:
    """The modules of an implementation, imported by name when first asked
    for: from the module path (a student's copy, or the project itself)."""

    def __init__(self, directory=None):
        self.directory = directory  # where the files are, to tell missing ones
        self.modules = {}

    def module(self, name):
        """Return the module name; raise Missing when its file is not
        there, Unavailable when it cannot be imported."""
        if name not in self.modules:
            if (self.directory is not None
                    and not os.path.exists(os.path.join(self.directory, name + '.py'))):
                raise Missing('no %s.py' % name)
            try:
                self.modules[name] = importlib.import_module(name)
            except BaseException as error:  # SyntaxError, SystemExit, ...
                if isinstance(error, (TimedOut, KeyboardInterrupt)):
                    raise
                raise Unavailable('%s.py: %s' % (name, last_line(error))) from None
        return self.modules[name]

    def get(self, module, name):
        """Return module.name (a class or function); raise Missing when
        it is not defined."""
        found = getattr(self.module(module), name, None)
        if found is None:
            raise Missing('%s.py defines no %s' % (module, name))
        return found


def last_line(error):
    """Return an exception's last line (type: message), with where in the
    student's files it was raised, when it was."""
    text = ''.join(traceback.format_exception_only(type(error), error)).strip()
    text = text.splitlines()[-1] if text else type(error).__name__
    if isinstance(error, SyntaxError):
        return '%s (%s line %s)' % (text, os.path.basename(error.filename or '?'),
                                    error.lineno)
    frames = [frame for frame in traceback.extract_tb(error.__traceback__)
              if os.path.basename(frame.filename) != os.path.basename(__file__)]
    if frames:
        frame = frames[-1]
        return '%s (%s line %d, in %s)' % (text, os.path.basename(frame.filename),
                                           frame.lineno, frame.name)
    return text


# ---------------------------------------------------------------- comparing

def close(actual, expected):
    """Return True when the number actual is within EPSILON of expected."""
    try:
        return actual == expected or abs(actual - expected) < EPSILON
    except TypeError:
        return False


def shown(value):
    """Return a value as a message shows it: a point as (x, y, z), a
    vector as <x, y, z>, a colour as Color(r, g, b), numbers short."""
    if isinstance(value, bool) or value is None:
        return repr(value)
    if isinstance(value, (int, float)):
        return '%.10g' % value
    if isinstance(value, (list, tuple)):
        inner = ', '.join(shown(item) for item in value)
        return '[%s]' % inner if isinstance(value, list) else '(%s)' % inner
    kind = type(value).__name__
    if all(hasattr(value, a) for a in 'xyz'):
        x, y, z = (shown(getattr(value, a)) for a in 'xyz')
        return ('<%s, %s, %s>' if kind == 'Vector' else '(%s, %s, %s)') % (x, y, z)
    if all(hasattr(value, a) for a in 'rgb'):
        return 'Color(%s, %s, %s)' % tuple(shown(getattr(value, a)) for a in 'rgb')
    if hasattr(value, 'center') and hasattr(value, 'radius'):
        return 'Sphere(%s, %s)' % (shown(value.center), shown(value.radius))
    return kind


def expect(call, actual, expected, same):
    """Raise Failed (call: expected ..., got ...) unless same(actual)."""
    if not same(actual):
        raise Failed('%s: expected %s, got %s' % (call, expected, shown(actual)))


def expect_number(call, actual, expected):
    expect(call, actual, shown(expected), lambda a: close(a, expected))


def expect_xyz(call, actual, kind, x, y, z):
    """Expect a new object of class kind (Point or Vector) at x, y, z."""
    shape = '<%s, %s, %s>' if kind == 'Vector' else '(%s, %s, %s)'
    expect(call, actual, 'the %s %s' % (kind, shape % (shown(x), shown(y), shown(z))),
           lambda a: (type(a).__name__ == kind
                      and all(close(getattr(a, k, None), v) for k, v in zip('xyz', (x, y, z)))))


def expect_color(call, actual, r, g, b):
    expect(call, actual, 'Color(%s, %s, %s)' % (shown(r), shown(g), shown(b)),
           lambda a: all(close(getattr(a, k, None), v) for k, v in zip('rgb', (r, g, b))))


def expect_attributes(call, actual, **values):
    """Expect an object whose attributes are the values (numbers compared
    with close; a point or colour the one given or one of its values)."""
    for name, value in values.items():
        got = getattr(actual, name, '(no attribute %s)' % name)
        if isinstance(value, (int, float)):
            same = close(got, value)
        else:  # the object given, or one with its values
            fields = [f for f in ('x', 'y', 'z', 'r', 'g', 'b') if hasattr(value, f)]
            same = got is value or (bool(fields) and all(
                close(getattr(got, f, None), getattr(value, f)) for f in fields))
        if not same:
            raise Failed('%s.%s: expected %s, got %s'
                         % (call, name, shown(value), got if isinstance(got, str)
                            else shown(got)))


def defines_eq(cls):
    """Return True when cls (or a class it derives from) defines __eq__."""
    return getattr(cls, '__eq__', object.__eq__) is not object.__eq__


# ---------------------------------------------------------------- P3 images

def p3_pixels(text, width, height):
    """Return the r, g, b values (ints) of a P3 image's text of width x
    height; raise Failed when it is not one."""
    words = re.sub(r'#[^\n]*', ' ', text).split()
    if words[:1] == ['P3']:
        header, words = words[1:4], words[4:]
        if header != [str(width), str(height), '255']:
            raise Failed('the P3 header says %s, expected %d %d 255'
                         % (' '.join(header), width, height))
    else:
        raise Failed('the output does not start with P3: %s' % (words[:1] or ['nothing'])[0])
    if len(words) != 3 * width * height:
        raise Failed('%d numbers after the header, expected %d (%d x %d pixels)'
                     % (len(words), 3 * width * height, width, height))
    try:
        return [int(word) for word in words]
    except ValueError:
        raise Failed('the image holds words that are not whole numbers') from None


class ImagesDiffer(Failed):
    """Two images further apart than allowed; .first: the (column, row) of
    the first differing pixels."""

    def __init__(self, message, first):
        super().__init__(message)
        self.first = first


def compare_images(actual, expected, width, largest_allowed=1, shown_pixels=3):
    """Return (pixels that differ, largest difference, the first differing
    pixels as (column, row, actual rgb, expected rgb)) of two lists of
    values; raise ImagesDiffer when a channel differs by more than
    largest_allowed."""
    differing, largest, first = 0, 0, []
    for i in range(0, len(expected), 3):
        a, e = actual[i:i + 3], expected[i:i + 3]
        if a != e:
            differing += 1
            largest = max(largest, max(abs(p - q) for p, q in zip(a, e)))
            if len(first) < shown_pixels:
                first.append((i // 3 % width, i // 3 // width, tuple(a), tuple(e)))
    if largest > largest_allowed:
        raise ImagesDiffer('%d of %d pixels differ, largest difference %d; %s'
                           % (differing, len(expected) // 3, largest,
                              '; '.join('(%d, %d): got %d %d %d, expected %d %d %d'
                                        % ((c, r) + a + e) for c, r, a, e in first)),
                           [(c, r) for c, r, _, _ in first])
    return differing, largest, first


def read_reference(samples, *parts):
    """Return the text of a reference file in the project's samples."""
    with open(os.path.join(samples, *parts)) as stream:
        return stream.read()


# ---------------------------------------------------------------- the checks

CHECKS = []


def check(part, name, *needs):
    """Register the decorated function as the check of name in part."""
    def register(function):
        CHECKS.append(Check(part, name, needs, function))
        return function
    return register


def made(s, kind, *args):
    """Return data.kind(*args) of the student's classes."""
    return s.get('data', kind)(*args)


def point(s, x, y, z):
    return made(s, 'Point', x, y, z)


def vector(s, x, y, z):
    return made(s, 'Vector', x, y, z)


def sphere(s, center, radius, color=(1.0, 1.0, 1.0), finish=(0.2, 0.4, 0.5, 0.05)):
    """Return a student's Sphere: center a Point, color and finish numbers."""
    return made(s, 'Sphere', center, radius, made(s, 'Color', *color),
                made(s, 'Finish', *finish))


# Part 1: the data classes and their __init__, arguments in order.

def _attributes_check(kind, args, names, text):
    def run(s):
        made_one = made(s, kind, *args)
        expect_attributes(text, made_one, **dict(zip(names, args)))
    return run


check('1', 'Point', 'data')(_attributes_check('Point', (1.5, -2.0, 3.25), 'xyz',
                                              'Point(1.5, -2.0, 3.25)'))
check('1', 'Vector', 'data')(_attributes_check('Vector', (1.5, -2.0, 3.25), 'xyz',
                                               'Vector(1.5, -2.0, 3.25)'))


@check('1', 'Ray', 'data')
def _ray(s):
    pt, direction = point(s, 1.0, 2.0, 3.0), vector(s, 4.0, 5.0, 6.0)
    ray = made(s, 'Ray', pt, direction)
    expect_attributes('Ray(Point(1, 2, 3), Vector(4, 5, 6))', ray, pt=pt, dir=direction)


@check('1', 'Sphere', 'data')
def _sphere(s):
    center = point(s, 1.0, 2.0, 3.0)
    made_one = sphere(s, center, 4.5)
    expect_attributes('Sphere(Point(1, 2, 3), 4.5, ...)', made_one, center=center,
                      radius=4.5)


# Part 2: __eq__, and the vector functions.

def _eq_check(kind, make, same_args, different):
    """A check that kind's __eq__ is True for equal attributes and False
    when any one differs (different: (label, args) pairs)."""
    def run(s):
        cls = s.get('data', kind)
        if not defines_eq(cls):
            raise Missing('data.%s defines no __eq__' % kind)
        expect('%s == %s, the same values' % (kind, kind),
               make(s, *same_args) == make(s, *same_args), True, lambda a: a is True)
        for label, args in different:
            expect('%s == %s, %s differs' % (kind, kind, label),
                   make(s, *same_args) == make(s, *args), False, lambda a: a is False)
    return run


def _make_xyz(kind):
    return lambda s, *args: made(s, kind, *args)


check('2', 'Point.__eq__', 'data')(_eq_check(
    'Point', _make_xyz('Point'), (1.0, 2.0, 3.0),
    [('x', (1.5, 2.0, 3.0)), ('y', (1.0, 2.5, 3.0)), ('z', (1.0, 2.0, 3.5))]))
check('2', 'Vector.__eq__', 'data')(_eq_check(
    'Vector', _make_xyz('Vector'), (1.0, 2.0, 3.0),
    [('x', (1.5, 2.0, 3.0)), ('y', (1.0, 2.5, 3.0)), ('z', (1.0, 2.0, 3.5))]))


def _make_ray(s, origin, direction):
    return made(s, 'Ray', point(s, *origin), vector(s, *direction))


check('2', 'Ray.__eq__', 'data')(_eq_check(
    'Ray', _make_ray, ((1.0, 2.0, 3.0), (4.0, 5.0, 6.0)),
    [('pt', ((1.0, 2.0, 3.5), (4.0, 5.0, 6.0))), ('dir', ((1.0, 2.0, 3.0), (4.0, 5.5, 6.0)))]))


def _make_sphere(s, center, radius, color, finish):
    return sphere(s, point(s, *center), radius, color, finish)


_SPHERE = ((1.0, 2.0, 3.0), 4.0, (0.5, 0.4, 0.3), (0.2, 0.4, 0.5, 0.05))
check('2', 'Sphere.__eq__', 'data')(_eq_check(
    'Sphere', _make_sphere, _SPHERE,
    [('center', ((1.0, 2.0, 3.5),) + _SPHERE[1:]),
     ('radius', _SPHERE[:1] + (4.5,) + _SPHERE[2:]),
     ('color', _SPHERE[:2] + ((0.5, 0.9, 0.3),) + _SPHERE[3:]),
     ('finish', _SPHERE[:3] + ((0.2, 0.4, 0.9, 0.05),))]))


@check('2', 'scale_vector', 'data', 'vector_math')
def _scale_vector(s):
    # The assignment's example: <1, 2, 3> scaled by 1.5 is <1.5, 3, 4.5>.
    original = vector(s, 1.0, 2.0, 3.0)
    scaled = s.get('vector_math', 'scale_vector')(original, 1.5)
    expect_xyz('scale_vector(Vector(1, 2, 3), 1.5)', scaled, 'Vector', 1.5, 3.0, 4.5)
    expect_xyz('the vector given to scale_vector(Vector(1, 2, 3), 1.5), afterwards',
               original, 'Vector', 1.0, 2.0, 3.0)


@check('2', 'dot_vector', 'data', 'vector_math')
def _dot_vector(s):
    # 1*4 + 2*(-5) + 3*6 = 12
    dot = s.get('vector_math', 'dot_vector')
    expect_number('dot_vector(Vector(1, 2, 3), Vector(4, -5, 6))',
                  dot(vector(s, 1.0, 2.0, 3.0), vector(s, 4.0, -5.0, 6.0)), 12.0)


@check('2', 'length_vector', 'data', 'vector_math')
def _length_vector(s):
    # sqrt(4 + 9 + 36) = 7
    expect_number('length_vector(Vector(2, 3, 6))',
                  s.get('vector_math', 'length_vector')(vector(s, 2.0, 3.0, 6.0)), 7.0)


@check('2', 'normalize_vector', 'data', 'vector_math')
def _normalize_vector(s):
    # <2, 3, 6> / 7
    expect_xyz('normalize_vector(Vector(2, 3, 6))',
               s.get('vector_math', 'normalize_vector')(vector(s, 2.0, 3.0, 6.0)),
               'Vector', 2 / 7, 3 / 7, 6 / 7)


@check('2', 'difference_point', 'data', 'vector_math')
def _difference_point(s):
    # (9, 0, 1) - (1, 2, 3), a Vector
    difference = s.get('vector_math', 'difference_point')
    expect_xyz('difference_point(Point(9, 0, 1), Point(1, 2, 3))',
               difference(point(s, 9.0, 0.0, 1.0), point(s, 1.0, 2.0, 3.0)),
               'Vector', 8.0, -2.0, -2.0)


@check('2', 'difference_vector', 'data', 'vector_math')
def _difference_vector(s):
    difference = s.get('vector_math', 'difference_vector')
    expect_xyz('difference_vector(Vector(9, 0, 1), Vector(1, 2, 3))',
               difference(vector(s, 9.0, 0.0, 1.0), vector(s, 1.0, 2.0, 3.0)),
               'Vector', 8.0, -2.0, -2.0)


@check('2', 'translate_point', 'data', 'vector_math')
def _translate_point(s):
    # The assignment's example: (9, 0, 1) along <1, 2, 3> is (10, 2, 4).
    translate = s.get('vector_math', 'translate_point')
    expect_xyz('translate_point(Point(9, 0, 1), Vector(1, 2, 3))',
               translate(point(s, 9.0, 0.0, 1.0), vector(s, 1.0, 2.0, 3.0)),
               'Point', 10.0, 2.0, 4.0)


@check('2', 'vector_from_to', 'data', 'vector_math')
def _vector_from_to(s):
    # to - from: (9, 0, 1) - (1, 2, 3)
    from_to = s.get('vector_math', 'vector_from_to')
    expect_xyz('vector_from_to(Point(1, 2, 3), Point(9, 0, 1))',
               from_to(point(s, 1.0, 2.0, 3.0), point(s, 9.0, 0.0, 1.0)),
               'Vector', 8.0, -2.0, -2.0)


# Part 3: the intersections. Each case: its text, the ray (origin,
# direction), the sphere (centre, radius), and the point or None.
INTERSECTIONS = [
    # t**2 + 10t + 24 = 0 from z = -5 towards a unit sphere: t = 4 (near), 6
    ('in front: the near point', ((0, 0, -5), (0, 0, 1)), ((0, 0, 0), 1), (0, 0, -1)),
    ('a direction of length 2: t = 2', ((0, 0, -5), (0, 0, 2)), ((0, 0, 0), 1), (0, 0, -1)),
    ('behind the ray', ((0, 0, 5), (0, 0, 1)), ((0, 0, 0), 1), None),
    ('from inside: the way out', ((0, 0, 0), (0, 0, 1)), ((0, 0, 0), 1), (0, 0, 1)),
    ('passing by', ((0, 2, -5), (0, 0, 1)), ((0, 0, 0), 1), None),
    # discriminant 0: t = 5
    ('touching (one root)', ((0, 1, -5), (0, 0, 1)), ((0, 0, 0), 1), (0, 1, 0)),
    # f = (-2, -2, -5), A = 6, B = -28, C = 29: t = (14 - sqrt 22) / 6
    ('at a slant', ((-1, 0, -2), (1, 1, 2)), ((1, 2, 3), 2),
     (0.5515973733627617, 1.5515973733627617, 1.1031947467255235)),
]


def _ray_of(s, origin, direction):
    return made(s, 'Ray', point(s, *map(float, origin)), vector(s, *map(float, direction)))


@check('3', 'sphere_intersection_point', 'data', 'collisions')
def _sphere_intersection_point(s):
    function = s.get('collisions', 'sphere_intersection_point')
    for text, (origin, direction), (center, radius), expected in INTERSECTIONS:
        call = 'sphere_intersection_point(Ray(%s, %s), sphere at %s radius %s) [%s]' % (
            shown(tuple(map(float, origin))), '<%s, %s, %s>' % direction,
            shown(tuple(map(float, center))), radius, text)
        got = function(_ray_of(s, origin, direction),
                       sphere(s, point(s, *map(float, center)), float(radius)))
        if expected is None:
            expect(call, got, 'None', lambda a: a is None)
        else:
            expect_xyz(call, got, 'Point', *expected)


@check('3', 'find_intersection_points', 'data', 'collisions')
def _find_intersection_points(s):
    function = s.get('collisions', 'find_intersection_points')
    # Along z from -10: the first and third spheres are met, the second not.
    spheres = [sphere(s, point(s, 0.0, 0.0, 0.0), 1.0),
               sphere(s, point(s, 5.0, 0.0, 0.0), 1.0),
               sphere(s, point(s, 0.0, 0.0, 5.0), 2.0)]
    ray = _ray_of(s, (0, 0, -10), (0, 0, 1))
    call = 'find_intersection_points([spheres at z 0, at x 5, at z 5], ray along z from -10)'
    got = function(spheres, ray)
    expected = '[(sphere 1, Point(0, 0, -1)), (sphere 3, Point(0, 0, 3))]'

    def same(found):
        try:
            pairs = list(found)
            return (len(pairs) == 2 and all(len(pair) == 2 for pair in pairs)
                    and pairs[0][0] is spheres[0] and pairs[1][0] is spheres[2]
                    and all(close(getattr(pairs[0][1], k, None), v)
                            for k, v in zip('xyz', (0, 0, -1)))
                    and all(close(getattr(pairs[1][1], k, None), v)
                            for k, v in zip('xyz', (0, 0, 3))))
        except TypeError:
            return False
    expect(call, got, expected, same)
    none = function(spheres, _ray_of(s, (0, 10, -10), (0, 0, 1)))
    expect('find_intersection_points(the same spheres, a ray that meets none)', none, '[]',
           lambda a: isinstance(a, list) and a == [])


@check('3', 'sphere_normal_at_point', 'data', 'collisions')
def _sphere_normal_at_point(s):
    function = s.get('collisions', 'sphere_normal_at_point')
    expect_xyz('sphere_normal_at_point(sphere at (1, 2, 3) radius 2, Point(1, 2, 5))',
               function(sphere(s, point(s, 1.0, 2.0, 3.0), 2.0), point(s, 1.0, 2.0, 5.0)),
               'Vector', 0.0, 0.0, 1.0)
    # (2, 3, 6) - (0, 0, 0) over its length 7
    expect_xyz('sphere_normal_at_point(sphere at (0, 0, 0) radius 7, Point(2, 3, 6))',
               function(sphere(s, point(s, 0.0, 0.0, 0.0), 7.0), point(s, 2.0, 3.0, 6.0)),
               'Vector', 2 / 7, 3 / 7, 6 / 7)


# Parts D2-D4: the classes they add.

def _class_check(kind, args, names):
    def run(s):
        made_one = made(s, kind, *args)
        expect_attributes('%s%r' % (kind, args), made_one, **dict(zip(names, args)))
    return run


check('D2', 'Color', 'data')(_class_check('Color', (0.25, 0.5, 1.0), 'rgb'))
check('D2', 'Color.__eq__', 'data')(_eq_check(
    'Color', _make_xyz('Color'), (0.25, 0.5, 1.0),
    [('r', (0.5, 0.5, 1.0)), ('g', (0.25, 0.75, 1.0)), ('b', (0.25, 0.5, 0.5))]))
check('D3', 'Finish', 'data')(_class_check('Finish', (0.2, 0.4, 0.5, 0.05),
                                           ('ambient', 'diffuse', 'specular', 'roughness')))
check('D3', 'Finish.__eq__', 'data')(_eq_check(
    'Finish', _make_xyz('Finish'), (0.2, 0.4, 0.5, 0.05),
    [('ambient', (0.3, 0.4, 0.5, 0.05)), ('diffuse', (0.2, 0.5, 0.5, 0.05)),
     ('specular', (0.2, 0.4, 0.6, 0.05)), ('roughness', (0.2, 0.4, 0.5, 0.06))]))


@check('D4', 'Light', 'data')
def _light(s):
    pt, color = point(s, -100.0, 100.0, -100.0), made(s, 'Color', 1.5, 1.5, 1.5)
    expect_attributes('Light(Point(-100, 100, -100), Color(1.5, 1.5, 1.5))',
                      made(s, 'Light', pt, color), pt=pt, color=color)


def _make_light(s, at, color):
    return made(s, 'Light', point(s, *at), made(s, 'Color', *color))


check('D4', 'Light.__eq__', 'data')(_eq_check(
    'Light', _make_light, ((1.0, 2.0, 3.0), (1.5, 1.5, 1.5)),
    [('pt', ((1.0, 2.0, 3.5), (1.5, 1.5, 1.5))), ('color', ((1.0, 2.0, 3.0), (1.5, 1.0, 1.5)))]))


# Parts D1-D5: cast_ray, with the final arguments (ray, spheres, ambient
# colour, light, eye). The lit scene: a unit sphere at the origin seen
# along z from the eye at (0, 0, -5): the hit is (0, 0, -1), N = <0, 0, -1>,
# p_e = (0, 0, -1.01), and the light at p_e + <0, 3, -4>, so L_dir =
# <0, 0.6, -0.8> and L_dot_N = 0.8.
EYE = (0.0, 0.0, -5.0)
LIGHT_AT = (0.0, 3.0, -5.01)
LIGHT_COLOR = (1.0, 1.5, 2.0)
SURFACE = (0.5, 0.4, 0.2)


def cast_one(s, spheres, finish=None, ambient=(1.0, 1.0, 1.0), light_at=LIGHT_AT):
    """Return the student's cast_ray of the ray from EYE along z."""
    light = made(s, 'Light', point(s, *light_at), made(s, 'Color', *LIGHT_COLOR))
    return s.get('cast', 'cast_ray')(_ray_of(s, EYE, (0, 0, 1)), spheres,
                                     made(s, 'Color', *ambient), light, point(s, *EYE))


def lit_sphere(s, finish):
    return sphere(s, point(s, 0.0, 0.0, 0.0), 1.0, SURFACE, finish)


@check('D1', 'cast_ray: hit or miss', 'data', 'cast')
def _cast_ray_hit(s):
    black = sphere(s, point(s, 0.0, 0.0, 0.0), 1.0, (0.0, 0.0, 0.0), (0.2, 0.4, 0.0, 0.05))
    expect_color('cast_ray(a ray that meets a black sphere, finish with specular 0)',
                 cast_one(s, [black]), 0.0, 0.0, 0.0)
    expect_color('cast_ray(a ray that meets no sphere)',
                 cast_one(s, [sphere(s, point(s, 5.0, 0.0, 0.0), 1.0)]), 1.0, 1.0, 1.0)


@check('D2', 'cast_ray: the nearest sphere', 'data', 'cast')
def _cast_ray_nearest(s):
    # Finish ambient 1, no diffuse or specular, white ambient light: the
    # colour of the sphere met first, whatever the order of the list.
    near = sphere(s, point(s, 0.0, 0.0, 0.0), 1.0, (1.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.05))
    far = sphere(s, point(s, 0.0, 0.0, 4.0), 2.0, (0.0, 0.0, 1.0), (1.0, 0.0, 0.0, 0.05))
    for order, spheres in (('near first', [near, far]), ('far first', [far, near])):
        expect_color('cast_ray(two spheres in line, %s)' % order, cast_one(s, spheres),
                     1.0, 0.0, 0.0)


@check('D3', 'cast_ray: ambient', 'data', 'cast')
def _cast_ray_ambient(s):
    # colour x finish ambient x ambient light:
    # (0.5 x 0.3 x 0.8, 0.4 x 0.3 x 1.0, 0.2 x 0.3 x 0.5)
    expect_color('cast_ray(ambient 0.3, no diffuse, no specular, ambient light '
                 '(0.8, 1, 0.5))',
                 cast_one(s, [lit_sphere(s, (0.3, 0.0, 0.0, 0.05))], ambient=(0.8, 1.0, 0.5)),
                 0.12, 0.12, 0.03)


# Ambient 0.2 of SURFACE: (0.1, 0.08, 0.04); diffuse 0.5: L_dot_N 0.8 x
# light x SURFACE x 0.5 = (0.2, 0.24, 0.16).
AMBIENT_ONLY = (0.1, 0.08, 0.04)
LIT = (0.3, 0.32, 0.2)


@check('D4', 'cast_ray: diffuse', 'data', 'cast')
def _cast_ray_diffuse(s):
    expect_color('cast_ray(L_dot_N 0.8, diffuse 0.5, light (1, 1.5, 2))',
                 cast_one(s, [lit_sphere(s, (0.2, 0.5, 0.0, 0.05))]), *LIT)
    expect_color('cast_ray(the light behind the surface: L_dot_N -1)',
                 cast_one(s, [lit_sphere(s, (0.2, 0.5, 0.0, 0.05))], light_at=(0.0, 0.0, 5.0)),
                 *AMBIENT_ONLY)


@check('D4', 'cast_ray: shadow', 'data', 'cast')
def _cast_ray_shadow(s):
    finish = (0.2, 0.5, 0.0, 0.05)
    # A sphere halfway from p_e to the light blocks it; one as far again
    # beyond the light does not.
    between = sphere(s, point(s, 0.0, 1.5, -3.01), 0.5)
    beyond = sphere(s, point(s, 0.0, 6.0, -9.01), 0.5)
    expect_color('cast_ray(a sphere between p_e and the light)',
                 cast_one(s, [lit_sphere(s, finish), between]), *AMBIENT_ONLY)
    expect_color('cast_ray(a sphere beyond the light)',
                 cast_one(s, [lit_sphere(s, finish), beyond]), *LIT)


@check('D5', 'cast_ray: specular', 'data', 'cast')
def _cast_ray_specular(s):
    # R = L_dir - 2 L_dot_N N = <0, 0.6, 0.8>; V_dir = <0, 0, 1>; intensity
    # 0.8, to the power 1 / 0.5: 0.64; light x 0.5 x 0.64 = (0.32, 0.48,
    # 0.64), on top of LIT.
    expect_color('cast_ray(specular 0.5, roughness 0.5, R . V_dir = 0.8)',
                 cast_one(s, [lit_sphere(s, (0.2, 0.5, 0.5, 0.5))]), 0.62, 0.8, 0.84)


# cast_all_rays on each part's scene at Part 5's small view, against the
# course's own images.

def part_spheres(s, samples, part):
    """Return the student's Spheres of samples/casting_test/partN.in."""
    spheres = []
    for line in read_reference(samples, 'casting_test', 'part%d.in' % part).splitlines():
        x, y, z, radius, r, g, b, ambient, diffuse, specular, roughness = map(float,
                                                                              line.split())
        spheres.append(sphere(s, point(s, x, y, z), radius, (r, g, b),
                              (ambient, diffuse, specular, roughness)))
    return spheres


def _cast_all_rays_check(part):
    def run(s, samples):
        spheres = part_spheres(s, samples, part)
        light = made(s, 'Light', point(s, -100.0, 100.0, -100.0),
                     made(s, 'Color', 1.5, 1.5, 1.5))
        function = s.get('cast', 'cast_all_rays')
        captured = io.StringIO()
        saved, sys.stdout = sys.stdout, captured
        try:
            function(*SMALL_VIEW, point(s, 0.0, 0.0, -14.0), spheres,
                     made(s, 'Color', 1.0, 1.0, 1.0), light)
        finally:
            sys.stdout = saved
        text = captured.getvalue()
        if not text.lstrip().startswith('P3'):  # the header left to the caller
            text = 'P3\n20 20\n255\n' + text
        return judge_image(text, samples, os.path.join('casting_test', 'part%d_small.ppm' % part),
                           20, 20, 'cast_all_rays(Part %d\'s scene, the small view): ' % part)
    run.takes_samples = True
    return run


class ImageFailed(Failed):
    """An image check that failed, with the image made, the name of the
    reference (for a difference picture) and the (column, row) of the first
    differing pixels (none where the image could not be read)."""

    def __init__(self, message, image, reference, first=()):
        super().__init__(message)
        self.image, self.reference, self.first = image, reference, list(first)


def judge_image(text, samples, reference, width, height, said=''):
    """Return (text, reference, no differing pixels) when the P3 text made
    is the reference of the samples, within one level; else raise
    ImageFailed: said, then what differs."""
    expected = p3_pixels(read_reference(samples, reference), width, height)
    try:
        compare_images(p3_pixels(text, width, height), expected, width)
    except Failed as failed:
        raise ImageFailed(said + str(failed), text, reference,
                          getattr(failed, 'first', ())) from None
    return text, reference, []


for _part in range(1, 6):
    check('D%d' % _part, 'cast_all_rays: Part %d, small view' % _part,
          'data', 'cast')(_cast_all_rays_check(_part))


def run_check(check, student, samples):
    """Return (verdict, detail, image) of a function check on student: the
    verdict one of VERDICTS, the detail one line, image (for an image
    check: the P3 text made, the reference's name and the (column, row) of
    the first pixels that differ) or None."""
    try:
        if getattr(check.run, 'takes_samples', False):
            made_image = check.run(student, samples)
        else:
            made_image = check.run(student)
        return 'pass', '', made_image
    except ImageFailed as failed:
        return 'fail', str(failed), (failed.image, failed.reference, failed.first)
    except Failed as failed:
        return 'fail', str(failed), None
    except Missing as missing:
        return 'missing', str(missing), None
    except Unavailable as unavailable:
        return 'error', str(unavailable), None
    except TimedOut:
        raise
    except RecursionError as error:
        return 'error', last_line(error), None
    except BaseException as error:  # SystemExit, MemoryError, anything
        if isinstance(error, KeyboardInterrupt):
            raise
        return 'error', last_line(error), None


VERDICTS = ('pass', 'fail', 'error', 'missing', 'timed out')


# ---------------------------------------------------------------- the programs

PROGRAMS = []


def program(name, program_file, *args):
    """Register the decorated judge of a program check (part E)."""
    def register(judge):
        PROGRAMS.append(ProgramCheck('E', name, program_file, args, judge))
        return judge
    return register


# What a program left: its exit code, standard output and error (text), and
# the bytes of image.ppm in its directory (None when it wrote none).
Result = collections.namedtuple('Result', 'code stdout stderr image')


class Raised(Exception):
    """A program ended in a traceback: the message is its last line."""


def no_traceback(result):
    """Raise Raised when the program ended in a traceback."""
    if 'Traceback (most recent call last)' in result.stderr:
        lines = result.stderr.strip().splitlines()
        raise Raised('it raised %s' % lines[-1].strip())


def expect_image(result, samples, reference, width, height, text=None):
    """Judge image.ppm (or text) against a reference of the samples."""
    no_traceback(result)
    made_text = text
    if made_text is None:
        if result.image is None:
            raise Failed('it wrote no image.ppm')
        made_text = result.image.decode('latin-1')
    return judge_image(made_text, samples, reference, width, height)


@program('casting_test.py prints Part 5', 'casting_test.py')
def _casting_test(result, samples):
    return expect_image(result, samples, os.path.join('casting_test', 'part5.ppm'), 512, 384,
                        text=result.stdout)


@program('ray_caster.py: Part 5, small view', 'ray_caster.py',
         'samples/casting_test/part5.in', '-view', *SMALL_VIEW_WORDS)
def _part5_small(result, samples):
    return expect_image(result, samples, os.path.join('casting_test', 'part5_small.ppm'),
                        20, 20)


@program('ray_caster.py: sphere.in at 64x48', 'ray_caster.py',
         'samples/sphere.in', '-view', '-10', '10', '-7.5', '7.5', '64', '48')
def _sphere_small(result, samples):
    return expect_image(result, samples, os.path.join('grading', 'sphere_64x48.ppm'), 64, 48)


@program('ray_caster.py: flags in another order', 'ray_caster.py',
         'samples/sphere.in', '-ambient', '0.2', '1.0', '0.2', '-eye', '0', '0', '-14',
         '-view', '-10', '10', '-7.5', '7.5', '64', '48',
         '-light', '-100', '100', '-100', '0.8', '1.5', '0.8')
def _flags_in_order(result, samples):
    return expect_image(result, samples,
                        os.path.join('grading', 'sphere_light_ambient_64x48.ppm'), 64, 48)


MALFORMED = re.compile(r'malformed\s+sphere\s+on\s+line\s+(\d+)\s*\.\.\.\s*skipping')


@program('ray_caster.py: malformed lines', 'ray_caster.py',
         'samples/malformed.in', '-view', '-10', '10', '-7.5', '7.5', '64', '48')
def _malformed(result, samples):
    no_traceback(result)
    expected = [int(n) for n in MALFORMED.findall(read_reference(samples, 'malformed.expected'))]
    said = result.stdout + '\n' + result.stderr
    found = [int(n) for n in MALFORMED.findall(said)]
    if found != expected:
        raise Failed('expected %s, got %s' % (
            ', '.join('"malformed sphere on line %d ... skipping"' % n for n in expected),
            ', '.join('"malformed sphere on line %d ... skipping"' % n for n in found)
            or _first_words(said)))
    # The two good lines are sphere.in's spheres.
    return expect_image(result, samples, os.path.join('grading', 'sphere_64x48.ppm'), 64, 48)


@program('ray_caster.py: no arguments', 'ray_caster.py')
def _no_arguments(result, samples):
    no_traceback(result)
    said = ' '.join((result.stdout + ' ' + result.stderr).split())
    if not said.startswith(USAGE) and (' ' + USAGE) not in said:
        raise Failed('expected the usage line "%s", got %s' % (USAGE, _first_words(said)))


@program('ray_caster.py: a scene file not there', 'ray_caster.py',
         'no_such_scene.in')
def _no_such_file(result, samples):
    no_traceback(result)
    if not (result.stdout + result.stderr).strip():
        raise Failed('expected a message that the file cannot be read, got nothing')
    if result.image is not None:
        raise Failed('expected the program to stop, but it wrote image.ppm')


def _first_words(text, count=12):
    """Return the start of what a program said, quoted, or 'nothing'."""
    words = text.split()
    if not words:
        return 'nothing'
    return '"%s%s"' % (' '.join(words[:count]), ' ...' if len(words) > count else '')


def judge_program(check, result, samples):
    """Return (verdict, detail, image) of a program check's result (see
    run_check)."""
    try:
        made_image = check.judge(result, samples)
        return 'pass', '', made_image
    except ImageFailed as failed:
        return 'fail', str(failed), (failed.image, failed.reference, failed.first)
    except Failed as failed:
        return 'fail', str(failed), None
    except Raised as raised:
        return 'error', str(raised), None


def all_checks():
    """Return every check, function and program, in the order of the
    parts (the order of the report and the gradebook)."""
    return sorted(CHECKS + PROGRAMS, key=lambda c: PARTS.index(c.part))


# ---------------------------------------------------------------- one check's process

def child_main(argv):
    """Run one function check in this process and write its verdict as
    JSON to a file: argv is the student's directory, the check's index in
    all_checks(), the samples directory, the file for the verdict, the
    CPU seconds and the bytes of memory and of a file it may use."""
    directory, index, samples, out, seconds, memory, file_size = argv
    sys.path[0] = directory  # the student's modules, not this project's
    with open(out, 'w') as verdict_file:
        _limit(int(seconds), int(memory), int(file_size))
        if hasattr(signal, 'SIGXCPU'):
            signal.signal(signal.SIGXCPU, _timed_out)
        sys.stdout, sys.stderr = io.StringIO(), io.StringIO()
        check = all_checks()[int(index)]
        try:
            verdict, detail, image = run_check(check, Student(directory), samples)
        except TimedOut as timed_out:
            verdict, detail, image = 'timed out', 'over %s s of CPU time%s' % (
                seconds, timed_out.args[0] if timed_out.args else ''), None
        json.dump({'verdict': verdict, 'detail': detail,
                   'image': image and list(image)}, verdict_file)
        verdict_file.flush()
    os._exit(0)  # no exit handlers of the student's code


def _timed_out(signum, frame):
    """SIGXCPU: the CPU time is used up; say where the student's code was."""
    where = ''
    while frame is not None:
        name = os.path.basename(frame.f_code.co_filename)
        if name != os.path.basename(__file__):
            where = ', in %s line %d (%s)' % (name, frame.f_lineno, frame.f_code.co_name)
            break
        frame = frame.f_back
    raise TimedOut(where)


def _limit(seconds, memory, file_size):
    """Limit this process's CPU seconds (SIGXCPU, then SIGKILL a second
    later), its memory and the size of a file it writes, where the
    platform can, and let every signal through (grade.py's threads that
    start checks hold some back)."""
    if hasattr(signal, 'pthread_sigmask'):
        signal.pthread_sigmask(signal.SIG_SETMASK, [])
    try:
        import resource
    except ImportError:  # no such limits here: grade.py's wall clock still holds
        return
    for kind, value, hard in ((resource.RLIMIT_CPU, seconds, seconds + 1),
                              (getattr(resource, 'RLIMIT_AS', None), memory, memory),
                              (resource.RLIMIT_FSIZE, file_size, file_size)):
        if kind is None:
            continue
        try:
            resource.setrlimit(kind, (value, hard))
        except (ValueError, OSError):
            pass  # a limit above the hard one already set: keep that one


def exec_main(argv):
    """Limit this process (CPU seconds, memory, file size) and become the
    program argv[3:] (a program check: its limits hold across exec)."""
    seconds, memory, file_size = (int(word) for word in argv[:3])
    _limit(seconds, memory, file_size)
    os.execv(argv[3], argv[3:])


if __name__ == '__main__':
    if sys.argv[1:2] == ['--check']:
        child_main(sys.argv[2:])
    elif sys.argv[1:2] == ['--exec']:
        exec_main(sys.argv[2:])
    else:
        sys.exit('contract.py is run by grade.py: python -m classroom.grade STUDENT_DIR')
