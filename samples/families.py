"""Stiff scenes, as text: the course's Part 5 scene moved far from the
origin, shrunk and blown up, under a ground of radius 1e15, with the light
on a surface, with colours no double holds; what doubles cannot resolve;
and decisions exactly on their edge. Each is (view, eye, spheres, ambient,
light), every number a decimal string (width and height ints), as exact_reference.exact_image and
ray_caster.py (through scene_arguments) take them.

    FAMILIES: name -> scene, rendered exactly by this project (README)
    DECISIONS: name -> scene, with decisions exactly on their edge
"""

import decimal
from decimal import Decimal

WIDTH, HEIGHT = 64, 48

# Part 5 of the assignment, and its view, eye, ambient colour and light.
COURSE = [['1', '1', '0', '2', '0', '0', '1', '0.2', '0.4', '0.5', '0.05'],
          ['0.5', '1.5', '-3', '0.5', '1', '0', '0', '0.4', '0.4', '0.5', '0.05']]
VIEW = ('-10', '10', '-7.5', '7.5', WIDTH, HEIGHT)
EYE = ('0', '0', '-14')
AMBIENT = ('1', '1', '1')
LIGHT = ('-100', '100', '-100', '1.5', '1.5', '1.5')


def _exactly(compute):
    """Return compute() done in decimals of 1000 digits (1e100 + 1 must
    keep its 1)."""
    with decimal.localcontext() as context:
        context.prec = 1000
        return compute()


def moved(shift, axes=(0, 1)):
    """The course scene with every position moved by shift along axes."""
    def compute():
        by = [Decimal(shift) if axis in axes else Decimal(0) for axis in range(3)]
        spheres = [[str(Decimal(v) + by[k]) if k < 3 else v for k, v in enumerate(row)]
                   for row in COURSE]
        view = (str(by[0] - 10), str(by[0] + 10), str(by[1] - Decimal('7.5')),
                str(by[1] + Decimal('7.5')), WIDTH, HEIGHT)
        eye = tuple(str(Decimal(e) + by[k]) for k, e in enumerate(EYE))
        light = tuple(str(Decimal(v) + by[k]) if k < 3 else v for k, v in enumerate(LIGHT))
        return view, eye, spheres, AMBIENT, light
    return _exactly(compute)


def moved_back(shift):
    """The course scene moved by shift along z, the eye 14 in front of it,
    and the view (fixed at z = 0) widened to frame the same picture."""
    def compute():
        by = Decimal(shift)
        spheres = [[str(Decimal(v) + by) if k == 2 else v for k, v in enumerate(row)]
                   for row in COURSE]
        widen = (14 - by) / 14
        view = (str(-10 * widen), str(10 * widen), str(Decimal('-7.5') * widen),
                str(Decimal('7.5') * widen), WIDTH, HEIGHT)
        light = (LIGHT[0], LIGHT[1], str(Decimal(LIGHT[2]) + by)) + LIGHT[3:]
        return view, ('0', '0', str(by - 14)), spheres, AMBIENT, light
    return _exactly(compute)


def scaled(factor):
    """The course scene with every length times factor (the 0.01 of p_e
    stays 0.01: the assignment gives it as a length of its own)."""
    def compute():
        k = Decimal(factor)
        spheres = [[str(Decimal(v) * k) if i < 4 else v for i, v in enumerate(row)]
                   for row in COURSE]
        view = tuple(str(Decimal(v) * k) for v in VIEW[:4]) + (WIDTH, HEIGHT)
        eye = tuple(str(Decimal(e) * k) for e in EYE)
        light = tuple(str(Decimal(v) * k) if i < 3 else v for i, v in enumerate(LIGHT))
        return view, eye, spheres, AMBIENT, light
    return _exactly(compute)


