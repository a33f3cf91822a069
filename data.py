"""The value classes of the ray caster: Point, Vector, Ray, Sphere, Color,
Finish and Light.

Each class takes its attributes in the assignment's order, compares equal
when every attribute does (floats within utility.EPSILON), and has a repr
that reads back, such as Vector(1.0, 2.0, 3.0).

Key: pt is a point, dir a direction, r/g/b colour channels (1.0 is full
intensity; lights may go above it).
"""

from utility import epsilon_equal


class _Value:
    """Shared __eq__ and __repr__ for the value classes below."""

    __slots__ = ()

    def __eq__(self, other):
        if type(other) is not type(self):
            return NotImplemented
        for name in self.__slots__:
            mine, theirs = getattr(self, name), getattr(other, name)
            if isinstance(mine, _Value):
                if mine != theirs:
                    return False
            elif not epsilon_equal(mine, theirs):
                return False
        return True

    __hash__ = None  # tolerant equality cannot agree with any hash

    def __repr__(self):
        args = ', '.join(repr(getattr(self, name)) for name in self.__slots__)
        return '%s(%s)' % (type(self).__name__, args)


class Point(_Value):
    """A position in three-dimensional space."""

    __slots__ = ('x', 'y', 'z')

    def __init__(self, x, y, z):
        self.x = x
        self.y = y
        self.z = z


class Vector(_Value):
    """A direction and a magnitude in three-dimensional space."""

    __slots__ = ('x', 'y', 'z')

    def __init__(self, x, y, z):
        self.x = x
        self.y = y
        self.z = z


class Ray(_Value):
    """A half-line that starts at the Point pt and goes along the Vector dir."""

    __slots__ = ('pt', 'dir')

    def __init__(self, pt, dir):
        self.pt = pt
        self.dir = dir


class Color(_Value):
    """A colour as red, green and blue floats (0.0 to 1.0 for surfaces)."""

    __slots__ = ('r', 'g', 'b')

    def __init__(self, r, g, b):
        self.r = r
        self.g = g
        self.b = b


class Finish(_Value):
    """How a surface takes light: the fractions of ambient, diffuse and
    specular light it reflects, and the roughness that spreads highlights."""

    __slots__ = ('ambient', 'diffuse', 'specular', 'roughness')

    def __init__(self, ambient, diffuse, specular, roughness):
        self.ambient = ambient
        self.diffuse = diffuse
        self.specular = specular
        self.roughness = roughness


class Sphere(_Value):
    """A sphere: a centre Point, a float radius, a Color and a Finish."""

    __slots__ = ('center', 'radius', 'color', 'finish')

    def __init__(self, center, radius, color, finish):
        self.center = center
        self.radius = radius
        self.color = color
        self.finish = finish


class Light(_Value):
    """A point light at the Point pt with the Color (intensity) color."""

    __slots__ = ('pt', 'color')

    def __init__(self, pt, color):
        self.pt = pt
        self.color = color
