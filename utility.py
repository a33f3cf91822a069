"""Small helpers that every layer of the ray caster shares.

epsilon_equal is the course's tolerant comparison of two floats; the data
classes use it in their __eq__ methods and the tests use it everywhere.
square_root and product work for floats and decimal.Decimal alike, so that
the teaching functions can also run at 50 digits to give an exact image.
"""

import math

EPSILON = 0.00001


def epsilon_equal(n, m, epsilon=EPSILON):
    """Return True when n and m differ by less than epsilon (equal infinities
    count as equal; nan equals nothing)."""
    return n == m or abs(n - m) < epsilon


def square_root(value):
    """Return the square root of a float or a Decimal, in its own kind
    (value >= 0)."""
    if isinstance(value, float):
        return math.sqrt(value)
    return value.sqrt() if hasattr(value, 'sqrt') else math.sqrt(value)


def product(*factors):
    """Return the factors multiplied left to right, as plain * does, except
    that where an overflow to infinity meets a zero factor (inf * 0, which is
    nan) the product is 0, as it is exactly."""
    result = 1
    for factor in factors:
        result *= factor
    if result != result and 0 in factors and all(f == f for f in factors):
        return 0 * factors[0]
    return result


def like(value, example):
    """Return the float value as a number of the kind of example: itself
    beside floats, the Decimal of its shortest repr beside a Decimal."""
    if isinstance(example, float) or not hasattr(example, 'sqrt'):
        return value
    return type(example)(repr(value))
