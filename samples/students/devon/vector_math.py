from math import sqrt
from data import Point, Vector


def scale_vector(vector, scalar):
    return Vector(vector.x * scalar, vector.y * scalar, vector.z * scalar)


def dot_vector(vector1, vector2):
    return vector1.x * vector2.x + vector1.y * vector2.y + vector1.z * vector2.z


def length_vector(vector):
    return sqrt(vector.x * vector.x + vector.y * vector.y + vector.z * vector.z)


def normalize_vector(vector):
    size = length_vector(vector)
    return Vector(vector.x / size, vector.y / size, vector.z / size)


def difference_point(point1, point2):
    return Vector(point1.x - point2.x, point1.y - point2.y, point1.z - point2.z)


def difference_vector(vector1, vector2):
    return Vector(vector1.x - vector2.x, vector1.y - vector2.y, vector1.z - vector2.z)


def translate_point(point, vector):
    return Point(point.x + vector.x, point.y + vector.y, point.z + vector.z)


def vector_from_to(from_point, to_point):
    return Vector(to_point.x - from_point.x, to_point.y - from_point.y,
                  to_point.z - from_point.z)
