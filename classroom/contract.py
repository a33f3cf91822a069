"""The assignment's contract, as checks any implementation can be put to:
the classes and functions it names, part by part (1, 2, 3, D1-D5, E), and
what its two programs must print and write.

A function check asks questions: each is the text of a call, a function
that makes the call on a student's code (run only in the check's own
process, never in the grader's), and the answer the assignment expects,
as plain data that the grader compares with what came back (judge.py).
A program check names a program, its arguments and what it must print or
write. So what a student's code says can never be a verdict: it is only
ever an answer, compared with these.

    questions(check)   -> the check's [Ask(text, run, expected)]
    all_checks()       -> every check, in the order of the parts

Only the contract is asked, never this project's own choices: floats are
compared with the course's epsilon_equal tolerance (1e-5), images against
the course's own, a channel one level off only where the exact value lies
within rounding of an integer, messages by their words; where the
assignment is silent (a zero direction, roughness 0, an __eq__ of the
attributes later parts add to Sphere) nothing is asked. Every expected
value was worked by hand from the assignment's formulas (beside each
case) or is the course's own image.

This module imports nothing of the project: the check's process runs it
with the student's files on the module path under their own names.

Key: s is the student (probe.Student, in the check's process): s.point(),
s.vector(), s.sphere() and the rest make the student's own objects,
s.call(module, name, ...) calls the student's function, s.known(obj,
label) names an object given so that an answer can be told to be it.
"""

import collections

# utility.epsilon_equal's tolerance, as the course hands it out.
EPSILON = 0.00001

# The assignment's parts, in order, with what each adds.
PARTS = ('1', '2', '3', 'D1', 'D2', 'D3', 'D4', 'D5', 'E')
PART_TITLES = {'1': 'the data classes', '2': 'equality and the vector functions',
               '3': 'collisions', 'D1': 'casting: hit or miss', 'D2': 'colour',
               'D3': 'ambient light', 'D4': 'diffuse light and shadows',
               'D5': 'specular light', 'E': 'the programs'}

# How a program check's argument names a file of the project's samples
# (samples/sphere.in): the grader makes it that file's path.
SAMPLE = 'samples/'

# The files a student hands in.
FILES = ('data.py', 'utility.py', 'vector_math.py', 'collisions.py', 'cast.py',
         'commandline.py', 'ray_caster.py', 'casting_test.py')

# The attributes the assignment names: what an answer is described by.
ATTRIBUTES = ('x', 'y', 'z', 'pt', 'dir', 'center', 'radius', 'color', 'finish',
              'r', 'g', 'b', 'ambient', 'diffuse', 'specular', 'roughness')

# Part 5's small view, and the defaults of ray_caster.py's flags (Part E).
SMALL_VIEW = (0.05859357, 0.44921857, 2.03125, 2.421875, 20, 20)
SMALL_VIEW_WORDS = ('0.05859357', '0.44921857', '2.03125', '2.421875', '20', '20')
DEFAULT_EYE = (0.0, 0.0, -14.0)
DEFAULT_VIEW = (-10.0, 10.0, -7.5, 7.5, 512, 384)
DEFAULT_LIGHT = ((-100.0, 100.0, -100.0), (1.5, 1.5, 1.5))
DEFAULT_AMBIENT = (1.0, 1.0, 1.0)

# One question of a check: the call as a report shows it, the function that
# makes it (on the student, in the check's process) and the expected answer.
Ask = collections.namedtuple('Ask', 'text run expected')

# A function check: its part and name, the assignment names it judges (its
# subjects: module.function or module.Class.method), the checks whose
# failure explains its own (after), and ask(s), the list of its questions.
Check = collections.namedtuple('Check', 'part name subjects after ask')

# A program check: part, name, the program, its arguments (words;
# 'samples/...' names a file of the project's samples), the expected
# output, and the checks whose failure explains its own.
Program = collections.namedtuple('Program', 'part name program args expected after')

# The expected answers, plain data. Given: the object given as label, or
# one with the values of like.
Number = collections.namedtuple('Number', 'value')
Xyz = collections.namedtuple('Xyz', 'kind x y z')
Rgb = collections.namedtuple('Rgb', 'r g b')
Given = collections.namedtuple('Given', 'label like')
Attributes = collections.namedtuple('Attributes', 'pairs')
Is = collections.namedtuple('Is', 'value')
Pairs = collections.namedtuple('Pairs', 'pairs')
Image = collections.namedtuple('Image', 'reference width height')
# What a program must print or write: an image (printed: on standard
# output or in image.ppm, as casting_test.py may), the malformed lines'
# messages and then an image, the usage line, a refusal to go on.
ProgramImage = collections.namedtuple('ProgramImage', 'reference width height printed')
MalformedLines = collections.namedtuple('MalformedLines', 'lines image')
UsageLine = collections.namedtuple('UsageLine', 'flags')
Refusal = collections.namedtuple('Refusal', 'name')

