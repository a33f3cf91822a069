"""The exact side of the decisions (decide.py): numbers of the scene's
text, a pixel made with every decision exact, and the arithmetic that
takes: numbers of Q(sqrt D) and decimal intervals.

How the decisions are exact. With the ray E + t d, f = E - C, a = d.d,
b = f.d, c = f.f - r**2 and D = b**2 - a c, all rational: the ray meets
the sphere when D >= 0; outside it (c > 0) at t = (-b - sqrt D)/a when
b < 0, inside it (c < 0) at t = (-b + sqrt D)/a, and on its surface
(c = 0) at t = 0. Every later quantity of the pixel lies in Q(sqrt D) for
the nearest sphere's D: the normal N = (f + t d)/|r| exactly (the hit is on
the sphere), p_e, w = light - p_e, and with them every sign the algorithm
asks (a Surd here: alpha + beta sqrt D, whose sign is exact). The shadow
ray p_e + s w meets a blocker before the light (s < 1) by the signs of
A = w.w, B = g.w, K = g.g - r**2 (g = p_e - centre) and of A + B and
A + 2B + K, the light's own place against the blocker; R . V_dir has the
sign of r**2 (w.V) - 2 (w.n)(n.V) with n = f + t d, V = p_e - E.

Each channel's value holds square roots of Surds and the roughness power:
it is bounded by intervals of decimals, rounded outward, at FIRST_DIGITS
and then twice as many until its truncation is settled, up to MOST_DIGITS.

Key: E the eye, C a centre, r a radius, d a ray's direction, t along it;
exact numbers are Fractions; a Surd is alpha + beta sqrt(D).
"""

import decimal
import math
from decimal import Decimal
from fractions import Fraction

from .scene import FIELDS, SphereArray, decimal_parts

# How far p_e sits off the surface: the assignment's 0.01, exactly.
OFFSET = Fraction(1, 100)

# Channels are first evaluated to this many digits, then to twice as many
# until the truncation is settled, up to MOST_DIGITS (a channel within
# about 10**-MOST_DIGITS of an integer over 255 keeps the float answer).
FIRST_DIGITS = 40
MOST_DIGITS = 1280


# ---------------------------------------------------------------- the scene

class ExactScene:
    """A scene's numbers as the exact values of its decimal text: the
    view (min_x, max_x, min_y, max_y, width, height) on the plane z = 0,
    the eye, the light and its colour, the ambient colour, and each sphere
    (centre, radius, colour, finish) when first asked for.

    A number's text is its word where the word was kept (texts, and the
    SphereArray's), else the shortest text of its double (repr), which is
    the very number written wherever a word has at most 15 significant
    digits and is not subnormal: the words that are not are the ones
    scene.keeps_text keeps."""

    def __init__(self, view, eye, light, ambient, spheres, texts=None):
        texts = texts or {}

        def exact(name, values):
            words = texts.get(name) or [None] * len(values)
            return tuple(exact_number(value, word) for value, word in zip(values, words))

        self.min_x, self.max_x, self.min_y, self.max_y = exact('view', view[:4])
        self.width, self.height = view[4:]
        self.eye = exact('eye', eye)
        light = exact('light', light)
        self.light, self.light_color = light[:3], light[3:]
        self.ambient = exact('ambient', ambient)
        if not hasattr(spheres, 'numbers'):  # data.Spheres: their numbers
            spheres = SphereArray(spheres)
        self.spheres, self.made = spheres, {}

    def __len__(self):
        return len(self.spheres)

    def sphere(self, index):
        """Return sphere index as (centre, radius, colour, finish): Fractions
        and triples and a quadruple of them."""
        made = self.made.get(index)
        if made is None:
            start = index * FIELDS
            numbers = self.spheres.numbers[start:start + FIELDS]
            words = self.spheres.texts.get(index) or [None] * FIELDS
            values = [exact_number(value, word) for value, word in zip(numbers, words)]
            made = self.made[index] = (tuple(values[:3]), values[3], tuple(values[4:7]),
                                       tuple(values[7:]))
        return made

    def ray(self, column, row):
        """Return (origin, direction, direction . direction) of the ray from
        the eye through pixel (column, row): (min_x + column dx, max_y - row
        dy, 0), dx and dy the view's size over the image's."""
        x = self.min_x + column * (self.max_x - self.min_x) / self.width
        y = self.max_y - row * (self.max_y - self.min_y) / self.height
        direction = _minus((x, y, Fraction(0)), self.eye)
        return self.eye, direction, _dot(direction, direction)


