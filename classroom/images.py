"""A student's P3 image against the course's: read as far as it can be
read, compared channel by channel, and what differs said in one line.

    judge_image(text, reference, header_optional) -> None, or Differs

Reading: the header ('P3', width, height, 255) is checked word by word,
and a header that is wrong or missing does not stop the pixels from being
compared where their numbers can be read, so that what is wrong with them
(an image one pixel off, upside down) is still named.

Comparing: a channel may be one level off only where the exact value, the
reference's before truncation (reference.py), lies within NEAR of an
integer: there two orders of the same sums may truncate apart, while a
channel rounded instead of truncated is off by one where the exact value
is nowhere near one. Any other difference fails, and the pixels that
differ most are named (column, row from the top left: got, expected).

Key: v is the list of a picture's r, g, b values, w and h its width and
height in pixels.
"""

import collections
import re

# How near an integer an exact channel value (255 x the colour) must lie
# for a channel one level off to pass: two orders of the same float sums
# differ by some 1e-13 here; rounding instead of truncating moves a channel
# by at least NEAR from where truncation puts it, but for one in a million.
NEAR = 1e-6
# How many of the pixels that differ most a finding names.
WORST_SHOWN = 3
# A rearrangement (a shift, a flip) is named when it makes at least this
# share of the pixels the reference's.
REARRANGED_SHARE = 0.9

# An image that fails: the one-line message, and for the picture and the
# hints the reference's name, its size, the student's values laid on the
# reference's size (None when nothing could be read), the (column, row) of
# the pixels that differ most, and whether its form (the header, the
# words) is wrong, which is the program's own doing.
Differs = collections.namedtuple('Differs', 'message reference width height values worst '
                                            'form')

_COMMENT = re.compile(r'#[^\n]*')


def judge_image(text, reference, header_optional=False):
    """Return None when the P3 text is the reference's image (a
    reference.Reference) within the allowed rounding, else Differs.
    header_optional: text without a header is pixels alone (cast_all_rays
    may leave the header to its caller, as Part D's casting_test prints
    it)."""
    if text.encode('latin-1') == reference.image:  # the course's own bytes: most are
        return None
    width, height = reference.width, reference.height
    words = _COMMENT.sub(' ', text).split()
    before = _before_p3(words)
    words = words[len(before):]
    count = 3 * width * height
    if (words[:1] == ['P3'] and not count <= len(words) - 1 <= count + 3
            and _other_size(words[1:3], width, height)):
        return Differs('the image is %s x %s, expected %d x %d' % (
            _quoted(words[1:2])[1:-1], _quoted(words[2:3])[1:-1], width, height),
            reference.name, width, height, None, [], True)
    header, words = _split_header(words, width, height, header_optional)
    problems = _header_problems(header, width, height)
    if before:
        problems.insert(0, 'it printed %s before the image' % _quoted(before))
    values, unreadable = _numbers(words)
    if not problems and values == reference.values():
        return None
    if unreadable:
        problems.append('the image holds words that are not whole numbers (%s)'
                        % _quoted(unreadable))
    found = _compare(values, reference)
    if found is None and not problems:
        return None
    laid = _laid(values, 3 * width * height)
    message, worst = found if found is not None else ('', [])
    return Differs('; '.join(problems + [message] if message else problems), reference.name,
                   width, height, laid, worst, bool(problems))


def _before_p3(words):
    """Return the words before a 'P3' among the first EARLY words (what a
    program printed before its image), or []."""
    if words[:1] == ['P3'] or 'P3' not in words[:EARLY]:
        return []
    return words[:words.index('P3')]


# A P3 this many words into the text is an image after other words.
EARLY = 50


def _other_size(words, width, height):
    """Return True when the header's width and height are whole numbers
    other than width and height (an image of another size: its pixels are
    not compared)."""
    return (len(words) == 2 and all(word.isdigit() for word in words)
            and (int(words[0]), int(words[1])) != (width, height))


