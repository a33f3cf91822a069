"""The scene: reading a scene file, keeping its spheres compact, and making
the assignment's data objects from them.

A scene file holds one sphere a line, eleven numbers:
x y z radius r g b ambient diffuse specular roughness. A line that is not
exactly eleven finite numbers is reported (lines count from 1) and
skipped. Lines end in LF, CRLF or a lone CR; a UTF-8 byte-order mark at
the start is dropped; bytes that are not ASCII leave their line malformed.

- load_scene(filename, warn) reads a file into a SphereArray: the eleven
  numbers of every sphere in one flat array of doubles, and the decimal
  words of the lines whose doubles may say less than their text (see
  keeps_text), for decide.py. It reads in bulk: a run of plain lines (see
  plain_numbers; a generated scene is nothing else) by a few passes in C
  over the whole run, any other line as read_spheres reads it, with the
  same numbers, texts and messages;
- Scene is what both renderers take: the view, the eye, the spheres, the
  ambient colour and the light, as plain numbers;
- teaching(scene) makes the data objects cast_ray takes, sphere_of and
  numbers_of turn one sphere's numbers into a data.Sphere and back.

Memory: a scene takes 88 bytes a sphere here; check_room refuses, in one
line, a scene whose plan would not fit (plan_bytes, measured).

Key: numbers are a sphere's eleven floats in a scene line's order; words
their decimal text.
"""

import io
import marshal
import math
import os
import sys
from array import array
from collections import namedtuple
from itertools import repeat

import commandline
from data import Color, Finish, Light, Point, Sphere

from . import processes

# The scene both renderers take: view (min_x, max_x, min_y, max_y, width,
# height) on the plane z = plane_z (0 unless exact.py moved the scene to
# its eye), the eye (x, y, z), spheres (a SphereArray or a list of
# data.Sphere), the ambient colour (r, g, b) and the light (x, y, z, r,
# g, b); exact, the scene's text where the doubles were rebuilt from it
# (exactly.ExactScene; None: the doubles are those read); texts, the
# decimal words of the view, eye, light and ambient colour as read
# (commandline.Settings.texts) when the doubles are those read from them
# (None: rebuilt, or not read from text).
Scene = namedtuple('Scene', 'view plane_z eye spheres ambient light exact texts',
                   defaults=(None, None))

# The eleven numbers of a sphere line, in order.
FIELDS = 11

# A scene line longer than this cannot be a sphere a person wrote; it is
# reported as malformed without being held in memory whole.
MAX_LINE = 1 << 16

# A sphere line is moderate when its numbers are all under TEXT_ABOVE in
# size, it has no exponent and no word of more than 15 digits, and at most
# MODERATE_LENGTH characters: then no number is a nonzero under 2**-200
# (which takes a word of 62 characters, such as '.', 60 zeros and a 6,
# beside ten words of one character and ten spaces), so the line keeps no
# text, no colour factor of it is beyond exact.COLOUR_SPAN, and its
# coordinates are far only against a radius under TEXT_ABOVE / exact.FAR.
# sphere_numbers tells, as it reads.
TEXT_ABOVE = 2.0 ** 20
MODERATE_LENGTH = 80


# ---------------------------------------------------------------- reading

def load_scene(filename, warn, jobs=1):
    """Return the spheres in the file filename as a SphereArray, calling
    warn with a message for each line that is not a sphere; raise OSError
    (or ValueError, for a name with a NUL) when it cannot be read, and
    processes.NoRoom when its plan would not fit in memory. A large file
    is read by jobs processes (_shared_runs): the same spheres, messages
    and all."""
    with open(filename, 'rb') as scene, processes.collector_paused():
        # (four ranges a process: each sends back less at once)
        ranges = _ranges(scene, 4 * jobs) if jobs > 1 else None
        if ranges:
            return read_runs(_shared_runs(filename, ranges, jobs), warn)
        return read_runs(scene_runs(scene), warn)


# A scene file of this many bytes or more is read by as many processes as
# the program renders with, each a range of its lines.
_SHARED_READ_LEAST = 1 << 22


