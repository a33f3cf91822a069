"""Command-line processing for ray_caster.py, as pure functions. The usage
lines, every flag and the exit codes are in HELP, what --help prints.

Rules: the first argument is the scene file; the flags may follow in any
order, and a repeated flag takes its last values. A flag takes the words
after it up to its count or up to the next flag name, whichever comes first.
A value that is missing or is not a finite number takes the default for that
value alone; width and height must be positive whole numbers. Any other
word is ignored with a warning. -h or --help anywhere asks for the help.

Nothing here reads files or prints: parse_arguments returns the settings
and the warnings, and raises UsageError when there is no file name, the
view is over MAX_PIXELS, or --compare lacks its two images.
"""

import math
import os
import re

USAGE = ('usage: python ray_caster.py <filename> [-eye x y z] '
         '[-view min_x max_x min_y max_y width height] '
         '[-light x y z r g b] [-ambient r g b]')

DEFAULT_EYE = (0.0, 0.0, -14.0)
DEFAULT_VIEW = (-10.0, 10.0, -7.5, 7.5, 512, 384)
DEFAULT_LIGHT = (-100.0, 100.0, -100.0, 1.5, 1.5, 1.5)
DEFAULT_AMBIENT = (1.0, 1.0, 1.0)
DEFAULT_OUTPUT = 'image.ppm'

# A number as people write one in a scene file or on a command line: digits
# with an optional point and exponent, such as 1, -0.5, .5, 2. or 1e-3.
# Python's float() also takes "nan", "inf", "1_000" and non-ASCII digits,
# none of which belong here; over these characters alone it takes exactly
# the plain decimal numbers (tests.py checks every short string of them),
# and checking a whole line of numbers at once is much faster than
# matching each word against a full pattern.
_NUMBER_CHARACTERS = r'0-9eE+\-.'
NUMBER = re.compile(r'[%s]+' % _NUMBER_CHARACTERS)
NUMBERS_LINE = re.compile(r'[%s \t\r\n\f\v]*' % _NUMBER_CHARACTERS)


def parse_number(text):
    """Return text as a finite float, or None when it is not a number in
    plain decimal notation or is too large for a float (1e400)."""
    if NUMBER.fullmatch(text) is None:
        return None
    try:
        value = float(text)
    except ValueError:  # such as "1e", "+-1" or "."
        return None
    return value if math.isfinite(value) else None


def parse_size(text):
    """Return text as a positive int when it is a whole number (512 or
    512.0), else None."""
    return _whole_number(text, 1)


def _whole_number(text, least):
    """Return text as an int of least or more when it is a whole number,
    else None."""
    value = parse_number(text)
    if value is None or value < least or value != math.floor(value):
        return None
    return int(value)


def parse_name(text):
    """Return text as a file name, or None for an empty one."""
    return text or None


# Each flag: the Settings attribute it sets, its defaults, and the parser
# of each of its values (their count is the number of values it takes). A
# flag of one value sets the value itself, not a tuple; one of none sets True.
FLAGS = {
    '-eye': ('eye', DEFAULT_EYE, (parse_number,) * 3),
    '-view': ('view', DEFAULT_VIEW, (parse_number,) * 4 + (parse_size,) * 2),
    '-light': ('light', DEFAULT_LIGHT, (parse_number,) * 6),
    '-ambient': ('ambient', DEFAULT_AMBIENT, (parse_number,) * 3),
    '-j': ('jobs', (None,), (parse_size,)),
    '-o': ('output', (DEFAULT_OUTPUT,), (parse_name,)),
    '-q': ('quiet', (), ()),
}

HELP_FLAGS = ('-h', '--help')
EXPLAIN_FLAG = '--explain'
EXPLAIN_USAGE = ('usage: python ray_caster.py <filename> [flags] --explain COLUMN ROW '
                 '(whole numbers from 0, 0 0 the top left pixel)')
COMPARE_FLAG = '--compare'
COMPARE_USAGE = ('usage: python ray_caster.py --compare <a.ppm> <b.ppm> '
                 '[-o difference.png]')
# The usage --help gives: the assignment's line with this program's own
# flags, the compare mode's line and the help's.
FULL_USAGE = '\n'.join([
    USAGE + ' [-o FILE] [-j N] [-q]',
    EXPLAIN_USAGE.replace('usage:', '      ').split(' (')[0],
    COMPARE_USAGE.replace('usage:', '      '),
    '       python ray_caster.py --help'])

