"""Small helpers that every layer of the ray caster shares.

epsilon_equal is the course's tolerant comparison of two floats; the data
classes use it in their __eq__ methods and the tests use it everywhere.
"""

EPSILON = 0.00001


def epsilon_equal(n, m, epsilon=EPSILON):
    """Return True when n and m differ by less than epsilon (equal infinities
    count as equal; nan equals nothing)."""
    return n == m or abs(n - m) < epsilon