FAMILIES = {
    'course scene': (VIEW, EYE, COURSE, AMBIENT, LIGHT),
    'moved by 1e9 in x and y': moved('1e9'),
    'moved by 1e15 in x and y': moved('1e15'),
    'moved by 1e30 in x and y': moved('1e30'),
    'moved by 1e100 in x and y': moved('1e100'),
    'moved by -1.4e15 in z, view widened': moved_back('-1.4e15'),
    'scaled by 1e-300': scaled('1e-300'),
    'scaled by 1e150': scaled('1e150'),
    'scaled by 1e300': scaled('1e300'),
    'a ground of radius 1e15 under it': (
        VIEW, EYE, COURSE + [['0', '-1000000000000002', '0', '1e15',
                              '0.2', '0.8', '0.2', '0.3', '0.6', '0', '0.05']],
        AMBIENT, LIGHT),
    'the light on top of the small sphere': (
        VIEW, EYE, COURSE, AMBIENT, ('0.5', '2', '-3', '1.5', '1.5', '1.5')),
    'the light on the side of the small sphere': (
        VIEW, EYE, COURSE, AMBIENT, ('0', '1.5', '-3', '1.5', '1.5', '1.5')),
    'subnormal colours, finishes and lights of 1e160': (
        VIEW, EYE, [['1', '1', '0', '2', '1e-322', '2e-322', '3e-322',
                     '1e160', '1e160', '0.5', '0.05'], COURSE[1]],
        ('1e160', '1e160', '1e160'), ('-100', '100', '-100', '1e160', '1e160', '1e160')),
}

UNIT_SPHERE = [['0', '0', '0', '1', '1', '0.5', '0.2', '0.2', '0.4', '0.5', '0.05']]
TELEPHOTO = ('-2', '2', '-1.5', '1.5', WIDTH, HEIGHT)


def unit_sphere_from(distance):
    """A unit sphere at the origin seen from distance along z, in a view
    that frames it."""
    return TELEPHOTO, ('0', '0', '-' + distance), UNIT_SPHERE, AMBIENT, LIGHT


def small_sphere(radius):
    """A sphere of this radius at the origin seen from 1 away, framed so
    that a column of pixels falls on its silhouette, where the exact
    discriminant over a r**2 is about radius**2."""
    def compute():
        r = Decimal(radius)
        view = (str(-2 * r), str(2 * r), str(Decimal('-1.5') * r), str(Decimal('1.5') * r),
                WIDTH, HEIGHT)
        sphere = [['0', '0', '0', radius] + UNIT_SPHERE[0][4:]]
        return view, ('0', '0', '-1'), sphere, AMBIENT, LIGHT
    return _exactly(compute)


FAMILIES.update({
    'unit sphere from 1e7': unit_sphere_from('1e7'),
    'unit sphere from 1e8': unit_sphere_from('1e8'),
})

# Decisions the doubles get wrong where the exact answer is plain: each
# scene holds pixels where a yes/no of the algorithm, or a channel's
# truncation, is exactly on its edge in the text's numbers.
GRID = ('-9.6', '9.6', '-7.2', '7.2', 32, 24)  # pixels 0.6 apart, 0 and 4.2 on them
PLAIN = ['1', '0.5', '0.2', '0.2', '0.4', '0.5', '0.05']  # a colour and a finish


def _sphere(x, y, z, radius, colouring=PLAIN):
    return [x, y, z, radius] + list(colouring)


def _moved_tiny():
    """The course scene scaled by 1e-200 and moved to (1, 1): 1 + 1e-200
    is a number no double holds."""
    def compute():
        k, by = Decimal('1e-200'), (Decimal(1), Decimal(1), Decimal(0))
        spheres = [[str(Decimal(v) * k + by[i]) if i < 3 else str(Decimal(v) * k) if i == 3
                    else v for i, v in enumerate(row)] for row in COURSE]
        view = (str(Decimal(VIEW[0]) * k + 1), str(Decimal(VIEW[1]) * k + 1),
                str(Decimal(VIEW[2]) * k + 1), str(Decimal(VIEW[3]) * k + 1), WIDTH, HEIGHT)
        eye = tuple(str(Decimal(e) * k + b) for e, b in zip(EYE, by))
        light = tuple(str(Decimal(v) * k + by[i]) if i < 3 else v
                      for i, v in enumerate(LIGHT))
        return view, eye, spheres, AMBIENT, light
    return _exactly(compute)


