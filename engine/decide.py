"""Every decision of the assignment's algorithm, exactly from the scene's
decimal text: what the floats settle, and exact arithmetic where they
cannot.

The image the assignment defines is a function of the scene file's text.
At each pixel the algorithm makes a handful of yes/no decisions and one
truncation per channel:

- the ray meets a sphere (the discriminant is >= 0), and which root it
  takes (the least t >= 0);
- the nearest sphere (strictly nearer; the first in the file on a tie);
- the light on this side (L . N > 0);
- the shadow (another sphere met strictly closer than the light);
- the highlight (R . V_dir > 0);
- each channel's integer: value x 255, truncated, capped to 0..255.

The fast renderer makes each in floats and tests it against an error
bound, which this module gives (plan_bounds and sphere_bounds below, and
the margins); where a value lies within its bound of the decision, the
pixel is made exactly instead: pixel() here, from the exact values of the
scene's text, every yes/no decided exactly and each channel from intervals
at a precision raised until its truncation is settled (exactly.py, which
holds that arithmetic and is loaded only by the first pixel that needs it,
since a module costs its compile time at every start where Python keeps no
bytecode cache).

Key: u is UNIT, the largest relative rounding of a double; a bound is an
error in absolute terms unless its name says otherwise; r a radius, c =
f.f - r**2 with f = eye - centre, a band a discriminant's error.
"""


import math

from .scene import decimal_parts


# ---------------------------------------------------------------- the bounds
#
# The fast renderer's floats come from doubles that are each the nearest
# double to the text's number (or the number itself), so each input is off
# by at most UNIT of its size, and each float operation adds at most UNIT of
# its result. From there each quantity's error is bounded by the sizes of
# what it is made of, once for the whole view (the eye, the view, the
# light) and once a sphere: plan_bounds and sphere_bounds below. Every
# bound is taken wider than its derivation gives (a factor of about 1.1 on
# each norm, a few units more on each rounding), and a sphere whose bounds
# are too wide for a decision to be settled often (STIFF) has every pixel
# it may cover made here, exactly. The decisions then test, in floats:
#
# - the discriminant against the sphere's band (-graze, graze): within it
#   the pixel is made exactly (a ray that grazes the sphere, or misses it
#   by less than its rounding);
# - L . N, R . V_dir against MARGIN, and two distances against each other
#   within the sum of their errors;
# - each channel against the integers: a value within half of 1 / SLOTS
#   of an integer is looked at again (channel_bound).

UNIT = 2.0 ** -53

# The margin of L . N and of R . V_dir: a sphere whose bounds exceed it is
# stiff.
MARGIN = 1e-5

# The fast path looks again at a channel whose value (times 255) lies
# within half of 1 / SLOTS of an integer, its slot; a sphere whose channels
# may be off by more than STIFF_CHANNEL (of one integer) is stiff, since
# its values could leave their slot unseen.
SLOTS = 1024
STIFF_CHANNEL = 0.25 / SLOTS

# A ray whose discriminant is below GRAZE times the radius squared grazes
# its sphere (its pixel is made exactly): above it, the error its hit takes
# from the discriminant's is band / (2 sqrt(GRAZE) radius) at most. A
# sphere stiff at GRAZE tries the wider ones of GRAZES in turn (a small
# sphere, whose normal takes the hit's error over its radius): more of its
# rays graze it, each made exactly, and the rest are settled.
GRAZE = 1e-6
GRAZES = (GRAZE, 1e-5, 1e-4, 1e-3)


class PlanBounds:
    """The errors common to a view: eye, view and light sizes, and those
    of each primary ray's direction (see sphere_bounds). texts: the decimal
    words of the view and the eye as read (commandline.Settings.texts),
    for a scene as read; None for one rebuilt from its text."""

    def __init__(self, view, plane_z, eye, light, texts=None):
        self.eye = max(map(abs, eye))
        self.view = max(map(abs, tuple(view[:4]) + (plane_z,)))
        self.light = max(map(abs, light[:3]))
        finite = all(map(math.isfinite, (self.eye, self.view, self.light)))
        # Each component of a primary ray's direction is off by at most
        # direction_error (see direction_error).
        self.direction_error = (direction_error(view, plane_z, eye, texts) if finite
                                else math.inf)
        self.eye_point, self.light_point = tuple(eye), tuple(light[:3])
        self.depth = abs(plane_z - eye[2])  # |d| >= |dz|, the same for every ray
        # (exact directions are exact at any depth, even 0: an eye in the
        # plane of the view)
        self.stiff = not finite or (self.direction_error > 0.0
                                    and not self.depth > 1e6 * self.direction_error)
        self.direction = (0.0 if not self.direction_error
                          else 1.8 * self.direction_error / self.depth if not self.stiff
                          else math.inf)
        self.own_p_e = self.own_direction = 0.0  # the largest, over ordinary spheres
        self.extent = 0.0  # the size of the scene's shells, for shadow rays