CHECKS = []


def check(part, name, subjects, after=()):
    """Register the decorated ask(s) as the check of name in part."""
    def register(ask):
        CHECKS.append(Check(part, name, tuple(subjects), tuple(after), ask))
        return ask
    return register


def questions(a_check):
    """Return the questions of a function check. Their run functions are
    not called: what each asks of the student waits until it is run."""
    return a_check.ask(None)


# ---------------------------------------------------------------- Part 1

def _made_check(kind, args, names):
    """A check that kind(*args) has the attributes names, in that order."""
    def ask(s):
        return [Ask('%s(%s)' % (kind, ', '.join('%g' % a for a in args)),
                    lambda: s.make(kind, *args),
                    Attributes(tuple(zip(names, map(Number, args)))))]
    return ask


check('1', 'Point', ['data.Point.__init__'])(
    _made_check('Point', (1.5, -2.0, 3.25), 'xyz'))
check('1', 'Vector', ['data.Vector.__init__'])(
    _made_check('Vector', (1.5, -2.0, 3.25), 'xyz'))


@check('1', 'Ray', ['data.Ray.__init__'])
def _ray(s):
    """Ray(pt, dir) keeps the Point and Vector it is given."""
    def make():
        return s.make('Ray', s.known(s.point(1.0, 2.0, 3.0), 'pt'),
                      s.known(s.vector(4.0, 5.0, 6.0), 'dir'))
    return [Ask('Ray(Point(1, 2, 3), Vector(4, 5, 6))', make,
                Attributes((('pt', Given('pt', Xyz('Point', 1.0, 2.0, 3.0))),
                            ('dir', Given('dir', Xyz('Vector', 4.0, 5.0, 6.0))))))]


@check('1', 'Sphere', ['data.Sphere.__init__'])
def _sphere(s):
    """Sphere(center, radius, ...) keeps its centre and radius."""
    return [Ask('Sphere(Point(1, 2, 3), 4.5, ...)',
                lambda: s.sphere(s.known(s.point(1.0, 2.0, 3.0), 'center'), 4.5),
                Attributes((('center', Given('center', Xyz('Point', 1.0, 2.0, 3.0))),
                            ('radius', Number(4.5)))))]


# ---------------------------------------------------------------- Part 2

def _eq_check(kind, make, same, different):
    """A check that kind's __eq__ is True for equal attributes and False
    when any one differs: make(s, *args) makes one, same are the args of
    both, different (label, args) pairs one that differs in label."""
    def ask(s):
        asked = [Ask('data.%s defines __eq__' % kind, lambda: s.defines_eq(kind), Is(True)),
                 Ask('%s == %s, the same values' % (kind, kind),
                     lambda: make(s, *same) == make(s, *same), Is(True))]
        for label, args in different:
            asked.append(Ask('%s == %s, %s differs' % (kind, kind, label),
                             lambda args=args: make(s, *same) == make(s, *args), Is(False)))
        return asked
    return ask


def _made(kind):
    """Return a maker of data.kind(*args) for _eq_check."""
    return lambda s, *args: s.make(kind, *args)


_XYZ_DIFFERENCES = [('x', (1.5, 2.0, 3.0)), ('y', (1.0, 2.5, 3.0)), ('z', (1.0, 2.0, 3.5))]
check('2', 'Point.__eq__', ['data.Point.__eq__'])(
    _eq_check('Point', _made('Point'), (1.0, 2.0, 3.0), _XYZ_DIFFERENCES))
check('2', 'Vector.__eq__', ['data.Vector.__eq__'])(
    _eq_check('Vector', _made('Vector'), (1.0, 2.0, 3.0), _XYZ_DIFFERENCES))


def _make_ray(s, origin, direction):
    """Return the student's Ray from plain numbers."""
    return s.make('Ray', s.point(*origin), s.vector(*direction))


check('2', 'Ray.__eq__', ['data.Ray.__eq__'])(_eq_check(
    'Ray', _make_ray, ((1.0, 2.0, 3.0), (4.0, 5.0, 6.0)),
    [('pt', ((1.0, 2.0, 3.5), (4.0, 5.0, 6.0))), ('dir', ((1.0, 2.0, 3.0), (4.0, 5.5, 6.0)))]))


