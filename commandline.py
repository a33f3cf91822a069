"""Command-line processing for ray_caster.py, as pure functions.

    python ray_caster.py <filename> [-eye x y z]
        [-view min_x max_x min_y max_y width height]
        [-light x y z r g b] [-ambient r g b]

Rules: the first argument is the scene file; the flags may follow in any
order, and a repeated flag takes its last values. A flag takes the words
after it up to its count or up to the next flag name, whichever comes first.
A value that is missing or is not a finite number takes the default for that
value alone; width and height must be positive whole numbers. Any other
word is ignored with a warning.

Nothing here reads files or prints: parse_arguments returns the settings
and the warnings, and raises UsageError when there is no file name.
"""

import math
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
# with an optional point and exponent. Python's float() also takes "nan",
# "inf", "1_000" and non-ASCII digits, none of which belong here.
_NUMBER = re.compile(r'[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?')


def parse_number(text):
    """Return text as a finite float, or None when it is not a number in
    plain decimal notation or is too large for a float (1e400)."""
    if _NUMBER.fullmatch(text) is None:
        return None
    value = float(text)
    return value if math.isfinite(value) else None


def parse_size(text):
    """Return text as a positive int when it is a whole number (512 or
    512.0), else None."""
    value = parse_number(text)
    if value is None or value < 1 or value != math.floor(value):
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
}


class UsageError(ValueError):
    """The command line names no scene file."""


class Settings:
    """What the command line asks for: the scene file name, the eye (x, y, z),
    the view (min_x, max_x, min_y, max_y, width, height), the light
    (x, y, z, r, g, b), the ambient colour (r, g, b), and the warnings
    about words that were ignored or values that took their defaults."""

    __slots__ = ('filename', 'eye', 'view', 'light', 'ambient', 'jobs',
                 'warnings')

    def __init__(self, filename):
        self.filename = filename
        self.eye = DEFAULT_EYE
        self.view = DEFAULT_VIEW
        self.light = DEFAULT_LIGHT
        self.ambient = DEFAULT_AMBIENT
        self.jobs = None
        self.warnings = []


def flag_values(flag, words):
    """Return the values of flag read from words (the words after it), each
    missing or bad one replaced by its default, and the warnings."""
    _, defaults, parsers = FLAGS[flag]
    values, warnings = [], []
    for position, (default, parse) in enumerate(zip(defaults, parsers)):
        word = words[position] if position < len(words) else None
        value = None if word is None else parse(word)
        if value is None:
            if word is not None:
                warnings.append('%s: %r is not a usable value, using %r'
                                % (flag, word, default))
            value = default
        values.append(value)
    return tuple(values), warnings


def parse_arguments(argv):
    """Return the Settings that argv (the arguments after the program name)
    asks for; raise UsageError when argv names no scene file."""
    if not argv or argv[0] in FLAGS:
        raise UsageError(USAGE)
    settings = Settings(argv[0])
    index = 1
    while index < len(argv):
        word = argv[index]
        index += 1
        if word not in FLAGS:
            settings.warnings.append('ignoring unknown argument %r' % word)
            continue
        name, defaults, _ = FLAGS[word]
        words = []
        while (index < len(argv) and len(words) < len(defaults)
               and argv[index] not in FLAGS):
            words.append(argv[index])
            index += 1
        values, warnings = flag_values(word, words)
        setattr(settings, name, values[0] if len(values) == 1 else values)
        settings.warnings.extend(warnings)
    return settings
