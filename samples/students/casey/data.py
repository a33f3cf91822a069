"""Data definitions for the ray caster."""
from utility import epsilon_equal


class Point:
    def __init__(self, x, y, z):
        self.x = float(x)
        self.y = float(y)
        self.z = float(z)

    def __eq__(self, other):
        if not isinstance(other, Point):
            return False
        return all(epsilon_equal(a, b) for a, b in
                   ((self.x, other.x), (self.y, other.y), (self.z, other.z)))

    def __repr__(self):
        return 'Point(%r, %r, %r)' % (self.x, self.y, self.z)


class Vector:
    def __init__(self, x, y, z):
        self.x = float(x)
        self.y = float(y)
        self.z = float(z)

    def __eq__(self, other):
        if not isinstance(other, Vector):
            return False
        return all(epsilon_equal(a, b) for a, b in
                   ((self.x, other.x), (self.y, other.y), (self.z, other.z)))

    def __repr__(self):
        return 'Vector(%r, %r, %r)' % (self.x, self.y, self.z)


class Ray:
    def __init__(self, pt, dir):
        self.pt = pt
        self.dir = dir

    def __eq__(self, other):
        return isinstance(other, Ray) and self.pt == other.pt and self.dir == other.dir


class Sphere:
    def __init__(self, center, radius, color, finish):
        self.center = center
        self.radius = float(radius)
        self.color = color
        self.finish = finish

    def __eq__(self, other):
        return (isinstance(other, Sphere) and self.center == other.center
                and epsilon_equal(self.radius, other.radius) and self.color == other.color
                and self.finish == other.finish)


class Color:
    def __init__(self, r, g, b):
        self.r = float(r)
        self.g = float(g)
        self.b = float(b)

    def __eq__(self, other):
        return (isinstance(other, Color) and epsilon_equal(self.r, other.r)
                and epsilon_equal(self.g, other.g) and epsilon_equal(self.b, other.b))

    def __repr__(self):
        return 'Color(%r, %r, %r)' % (self.r, self.g, self.b)


class Finish:
    def __init__(self, ambient, diffuse, specular, roughness):
        self.ambient = ambient
        self.diffuse = diffuse
        self.specular = specular
        self.roughness = roughness

    def __eq__(self, other):
        return (isinstance(other, Finish) and epsilon_equal(self.ambient, other.ambient)
                and epsilon_equal(self.diffuse, other.diffuse)
                and epsilon_equal(self.specular, other.specular)
                and epsilon_equal(self.roughness, other.roughness))


class Light:
    def __init__(self, pt, color):
        self.pt = pt
        self.color = color

    def __eq__(self, other):
        return isinstance(other, Light) and self.pt == other.pt and self.color == other.color