def _make_sphere(s, center, radius):
    """Return the student's Sphere of a centre and a radius."""
    return s.sphere(s.point(*center), radius)


# Part 2's Sphere has a centre and a radius; the assignment never says to
# compare the colour and finish that later parts add, so they are not asked.
check('2', 'Sphere.__eq__', ['data.Sphere.__eq__'])(_eq_check(
    'Sphere', _make_sphere, ((1.0, 2.0, 3.0), 4.0),
    [('center', ((1.0, 2.0, 3.5), 4.0)), ('radius', ((1.0, 2.0, 3.0), 4.5))]))


def _unchanged(text, given, kind, values):
    """The question that the object given['it'] still holds values."""
    return Ask('the %s given to %s, afterwards' % (kind, text), lambda: given['it'],
               Xyz(kind, *values))


def _keeping(s, given, made):
    """Return made, remembered in given['it'] (for _unchanged)."""
    given['it'] = made
    return made


@check('2', 'scale_vector', ['vector_math.scale_vector'])
def _scale_vector(s):
    """scale_vector scales each component, into a new Vector."""
    # The assignment's example: <1, 2, 3> scaled by 1.5 is <1.5, 3, 4.5>, a
    # new vector.
    given, text = {}, 'scale_vector(Vector(1, 2, 3), 1.5)'
    return [Ask(text, lambda: s.call('vector_math', 'scale_vector',
                                     _keeping(s, given, s.vector(1.0, 2.0, 3.0)), 1.5),
                Xyz('Vector', 1.5, 3.0, 4.5)),
            _unchanged(text, given, 'Vector', (1.0, 2.0, 3.0))]


@check('2', 'dot_vector', ['vector_math.dot_vector'])
def _dot_vector(s):
    """dot_vector sums the products of the components."""
    # 1*4 + 2*(-5) + 3*6 = 12
    return [Ask('dot_vector(Vector(1, 2, 3), Vector(4, -5, 6))',
                lambda: s.call('vector_math', 'dot_vector', s.vector(1.0, 2.0, 3.0),
                               s.vector(4.0, -5.0, 6.0)),
                Number(12.0))]


@check('2', 'length_vector', ['vector_math.length_vector'])
def _length_vector(s):
    """length_vector is the square root of the vector with itself."""
    # sqrt(4 + 9 + 36) = 7
    return [Ask('length_vector(Vector(2, 3, 6))',
                lambda: s.call('vector_math', 'length_vector', s.vector(2.0, 3.0, 6.0)),
                Number(7.0))]


@check('2', 'normalize_vector', ['vector_math.normalize_vector'])
def _normalize_vector(s):
    """normalize_vector scales to length 1, into a new Vector."""
    # <2, 3, 6> / 7, a new vector
    given, text = {}, 'normalize_vector(Vector(2, 3, 6))'
    return [Ask(text, lambda: s.call('vector_math', 'normalize_vector',
                                     _keeping(s, given, s.vector(2.0, 3.0, 6.0))),
                Xyz('Vector', 2 / 7, 3 / 7, 6 / 7)),
            _unchanged(text, given, 'Vector', (2.0, 3.0, 6.0))]


@check('2', 'difference_point', ['vector_math.difference_point'])
def _difference_point(s):
    """difference_point subtracts the second point, giving a Vector."""
    # (9, 0, 1) - (1, 2, 3), a Vector
    return [Ask('difference_point(Point(9, 0, 1), Point(1, 2, 3))',
                lambda: s.call('vector_math', 'difference_point', s.point(9.0, 0.0, 1.0),
                               s.point(1.0, 2.0, 3.0)),
                Xyz('Vector', 8.0, -2.0, -2.0))]


@check('2', 'difference_vector', ['vector_math.difference_vector'])
def _difference_vector(s):
    """difference_vector subtracts the second vector."""
    return [Ask('difference_vector(Vector(9, 0, 1), Vector(1, 2, 3))',
                lambda: s.call('vector_math', 'difference_vector', s.vector(9.0, 0.0, 1.0),
                               s.vector(1.0, 2.0, 3.0)),
                Xyz('Vector', 8.0, -2.0, -2.0))]


