"""An exact renderer of the assignment, to measure the project against.

    from exact_reference import exact_image
    image = exact_image(view, eye, spheres, ambient, light)

It is written from the assignment's text, apart from the project's code,
in decimal arithmetic on the numbers as they are written (strings), at a
precision chosen from their exponents, and it follows the assignment's
steps with exact arithmetic where the project follows them in doubles:

- the pixel (i, j) looks through (min_x + i dx, max_y - j dy, 0), dx and dy
  the view's width and height over the image's;
- the nearest root t >= 0 of |eye + t d - centre|**2 = radius**2, the
  sphere first in the file on a tie; a ray of no direction, or a sphere of
  radius 0, meets nothing;
- N = (hit - centre) / radius, p_e = hit + 0.01 N, L_dir the unit vector
  from p_e to the light, lit where N . L_dir > 0 and no other sphere is
  met on the way to the light closer than the light (strictly: a sphere
  whose surface holds the light meets the way there at the light's own
  distance, a tie, and blocks only where the way enters it first);
- ambient, diffuse and specular as the assignment gives them, the highlight
  only for a positive roughness (where the assignment is silent);
- each channel times 255, truncated, capped to 0..255.

precision(...) picks the digits: enough for the widest span of exponents
among the lengths (a scene 1e100 from the origin must keep its digits of
size 1), and more, for the roots and square roots; exact_image(...,
digits=more) renders with more, so that a caller can show the image no
longer changes.
"""

import decimal
from decimal import Decimal

# Beyond the span of the lengths' exponents, this many digits are kept.
SPARE_DIGITS = 40

# See _channel.
SNAP_DIGITS = 12


def precision(view, eye, spheres, light):
    """Return the digits that render the scene exactly: the span of the
    decimal exponents of its lengths (view, eye, light, centres and radii,
    and the 0.01 of p_e), twice over for the squares, the largest decimal
    exponent of a roughness (either way), plus SPARE_DIGITS."""
    lengths = [Decimal(v) for v in list(view[:4]) + list(eye) + list(light[:3])]
    for sphere in spheres:
        lengths += [Decimal(v) for v in sphere[:4]]
    lengths.append(Decimal('0.01'))
    exponents = [v.adjusted() for v in lengths if v]
    # The highlight's power: an exponent 1/roughness of 10**k multiplies
    # the relative error of R . V_dir by 10**k, and one of 10**-k brings
    # its power within 10**-k of 1; either needs k digits more.
    return 2 * (max(exponents) - min(exponents)) + _power_digits(spheres) + SPARE_DIGITS


def _power_digits(spheres, amplified=False):
    """Return the largest decimal exponent of a roughness, either way (the
    digits the highlight's power needs); amplified: only of those below 1
    (the digits the power's exponent 1/roughness multiplies its error by)."""
    exponents = [Decimal(sphere[10]).adjusted() for sphere in spheres if Decimal(sphere[10])]
    if amplified:
        return max((-e for e in exponents if e < 0), default=0)
    return max(map(abs, exponents), default=0)


def exact_image(view, eye, spheres, ambient, light, digits=None):
    """Return the P3 text of the scene, exactly: view is (min_x, max_x,
    min_y, max_y, width, height), eye and ambient three numbers, light six
    (x y z r g b), spheres lists of eleven (x y z radius r g b ambient
    diffuse specular roughness); numbers as strings (or ints). digits:
    the precision (by default precision(...))."""
    with decimal.localcontext() as context:
        context.prec = digits or precision(view, eye, spheres, light)
        context.Emax, context.Emin = 10 ** 8, -10 ** 8
        context.traps[decimal.InvalidOperation] = True
        scene = _Scene(view, eye, spheres, ambient, light)
        # the digits a value may lose: those the power's exponent amplifies
        # its error by, and SNAP_DIGITS more
        snap = SNAP_DIGITS + _power_digits(spheres, amplified=True)
        text = ['P3\n%d %d\n255\n' % (scene.width, scene.height)]
        for j in range(scene.height):
            y = scene.max_y - j * scene.dy
            for i in range(scene.width):
                x = scene.min_x + i * scene.dx
                for value in scene.color(x, y):
                    text.append('%d\n' % _channel(value, snap))
        return ''.join(text)


def _channel(value, snap):
    """Return a colour value as the image's integer: value * 255 truncated,
    capped to 0..255. A value that lies on an integer k/255 exactly (0.7 +
    0.1 x cos 0, say) comes out of decimal square roots and powers within
    a few units of the last digit of it, either side, more for a power of
    a large exponent: within snap fewer digits of k it is taken as k."""
    scaled = value * 255
    nearest = scaled.to_integral_value()
    if abs(scaled - nearest) <= abs(nearest).scaleb(snap - decimal.getcontext().prec):
        scaled = nearest
    if scaled >= 255:
        return 255
    if scaled <= 0:
        return 0
    return int(scaled)