def _ranges(stream, parts):
    """Return parts byte ranges (start, end) of a binary stream (a file
    from its start), each from the start of a line (just after a line
    feed) to the next one's; None where the file is too small to share
    out, or a part holds no line feed."""
    size = os.fstat(stream.fileno()).st_size
    if size < _SHARED_READ_LEAST:
        return None
    starts = [0]
    for part in range(1, parts):
        stream.seek(part * size // parts)
        ahead = stream.read(MAX_LINE + 2)
        feed = ahead.find(b'\n')
        if feed == -1:
            stream.seek(0)
            return None
        starts.append(part * size // parts + feed + 1)
    stream.seek(0)  # (read from its start, either way)
    ends = starts[1:] + [size]
    if any(end <= start for start, end in zip(starts, ends)):
        return None
    return list(zip(starts, ends))


class _Plain:
    """A run of count plain lines, read already: their numbers
    (plain_numbers)."""

    __slots__ = ('count', 'numbers')

    def __init__(self, count, numbers):
        self.count, self.numbers = count, numbers

    def __len__(self):
        return self.count


def _shared_runs(filename, ranges, jobs):
    """Yield the runs of lines of a file, as scene_runs would, each range
    of its bytes read by a process of its own (processes.in_order), which
    sends back each plain run's numbers as the bytes of their doubles
    (_Plain) and any other run's lines; a line feed starts every range but
    the first, so that each line lies in one range, and only the first
    drops a byte-order mark."""
    def read_range(bounds):
        start, end = bounds
        with open(filename, 'rb') as stream:
            stream.seek(start)
            data = stream.read(end - start)
        found = []
        for run in scene_runs(io.BytesIO(data), mark=start == 0):
            numbers = plain_numbers(run)
            found.append(run if numbers is None else (len(run), numbers.tobytes()))
        return marshal.dumps(found)
    for data in processes.in_order(ranges, read_range, jobs):
        for run in marshal.loads(data):
            if isinstance(run, tuple):
                numbers = array('d')
                numbers.frombytes(run[1])
                run = _Plain(run[0], numbers)
            yield run


def read_spheres(lines, warn):
    """Return the spheres of the scene lines (text), in order, as a
    SphereArray, calling warn with a message for each line that is not a
    sphere (lines count from 1)."""
    spheres, said = SphereArray(), False  # said: a word beyond reach
    for number, line in enumerate(lines, 1):
        said = _read_line(spheres, line, number, warn, said)
    check_room(len(spheres))
    return spheres


def read_runs(runs, warn):
    """Return the spheres of runs of scene lines (lists of lines as bytes,
    None for a line too long to keep; see scene_runs) as read_spheres
    reads the same lines, warnings and all."""
    spheres, read, said = SphereArray(), 0, False  # read: the lines so far
    for run in runs:
        read, said = _read_run(spheres, run, read, warn, said)
    check_room(len(spheres))
    return spheres


# A run of lines that is not plain is read in halves down to this many
# lines, and these line by line.
_LINE_BY_LINE = 64


def _read_run(spheres, run, read, warn, said):
    """Add the spheres of a run of lines, which follow line number read,
    to spheres, warning about each malformed line and about the first word
    beyond reach unless said; return the number of the run's last line and
    whether a word beyond reach has been said. A plain run (plain_numbers) is read whole, by a
    few passes in C; any other is read in halves, so that only the lines
    near one that is not plain are read one at a time."""
    numbers = run.numbers if isinstance(run, _Plain) else plain_numbers(run)
    if numbers is not None:
        before = len(spheres)
        spheres.extend_moderate(numbers)
        # check_room as _read_line asks it, at each multiple passed
        for count in range(before - before % _ROOM_EVERY + _ROOM_EVERY,
                           len(spheres) + 1, _ROOM_EVERY):
            check_room(count, more=True)
        return read + len(run), said
    if len(run) > _LINE_BY_LINE:
        half = len(run) // 2
        read, said = _read_run(spheres, run[:half], read, warn, said)
        return _read_run(spheres, run[half:], read, warn, said)
    for line in run:
        read += 1
        said = _read_line(spheres, None if line is None else line.decode('latin-1'),
                          read, warn, said)
    return read, said


def _read_line(spheres, line, number, warn, said):
    """Add the sphere of the scene line (text, or None for one too long)
    numbered number to spheres, or warn that it is malformed; warn of its
    first word beyond reach unless said. Return whether a word beyond
    reach has been said."""
    numbers = None if line is None else sphere_numbers(line)
    if numbers is None:
        warn('malformed sphere on line %d ... skipping' % number)
        return said
    if type(numbers) is list:  # a moderate line
        spheres.extend(numbers, None, True)
    else:
        spheres.extend(numbers, numbers.words)
        if numbers.beyond is not None and not said:
            warn('line %d: %s' % (number, beyond_reach(numbers.beyond, float(numbers.beyond))))
            said = True
    if len(spheres) % _ROOM_EVERY == 0:
        check_room(len(spheres), more=True)  # not read on for ever
    return said


# While a scene is read, whether its plan will fit is asked every this
# many spheres.
_ROOM_EVERY = 1 << 16

# The bytes of a plain run of lines: digits, signs, points, spaces and
# line ends (no exponent, no tab, no carriage return).
_PLAIN_BYTES = b'0123456789+-. \n'

# Every number of a plain run is under this in size, so that the
# hypotenuse of a line's eleven (at most sqrt(11) times this) is under
# TEXT_ABOVE: each line is moderate, as sphere_numbers would find it.
_PLAIN_MOST = TEXT_ABOVE / 8

# The byte of a double that holds its sign and the top seven bits of its
# exponent, and the values of that byte for the doubles under _PLAIN_MOST
# in size (2**17: biased exponent 1039 or less, that byte's low seven
# bits 64 or less); infinities and nan have 127 there.
_TOP_BYTE = 7 if sys.byteorder == 'little' else 0
_UNDER_PLAIN_MOST = bytes(range(65)) + bytes(range(128, 128 + 65))


def plain_numbers(run):
    """Return the numbers of a run of scene lines (bytes) as one array of
    FIELDS doubles a line, when every line is plain: eleven numbers
    without exponents, each under _PLAIN_MOST in size and of at most 15
    characters, one space apart, nothing before or after them, at most
    MODERATE_LENGTH characters a line; such
    a line is a moderate sphere line (sphere_numbers). Return None when a
    line is not plain (it is then read as read_spheres reads it).

    Each check is one pass in C over the run: the bytes (translate), the
    spaces (count, a line at a time), the words (split, then float on
    each), the sizes (one byte of each double)."""
    if not run or None in run:
        return None
    block = b'\n'.join(run)
    if block.translate(None, _PLAIN_BYTES) or max(map(len, run)) > MODERATE_LENGTH:
        return None
    # Ten spaces on every line and eleven words a line in all: then no
    # line has a space before, after or beside another.
    if list(map(bytes.count, run, repeat(b' '))).count(FIELDS - 1) != len(run):
        return None
    words = block.split()
    if len(words) != FIELDS * len(run) or max(map(len, words)) >= 16:
        return None  # not eleven words a line, or a word of 16 characters
    try:
        numbers = array('d', map(float, words))
    except ValueError:  # such as "1.2.3", "+-1" or "."
        return None
    sizes = memoryview(numbers).cast('B')[_TOP_BYTE::numbers.itemsize]
    if bytes(sizes).translate(None, _UNDER_PLAIN_MOST):
        return None  # a number of _PLAIN_MOST or more in size
    return numbers


def sphere_numbers(line):
    """Return the eleven numbers of a scene line as a list of floats, or
    None when the line is not exactly eleven finite numbers. The list is a
    plain list for a moderate line (see MODERATE_LENGTH), else one with
    .words (see keeps_text)."""
    words = line.split()
    if (len(words) != FIELDS
            or commandline.NUMBERS_LINE.fullmatch(line) is None):
        return None
    try:
        numbers = [float(word) for word in words]
    except ValueError:  # such as "1e", "+-1" or "."
        return None
    # No exponent and no word of 16 characters: every word is the shortest
    # text of its double (see keeps_text).
    short = not ('e' in line or 'E' in line) and max(map(len, words)) < 16
    # A moderate line: short, every number finite and under TEXT_ABOVE in
    # size (the hypotenuse is at least the largest size, inf for an inf),
    # not long.
    if short and math.hypot(*numbers) < TEXT_ABOVE and len(line) <= MODERATE_LENGTH:
        return numbers
    # Finite (1e400 overflows to inf; the characters allow no nan), and,
    # for decide.py, more than its doubles say or not.
    if not (max(numbers) < math.inf and min(numbers) > -math.inf):
        return None
    if short or not keeps_text(words, numbers):
        return _NotModerate(numbers, None)
    kept = [word if within_reach(word) else None for word in words]
    beyond = next((word for word, text in zip(words, kept) if text is None), None)
    return _NotModerate(numbers, kept, beyond)


def sphere_from_line(line):
    """Return the data.Sphere a scene line describes, or None when the line
    is not exactly eleven finite numbers."""
    numbers = sphere_numbers(line)
    return None if numbers is None else sphere_of(numbers)


def keeps_text(words, numbers):
    """Return True when the decimal words of a sphere line (read as the
    floats numbers) say more than their doubles, and must be kept: a word
    of more than 15 significant digits, or of a number too small for a
    normal double (a subnormal, or one that underflows to 0). Every other
    word is, as a number, the shortest text of its double (repr), which a
    double of 15 digits or fewer always reads back as: exactly.ExactScene
    takes that text."""
    for word, number in zip(words, numbers):
        digits = significant_digits(word)
        if digits > 15 or (digits and abs(number) < sys.float_info.min):
            return True
    return False


def significant_digits(word):
    """Return how many significant digits a number's word has (0 for a
    zero): those of its mantissa, from the first nonzero to the last."""
    mantissa = word.lstrip('+-').lower().split('e')[0].replace('.', '')
    return len(mantissa.strip('0'))



class _NotModerate(list):
    """The numbers of a scene line that is not moderate (see
    MODERATE_LENGTH), and .words: its decimal words where they say more
    than its doubles (keeps_text), else None (a word None where it is
    beyond reach: .beyond, the first such)."""

    def __init__(self, numbers, words, beyond=None):
        super().__init__(numbers)
        self.words, self.beyond = words, beyond


# ---------------------------------------------------------------- the text
#
# The exact decisions take a number's decimal word for its value while the
# word's exponent lies within EXPONENTS either way (1e-9999 to 1e9999,
# thirty times the range of doubles): beyond it, a word such as
# 1e-999999999 (whose double is 0.0) would ask for more digits than any
# decision can afford, and is taken as its double instead, with a word on
# standard error.

EXPONENTS = 9999


def within_reach(word):
    """Return True when the decimal word is zero or its exponent (that of
    its first significant digit) is within EXPONENTS either way."""
    mantissa, _, exponent = word.lower().lstrip('+-').partition('e')
    whole, _, fraction = mantissa.partition('.')
    digits = whole + fraction
    first = len(digits) - len(digits.lstrip('0'))
    if first == len(digits):
        return True  # zero, at any exponent
    if len(exponent.lstrip('+-')) > 6:
        return False
    return abs(int(exponent or '0') + len(whole) - 1 - first) <= EXPONENTS


def beyond_reach(word, value):
    """Return what the program says of a number word beyond reach."""
    return ('%s is beyond the exact range (exponents to %d either way): it and any '
            'number like it are taken as their doubles (%r)' % (word, EXPONENTS, value))


def reachable(texts, warn):
    """Return the command line's decimal words (commandline.Settings.texts)
    with each word beyond reach taken as its double (None), calling warn
    once when there is one."""
    kept, said = {}, False
    for name, words in texts.items():
        beyond = [word is not None and commandline.parse_number(word) is not None
                  and not within_reach(word) for word in words]
        kept[name] = [None if far else word for word, far in zip(words, beyond)]
        if any(beyond) and not said:
            word = words[beyond.index(True)]
            warn('-%s: %s' % (name, beyond_reach(word, float(word))))
            said = True
    return kept


def decimal_parts(value, word):
    """Return (digits, power): the decimal word (None: repr(value)), a
    number within reach, is digits * 10**power exactly."""
    word = (word or repr(value)).lower().lstrip('+')
    negative = word.startswith('-')
    mantissa, _, exponent = word.lstrip('-').partition('e')
    whole, _, fraction = mantissa.partition('.')
    text = (whole + fraction).lstrip('0') or '0'
    if len(text) < 4000:
        digits = int(text)
    else:  # past the length int() reads from text in Python 3.11 and later
        import decimal
        digits = int(decimal.Decimal(text))
    return (-digits if negative else digits), int(exponent or '0') - len(fraction)


def scene_lines(stream):
    """Yield the lines of a binary stream as text, with None in place of a
    line longer than MAX_LINE bytes (which is read past, not kept), as
    scene_runs splits them.

    Bytes that are not ASCII cannot be part of a number, so the one-to-one
    latin-1 decoding keeps every line and leaves such a line malformed."""
    for run in scene_runs(stream):
        for line in run:
            yield None if line is None else line.decode('latin-1')


def scene_runs(stream, mark=True):
    """Yield the lines of a binary stream in runs, each a list of lines as
    bytes, with None in place of a line longer than MAX_LINE bytes (which
    is read past, not kept).

    A line ends at \\n, \\r\\n or a lone \\r (as old Mac editors wrote), and
    a UTF-8 byte-order mark at the start is dropped (where mark: at the
    start of a file)."""
    pending = _start_of(stream) if mark else b''
    skipping = False  # past a line too long to keep, up to its end
    while True:
        block = stream.read(_READ_BLOCK)
        data = pending + block
        if block:
            end = max(data.rfind(b'\n'), data.rfind(b'\r', 0, len(data) - 1))
            complete, pending = data[:end + 1], data[end + 1:]
        else:
            complete, pending = data, b''
        lines = complete.splitlines()
        if skipping and lines:
            del lines[0]  # the rest of the long line
            skipping = False
        if lines and max(map(len, lines)) > MAX_LINE:
            lines = [None if len(line) > MAX_LINE else line for line in lines]
        if lines:
            yield lines
        if len(pending) > MAX_LINE:
            if not skipping:
                yield [None]
            pending, skipping = b'', True
        if not block:
            return


# Scene files are read in blocks of this many bytes.
_READ_BLOCK = 1 << 20
_BYTE_ORDER_MARK = b'\xef\xbb\xbf'


def _start_of(stream):
    """Return the first bytes of stream with a UTF-8 byte-order mark
    dropped (reading until three bytes are in, or the stream ends)."""
    start = b''
    while len(start) < len(_BYTE_ORDER_MARK):
        more = stream.read(len(_BYTE_ORDER_MARK) - len(start))
        if not more:
            break
        start += more
    return start[len(_BYTE_ORDER_MARK):] if start == _BYTE_ORDER_MARK else start


# ---------------------------------------------------------------- keeping

class SphereArray:
    """The spheres of a scene kept compact: their eleven numbers each (x y z
    radius r g b ambient diffuse specular roughness, as a scene line gives
    them) in one flat array of floats, 88 bytes a sphere. It is a sequence
    of data.Sphere, each made when asked for, so that cast_ray can take it
    too."""

    FIELDS = FIELDS

    def __init__(self, spheres=()):
        self.numbers = array('d')
        self.texts = {}  # index: the eleven words, for lines that keep them
        self.moderate = True  # every sphere from a moderate line (exact.py)
        for sphere in spheres:
            self.append(sphere)

    def append(self, sphere):
        """Add a data.Sphere."""
        self.extend(numbers_of(sphere))

    def extend(self, numbers, words=None, moderate=False):
        """Add a sphere given as its eleven numbers, and the decimal words
        they were read from where those may say more; moderate: read from a
        line that MODERATE_LENGTH calls moderate."""
        if words is not None:
            self.texts[len(self)] = words
        self.moderate = self.moderate and moderate
        self.numbers.extend(numbers)

    def extend_moderate(self, numbers):
        """Add the spheres of an array of FIELDS numbers each, all read from
        moderate lines that keep no text."""
        self.numbers.extend(numbers)

    def __len__(self):
        return len(self.numbers) // FIELDS

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(len(self)))]
        if index < 0:
            index += len(self)
        if not 0 <= index < len(self):
            raise IndexError('sphere index out of range')
        start = index * FIELDS
        return sphere_of(self.numbers[start:start + FIELDS])

    def rows(self):
        """Yield each sphere's eleven numbers as a tuple."""
        numbers = self.numbers
        for start in range(0, len(numbers), FIELDS):
            yield tuple(numbers[start:start + FIELDS])

    def __eq__(self, other):
        if not isinstance(other, (SphereArray, list, tuple)):
            return NotImplemented
        return len(self) == len(other) and all(a == b for a, b in zip(self, other))

    __hash__ = None  # equal to lists, which have none