# The largest image rendered: a 10000 x 10000 picture takes a gigabyte of
# P3 text and several minutes; a larger view is refused before any work.
MAX_PIXELS = 100_000_000

HELP = FULL_USAGE + '''

Reads a file of spheres (one a line: x y z radius r g b ambient diffuse
specular roughness), casts a ray through every pixel of the view and writes
the image: image.ppm (P3) by default.

  -eye x y z            where the eye is                (0 0 -14)
  -view min_x max_x min_y max_y width height
                        the view rectangle at z = 0 and the image size
                                                        (-10 10 -7.5 7.5 512 384)
  -light x y z r g b    the point light and its colour  (-100 100 -100 1.5 1.5 1.5)
  -ambient r g b        the ambient light colour        (1 1 1)
  -o FILE               write FILE instead: a name ending in .png gives a PNG,
                        any other name P3               (image.ppm)
  -j N                  render with N processes         (one per core)
  -q                    no progress line or summary on a terminal
  -h, --help            this text

A missing or bad value takes its default; the flags may come in any order.
Lines of the scene file that are not eleven numbers are reported and skipped.

  --explain COLUMN ROW  print how the pixel is made, step by step, with the
                        numbers (0 0 is the top left); no image is written
  --compare a.ppm b.ppm compare two PPM images (P3 or P6): size, pixels that
                        differ, largest channel difference; -o writes a
                        picture of where they differ

Exit codes: 0 image written (with --compare: the images are the same);
1 error, the previous image kept (with --compare: the images differ);
2 usage: no scene file, a view over %s pixels, --compare not
first (with --compare: the images cannot be compared, or the result not
written);
129 hung up (SIGHUP), 130 interrupted (Ctrl-C), 143 terminated (SIGTERM).
An image.ppm that was there before a run that did not finish is left as
it was.''' % format(MAX_PIXELS, ',')


class UsageError(ValueError):
    """The command line names no scene file, asks for too large an image or
    compares fewer than two images."""


class Settings:
    """What the command line asks for: mode ('render', 'compare' or 'help'),
    the scene file name, the eye (x, y, z), the view (min_x, max_x, min_y,
    max_y, width, height), the light (x, y, z, r, g, b), the ambient colour
    (r, g, b), the number of processes (None: one per core), the output
    file, quiet, the two images to compare, and the warnings about words
    that were ignored or values that took their defaults."""

    __slots__ = ('mode', 'filename', 'eye', 'view', 'light', 'ambient', 'jobs',
                 'output', 'quiet', 'compare', 'explain', 'warnings', 'texts')

    def __init__(self, mode, filename=None):
        self.mode = mode
        self.filename = filename
        self.eye = DEFAULT_EYE
        self.view = DEFAULT_VIEW
        self.light = DEFAULT_LIGHT
        self.ambient = DEFAULT_AMBIENT
        self.jobs = None
        self.output = DEFAULT_OUTPUT
        self.quiet = False
        self.compare = None
        self.explain = None  # (column, row) in the explain mode
        self.warnings = []
        self.texts = {}  # attribute: the decimal words of its values


def flag_values(flag, words, defaults=None):
    """Return the values of flag read from words (the words after it, up to
    its count), each missing or bad one replaced by its default (from
    defaults when given, else FLAGS), and the warnings about them."""
    _, flag_defaults, parsers = FLAGS[flag]
    defaults = flag_defaults if defaults is None else defaults
    values, warnings = [], []
    for position, (default, parse) in enumerate(zip(defaults, parsers)):
        value = default
        if position < len(words):
            value = parse(words[position])
            if value is None:
                warnings.append('%s: %s is not a usable value, using %s'
                                % (flag, quoted(words[position]),
                                   describe(flag, default)))
                value = default
        values.append(value)
    missing = defaults[len(words):]
    if missing:
        what = ('its value is missing' if len(defaults) == 1 else
                '%d of its %d values are missing' % (len(missing), len(defaults)))
        warnings.append('%s: %s, using %s' % (
            flag, what, ' '.join(describe(flag, value) for value in missing)))
    return tuple(values), warnings


def describe(flag, value):
    """Return how a warning names the value of flag: the number or name,
    or what None stands for."""
    if value is None:
        return {'-j': 'one process per core', '-o': 'none (no difference picture)'}[flag]
    return value if isinstance(value, str) else repr(value)