def exact_number(value, word=None):
    """Return the exact value of a number read as the float value from the
    decimal word (None: the word was the shortest text of value)."""
    digits, power = decimal_parts(value, word)
    return Fraction(digits * 10 ** power) if power >= 0 else Fraction(digits, 10 ** -power)


# ---------------------------------------------------------------- the pixel

def pixel(scene, column, row, primary, blockers):
    """Return the three integers the image holds at (column, row) of the
    ExactScene scene, every decision exact: primary are the indices of the
    spheres the pixel's ray may meet (at least those it meets), and
    blockers(point) the indices of the spheres that may stand between a
    float point near p_e and the light (None: every sphere). Also return
    whether each channel was settled (False: the float answer would be
    needed; see channel_integers)."""
    ray = scene.ray(column, row)
    hit = nearest(scene, ray, primary)
    if hit is None:
        return (255, 255, 255), True
    return shade(scene, ray, hit, blockers)


def nearest(scene, ray, indices):
    """Return the Hit of the least t >= 0 among the spheres of indices
    (the first in the file on a tie), or None when the ray meets none."""
    best = None
    for index in sorted(indices):
        hit = meets(scene, ray, index)
        if hit is not None and (best is None or hit.before(best)):
            best = hit
    return best


class Hit:
    """Where the ray with direction d meets sphere index: t = (u + sign
    sqrt D)/a (sign 0 for t = 0), D rational, u rational."""

    __slots__ = ('index', 'u', 'sign', 'discriminant', 'a')

    def __init__(self, index, u, sign, discriminant, a):
        self.index, self.u, self.sign = index, u, sign
        self.discriminant, self.a = discriminant, a

    def before(self, other):
        """Return True when this hit is strictly nearer than other (the
        same ray, so the same a): u1 + s1 sqrt D1 < u2 + s2 sqrt D2."""
        return sign_of_sum(self.u - other.u, self.sign, self.discriminant,
                           other.sign, other.discriminant) < 0

    def t(self):
        """Return t as a Surd of Q(sqrt D)."""
        return Surd(self.u, self.sign, self.discriminant) / self.a


def meets(scene, ray, index):
    """Return the Hit where ray (origin, direction, a) meets sphere index,
    or None when it does not (a ray of no direction, a sphere of radius 0
    and both roots negative meet nothing)."""
    origin, direction, a = ray
    center, radius = scene.sphere(index)[:2]
    if a == 0 or radius == 0:
        return None
    f = _minus(origin, center)
    b = _dot(f, direction)
    c = _dot(f, f) - radius * radius
    discriminant = b * b - a * c
    if discriminant < 0:
        return None
    if c > 0:  # from outside: both roots have the sign of -b (b != 0)
        return None if b > 0 else Hit(index, -b, -1, discriminant, a)
    if c < 0:  # from inside: the larger root, the only positive one
        return Hit(index, -b, 1, discriminant, a)
    return Hit(index, Fraction(0), 0, Fraction(0), a)  # on the surface: t = 0