def _split_header(words, width, height, optional):
    """Return (the header's words after 'P3', None when there is no P3, or
    OMITTED when there need be none; the pixels' words). A header that
    lacks words (the maximum value, say) is told by the count of the words
    after it, so that the pixels are still read from the right place."""
    if words[:1] != ['P3']:
        return (OMITTED if optional else None), words
    rest, count = words[1:], 3 * width * height
    if rest[:3] == [str(width), str(height), '255']:
        return rest[:3], rest[3:]
    for length in (3, 2, 1, 0):
        if len(rest) == count + length:
            return rest[:length], rest[length:]
    return rest[:3], rest[3:]


def _header_problems(header, width, height):
    """Return what is wrong with the header's words, as messages."""
    expected = [str(width), str(height), '255']
    if header is None:
        return ['the image does not start with P3 (no P3 header)']
    if header is not OMITTED and header != expected:
        return ['the P3 header says %s, expected %s' % (_quoted(header) if header else
                                                        'nothing', ' '.join(expected))]
    return []


OMITTED = 'omitted'  # a header left to the caller


def _numbers(words):
    """Return (the words as whole numbers, the first few that are not):
    a word like 255.0 is read as 255, one like bob as None."""
    try:
        return [int(word) for word in words], []
    except ValueError:
        pass
    values, unreadable = [], []
    for word in words:
        try:
            values.append(int(word))
            continue
        except ValueError:
            pass
        if len(unreadable) < WORST_SHOWN:
            unreadable.append(word)
        try:
            values.append(int(float(word)))
        except (ValueError, OverflowError):
            values.append(None)
    return values, unreadable


def _quoted(words):
    """Return a few words as a message quotes them, cut short."""
    shown = ' '.join(word[:20] for word in words[:6])
    return '"%s%s"' % (shown, ' ...' if len(words) > 6 else '')


def _laid(values, count):
    """Return values as count channel bytes: cut or padded with 0, each
    clamped to 0..255 (None as 0)."""
    laid = bytes(min(255, max(0, v)) if v is not None else 0 for v in values[:count])
    return laid + bytes(count - len(laid))


# ---------------------------------------------------------------- comparing

def _compare(values, reference):
    """Return None when values are the reference's within the allowed
    rounding, else (the message, the worst pixels)."""
    expected, width = reference.values(), reference.width
    if len(values) != len(expected):
        return _miscounted(values, reference), _worst(values, expected, width)
    differing, largest, one_off = _differences(values, expected)
    unexplained = _unexplained(one_off, reference) if largest <= 1 else None
    if not differing or (largest <= 1 and unexplained is None):
        return None
    worst = _worst(values, expected, width)
    message = '%d of %d pixels differ, largest difference %d; %s' % (
        differing, len(expected) // 3, largest,
        '; '.join('(%d, %d): got %s, expected %s' % (c, r, _pixel(values, c, r, width),
                                                      _pixel(expected, c, r, width))
                  for c, r in worst))
    if unexplained is not None:
        message += '; ' + unexplained
    rearranged = _rearrangement(values, expected, reference.width, reference.height)
    return ('%s; %s' % (rearranged, message) if rearranged else message), worst