@check('2', 'translate_point', ['vector_math.translate_point'])
def _translate_point(s):
    """translate_point moves a point along a vector, into a new Point."""
    # The assignment's example: (9, 0, 1) along <1, 2, 3> is (10, 2, 4), a
    # new point.
    given, text = {}, 'translate_point(Point(9, 0, 1), Vector(1, 2, 3))'
    return [Ask(text, lambda: s.call('vector_math', 'translate_point',
                                     _keeping(s, given, s.point(9.0, 0.0, 1.0)),
                                     s.vector(1.0, 2.0, 3.0)),
                Xyz('Point', 10.0, 2.0, 4.0)),
            _unchanged(text, given, 'Point', (9.0, 0.0, 1.0))]


@check('2', 'vector_from_to', ['vector_math.vector_from_to'])
def _vector_from_to(s):
    """vector_from_to is the Vector from the first point to the second."""
    # to - from: (9, 0, 1) - (1, 2, 3)
    return [Ask('vector_from_to(Point(1, 2, 3), Point(9, 0, 1))',
                lambda: s.call('vector_math', 'vector_from_to', s.point(1.0, 2.0, 3.0),
                               s.point(9.0, 0.0, 1.0)),
                Xyz('Vector', 8.0, -2.0, -2.0))]


# ---------------------------------------------------------------- Part 3

# Each case: its text, the ray (origin, direction), the sphere (centre,
# radius), and the point or None.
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


def _coordinates(values):
    """Return numbers as a message shows a point: (1, 2, 3)."""
    return '(%s)' % ', '.join('%g' % v for v in values)


@check('3', 'sphere_intersection_point', ['collisions.sphere_intersection_point'])
def _sphere_intersection_point(s):
    """sphere_intersection_point on each of INTERSECTIONS."""
    asked = []
    for text, (origin, direction), (center, radius), expected in INTERSECTIONS:
        call = 'sphere_intersection_point(Ray(%s, <%s>), sphere at %s radius %g) [%s]' % (
            _coordinates(origin), _coordinates(direction)[1:-1], _coordinates(center), radius,
            text)
        asked.append(Ask(call, lambda o=origin, d=direction, c=center, r=radius: s.call(
            'collisions', 'sphere_intersection_point', s.ray(o, d),
            s.sphere(s.point(*map(float, c)), float(r))),
            Is(None) if expected is None else Xyz('Point', *expected)))
    return asked


def _three_spheres(s):
    """Spheres at z 0, at x 5 and at z 5, named sphere 1, 2 and 3."""
    return [s.known(s.sphere(s.point(x, 0.0, z), radius), 'sphere %d' % number)
            for number, (x, z, radius) in enumerate([(0.0, 0.0, 1.0), (5.0, 0.0, 1.0),
                                                     (0.0, 5.0, 2.0)], 1)]


@check('3', 'find_intersection_points', ['collisions.find_intersection_points'])
def _find_intersection_points(s):
    """find_intersection_points keeps the pairs met, in the list's order."""
    # Along z from -10: the first and third spheres are met, the second not,
    # in the order of the list.
    return [Ask('find_intersection_points([spheres at z 0, at x 5, at z 5], ray along z '
                'from -10)',
                lambda: s.call('collisions', 'find_intersection_points', _three_spheres(s),
                               s.ray((0, 0, -10), (0, 0, 1))),
                Pairs((('sphere 1', Xyz('Point', 0.0, 0.0, -1.0)),
                       ('sphere 3', Xyz('Point', 0.0, 0.0, 3.0))))),
            Ask('find_intersection_points(the same spheres, a ray that meets none)',
                lambda: s.call('collisions', 'find_intersection_points', _three_spheres(s),
                               s.ray((0, 10, -10), (0, 0, 1))),
                Pairs(()))]


@check('3', 'sphere_normal_at_point', ['collisions.sphere_normal_at_point'])
def _sphere_normal_at_point(s):
    """sphere_normal_at_point is the unit vector from the centre out."""
    def normal(center, radius, at):
        return lambda: s.call('collisions', 'sphere_normal_at_point',
                              s.sphere(s.point(*center), radius), s.point(*at))
    return [Ask('sphere_normal_at_point(sphere at (1, 2, 3) radius 2, Point(1, 2, 5))',
                normal((1.0, 2.0, 3.0), 2.0, (1.0, 2.0, 5.0)), Xyz('Vector', 0.0, 0.0, 1.0)),
            # (2, 3, 6) - (0, 0, 0) over its length 7
            Ask('sphere_normal_at_point(sphere at (0, 0, 0) radius 7, Point(2, 3, 6))',
                normal((0.0, 0.0, 0.0), 7.0, (2.0, 3.0, 6.0)),
                Xyz('Vector', 2 / 7, 3 / 7, 6 / 7))]


