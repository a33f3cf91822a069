from utility import epsilon_equal


def _same(a, b, names):
    return all(epsilon_equal(getattr(a, n), getattr(b, n)) for n in names)


class Point(object):
    def __init__(self, x, y, z):
        self.x, self.y, self.z = x, y, z

    def __eq__(self, other):
        return _same(self, other, 'xyz')


class Vector(object):
    def __init__(self, x, y, z):
        self.x, self.y, self.z = x, y, z

    def __eq__(self, other):
        return _same(self, other, 'xyz')


class Ray(object):
    def __init__(self, pt, dir):
        self.pt, self.dir = pt, dir

    def __eq__(self, other):
        return self.pt == other.pt and self.dir == other.dir


class Sphere(object):
    def __init__(self, center, radius, color, finish):
        self.center, self.radius, self.color, self.finish = center, radius, color, finish

    def __eq__(self, other):
        return (self.center == other.center and epsilon_equal(self.radius, other.radius)
                and self.color == other.color and self.finish == other.finish)


class Color(object):
    def __init__(self, r, g, b):
        self.r, self.g, self.b = r, g, b

    def __eq__(self, other):
        return _same(self, other, 'rgb')


class Finish(object):
    def __init__(self, ambient, diffuse, specular, roughness):
        self.ambient, self.diffuse = ambient, diffuse
        self.specular, self.roughness = specular, roughness

    def __eq__(self, other):
        return _same(self, other, ['ambient', 'diffuse', 'specular', 'roughness'])


class Light(object):
    def __init__(self, pt, color):
        self.pt, self.color = pt, color

    def __eq__(self, other):
        return self.pt == other.pt and self.color == other.color
