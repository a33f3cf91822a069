"""Image formats: the course's P3 text and PNG, written (ppm.py beside it
reads PPM files and compares them).

Pixels travel as rows of (r, g, b) floats, 1.0 being full intensity; a
channel becomes a byte only here, once: times 255, truncated, capped to
0..255 at both ends (nan gives 0).

- P3 as the course writes it: "P3", "width height", "255", then one integer
  per line, r g b for each pixel, top row first.
- PNG: 8-bit RGB, no interlace, each row behind filter byte 0 (none), one
  zlib stream in IDAT chunks, every chunk with its CRC-32 (zlib, struct).
- PictureWriter writes an image given as channel bytes, as P3 or PNG.

Key: w and h are the width and height in pixels.
"""

import struct
import zlib

from cast import channel_integer

# The text of each byte in P3, one value per line.
_CHANNEL_TEXT = ['%d\n' % value for value in range(256)]

PNG_SIGNATURE = b'\x89PNG\r\n\x1a\n'
_IDAT_SIZE = 1 << 16  # compressed bytes per IDAT chunk at most


class ImageError(ValueError):
    """A file that is not an image this module reads."""


# A channel as the image holds it: the assignment's conversion, cast.py's.
channel_byte = channel_integer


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
    """How the fast renderer writes pixels without building them first.

    base[v] is what channel byte v becomes, row_start what begins each row
    (or None), join what makes one piece of a list of them and finish what
    the piece is written as (text for P3, bytes for PNG)."""

    __slots__ = ('base', 'row_start', 'join', 'finish')

    def __init__(self, base, row_start, join, finish):
        self.base, self.row_start, self.join, self.finish = base, row_start, join, finish


def _same(text):
    return text


def _latin_bytes(text):
    return text.encode('latin-1')


# P3 text, one value a line; PNG data, each row behind its filter byte 0,
# made as text of one character a byte, then encoded; CAPTURE gives the
# loop's channel values themselves (a list of floats: render.py).
P3_TEXT = Encoding(tuple(_CHANNEL_TEXT), None, ''.join, _same)
PNG_DATA = Encoding(tuple(chr(value) for value in range(256)), '\x00', ''.join,
                    _latin_bytes)
CAPTURE = Encoding((0.0,) * 256, None, list, _same)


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


class PictureWriter:
    """Writes an image of width x height to a binary stream as P3 or PNG
    (kind 'ppm' or 'png') from its r, g, b byte values, given in pieces of
    any length, in order."""

    def __init__(self, stream, width, height, kind):
        self.stream, self.width, self.kind = stream, width, kind
        self.column = 0  # of the next value, within its row's 3 * width
        if kind == 'png':
            if not (0 < width < 2 ** 31 and 0 < height < 2 ** 31):
                raise ImageError('a PNG cannot be %d x %d' % (width, height))
            self.png = PngWriter(stream, width, height)
        else:
            stream.write(p3_header(width, height).encode('ascii'))

    def write(self, values):
        """Add values (a bytes-like of channel bytes) to the image."""
        if self.kind != 'png':
            self.stream.write(''.join([_CHANNEL_TEXT[v] for v in values]).encode('ascii'))
            return
        row = 3 * self.width
        pieces, start = [], 0
        while start < len(values):
            if self.column == 0:
                pieces.append(b'\x00')  # each row's filter byte
            take = min(row - self.column, len(values) - start)
            pieces.append(bytes(values[start:start + take]))
            start += take
            self.column = (self.column + take) % row
        self.png.write(b''.join(pieces))

    def close(self):
        """Finish the file (PNG's last chunks)."""
        if self.kind == 'png':
            self.png.close()