# ---------------------------------------------------------------- Parts D2-D4: classes

check('D2', 'Color', ['data.Color.__init__'])(
    _made_check('Color', (0.25, 0.5, 1.0), 'rgb'))
check('D2', 'Color.__eq__', ['data.Color.__eq__'])(_eq_check(
    'Color', _made('Color'), (0.25, 0.5, 1.0),
    [('r', (0.5, 0.5, 1.0)), ('g', (0.25, 0.75, 1.0)), ('b', (0.25, 0.5, 0.5))]))
check('D3', 'Finish', ['data.Finish.__init__'])(
    _made_check('Finish', (0.2, 0.4, 0.5, 0.05), ('ambient', 'diffuse', 'specular',
                                                 'roughness')))
check('D3', 'Finish.__eq__', ['data.Finish.__eq__'])(_eq_check(
    'Finish', _made('Finish'), (0.2, 0.4, 0.5, 0.05),
    [('ambient', (0.3, 0.4, 0.5, 0.05)), ('diffuse', (0.2, 0.5, 0.5, 0.05)),
     ('specular', (0.2, 0.4, 0.6, 0.05)), ('roughness', (0.2, 0.4, 0.5, 0.06))]))


@check('D4', 'Light', ['data.Light.__init__'])
def _light(s):
    """Light(pt, color) keeps the Point and Color it is given."""
    def make():
        return s.make('Light', s.known(s.point(-100.0, 100.0, -100.0), 'pt'),
                      s.known(s.color(1.5, 1.5, 1.5), 'color'))
    return [Ask('Light(Point(-100, 100, -100), Color(1.5, 1.5, 1.5))', make,
                Attributes((('pt', Given('pt', Xyz('Point', -100.0, 100.0, -100.0))),
                            ('color', Given('color', Rgb(1.5, 1.5, 1.5))))))]


def _make_light(s, at, color):
    """Return the student's Light from plain numbers."""
    return s.make('Light', s.point(*at), s.color(*color))


check('D4', 'Light.__eq__', ['data.Light.__eq__'])(_eq_check(
    'Light', _make_light, ((1.0, 2.0, 3.0), (1.5, 1.5, 1.5)),
    [('pt', ((1.0, 2.0, 3.5), (1.5, 1.5, 1.5))), ('color', ((1.0, 2.0, 3.0), (1.5, 1.0, 1.5)))]))


# ---------------------------------------------------------------- Parts D1-D5: cast_ray

# cast_ray's final arguments: (ray, spheres, ambient colour, light, eye).
# The lit scene: a unit sphere at the origin seen along z from the eye at
# (0, 0, -5): the hit is (0, 0, -1), N = <0, 0, -1>, p_e = (0, 0, -1.01),
# and the light at p_e + <0, 3, -4>, so L_dir = <0, 0.6, -0.8> and
# L_dot_N = 0.8.
EYE = (0.0, 0.0, -5.0)
LIGHT_AT = (0.0, 3.0, -5.01)
LIGHT_COLOR = (1.0, 1.5, 2.0)
SURFACE = (0.5, 0.4, 0.2)
# A sphere halfway from p_e to the light, on the way to it.
BETWEEN = ((0.0, 1.5, -3.01), 0.5)
# Ambient 0.2 of SURFACE: (0.1, 0.08, 0.04); diffuse 0.5: L_dot_N 0.8 x
# light x SURFACE x 0.5 = (0.2, 0.24, 0.16).
AMBIENT_ONLY = (0.1, 0.08, 0.04)
LIT = (0.3, 0.32, 0.2)


def cast_one(s, spheres, ambient=(1.0, 1.0, 1.0), light_at=LIGHT_AT, eye=EYE):
    """Return the student's cast_ray of the ray from eye along z."""
    light = s.make('Light', s.point(*light_at), s.color(*LIGHT_COLOR))
    return s.call('cast', 'cast_ray', s.ray(eye, (0, 0, 1)), spheres, s.color(*ambient),
                  light, s.point(*eye))


def lit_sphere(s, finish):
    """Return the unit sphere of the lit scene, of colour SURFACE, with finish."""
    return s.sphere(s.point(0.0, 0.0, 0.0), 1.0, SURFACE, finish)