def quoted(word):
    """Return a word of the command line quoted for a message, with
    escapes for what would not print as itself (see shown)."""
    return "'%s'" % shown(word)


def shown(name):
    """Return a file name or word as a message shows it: as it is when it
    prints as itself, else with escapes (bytes that are not UTF-8 as
    \\xff, control characters as \\n or \\x1b), so that no name can garble
    a terminal or fail to print."""
    text = os.fsencode(name).decode('utf-8', 'backslashreplace')
    if text == name and name.isprintable():
        return name
    return ''.join(c if c.isprintable() else ascii(c)[1:-1] for c in text)


# In --compare mode only -o applies, and by default no picture is written.
COMPARE_FLAGS = {'-o': (None,)}


def parse_arguments(argv):
    """Return the Settings that argv (the arguments after the program name)
    asks for; raise UsageError when argv names no scene file, asks for more
    than MAX_PIXELS, or compares fewer than two images."""
    if any(word in HELP_FLAGS for word in argv):
        return Settings('help')
    if argv and argv[0] == COMPARE_FLAG:
        names = list(argv[1:3])
        if (len(names) < 2 or any(name in FLAGS or name == COMPARE_FLAG
                                  for name in names)):
            raise UsageError(COMPARE_USAGE)
        settings = Settings('compare')
        settings.compare = tuple(names)
        settings.output = None
        _read_flags(settings, argv, 3, COMPARE_FLAGS)
        return settings
    if not argv or argv[0] in FLAGS:
        raise UsageError(USAGE)
    if COMPARE_FLAG in argv:
        raise UsageError('--compare comes first: %s'
                         % COMPARE_USAGE[len('usage: '):])
    argv, pixel = _explained_pixel(argv)
    settings = Settings('render' if pixel is None else 'explain', argv[0])
    _read_flags(settings, argv, 1)
    width, height = settings.view[4:]
    if width * height > MAX_PIXELS:
        raise UsageError('a view of %d x %d pixels is over the limit of %s '
                         'pixels' % (width, height, format(MAX_PIXELS, ',')))
    if pixel is not None:
        column, row = pixel
        if column >= width or row >= height:
            raise UsageError('--explain %d %d: the image is %d x %d, so the column is '
                             '0..%d and the row 0..%d'
                             % (column, row, width, height, width - 1, height - 1))
        settings.explain = pixel
    return settings


def _explained_pixel(argv):
    """Return argv without --explain and its two words, and the (column,
    row) they give (None without --explain); raise UsageError when they
    are not two whole numbers from 0."""
    if EXPLAIN_FLAG not in argv:
        return argv, None
    at = argv.index(EXPLAIN_FLAG)
    pixel = tuple(parse_index(word) for word in argv[at + 1:at + 3])
    if len(pixel) < 2 or None in pixel or EXPLAIN_FLAG in argv[at + 3:] or at == 0:
        raise UsageError(EXPLAIN_USAGE)
    return argv[:at] + argv[at + 3:], pixel


def parse_index(text):
    """Return text as an int >= 0 when it is a whole number, else None."""
    return _whole_number(text, 0)


def _read_flags(settings, argv, index, only=None):
    """Set the flags in argv from index on into settings; with only (a dict
    {flag: its defaults}), other flags are skipped with their values, with
    a warning."""
    while index < len(argv):
        word = argv[index]
        index += 1
        if word not in FLAGS:
            settings.warnings.append('ignoring unknown argument %s' % quoted(word))
            continue
        name, defaults, _ = FLAGS[word]
        if only is not None:
            defaults = only.get(word)
        words = []
        while (index < len(argv) and len(words) < len(FLAGS[word][1])
               and argv[index] not in FLAGS and argv[index] != COMPARE_FLAG):
            words.append(argv[index])
            index += 1
        if defaults is None:
            settings.warnings.append('ignoring %s%s: --compare takes only -o'
                                     % (word, ' and its values' if words else ''))
            continue
        values, warnings = flag_values(word, words, defaults)
        if not defaults:  # a switch such as -q
            values = (True,)
        setattr(settings, name, values[0] if len(values) == 1 else values)
        settings.warnings.extend(warnings)
        # Each value's decimal word (None: the default), for exact.prepare.
        parsers = FLAGS[word][2]
        settings.texts[name] = [text if text is not None and parse(text) is not None
                                else None for text, parse
                                in zip(words + [None] * len(parsers), parsers)]
