"""The eight teaching functions on points and vectors.

Every function returns a new Point, Vector or float and changes nothing;
the arguments are Points and Vectors of any finite components.

They follow the assignment's formulas to the letter (the course's reference
images depend on the exact order of the floating-point operations). The only
additions are in length_vector and normalize_vector, which step around
overflow and underflow for vectors far outside the range a scene uses.
"""

import math
import sys

from data import Point, Vector

# Below this squared length, or at infinity, the plain formulas lose digits
# (subnormal squares) or overflow, so the vector is rescaled first.
SMALLEST_SAFE_SQUARE = sys.float_info.min  # 2.2250738585072014e-308


def scale_vector(vector, scalar):
    """Return vector with each component multiplied by scalar."""
    return Vector(vector.x * scalar, vector.y * scalar, vector.z * scalar)


def dot_vector(vector1, vector2):
    """Return the dot product x1*x2 + y1*y2 + z1*z2."""
    return vector1.x * vector2.x + vector1.y * vector2.y + vector1.z * vector2.z


def length_vector(vector):
    """Return the length (magnitude) of vector, correct even where its
    squared length would overflow or underflow."""
    square = dot_vector(vector, vector)
    if SMALLEST_SAFE_SQUARE <= square < math.inf:
        return math.sqrt(square)
    largest, shrunk = _rescale(vector)
    if shrunk is None:
        return largest
    return largest * math.sqrt(dot_vector(shrunk, shrunk))


def normalize_vector(vector):
    """Return the vector of length 1 that points the way vector does; a
    vector with no direction (zero, or not finite) comes back as zero."""
    square = dot_vector(vector, vector)
    if SMALLEST_SAFE_SQUARE <= square < math.inf:
        return scale_vector(vector, 1 / math.sqrt(square))
    largest, shrunk = _rescale(vector)
    if shrunk is None or not math.isfinite(largest):
        return Vector(0.0, 0.0, 0.0)
    return scale_vector(shrunk, 1 / math.sqrt(dot_vector(shrunk, shrunk)))


def difference_point(point1, point2):
    """Return the Vector point1 - point2 (pointing from point2 to point1)."""
    return Vector(point1.x - point2.x, point1.y - point2.y, point1.z - point2.z)


def difference_vector(vector1, vector2):
    """Return the Vector vector1 - vector2."""
    return Vector(vector1.x - vector2.x, vector1.y - vector2.y,
                  vector1.z - vector2.z)


def translate_point(point, vector):
    """Return the Point reached by moving point along vector."""
    return Point(point.x + vector.x, point.y + vector.y, point.z + vector.z)


def vector_from_to(from_point, to_point):
    """Return the Vector from from_point to to_point (to_point - from_point)."""
    return difference_point(to_point, from_point)


def _rescale(vector):
    """Return (m, vector / m) for m the largest absolute component, so that
    the second vector's length lies in [1, sqrt(3)]; (m, None) where m is 0
    or infinite and (nan, None) where a component is nan: no rescaling helps."""
    components = (abs(vector.x), abs(vector.y), abs(vector.z))
    if any(math.isnan(c) for c in components):
        return math.nan, None
    largest = max(components)
    if largest == 0.0 or largest == math.inf:
        return largest, None
    return largest, Vector(vector.x / largest, vector.y / largest,
                           vector.z / largest)