# Each part's cast_ray builds on the one before it (a check names, in after,
# the checks whose failure is likely its own cause).
@check('D1', 'cast_ray: hit or miss', ['cast.cast_ray'])
def _cast_ray_hit(s):
    """cast_ray: a sphere's colour where the ray meets one, white where not."""
    def black():
        return [s.sphere(s.point(0.0, 0.0, 0.0), 1.0, (0.0, 0.0, 0.0), (0.2, 0.4, 0.0, 0.05))]
    return [Ask('cast_ray(a ray that meets a black sphere, finish with specular 0)',
                lambda: cast_one(s, black()), Rgb(0.0, 0.0, 0.0)),
            Ask('cast_ray(a ray that meets no sphere)',
                lambda: cast_one(s, [s.sphere(s.point(5.0, 0.0, 0.0), 1.0)]),
                Rgb(1.0, 1.0, 1.0))]


@check('D2', 'cast_ray: the nearest sphere', ['cast.cast_ray'], after=('cast_ray: hit or miss',))
def _cast_ray_nearest(s):
    """cast_ray: the colour of the nearest sphere, whatever the list's order."""
    # Finish ambient 1, no diffuse or specular, white ambient light: the
    # colour of the sphere met first, whatever the order of the list.
    def spheres(near_first):
        near = s.sphere(s.point(0.0, 0.0, 0.0), 1.0, (1.0, 0.0, 0.0), (1.0, 0.0, 0.0, 0.05))
        far = s.sphere(s.point(0.0, 0.0, 4.0), 2.0, (0.0, 0.0, 1.0), (1.0, 0.0, 0.0, 0.05))
        return [near, far] if near_first else [far, near]
    return [Ask('cast_ray(two spheres in line, %s)' % order,
                lambda first=first: cast_one(s, spheres(first)), Rgb(1.0, 0.0, 0.0))
            for order, first in (('near first', True), ('far first', False))]


@check('D3', 'cast_ray: ambient', ['cast.cast_ray'], after=('cast_ray: the nearest sphere',))
def _cast_ray_ambient(s):
    """cast_ray: the ambient term, colour x finish ambient x ambient light."""
    # colour x finish ambient x ambient light:
    # (0.5 x 0.3 x 0.8, 0.4 x 0.3 x 1.0, 0.2 x 0.3 x 0.5)
    return [Ask('cast_ray(ambient 0.3, no diffuse, no specular, ambient light (0.8, 1, 0.5))',
                lambda: cast_one(s, [lit_sphere(s, (0.3, 0.0, 0.0, 0.05))],
                                 ambient=(0.8, 1.0, 0.5)),
                Rgb(0.12, 0.12, 0.03))]


# A light just behind the surface's edge: from p_e along <0, 99.5, 10>,
# whose length is 100.00125, so L_dot_N = -10 / 100.00125, about -0.1. A
# shadow ray from p_e (1.01 from the centre) meets the sphere only where
# |L_dot_N| >= sqrt(1.01 ** 2 - 1) / 1.01 = 0.14: this one leaves it, and
# only the test of L_dot_N keeps the light from adding a negative diffuse.
JUST_BEHIND_AT = (0.0, 99.5, 8.99)


@check('D4', 'cast_ray: diffuse', ['cast.cast_ray'], after=('cast_ray: ambient',))
def _cast_ray_diffuse(s):
    """cast_ray: the diffuse term, and none where the light is behind."""
    finish = (0.2, 0.5, 0.0, 0.05)
    return [Ask('cast_ray(L_dot_N 0.8, diffuse 0.5, light (1, 1.5, 2))',
                lambda: cast_one(s, [lit_sphere(s, finish)]), Rgb(*LIT)),
            Ask('cast_ray(the light behind the surface: L_dot_N -1)',
                lambda: cast_one(s, [lit_sphere(s, finish)], light_at=(0.0, 0.0, 5.0)),
                Rgb(*AMBIENT_ONLY)),
            Ask('cast_ray(the light just behind the edge: L_dot_N -0.1, no sphere between)',
                lambda: cast_one(s, [lit_sphere(s, finish)], light_at=JUST_BEHIND_AT),
                Rgb(*AMBIENT_ONLY)),
            # A sphere behind the lit one, first in the list: the ray meets it
            # at (0, 0, 3), but the light falls on the nearest point met.
            Ask('cast_ray(L_dot_N 0.8 at the nearest point, a farther sphere first in the list)',
                lambda: cast_one(s, [s.sphere(s.point(0.0, 0.0, 4.0), 1.0),
                                     lit_sphere(s, finish)]), Rgb(*LIT))]