def shade(scene, ray, hit, blockers):
    """Return the channels of the pixel whose ray meets hit first (see
    pixel), and whether each was settled."""
    origin, direction, _ = ray
    center, radius, color, finish = scene.sphere(hit.index)
    ambient_color, light_point, light_color = scene.ambient, scene.light, scene.light_color
    t = hit.t()
    n = tuple(f + t * d for f, d in zip(_minus(origin, center), direction))  # N |r|
    size = abs(radius)
    p_e = tuple(e + t * d + OFFSET * m / size for e, d, m in zip(origin, direction, n))
    w = tuple(l - p for l, p in zip(light_point, p_e))  # p_e to the light
    ambient_terms = [c * finish[0] * a for c, a in zip(color, ambient_color)]
    w_n = _dot(w, n)
    if w_n.sign() <= 0 or shadowed(scene, p_e, w, hit.index, blockers):
        return channel_integers([Value(term) for term in ambient_terms])
    diffuse = [l * c * finish[1] for l, c in zip(light_color, color)]
    v = tuple(p - e for p, e in zip(p_e, origin))  # the eye to p_e
    highlight = None
    if finish[3] > 0 and finish[2] != 0:
        intensity = size * size * _dot(w, v) - 2 * w_n * _dot(n, v)
        if intensity.sign() > 0:
            highlight = (intensity, size * size, _dot(w, w), _dot(v, v), 1 / finish[3])
    values = [Value(a, d, w_n, size, _dot(w, w), highlight, l * finish[2])
              for a, d, l in zip(ambient_terms, diffuse, light_color)]
    return channel_integers(values)


def shadowed(scene, p_e, w, own, blockers):
    """Return True when a sphere other than own meets the way from p_e to
    the light (p_e + s w, 0 <= s < 1) strictly before the light."""
    near = tuple(float(x) for x in p_e)
    indices = blockers(near) if blockers else range(len(scene))
    a = _dot(w, w)
    light = tuple(float(x) for x in scene.light)
    numbers = scene.spheres.numbers
    for index in indices:
        if index == own or _far_from_the_way(near, light, numbers[index * FIELDS:
                                                                index * FIELDS + 4]):
            continue
        center, radius = scene.sphere(index)[:2]
        if radius == 0:
            continue
        g = _minus(p_e, center)
        b, k = _dot(g, w), _dot(g, g) - radius * radius
        if blocks(a, b, k):
            return True
    return False


def _far_from_the_way(p_e, light, sphere):
    """Return True when the sphere (x, y, z, radius: the doubles nearest
    its numbers) is certainly further from the way from p_e to the light
    (floats within a unit of the last place of the exact ones) than its
    radius: in floats, by a margin of 1e-9 of the sizes involved, a
    million times the rounding of the few operations (False wherever a
    float leaves the range where that holds)."""
    x, y, z, radius = sphere
    px, py, pz = p_e
    dx, dy, dz = light[0] - px, light[1] - py, light[2] - pz
    cx, cy, cz = x - px, y - py, z - pz
    way = dx * dx + dy * dy + dz * dz
    size = max(map(abs, p_e + light + (x, y, z, radius)))
    if not (1e-100 < size < 1e100 and way > 1e-200 * size * size):
        return False
    s = min(max((cx * dx + cy * dy + cz * dz) / way, 0.0), 1.0)  # the nearest point
    ex, ey, ez = cx - s * dx, cy - s * dy, cz - s * dz
    reach = abs(radius) + 1e-9 * size
    return ex * ex + ey * ey + ez * ez > reach * reach


def blocks(a, b, k):
    """Return True when a s**2 + 2 b s + k = 0 (a > 0; Surds) has its least
    root s >= 0 below 1: the way from p_e (s = 0) to the light (s = 1)
    meets the sphere strictly before the light."""
    k_sign = k.sign()
    if k_sign == 0:  # p_e on its surface: met at s = 0
        return True
    if (b * b - a * k).sign() < 0:
        return False
    beyond = (a + 2 * b + k).sign()  # the light outside (+), on, inside (-)
    if k_sign < 0:  # p_e inside: it leaves once, before the light if outside
        return beyond > 0
    if b.sign() >= 0:  # outside, heading away: both roots negative
        return False
    return (a + b).sign() > 0 or beyond < 0


# ---------------------------------------------------------------- the channels