def rows(sphere_list):
    """Yield the eleven numbers of each sphere of sphere_list (data.Sphere
    objects, or a SphereArray) as a tuple."""
    if isinstance(sphere_list, SphereArray):
        yield from sphere_list.rows()
        return
    yield from map(numbers_of, sphere_list)


# ---------------------------------------------------------------- data objects

def sphere_of(numbers):
    """Return the data.Sphere of a sphere's eleven numbers."""
    x, y, z, radius, r, g, b, ambient, diffuse, specular, roughness = numbers
    return Sphere(Point(x, y, z), radius, Color(r, g, b),
                  Finish(ambient, diffuse, specular, roughness))


def numbers_of(sphere):
    """Return the eleven numbers of a data.Sphere, in a scene line's order
    (the inverse of sphere_of)."""
    center, color, finish = sphere.center, sphere.color, sphere.finish
    return (center.x, center.y, center.z, sphere.radius, color.r, color.g,
            color.b, finish.ambient, finish.diffuse, finish.specular,
            finish.roughness)


def teaching(scene):
    """Return what cast_ray takes for scene: (eye Point, list of Sphere,
    ambient Color, Light). The Spheres are made once: cast_ray tells a
    point's own sphere by identity."""
    x, y, z, r, g, b = scene.light
    return (Point(*scene.eye), list(scene.spheres), Color(*scene.ambient),
            Light(Point(x, y, z), Color(r, g, b)))