@check('D4', 'cast_ray: shadow', ['cast.cast_ray'], after=('cast_ray: diffuse',))
def _cast_ray_shadow(s):
    """cast_ray: no diffuse where a sphere is between p_e and the light."""
    # A sphere halfway from p_e to the light blocks it; one as far again
    # beyond the light does not. Specular 0: only the diffuse term shows.
    finish = (0.2, 0.5, 0.0, 0.05)
    return [Ask('cast_ray(a sphere between p_e and the light)',
                lambda: cast_one(s, [lit_sphere(s, finish), s.sphere(s.point(*BETWEEN[0]),
                                                                     BETWEEN[1])]),
                Rgb(*AMBIENT_ONLY)),
            Ask('cast_ray(a sphere beyond the light)',
                lambda: cast_one(s, [lit_sphere(s, finish),
                                     s.sphere(s.point(0.0, 6.0, -9.01), 0.5)]),
                Rgb(*LIT))]


@check('D5', 'cast_ray: specular', ['cast.cast_ray'], after=('cast_ray: diffuse',))
def _cast_ray_specular(s):
    """cast_ray: the specular highlight, intensity ** (1 / roughness)."""
    # R = L_dir - 2 L_dot_N N = <0, 0.6, 0.8>; V_dir = <0, 0, 1>; intensity
    # 0.8, to the power 1 / 0.5: 0.64; light x 0.5 x 0.64 = (0.32, 0.48,
    # 0.64), on top of LIT.
    return [Ask('cast_ray(specular 0.5, roughness 0.5, R . V_dir = 0.8)',
                lambda: cast_one(s, [lit_sphere(s, (0.2, 0.5, 0.5, 0.5))]),
                Rgb(0.62, 0.8, 0.84))]


# The eye and light of a point whose light is just behind its surface while
# the light's reflection still points at the eye: the ray along z at y =
# 0.6 meets the unit sphere at (0, 0.6, -0.8), N = <0, 0.6, -0.8>, p_e =
# (0, 0.606, -0.808); the light lies along <0, 73.6, 67.7> from p_e, of
# length 100.00125 (-0.1 N + 0.995 T, T = <0, 0.8, 0.6>): L_dot_N = (44.16 -
# 54.16) / 100.00125, about -0.1, so that the shadow ray leaves the sphere
# (see JUST_BEHIND_AT); V_dir is <0, 0.0012, 1> within 1e-6, so R . V_dir =
# L . V_dir - 2 L_dot_N (N . V_dir) = 0.677 - 0.16 = 0.517 > 0.
BEHIND_EYE = (0.0, 0.6, -5.8)
BEHIND_LIGHT_AT = (0.0, 74.206, 66.892)


@check('D5', 'cast_ray: no highlight where unlit', ['cast.cast_ray'],
       after=('cast_ray: shadow', 'cast_ray: diffuse'))
def _cast_ray_no_highlight(s):
    """cast_ray: no highlight where the light is obscured or behind."""
    # Part 4: an obscured light, or one behind the surface, "does not
    # contribute to the color of this point"; the highlight is part 5's
    # share of the light. Diffuse 0: only a highlight can show. A highlight
    # there would add light x 0.5 x 0.8 ** 2 = (0.32, 0.48, 0.64) and light
    # x 0.5 x 0.517 ** 2, some (0.13, 0.2, 0.27).
    finish = (0.2, 0.0, 0.5, 0.5)
    return [Ask('cast_ray(specular 0.5, a sphere between p_e and the light)',
                lambda: cast_one(s, [lit_sphere(s, finish), s.sphere(s.point(*BETWEEN[0]),
                                                                     BETWEEN[1])]),
                Rgb(*AMBIENT_ONLY)),
            Ask('cast_ray(specular 0.5, the light behind the surface, its reflection towards '
                'the eye)',
                lambda: cast_one(s, [lit_sphere(s, finish)], light_at=BEHIND_LIGHT_AT,
                                 eye=BEHIND_EYE),
                Rgb(*AMBIENT_ONLY))]


# ---------------------------------------------------------------- cast_all_rays

def part_scene(part):
    """Return the samples' name of Part part's scene (11 numbers a line)."""
    return 'casting_test/part%d.in' % part


def _cast_all_rays_check(part):
    """The check of cast_all_rays on Part part's scene at the small view
    against the course's own image (the scene's lines, one sphere each,
    come from the samples through s.scene)."""
    def ask(s):
        def run():
            return s.printed('cast', 'cast_all_rays', *SMALL_VIEW, s.point(*DEFAULT_EYE),
                             s.scene(part_scene(part)), s.color(*DEFAULT_AMBIENT),
                             s.make('Light', s.point(*DEFAULT_LIGHT[0]),
                                    s.color(*DEFAULT_LIGHT[1])))
        return [Ask("cast_all_rays(Part %d's scene, the small view)" % part, run,
                    Image('casting_test/part%d_small.ppm' % part, 20, 20))]
    return ask