class Value:
    """A channel's exact value: ambient + diffuse w.n / (|w| r) + specular
    x intensity ** exponent, the intensity being i / (r2 |w| |v|) for
    highlight = (i, r2, w.w, v.v, exponent); diffuse 0 and no highlight for
    an unlit point."""

    __slots__ = ('ambient', 'diffuse', 'w_n', 'size', 'w_w', 'highlight', 'specular')

    def __init__(self, ambient, diffuse=0, w_n=None, size=None, w_w=None,
                 highlight=None, specular=0):
        self.ambient, self.diffuse, self.w_n = ambient, diffuse, w_n
        self.size, self.w_w = size, w_w
        self.highlight, self.specular = highlight, specular

    def interval(self, digits):
        """Return (low, high) Decimals around the value, at digits."""
        total = _point(self.ambient, digits)
        if self.w_n is not None and self.diffuse != 0:
            length = _interval_sqrt(self.w_w.interval(digits), digits)
            cosine = _divide(self.w_n.interval(digits),
                             _times(length, _point(self.size, digits), digits), digits)
            total = _plus(total, _times(cosine, _point(self.diffuse, digits), digits),
                          digits)
        if self.highlight is not None and self.specular != 0:
            i, r2, w_w, v_v, exponent = self.highlight
            lengths = _times(_interval_sqrt(w_w.interval(digits), digits),
                             _interval_sqrt(v_v.interval(digits), digits), digits)
            intensity = _divide(i.interval(digits),
                                _times(lengths, _point(r2, digits), digits), digits)
            power = _power(intensity, exponent, digits)
            total = _plus(total, _times(power, _point(self.specular, digits), digits),
                          digits)
        return total

    def equals(self, q):
        """Return True when the value is the rational q exactly, as far as
        exact arithmetic can tell: a highlight of intensity exactly 1 is
        1, one of any other intensity is taken as never rational (its
        power is transcendental but for exponents that make it otherwise,
        which no decision of this kind has shown)."""
        rest = q - self.ambient
        if self.highlight is not None and self.specular != 0:
            i, r2, w_w, v_v, _ = self.highlight
            i = _surd(i)
            if not (i.sign() > 0 and (i * i - _surd(w_w) * _surd(v_v) * (r2 * r2)).sign() == 0):
                return False
            rest -= self.specular  # intensity 1: its power is 1
        if self.w_n is None or self.diffuse == 0:
            return rest == 0
        # rest = diffuse w.n / (size |w|): compare the signs, then the squares
        x = _surd(self.w_n) * (self.diffuse / self.size)
        if x.sign() != _sign(rest):
            return False
        return (x * x - _surd(self.w_w) * (rest * rest)).sign() == 0


def _surd(x):
    """Return x as a Surd (a rational as one of no root)."""
    return x if isinstance(x, Surd) else Surd(x)


def channel_integers(values):
    """Return the integers of the channel Values (x 255, truncated, capped
    to 0..255) and True, the precision raised until each is settled; for
    a channel no precision up to MOST_DIGITS settles, None in its place
    and False."""
    integers, settled = [], True
    for value in values:
        digits, found, edge = FIRST_DIGITS, None, None
        while found is None and digits <= MOST_DIGITS:
            low, high = value.interval(digits)
            found = _settled(low, high)
            if found is None and edge is None and _integer(low) + 1 == _integer(high):
                # about k/255 for k = _integer(high): exactly there, it is k
                edge = value.equals(Fraction(_integer(high), 255))
                if edge:
                    found = _integer(high)
            digits *= 2
        integers.append(found)
        settled = settled and found is not None
    return tuple(integers), settled


def _settled(low, high):
    """Return the channel integer every value in [low, high] gives, or None
    when they give two."""
    first, last = _integer(low), _integer(high)
    return first if first == last else None


def _integer(value):
    """Return value x 255 truncated and capped to 0..255 (a Decimal; the
    product exact, at any number of digits)."""
    if value >= 1:
        return 255
    if value <= 0:
        return 0
    return int(Fraction(value) * 255)


# ---------------------------------------------------------------- exact numbers

