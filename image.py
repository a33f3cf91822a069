"""Image formats: the course's P3 text, PNG, reading PPM files, comparing.

Pixels travel as rows of (r, g, b) floats, 1.0 being full intensity; a
channel becomes a byte only here, once: times 255, truncated, capped to
0..255 at both ends (nan gives 0).

- P3 as the course writes it: "P3", "width height", "255", then one integer
  per line, r g b for each pixel, top row first.
- PNG: 8-bit RGB, no interlace, each row behind filter byte 0 (none), one
  zlib stream in IDAT chunks, every chunk with its CRC-32 (zlib, struct).
- read_ppm takes P3 and P6 with any whitespace and # comments, any maximum
  value up to 65535, and returns 8-bit-scaled rows for comparison.

Key: w and h are the width and height in pixels.
"""

import struct
import zlib

# The text of each byte in P3, one value per line.
_CHANNEL_TEXT = ['%d\n' % value for value in range(256)]

PNG_SIGNATURE = b'\x89PNG\r\n\x1a\n'
_IDAT_SIZE = 1 << 16  # compressed bytes per IDAT chunk at most


class ImageError(ValueError):
    """A file that is not an image this module reads."""


def channel_byte(value):
    """Return value * 255 truncated to an int and capped to 0..255 (nan
    gives 0)."""
    scaled = value * 255
    if scaled >= 255:
        return 255
    if scaled > 0:
        return int(scaled)
    return 0


def p3_header(width, height):
    """Return the P3 header for an image of width x height."""
    return 'P3\n%d %d\n255\n' % (width, height)


def row_text(row):
    """Return the P3 text of a row of (r, g, b) float triples."""
    text = _CHANNEL_TEXT
    return ''.join([text[channel_byte(value)] for pixel in row for value in pixel])


def rows_text(rows):
    """Return the P3 text of a list of rows."""
    return ''.join([row_text(row) for row in rows])


class Encoding:
    """How the fast renderer writes pixels without building them first:
    tokens[v] is what channel byte v becomes, row_start what begins each
    row, join what makes one piece of a list of them."""

    __slots__ = ('tokens', 'row_start', 'join')

    def __init__(self, tokens, row_start, join):
        self.tokens = tokens
        self.row_start = row_start
        self.join = join


# P3 text, one value a line; PNG data, each row behind its filter byte 0.
P3_TEXT = Encoding(tuple(_CHANNEL_TEXT), None, ''.join)
PNG_DATA = Encoding(tuple(bytes((value,)) for value in range(256)), b'\x00',
                    b''.join)


def _chunk(kind, data):
    """Return a PNG chunk: length, kind, data and the CRC of kind + data."""
    return (struct.pack('>I', len(data)) + kind + data
            + struct.pack('>I', zlib.crc32(kind + data) & 0xffffffff))


class PngWriter:
    """Writes a PNG to a binary stream from its uncompressed data, which may
    come in pieces (rows in the PNG_DATA encoding)."""

    def __init__(self, stream, width, height):
        self.stream = stream
        self.compressor = zlib.compressobj(6)
        self.pending = b''
        stream.write(PNG_SIGNATURE + _chunk(
            b'IHDR', struct.pack('>IIBBBBB', width, height, 8, 2, 0, 0, 0)))

    def write(self, data):
        """Compress more of the image data."""
        self._emit(self.compressor.compress(data))

    def close(self):
        """Finish the data stream and the file."""
        self._emit(self.compressor.flush(), last=True)
        self.stream.write(_chunk(b'IEND', b''))

    def _emit(self, compressed, last=False):
        """Write the compressed bytes in IDAT chunks of at most _IDAT_SIZE."""
        self.pending += compressed
        while len(self.pending) >= _IDAT_SIZE or (last and self.pending):
            piece, self.pending = (self.pending[:_IDAT_SIZE],
                                   self.pending[_IDAT_SIZE:])
            self.stream.write(_chunk(b'IDAT', piece))


def png_bytes(width, height, pixels):
    """Return a whole PNG of width x height from a flat bytes-like of
    r, g, b values."""
    rows = bytearray()
    for y in range(height):
        rows.append(0)
        rows.extend(pixels[y * width * 3:(y + 1) * width * 3])
    return (PNG_SIGNATURE
            + _chunk(b'IHDR', struct.pack('>IIBBBBB', width, height, 8, 2, 0, 0, 0))
            + _chunk(b'IDAT', zlib.compress(bytes(rows)))
            + _chunk(b'IEND', b''))


def read_ppm(data):
    """Return (width, height, pixels) of a P3 or P6 file's bytes, pixels a
    bytearray of r, g, b scaled to 0..255; raise ImageError when the bytes
    are not such an image."""
    magic = data[:2]
    if magic not in (b'P3', b'P6'):
        raise ImageError('not a PPM image (P3 or P6)')
    fields, position = [], 2
    while len(fields) < 3:
        position = _skip_space_and_comments(data, position)
        start = position
        while position < len(data) and data[position:position + 1].isdigit():
            position += 1
        if start == position:
            raise ImageError('bad PPM header')
        fields.append(int(data[start:position]))
    width, height, maximum = fields
    if not 0 < maximum < 65536:
        raise ImageError('bad PPM maximum value %d' % maximum)
    count = width * height * 3
    if magic == b'P6':
        size = 1 if maximum < 256 else 2
        body = data[position + 1:position + 1 + count * size]
        if len(body) != count * size:
            raise ImageError('the image data is short')
        values = (body if size == 1
                  else struct.unpack('>%dH' % count, body))
    else:
        words = data[position:].split()
        if len(words) != count or not all(word.isdigit() for word in words):
            raise ImageError('expected %d values, found %d' % (count, len(words)))
        values = [int(word) for word in words]
    if max(values, default=0) > maximum:
        raise ImageError('a value exceeds the maximum %d' % maximum)
    if maximum == 255:
        return width, height, bytearray(values)
    return width, height, bytearray((value * 255 + maximum // 2) // maximum
                                    for value in values)


def _skip_space_and_comments(data, position):
    """Return the position after white space and # comments."""
    while position < len(data):
        if data[position:position + 1].isspace():
            position += 1
        elif data[position:position + 1] == b'#':
            end = data.find(b'\n', position)
            position = len(data) if end < 0 else end + 1
        else:
            break
    return position


def compare(first, second):
    """Return (pixels that differ, largest channel difference) of two images
    of the same size given as flat r, g, b bytes."""
    differing, largest = 0, 0
    if first == second:
        return differing, largest
    for i in range(0, len(first), 3):
        a, b = first[i:i + 3], second[i:i + 3]
        if a != b:
            differing += 1
            largest = max(largest, abs(a[0] - b[0]), abs(a[1] - b[1]),
                          abs(a[2] - b[2]))
    return differing, largest


def difference_pixels(first, second):
    """Return the pixels of a picture of where two images differ: the first
    image faded to light grey, with each differing pixel red, darker for a
    larger difference."""
    out = bytearray(len(first))
    for i in range(0, len(first), 3):
        a, b = first[i:i + 3], second[i:i + 3]
        if a == b:
            grey = 192 + (a[0] + a[1] + a[2]) // 12
            out[i:i + 3] = bytes((grey, grey, grey))
        else:
            gap = max(abs(a[0] - b[0]), abs(a[1] - b[1]), abs(a[2] - b[2]))
            out[i:i + 3] = bytes((255 - gap // 2, 0, 0))
    return out