def direction_error(view, plane_z, eye, texts=None):
    """Return a bound on the error of each component of every primary
    ray's direction, (min_x + i dx, max_y - j dy, plane_z) - eye as the
    renderer computes it, against its value from the text: the numbers'
    own errors (0 for a number its double holds exactly, as texts tell:
    see PlanBounds), and each rounding that is not exact (none, for a view
    of dyadic steps such as -10 10 at 512 pixels)."""
    min_x, max_x, min_y, max_y, width, height = view
    read = texts is not None
    texts = texts or {}
    view_words = texts.get('view') or [None] * 6
    eye_words = texts.get('eye') or [None] * 3
    errors = [_number_error(value, word, read) for value, word in zip(view[:4], view_words)]
    eye_errors = [_number_error(value, word, read) for value, word in zip(eye, eye_words)]
    across = _axis_error(min_x, max_x, width, eye[0], errors[0], errors[1], eye_errors[0])
    down = _axis_error(max_y, min_y, height, eye[1], errors[3], errors[2], eye_errors[1])
    depth = eye_errors[2] + _rounding((plane_z, eye[2]))
    return max(across, down, depth)


def _number_error(value, word, read):
    """Return the error of a double against its text: 0 where the text
    (word, or the double's shortest text where read and no word is given:
    a default) is exactly the double, else UNIT times its size."""
    if read and _exactly(value, word):
        return 0.0
    return UNIT * abs(value)


def _exactly(value, word):
    """Return True when the decimal word (None: repr(value)) is exactly the
    double value."""
    digits, power = decimal_parts(value, word)
    top, bottom = abs(value).as_integer_ratio()
    if (value < 0) != (digits < 0) and digits:
        return False
    if power >= 0:
        return abs(digits) * 10 ** power * bottom == top
    return abs(digits) * bottom == top * 10 ** -power


def _axis_error(origin, end, count, eye, origin_error, end_error, eye_error):
    """Return a bound on the error of fl(fl(origin + fl(i step)) - eye),
    step = fl(fl(end - origin) / count), against its exact value, for
    0 <= i < count; each number off by its error (the sign of step and of
    i step does not change the bound)."""
    width = end - origin
    step = width / count
    if not math.isfinite(width):
        return math.inf
    # the step: the numbers' errors over count, and its two roundings
    step_error = (origin_error + end_error) / count
    if not (_exact_difference(end, origin, width) and _exact_product(step, count, width)):
        step_error += 2 * UNIT * abs(step)
    products = 0.0 if _bits(step) + (count - 1).bit_length() <= 53 else UNIT * count * abs(step)
    sums = _rounding((origin, step, eye), abs(origin) + count * abs(step) + abs(eye))
    return origin_error + eye_error + count * step_error + products + 2 * sums


def _exact_difference(a, b, difference):
    """Return True when the double difference is a - b exactly."""
    top_a, bottom_a = a.as_integer_ratio()
    top_b, bottom_b = b.as_integer_ratio()
    top, bottom = difference.as_integer_ratio()
    return (top_a * bottom_b - top_b * bottom_a) * bottom == top * bottom_a * bottom_b


def _exact_product(step, count, width):
    """Return True when the double step times count is width exactly."""
    top, bottom = step.as_integer_ratio()
    width_top, width_bottom = width.as_integer_ratio()
    return top * count * width_bottom == width_top * bottom