def _differences(values, expected):
    """Return (pixels that differ, the largest channel difference, the
    (pixel, channel, value) of each channel one level off)."""
    differing = largest = 0
    one_off = []
    for i in range(0, len(expected), 3):
        if values[i:i + 3] == expected[i:i + 3]:
            continue
        differing += 1
        for channel in range(3):
            got, wanted = values[i + channel], expected[i + channel]
            gap = abs(got - wanted) if got is not None else 256
            largest = max(largest, gap)
            if gap == 1:
                one_off.append((i // 3, channel, got))
    return differing, largest, one_off


def _unexplained(one_off, reference):
    """Return None when every channel one level off lies where the exact
    value is within rounding of an integer, else the message naming the
    first that does not (looked at in scan order, so that a rounded image
    costs a look or two)."""
    for pixel, channel, got in one_off:
        exact = reference.exact(pixel, channel)
        if not within_rounding(exact, got):
            column, row = pixel % reference.width, pixel // reference.width
            return ('(%d, %d) %s is %d where the exact value, %.4f, truncates to %d '
                    '(rounded instead of truncated?)'
                    % (column, row, ('red', 'green', 'blue')[channel], got, exact,
                       int(min(255.0, max(0.0, exact)))))
    return None


def within_rounding(exact, got):
    """Return True when got, a channel one level off the truncation of
    exact (255 x the colour), is what truncating a value within NEAR of
    exact gives: exact lies within NEAR of the integer between them."""
    if not exact == exact:  # nan
        return False
    truncated = int(min(255.0, max(0.0, exact)))
    return abs(got - truncated) == 1 and abs(exact - max(truncated, got)) <= NEAR


def _worst(values, expected, width):
    """Return the (column, row) of the WORST_SHOWN pixels that differ most
    (the first in scan order among equals)."""
    gaps = []
    for i in range(0, min(len(values), len(expected)) - 2, 3):
        got, wanted = values[i:i + 3], expected[i:i + 3]
        if got != wanted:
            gap = max(abs(g - w) if g is not None else 256 for g, w in zip(got, wanted))
            gaps.append((-gap, i // 3))
    gaps.sort()
    return [(pixel % width, pixel // width) for _, pixel in gaps[:WORST_SHOWN]]


def _pixel(values, column, row, width):
    """Return the r g b of a pixel as text ('-' for a value missing)."""
    i = 3 * (row * width + column)
    return ' '.join('-' if v is None else str(v) for v in values[i:i + 3]) or 'nothing'


def _miscounted(values, reference):
    """Return the message for an image with too few or too many numbers,
    naming the size it seems to have when its pixels fit one."""
    width, height = reference.width, reference.height
    message = '%d numbers after the header, expected %d (%d x %d pixels)' % (
        len(values), 3 * width * height, width, height)
    for other_width, other_height in ((width + 1, height), (width - 1, height),
                                      (width, height + 1), (width, height - 1),
                                      (width + 1, height + 1), (width - 1, height - 1)):
        if len(values) == 3 * other_width * other_height and other_width and other_height:
            return '%s: the image is %d x %d (a pixel loop that adds dx up, or ' \
                   'range(width + 1)?)' % (message, other_width, other_height)
    return message


# ---------------------------------------------------------------- rearranged

def _rearrangement(values, expected, width, height):
    """Return what makes values the expected image (a shift by a pixel or
    a row, a flip), or '': what matches REARRANGED_SHARE of the pixels
    within a level, and leaves at most half as many pixels wrong."""
    wrong = 1 - _share_moved(values, expected, width, height, 0, 0)
    flipped = [v for row in range(height - 1, -1, -1)
               for v in values[3 * row * width:3 * (row + 1) * width]]
    candidates = [('the image is the course\'s moved one pixel left', values, 1, 0),
                  ('the image is the course\'s moved one pixel right', values, -1, 0),
                  ('the image is the course\'s moved one row up', values, 0, 1),
                  ('the image is the course\'s moved one row down', values, 0, -1),
                  ('the image is the course\'s upside down (rows from min_y up?)',
                   flipped, 0, 0)]
    if width * height < REARRANGED_LEAST:
        return ''
    shares = [(_share_moved(arranged, expected, width, height, dx, dy), said)
              for said, arranged, dx, dy in candidates]
    best = max(share for share, _ in shares)
    if best < REARRANGED_SHARE or 1 - best > wrong / 2:
        return ''
    # Where an edge runs at 45 degrees a pixel and a row say the same: the
    # first that is as good as the best, within TIED, is named.
    return next(said for share, said in shares if share >= best - TIED)


TIED = 0.01
# An image of fewer pixels is too small to say it is moved.
REARRANGED_LEAST = 64


def _share_moved(values, expected, width, height, dx, dy):
    """Return the share of the pixels (column, row), a sample of SAMPLED of
    them at most, whose values are expected's at (column + dx, row + dy)
    within one level, of those where that pixel is in the image."""
    pixels = [(c, r) for r in range(max(0, -dy), min(height, height - dy))
              for c in range(max(0, -dx), min(width, width - dx))]
    pixels = pixels[::max(1, len(pixels) // SAMPLED)]
    same = 0
    for column, row in pixels:
        i, j = 3 * (row * width + column), 3 * ((row + dy) * width + column + dx)
        if all(g is not None and abs(g - w) <= 1
               for g, w in zip(values[i:i + 3], expected[j:j + 3])):
            same += 1
    return same / max(1, len(pixels))


# The share of pixels a rearrangement makes right is measured on this many.
SAMPLED = 2000