class _Scene:
    """The scene in decimals, and the colour of each pixel."""

    def __init__(self, view, eye, spheres, ambient, light):
        self.min_x, self.max_x, self.min_y, self.max_y = map(Decimal, view[:4])
        self.width, self.height = int(view[4]), int(view[5])
        self.dx = (self.max_x - self.min_x) / self.width
        self.dy = (self.max_y - self.min_y) / self.height
        self.eye = tuple(map(Decimal, eye))
        self.ambient = tuple(map(Decimal, ambient))
        self.light = tuple(map(Decimal, light[:3]))
        self.light_color = tuple(map(Decimal, light[3:]))
        self.spheres = [tuple(map(Decimal, sphere)) for sphere in spheres]
        # Where the light lies on a sphere's surface, exactly.
        self.holds_light = [_dot(_minus(self.light, s[:3]), _minus(self.light, s[:3]))
                            == s[3] * s[3] for s in self.spheres]

    def color(self, x, y):
        """Return the (r, g, b) seen through the point (x, y, 0)."""
        eye = self.eye
        direction = (x - eye[0], y - eye[1], 0 - eye[2])
        nearest = None
        for index, sphere in enumerate(self.spheres):
            t = _nearest_t(eye, direction, sphere)
            if t is not None and (nearest is None or t < nearest[0]):
                nearest = (t, index)
        if nearest is None:
            return (Decimal(1), Decimal(1), Decimal(1))
        t, index = nearest
        sphere = self.spheres[index]
        center, radius = sphere[:3], abs(sphere[3])
        color, (ambient, diffuse, specular, roughness) = sphere[4:7], sphere[7:]
        hit = tuple(e + t * d for e, d in zip(eye, direction))
        normal = tuple(h / radius for h in _minus(hit, center))
        p_e = tuple(h + Decimal('0.01') * n for h, n in zip(hit, normal))
        result = [c * ambient * a for c, a in zip(color, self.ambient)]
        to_light = _minus(self.light, p_e)
        distance = _dot(to_light, to_light).sqrt()
        l_dir = tuple(v / distance for v in to_light)
        l_dot_n = _dot(normal, l_dir)
        if l_dot_n > 0 and not self.shadowed(p_e, l_dir, distance, index):
            for k in range(3):
                result[k] += l_dot_n * self.light_color[k] * color[k] * diffuse
            if roughness > 0:
                reflection = tuple(u - 2 * l_dot_n * n for u, n in zip(l_dir, normal))
                view = _minus(p_e, eye)
                length = _dot(view, view).sqrt()
                intensity = _dot(reflection, view) / length
                if intensity > 0:
                    highlight = intensity ** (1 / roughness)
                    for k in range(3):
                        result[k] += self.light_color[k] * specular * highlight
        return result

    def shadowed(self, p_e, l_dir, distance, own):
        """Return True when a sphere other than the one of index own is met
        on the way from p_e to the light, closer than the light."""
        for index, sphere in enumerate(self.spheres):
            if index == own:
                continue
            if self.holds_light[index]:
                w = _minus(p_e, self.light)
                along = 2 * _dot(w, _minus(sphere[:3], self.light))
                if 0 < along <= _dot(w, w):
                    return True
                continue
            t = _nearest_t(p_e, l_dir, sphere)
            if t is not None and t < distance:  # l_dir is a unit vector
                return True
        return False


def _nearest_t(origin, direction, sphere):
    """Return the least t >= 0 where origin + t direction meets the sphere,
    or None."""
    center, radius = sphere[:3], sphere[3]
    a = _dot(direction, direction)
    if a == 0 or radius == 0:
        return None
    f = _minus(origin, center)
    b = _dot(f, direction)  # half the textbook B
    c = _dot(f, f) - radius * radius
    discriminant = b * b - a * c
    if discriminant < 0:
        return None
    root = discriminant.sqrt()
    for t in ((-b - root) / a, (-b + root) / a):
        if t >= 0:
            return t
    return None


def _minus(p, q):
    """Return p - q for 3-tuples."""
    return (p[0] - q[0], p[1] - q[1], p[2] - q[2])


def _dot(p, q):
    """Return the dot product of 3-tuples."""
    return p[0] * q[0] + p[1] * q[1] + p[2] * q[2]