def _rounding(values, largest=None):
    """Return 0 when every sum and difference of multiples of values up to
    largest in size is exact (they share a grid of 2**-k fine enough),
    else UNIT * largest (the rounding of one such sum)."""
    largest = max(map(abs, values)) * 2 if largest is None else largest
    finest = min((_lowest_bit(v) for v in values if v), default=0)
    if largest == 0 or math.frexp(largest)[1] - finest <= 52:  # largest < 2**52 2**finest
        return 0.0
    return UNIT * largest


def _bits(x):
    """Return the significant bits of the double x."""
    top = abs(x.as_integer_ratio()[0])
    return (top // (top & -top)).bit_length() if top else 0


def _lowest_bit(x):
    """Return k for the lowest set bit 2**k of the double x."""
    top, bottom = x.as_integer_ratio()
    return (top & -top).bit_length() - 1 - (bottom.bit_length() - 1)


UNSATURATED = (False, False, False)
NO_FACTORS = (0.0, 0.0, 0.0)


class SphereBounds:
    """One sphere's errors, as the sphere of a pixel (see sphere_bounds):
    stiff when the pixels it may cover are made exactly; graze, the
    discriminant's band; p_e and direction, the largest errors of its p_e
    and its L_dir; channel, of a pixel's channel (in units of one integer).
    The rest is what pixel_channel_error needs: the sphere's sizes, the
    hit's error away from grazing (hit), the discriminant's (band), the
    largest colour factors of its channels (ambient, diffuse, specular)
    and the highlight's exponent (0: none)."""

    __slots__ = ('stiff', 'graze', 'p_e', 'direction', 'channel', 'sizes', 'hit', 'band',
                 'factors', 'exponent', 'distance', 'saturated')

    def __init__(self, stiff, graze=math.inf, p_e=math.inf, direction=math.inf,
                 channel=math.inf, sizes=None, hit=0.0, band=math.inf, factors=NO_FACTORS,
                 exponent=0.0):
        self.stiff, self.graze, self.p_e = stiff, graze, p_e
        self.direction, self.channel, self.sizes = direction, channel, sizes
        self.hit, self.band, self.factors, self.exponent = hit, band, factors, exponent
        self.distance = math.inf  # the largest error of a hit's distance from the eye
        self.saturated = UNSATURATED  # the channels that are 255 (saturates)


STIFF = SphereBounds(True)


def sphere_bounds(plan, radius, size, c, colouring, ambient, light_color, light_gap,
                  view_gap, geometries=None):
    """Return the SphereBounds of a sphere of this radius, of centre
    coordinates up to size in magnitude, for the PlanBounds plan (c:
    f.f - radius**2 as the plan computed it, or a number nearer 0 of its
    sign; colouring: the sphere's colour and finish, the last seven of a
    scene line's numbers; ambient and light_color the scene's; light_gap
    and view_gap at most the distances from the light and the eye to its
    shell, the sphere grown by 0.01). Stiff where any bound would leave its
    margin, or the numbers leave those the floats hold safely.

    The bounds of the hit and its geometry (at each grazing band) depend
    on none of the colouring: geometries, a dict, keeps them for the
    spheres of one radius, size, c and gaps, whatever their colours, and
    under None the narrowest band that settled one of them, where the next
    one starts (any band gives sound bounds: a narrower one only makes
    fewer pixels exactly)."""
    r = abs(radius)
    if plan.stiff or not (1e-100 < r < 1e100 and size < 1e100 and math.isfinite(c)):
        return STIFF
    start = 0 if geometries is None else geometries.get(None, 0)
    for at in range(start, len(GRAZES)):
        graze = GRAZES[at]
        geometry = None if geometries is None else geometries.get(graze)
        if geometry is None:
            geometry = _geometry(plan, r, size, c, light_gap, view_gap, graze)
            if geometries is not None:
                geometries[graze] = geometry
        if geometry:
            made = _shaded(geometry, colouring, ambient, light_color)
            if not made.stiff:
                if geometries is not None:
                    geometries[None] = at
                return made
    return STIFF


def group_errors(plan, radius, size, c, light_gap, view_gap, geometries):
    """Return (p_e, direction): the largest errors of p_e and L_dir that
    sphere_bounds gives any sphere of this radius with these worst size,
    c and gaps and the same geometries (a dict, which keeps the group's
    geometry: see sphere_bounds), those of its narrowest grazing band
    whose geometry holds ((0.0, 0.0) where none does: every such sphere
    is stiff)."""
    r = abs(radius)
    if plan.stiff or not (1e-100 < r < 1e100 and size < 1e100 and math.isfinite(c)):
        return 0.0, 0.0
    for graze in GRAZES:
        geometry = geometries.get(graze)
        if geometry is None:
            geometry = geometries[graze] = _geometry(plan, r, size, c, light_gap, view_gap,
                                                     graze)
        if geometry:
            return geometry[5], geometry[6]
    return 0.0, 0.0


def _geometry(plan, r, size, c, light_gap, view_gap, graze):
    """Return the errors of a hit of rays whose discriminant is above
    graze times the radius squared, and of its p_e, L_dir, L . N and
    R . V_dir, as (graze, sizes, hit, band, distance, p_e, direction,
    l_dot_n, intensity): sphere_bounds' without the colouring; () where
    they leave a margin (the sphere is stiff)."""
    eye, u = plan.eye, UNIT
    reach = 1.8 * (eye + size)            # |f| = |eye - centre| at most
    f_error = 2 * u * (eye + size)        # of each component of f
    c_error = 3.6 * reach * f_error + 4 * u * (reach * reach + r * r)
    if not abs(c) > 2 * c_error:
        return ()                          # the eye near the surface
    # q = f - (b/a) d, the ray's closest approach to the centre
    q_error = 1.8 * f_error + 2 * reach * plan.direction + 12 * u * reach
    band = 2.2 * r * q_error + q_error * q_error + 10 * u * r * r
    # t's relative error away from grazing, then the hit's
    t_error = (c_error / abs(c) + (1.8 * f_error + reach * plan.direction + 3 * u * reach)
               / math.sqrt(abs(c)) + 4 * u)
    hit = u * eye + (reach + r) * (t_error + plan.direction + 3 * u) + u * (eye + reach + r)
    # A ray whose discriminant is D moves its hit by band / (2 sqrt D) at
    # most for the discriminant's error: above graze, by budget at most.
    graze = max(2 * band, graze * r * r)
    budget = band / (2 * math.sqrt(graze))
    sizes = (r, size, reach)
    errors = _shading_errors(plan, sizes, hit + budget, light_gap, view_gap)
    if errors is None or not errors[2] < MARGIN:
        return ()
    return (graze, sizes, hit, band, hit + budget + 4 * u * (reach + r)) + errors


def _shaded(geometry, colouring, ambient, light_color):
    """Return the SphereBounds of a sphere of this _geometry and colouring
    (STIFF where its channels may leave their slot)."""
    graze, sizes, hit, band, distance, p_e, direction, l_dot_n_error, intensity_error = geometry
    colour, finish = colouring[:3], colouring[3:]
    ka, kd, ks, roughness = map(abs, finish)
    exponent = 1 / roughness if finish[3] > 0 and finish[2] != 0 else 0.0
    if exponent and not intensity_error < MARGIN:
        return STIFF
    # (No channel's ambient term reaches 1: none saturates, the usual case.)
    saturated = UNSATURATED if max(
        s * finish[0] * a for s, a in zip(colour, ambient)) < 1.0 else tuple(
            saturates(s, finish[:3], a, l) for s, a, l in zip(colour, ambient, light_color))
    # the largest ambient, diffuse and specular factor of a channel that is
    # not 255 throughout (a bound for every channel: one tuple a sphere)
    factors = [(s * ka * a, l * s * kd, l * ks)
               for s, a, l, full in zip(map(abs, colour), map(abs, ambient),
                                        map(abs, light_color), saturated) if not full]
    factors = tuple(map(max, zip(*factors))) if factors else NO_FACTORS
    made = SphereBounds(False, graze, sizes=sizes, hit=hit, band=band,
                        factors=factors, exponent=exponent)
    if saturated is not UNSATURATED:
        made.saturated = saturated
    made.distance, made.p_e, made.direction = distance, p_e, direction
    made.channel = _channel_error(made, l_dot_n_error, intensity_error, 1.0)
    return made if made.channel < STIFF_CHANNEL else STIFF


# Colour products can reach nan (inf * 0) only with factors beyond this.
COLOUR_RANGE = 1e100


def within_colour_range(factors):
    """Return True when no product of the colour factors can overflow into
    nan (inf * 0): all of them within COLOUR_RANGE."""
    return max(map(abs, factors)) <= COLOUR_RANGE


def saturates(surface, finish, ambient, light):
    """Return True when a channel is 255 at every point of a sphere, lit
    or not: its terms can add nothing below 0 (surface, ambient light and
    light colour, and the finish's ambient, diffuse and specular, all at
    least 0), and its ambient term alone is at least 1 (its float at least
    1 by more than its rounding, or beyond the doubles: then so is the
    exact product). Its floats may then overflow to inf, harmlessly."""
    ka, kd, ks = finish
    if not min(surface, ambient, light, ka, kd, ks) >= 0.0:
        return False
    return surface * ka * ambient >= 1.0 + 1e-12


def _shading_errors(plan, sizes, hit_error, light_gap, view_gap):
    """Return the errors of p_e, L_dir, L . N and R . V_dir for a hit off
    by hit_error of a sphere of these sizes (radius, size, reach), the
    light light_gap from p_e and the eye view_gap (less their own errors);
    None where either gap may be 0."""
    u, eye = UNIT, plan.eye
    r, size, reach = sizes
    normal_error = 2.2 * (hit_error + 2 * u * (size + eye + reach + r)) / r + 4 * u
    p_e_error = hit_error + 0.02 * normal_error + 2 * u * (size + r + 0.01)
    light_gap -= p_e_error + 4 * u * (plan.light + size + r)
    view_gap -= p_e_error + 4 * u * (eye + size + r)
    if not (light_gap > 0.0 and view_gap > 0.0):
        return None
    w_error = p_e_error + 2 * u * (plan.light + size + r + 0.01)
    direction_error = 2.2 * w_error / light_gap + 4 * u
    l_dot_n_error = normal_error + direction_error + 4 * u
    v_error = 2.2 * (p_e_error + 2 * u * (eye + size + r)) / view_gap + 4 * u
    intensity_error = direction_error + 2 * (l_dot_n_error + normal_error) + v_error + 4 * u
    return p_e_error, direction_error, l_dot_n_error, intensity_error


def _channel_error(bounds, l_dot_n_error, intensity_error, highlight):
    """Return the largest error of a channel of a pixel of the sphere (in
    integers) whose highlight intensity ** exponent is highlight (1 at
    the most)."""
    u, exponent = UNIT, bounds.exponent
    power_error = 0.0
    if exponent >= 1:  # d(h) = e h / I d(I), I = h ** (1/e)
        power_error = exponent * highlight ** (1 - 1 / exponent) * intensity_error + 2 * u
    elif exponent:
        power_error = intensity_error ** exponent + 2 * u
    ambient, diffuse, specular = bounds.factors
    return 255 * (7 * u * ambient + diffuse * (l_dot_n_error + 8 * u)
                  + specular * (power_error + 6 * u) + 3 * u * (ambient + diffuse + specular))


def pixel_channel_error(plan, bounds, discriminant, light_distance, view_distance, highlight):
    """Return the largest error of a channel of one pixel of the sphere of
    bounds, from what the pixel's cast found: its ray's discriminant, the
    light's distance and the eye's from p_e, and its highlight (0 for
    none)."""
    hit_error = bounds.hit + bounds.band / (2 * math.sqrt(discriminant))
    errors = _shading_errors(plan, bounds.sizes, hit_error, light_distance, view_distance)
    if errors is None:
        return math.inf
    return _channel_error(bounds, errors[2], errors[3], highlight)


def blocker_bounds(plan, radius, size):
    """Return (away, band, graze, c_error, b_error, rounding) of a
    sphere of this radius, of centre coordinates up to size in
    magnitude, as the blocker of shadow rays from the p_e of ordinary
    spheres (plan.own_p_e, plan.own_direction: their largest errors;
    plan.extent: the size of the scene): a shadow ray with f = p_e -
    centre leaves it from outside, missing it, when f.f > away and b > 0;
    its discriminant is settled outside (-band, band), and errs by at most
    graze / sqrt(discriminant) in its root; c's sign is settled beyond
    c_error, b's beyond b_error, for the farthest f of the scene and the
    largest errors of p_e and L_dir. A shadow ray's f errs by at most its
    p_e's error plus rounding a component: blocker_bounds_at gives the
    bounds for a given f and the errors of the sphere its p_e lies on. A
    sphere beyond the numbers floats hold safely gets band nan (never
    settled)."""
    r = abs(radius)
    u = UNIT
    reach = plan.extent + 1.8 * size        # |f| at most
    rounding = 2 * u * (plan.extent + size)
    f_error = plan.own_p_e + rounding
    spread = 2 * r * (plan.own_direction + 4 * u) + f_error
    kappa = 2 * f_error + spread * spread / max(r, 1e-300)
    away = (r + kappa) * (r + kappa) * (1 + 8 * u)
    if not (1e-100 < r < 1e100 and size < 1e100 and math.isfinite(reach)):
        return (away if math.isfinite(away) else math.inf), math.nan, 0.0, 0.0, 0.0, 0.0
    band, c_error, b_error = _blocker_errors(reach, r * r, f_error, plan.own_direction)
    return away, band, 0.5 * band, c_error, b_error, rounding


def _blocker_errors(reach, radius_squared, f_error, direction):
    """Return blocker_bounds' band, c_error and b_error for |f| at most
    reach."""
    u = UNIT
    q_error = 1.8 * f_error + 2 * reach * direction + 12 * u * reach
    band = (2.2 * math.sqrt(radius_squared) * q_error + q_error * q_error
            + 10 * u * radius_squared)
    c_error = 3.6 * reach * f_error + 4 * u * (reach * reach + radius_squared)
    b_error = 1.8 * f_error + reach * direction + 3 * u * reach
    return band, c_error, b_error


def blocker_bounds_at(f_squared, radius_squared, rounding, hit):
    """Return (band, c_error, b_error) of a shadow ray whose f.f came out
    as f_squared, from the p_e of a sphere of SphereBounds hit:
    blocker_bounds' (rounding its f's rounding) with |f| bounded by this
    f's own length (its float, grown by its rounding and f's error) and
    the errors of this sphere's p_e and L_dir, not the scene's largest."""
    f_error, direction = hit.p_e + rounding, hit.direction
    reach = 1.01 * math.sqrt(f_squared) + 2 * f_error
    return _blocker_errors(reach, radius_squared * 1.01, f_error, direction)


def shell_gap(point, center, radius):
    """Return the distance from point to the shell of the sphere of this
    centre and radius grown by 0.01 (where p_e lies), in floats."""
    distance = math.hypot(point[0] - center[0], point[1] - center[1], point[2] - center[2])
    return abs(distance - (abs(radius) + 0.01))


def box_gap(point, low, high):
    """Return the distance from point to the box low..high (0 inside)."""
    return math.hypot(*(max(l - p, 0.0, p - h) for p, l, h in zip(point, low, high)))


# ---------------------------------------------------------------- exactly

def exact_scene(view, eye, light, ambient, spheres, texts=None):
    """Return the exactly.ExactScene of a scene's numbers and words (see
    there), made when first asked for."""
    from . import exactly
    return exactly.ExactScene(view, eye, light, ambient, spheres, texts)


def pixel(scene, column, row, primary, blockers):
    """Return the three integers of pixel (column, row) of the ExactScene
    scene, every decision exact (exactly.pixel), and whether each was
    settled at the precision this program affords (exactly.MOST_DIGITS)."""
    from . import exactly
    return exactly.pixel(scene, column, row, primary, blockers)


def exact_ambient(values, words):
    """Return the integers of an unlit point's channels from its factors'
    decimal text: for each channel (surface, finish ambient, ambient
    light), each given as the float read and its word (None: the float's
    shortest text), the product times 255 truncated and capped, in
    integer arithmetic."""
    made = []
    for factors, texts in zip(values, words):
        digits, power = 255, 0
        for value, word in zip(factors, texts):
            top, places = decimal_parts(value, word)
            digits, power = digits * top, power + places
        if digits <= 0:
            made.append(0)
        elif power >= 0:  # a whole number of 1 or more: 10**3 is past 255
            made.append(min(digits * 10 ** min(power, 3), 255))
        elif -power > digits.bit_length() * 0.302 + 1:  # 10**-power is past digits
            made.append(0)
        else:
            made.append(min(digits // 10 ** -power, 255))
    return tuple(made)
