"""Stiff scenes, as text: the course's Part 5 scene moved far from the
origin, shrunk and blown up, under a ground of radius 1e15, with the light
on a surface, with colours no double holds; and what doubles cannot
resolve. Each is (view, eye, spheres, ambient, light), every number a
decimal string (width and height ints), as exact_reference.exact_image and
ray_caster.py (through scene_arguments) take them.

    FAMILIES: name -> scene, rendered exactly by this project (README)
    LIMITS: name -> scene, where doubles cannot hold the answer (README)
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

LIMITS = {
    'unit sphere from 1e12': unit_sphere_from('1e12'),
    'unit sphere from 1e13': unit_sphere_from('1e13'),
    'unit sphere from 1e14': unit_sphere_from('1e14'),
    'unit sphere from 1e15': unit_sphere_from('1e15'),
    'radius 1e-7 from 1': small_sphere('1e-7'),
    'radius 1e-8 from 1': small_sphere('1e-8'),
}


def scene_arguments(scene):
    """Return ray_caster.py's arguments for a scene (after the scene file
    name), and the scene file's lines."""
    view, eye, spheres, ambient, light = scene
    argv = (['-view'] + [str(v) for v in view] + ['-eye'] + list(eye)
            + ['-ambient'] + list(ambient) + ['-light'] + list(light))
    return argv, [' '.join(row) for row in spheres]