class Surd:
    """alpha + beta sqrt(square): alpha and beta Fractions, square >= 0 a
    Fraction that is not the square of a rational (0 for a rational
    number). The numbers of one pixel share one square, the discriminant
    of its nearest sphere."""

    __slots__ = ('alpha', 'beta', 'square')

    def __init__(self, alpha, beta=0, square=0):
        alpha, beta, square = Fraction(alpha), Fraction(beta), Fraction(square)
        root = _rational_root(square) if beta else 0
        if root is not None:  # sqrt(square) is rational: a rational number
            alpha, beta, square = alpha + beta * root, Fraction(0), Fraction(0)
        self.alpha, self.beta, self.square = alpha, beta, square

    @staticmethod
    def _made(alpha, beta, square):
        made = Surd.__new__(Surd)
        made.alpha, made.beta = alpha, beta
        made.square = square if beta else Fraction(0)
        return made

    def _square_with(self, other):
        """Return the square two numbers share (one of them may have none)."""
        return self.square or other.square

    def __add__(self, other):
        if isinstance(other, Surd):
            return Surd._made(self.alpha + other.alpha, self.beta + other.beta,
                              self._square_with(other))
        return Surd._made(self.alpha + other, self.beta, self.square)

    __radd__ = __add__

    def __sub__(self, other):
        if isinstance(other, Surd):
            return Surd._made(self.alpha - other.alpha, self.beta - other.beta,
                              self._square_with(other))
        return Surd._made(self.alpha - other, self.beta, self.square)

    def __rsub__(self, other):
        return Surd._made(other - self.alpha, -self.beta, self.square)

    def __neg__(self):
        return Surd._made(-self.alpha, -self.beta, self.square)

    def __mul__(self, other):
        if isinstance(other, Surd):
            square = self._square_with(other)
            return Surd._made(self.alpha * other.alpha + self.beta * other.beta * square,
                              self.alpha * other.beta + self.beta * other.alpha, square)
        return Surd._made(self.alpha * other, self.beta * other, self.square)

    __rmul__ = __mul__

    def __truediv__(self, other):  # by a rational only
        return Surd._made(self.alpha / other, self.beta / other, self.square)

    def sign(self):
        """Return -1, 0 or 1: the sign of the number, exactly."""
        return _sign_of_surd(self.alpha, self.beta, self.square)

    def __float__(self):
        """The double nearest the number (from 40 digits: no cancellation
        of alpha against beta sqrt(square) reaches the double)."""
        low, high = self.interval(40 + _digits_of(self.alpha))
        return float((low + high) / 2)

    def interval(self, digits):
        """Return (low, high) Decimals around the number, at digits."""
        bounds = _point(self.alpha, digits)
        if self.beta:
            root = _interval_sqrt(_point(self.square, digits), digits)
            bounds = _plus(bounds, _times(_point(self.beta, digits), root, digits), digits)
        return bounds


def sign_of_sum(p, s, x, t, y):
    """Return the sign (-1, 0, 1) of p + s sqrt(x) - t sqrt(y), exactly,
    for rationals p, x >= 0, y >= 0 and s, t in -1, 0, 1."""
    root_x, root_y = _rational_root(x), _rational_root(y)
    if root_x is not None:
        p, s = p + s * root_x, 0
    if root_y is not None:
        p, t = p - t * root_y, 0
    if s == 0 or t == 0:  # at most one irrational root
        return _sign_of_surd(p, s, x) if s else _sign_of_surd(p, -t, y)
    first, second = _sign_of_surd(p, s, x), t  # the signs of both sides
    if first != second:
        return first if first else -second
    # p + s sqrt(x) and t sqrt(y) of one sign: compare their squares
    squares = _sign_of_surd(p * p + x - y, 2 * p * s, x)
    return squares if first > 0 else -squares


def _sign_of_surd(alpha, beta, square):
    """Return the sign of alpha + beta sqrt(square), exactly (square >= 0
    not the square of a rational, or beta 0)."""
    a, b = _sign(alpha), (_sign(beta) if square else 0)
    if b == 0:
        return a
    if a == 0 or a == b:
        return b
    return a * _sign(alpha * alpha - beta * beta * square)