# Each part's image builds on the one before: an image that fails where the
# one before fails too depends on it.
for _part in range(1, 6):
    check('D%d' % _part, 'cast_all_rays: Part %d, small view' % _part, ['cast.cast_all_rays'],
          after=('cast_all_rays: Part %d, small view' % (_part - 1),) if _part > 1 else ()
          )(_cast_all_rays_check(_part))


# ---------------------------------------------------------------- the programs

PROGRAMS = []


def program(name, program_file, args, expected, after=()):
    """Register a program check of part E."""
    PROGRAMS.append(Program('E', name, program_file, tuple(args), expected, tuple(after)))


def _flag_words(eye=True, view=True, light=True, ambient=True):
    """Return the words of ray_caster.py's flags with the defaults' values
    (view: Part 5's small one), leaving out those asked to be left out."""
    words = []
    if eye:
        words += ['-eye', '0', '0', '-14']
    if view:
        words += ['-view'] + list(SMALL_VIEW_WORDS)
    if light:
        words += ['-light', '-100', '100', '-100', '1.5', '1.5', '1.5']
    if ambient:
        words += ['-ambient', '1', '1', '1']
    return words


PART5 = SAMPLE + part_scene(5)
PART5_SMALL = ProgramImage('casting_test/part5_small.ppm', 20, 20, False)
EVERY_FLAG = 'ray_caster.py: Part 5, every flag given'

program('casting_test.py prints Part 5', 'casting_test.py', [],
        ProgramImage('casting_test/part5.ppm', 512, 384, True))
program(EVERY_FLAG, 'ray_caster.py', [PART5] + _flag_words(), PART5_SMALL)
program('ray_caster.py: the default eye', 'ray_caster.py',
        [PART5] + _flag_words(eye=False), PART5_SMALL, after=(EVERY_FLAG,))
program('ray_caster.py: the default light', 'ray_caster.py',
        [PART5] + _flag_words(light=False), PART5_SMALL, after=(EVERY_FLAG,))
program('ray_caster.py: the default ambient', 'ray_caster.py',
        [PART5] + _flag_words(ambient=False), PART5_SMALL, after=(EVERY_FLAG,))
program('ray_caster.py: the default view', 'ray_caster.py',
        [PART5] + _flag_words(view=False),
        ProgramImage('casting_test/part5.ppm', 512, 384, False), after=(EVERY_FLAG,))
program('ray_caster.py: flags in another order', 'ray_caster.py',
        [SAMPLE + 'sphere.in', '-ambient', '0.2', '1.0', '0.2', '-eye', '0', '0', '-14',
         '-view', '-10', '10', '-7.5', '7.5', '64', '48',
         '-light', '-100', '100', '-100', '0.8', '1.5', '0.8'],
        ProgramImage('grading/sphere_light_ambient_64x48.ppm', 64, 48, False),
        after=(EVERY_FLAG,))
# samples/malformed.in: the assignment's example of a file with bad lines,
# whose two good lines are sphere.in's spheres. Every flag is given (with
# the defaults' values, the view a small one), so that a default's bug is
# charged to the default's check alone.
program('ray_caster.py: malformed lines', 'ray_caster.py',
        [SAMPLE + 'malformed.in', '-eye', '0', '0', '-14', '-view', '-10', '10', '-7.5', '7.5',
         '64', '48', '-light', '-100', '100', '-100', '1.5', '1.5', '1.5',
         '-ambient', '1', '1', '1'],
        MalformedLines((1, 3, 4, 6, 7), ProgramImage('grading/sphere_64x48.ppm', 64, 48,
                                                     False)), after=(EVERY_FLAG,))
program('ray_caster.py: no arguments', 'ray_caster.py', [],
        UsageLine(('-eye', '-view', '-light', '-ambient')))
program('ray_caster.py: a scene file not there', 'ray_caster.py', ['no_such_scene.in'],
        Refusal('no_such_scene.in'))


def all_checks():
    """Return every check, function and program, in the order of the
    parts (the order of the report and the gradebook)."""
    return sorted(CHECKS + PROGRAMS, key=lambda c: PARTS.index(c.part))


def check_named(name):
    """Return the check called name; raise KeyError when there is none."""
    for found in all_checks():
        if found.name == name:
            return found
    raise KeyError(name)