def from_objects(min_x, max_x, min_y, max_y, width, height, eye_point,
                 sphere_list, color, light, plane_z=0.0):
    """Return the Scene of cast_all_rays' arguments (and the plane of the
    view, exact.py's)."""
    return Scene((min_x, max_x, min_y, max_y, width, height), plane_z,
                 (eye_point.x, eye_point.y, eye_point.z), sphere_list,
                 (color.r, color.g, color.b),
                 (light.pt.x, light.pt.y, light.pt.z,
                  light.color.r, light.color.g, light.color.b))


# ---------------------------------------------------------------- memory

# The most a sphere takes while its plan is built and rendered, measured as
# ray_caster.py's peak resident memory less its start: 1.3 KB for 10**6
# small random spheres of as many colours, 2.4 KB for 12 copies of
# bunny_large.in on one another (the light buffer's cells), 1.5 KB for the
# bunny itself. The scene's numbers add 88 bytes; the image, a block of
# pixels at a time, a few MB whatever its size.
PEAK_PER_SPHERE = 2600
_BASE_BYTES = 40 << 20


def plan_bytes(spheres):
    """Return the bytes a plan of this many spheres may take at most."""
    return _BASE_BYTES + spheres * PEAK_PER_SPHERE


def check_room(spheres, more=False):
    """Raise processes.NoRoom, with a one-line message, when a plan of this
    many spheres (more=True: and more to come) would not fit in the memory
    available (when the system says how much that is)."""
    room = processes.memory_available()
    if room is not None and plan_bytes(spheres) > room:
        raise processes.NoRoom(
            '%s spheres%s need about %s of memory to render, and %s are available'
            % (format(spheres, ','), ' and more' if more else '',
               processes.gigabytes(plan_bytes(spheres)), processes.gigabytes(room)))