def _digits_of(x):
    """Return about how many decimal digits a Fraction's parts take."""
    return (abs(x.numerator).bit_length() + x.denominator.bit_length()) * 3 // 10


def _sign(x):
    return (x > 0) - (x < 0)


def _rational_root(x):
    """Return sqrt(x) for a Fraction x >= 0 when it is rational, else None."""
    x = Fraction(x)
    top, bottom = math.isqrt(x.numerator), math.isqrt(x.denominator)
    if top * top == x.numerator and bottom * bottom == x.denominator:
        return Fraction(top, bottom)
    return None


def _minus(p, q):
    return tuple(a - b for a, b in zip(p, q))


def _dot(p, q):
    return p[0] * q[0] + p[1] * q[1] + p[2] * q[2]


# ---------------------------------------------------------------- intervals

def _context(digits, rounding):
    return decimal.Context(prec=digits, rounding=rounding, Emax=10 ** 8,
                           Emin=-10 ** 8, traps=[decimal.InvalidOperation])


def _point(x, digits):
    """Return (low, high) Decimals around the rational x."""
    x = Fraction(x)
    top, bottom = Decimal(x.numerator), Decimal(x.denominator)
    return (_context(digits, decimal.ROUND_FLOOR).divide(top, bottom),
            _context(digits, decimal.ROUND_CEILING).divide(top, bottom))


def _plus(p, q, digits):
    return (_context(digits, decimal.ROUND_FLOOR).add(p[0], q[0]),
            _context(digits, decimal.ROUND_CEILING).add(p[1], q[1]))


def _times(p, q, digits):
    down, up = _context(digits, decimal.ROUND_FLOOR), _context(digits, decimal.ROUND_CEILING)
    products = [(x, y) for x in p for y in q]
    return (min(down.multiply(x, y) for x, y in products),
            max(up.multiply(x, y) for x, y in products))


def _divide(p, q, digits):
    """Return p / q for an interval q of one sign (a length, positive)."""
    if not q[0] > 0:
        raise ZeroDivisionError('an interval that holds 0')
    down, up = _context(digits, decimal.ROUND_FLOOR), _context(digits, decimal.ROUND_CEILING)
    quotients = [(x, y) for x in p for y in q]
    return (min(down.divide(x, y) for x, y in quotients),
            max(up.divide(x, y) for x, y in quotients))


def _interval_sqrt(p, digits):
    """Return the square roots of an interval of values >= 0 (rounding
    widened by two units in the last place)."""
    context = _context(digits, decimal.ROUND_HALF_EVEN)
    low = context.sqrt(max(p[0], Decimal(0)))
    high = context.sqrt(p[1])
    return (max(Decimal(0), context.next_minus(context.next_minus(low))),
            context.next_plus(context.next_plus(high)))


def _power(p, exponent, digits):
    """Return [low**exponent, high**exponent] for an interval of values in
    (0, 1] widened to it and an exponent > 0 (a Fraction): by exp(e ln x),
    each correctly rounded step widened by two units in the last place."""
    context = _context(digits + 10, decimal.ROUND_HALF_EVEN)
    e = _point(exponent, digits + 10)
    low = min(max(p[0], Decimal(0)), Decimal(1))
    high = min(p[1], Decimal(1))

    def raised(x, e_value, down):
        if x <= 0:
            return Decimal(0)
        if x == 1:
            return Decimal(1)
        logarithm = context.ln(x)
        logarithm = context.next_minus(context.next_minus(logarithm)) if down else \
            context.next_plus(context.next_plus(logarithm))
        result = context.exp(context.multiply(e_value, logarithm))
        return (context.next_minus(context.next_minus(result)) if down else
                context.next_plus(context.next_plus(result)))

    # x**e grows with x; for x < 1, ln x < 0, so a larger e gives less.
    return (max(Decimal(0), raised(low, e[1], True)), min(Decimal(1), raised(high, e[0], False)))