# Four spheres centred on the pixel rays through (+-4.2, 0) and (0, +-4.2),
# the light at the eye: at those pixels N, L_dir and -V_dir are one vector.
_ON_AXES = [('1.5', '0', '-9'), ('-1.5', '0', '-9'), ('0', '1.5', '-9'), ('0', '-1.5', '-9')]
_AT_EYE = ('0', '0', '-14', '1', '1', '1')

DECISIONS = {
    'rays exactly tangent (3-4-5, times 1.1)': (  # 12 pixels at 4.125 from the middle
        ('-6.6', '6.6', '-6.6', '6.6', 16, 16), ('0', '0', '-5.5'),
        [_sphere('0', '0', '0', '3.3')], AMBIENT, LIGHT),
    'the eye on a surface': (  # (every pixel made exactly: a small view)
        ('-10', '10', '-7.5', '7.5', 16, 12), EYE, COURSE + [_sphere('0', '0', '-13.9', '0.1')], AMBIENT, LIGHT),
    'p_e on a blocker\'s surface': (
        GRID, EYE, [_sphere('0', '0', '0', '5')]
        + [_sphere(*centre, '1') for centre in [('3.006', '1', '-4.008'),
                                                 ('-3.006', '1', '-4.008'),
                                                 ('-1', '3.006', '-4.008'),
                                                 ('-1', '-3.006', '-4.008')]],
        AMBIENT, LIGHT),
    'R . V_dir exactly 1, roughness 1e-16': (
        GRID, EYE, [_sphere(*centre, '1', PLAIN[:6] + ['1e-16']) for centre in _ON_AXES],
        AMBIENT, _AT_EYE),
    'a channel of exactly 0.7 + 0.1': (
        GRID, EYE, [_sphere(*centre, '1', ['1', '1', '1', '0.7', '0.1', '0', '0.05'])
                    for centre in _ON_AXES], AMBIENT, _AT_EYE),
    'roughness 1e300': (
        VIEW, EYE, [row[:7] + ['0', '0', '1', '1e300'] for row in COURSE], AMBIENT,
        LIGHT[:3] + ('1', '1', '1')),
    'the light 1e-17 inside a sphere': (
        VIEW, EYE, COURSE, AMBIENT, ('1', '2.99999999999999999', '0', '1.5', '1.5', '1.5')),
    'scaled by 1e-200 and moved to (1, 1)': _moved_tiny(),
    'radii 1e-150 to 5e-324 on pixel rays': (
        VIEW, EYE, [_sphere('0', '0', '0', '1e-150'), _sphere('5', '0', '0', '1e-200'),
                    _sphere('0', '5', '0', '1e-300'), _sphere('-5', '0', '0', '5e-324')],
        AMBIENT, LIGHT),
    'intersecting spheres, tied along a column': (
        VIEW, EYE, [_sphere('-3', '0', '0', '5', ['1', '0', '0'] + PLAIN[3:]),
                    _sphere('3', '0', '0', '5', ['0', '0', '1'] + PLAIN[3:])], AMBIENT, LIGHT),
    'colours, finishes and lights near 1e300': (
        VIEW, EYE, [['1', '1', '0', '2', '1', '1e300', '1', '1e300', '0.4', '0.5', '0.05'],
                    COURSE[1][:7] + ['1e300', '1e300', '1e300', '0.05']],
        ('1e300', '1', '1'), ('-100', '100', '-100', '1e300', '1.5', '1e-300')),
}

# Beyond what doubles can hold: the program makes these exactly, pixel by
# pixel.
FAMILIES.update({
    'unit sphere from 1e12': unit_sphere_from('1e12'),
    'unit sphere from 1e13': unit_sphere_from('1e13'),
    'unit sphere from 1e14': unit_sphere_from('1e14'),
    'unit sphere from 1e15': unit_sphere_from('1e15'),
    'radius 1e-7 from 1': small_sphere('1e-7'),
    'radius 1e-8 from 1': small_sphere('1e-8'),
})


def scene_arguments(scene):
    """Return ray_caster.py's arguments for a scene (after the scene file
    name), and the scene file's lines."""
    view, eye, spheres, ambient, light = scene
    argv = (['-view'] + [str(v) for v in view] + ['-eye'] + list(eye)
            + ['-ambient'] + list(ambient) + ['-light'] + list(light))
    return argv, [' '.join(row) for row in spheres]
