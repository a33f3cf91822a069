"""Image formats, read: PPM files (P3 and P6) and comparing two of them.
The other half of image.py, which writes them: a render reads no image,
and imports none of this.

PpmReader reads P3 and P6 with any white space and # comments in the
header, any maximum value up to 65535, as a stream of 8-bit-scaled blocks;
compare compares two block by block. Memory stays within a block of
pixels, whatever the image's size.

Key: w and h are the width and height in pixels.
"""

import io
import re
import struct

from .image import ImageError


# ---------------------------------------------------------------- reading

# A PPM header field has at most this many digits, and a header with its
# comments at most this many bytes: past them it is not an image this reads.
_HEADER_DIGITS = 20
_HEADER_BYTES = 1 << 16
# Pixels are read, and compared, in blocks of at most this many.
BLOCK_PIXELS = 1 << 16
# After the pixels only white space may follow, up to this many bytes.
_TRAILING_BYTES = 1 << 16


class PpmReader:
    """A PPM image (P3 or P6, any layout, # comments in the header, any
    maximum value up to 65535) read from a binary stream as it goes: the
    header at once (width, height, maximum), the pixels block by block,
    scaled to 0..255. Memory stays within a block whatever the size.

    size is the stream's length in bytes where it is known (a regular
    file): a file too short for its header's size is refused before any
    pixel is read. Every problem raises ImageError."""

    def __init__(self, stream, size=None, name=None):
        self.stream, self.name = stream, name
        self.read_bytes = 0  # bytes of the stream used so far
        try:
            self._read_header(size)
        except ImageError as error:
            raise self._named(error) from None

    def _named(self, error):
        """Return the ImageError error with the image's name in front."""
        return ImageError('%s: %s' % (self.name, error)) if self.name else error

    def _read_header(self, size):
        """Read the header and check it against size (see the class)."""
        magic = self._read(2)
        if magic not in (b'P3', b'P6'):
            raise ImageError('not a PPM image (P3 or P6)')
        self.binary = magic == b'P6'
        self.width, self.height, self.maximum = (self._header_number('width'),
                                                 self._header_number('height'),
                                                 self._header_number('maximum value'))
        if self.width < 1 or self.height < 1:
            raise ImageError('a PPM image cannot be %d x %d' % (self.width, self.height))
        if not 0 < self.maximum < 65536:
            raise ImageError('bad PPM maximum value %d' % self.maximum)
        self.values = 3 * self.width * self.height
        self.value_bytes = 1 if self.maximum < 256 else 2
        # The raster's bytes at least: each value's own in P6; in P3 a digit
        # each, with white space between.
        least = (self.values * self.value_bytes if self.binary
                 else 2 * self.values - 1)
        if size is not None and size - self.read_bytes < least:
            raise ImageError('the image data is short: %d x %d needs %s bytes or more, '
                             'the file has %s' % (self.width, self.height,
                                                  format(self.read_bytes + least, ','),
                                                  format(size, ',')))
        self.pending = b''  # P3 text read but not yet taken

    def _read(self, count):
        """Return up to count bytes from the stream; raise ImageError when
        it cannot be read."""
        try:
            data = self.stream.read(count)
        except OSError as error:
            raise ImageError('cannot read it: %s' % (error.strerror or error)) from None
        self.read_bytes += len(data)
        return data

    def _header_number(self, name):
        """Read past white space and # comments, then return the number."""
        while True:
            if self.read_bytes > _HEADER_BYTES:
                raise ImageError('bad PPM header: too long')
            byte = self._read(1)
            if byte == b'#':
                while byte not in (b'\n', b'\r', b''):
                    if self.read_bytes > _HEADER_BYTES:
                        raise ImageError('bad PPM header: too long')
                    byte = self._read(1)
            elif not byte.isspace():
                break
        digits = b''
        while byte.isdigit():
            digits += byte
            if len(digits) > _HEADER_DIGITS:
                raise ImageError('bad PPM header: the %s is too long' % name)
            byte = self._read(1)
        if not digits or not (byte.isspace() or byte in (b'#', b'')):
            raise ImageError('bad PPM header: no %s' % name)
        if byte == b'#':  # a comment right after the number
            while byte not in (b'\n', b'\r', b''):
                byte = self._read(1)
        return int(digits)

    def blocks(self, pixels=BLOCK_PIXELS):
        """Yield the pixels' r, g, b values scaled to 0..255, as bytes-likes
        of 3 * pixels values at most, in order; then check that nothing but
        white space follows."""
        try:
            yield from self._blocks(pixels)
        except ImageError as error:
            raise self._named(error) from None

    def _blocks(self, pixels):
        """blocks, with messages that do not name the image."""
        done = 0
        while done < self.values:
            count = min(self.values - done, 3 * pixels)
            values = self._binary(count) if self.binary else self._text(count, done)
            if max(values) > self.maximum:
                position = done + next(i for i, v in enumerate(values) if v > self.maximum)
                raise ImageError('the value %d of %s exceeds the maximum %d'
                                 % (max(values), self._where(position), self.maximum))
            done += count
            if self.maximum == 255:
                yield values if isinstance(values, bytes) else bytes(values)
            else:
                yield bytes([(v * 255 + self.maximum // 2) // self.maximum
                             for v in values])
        self._check_the_end()

    def _where(self, position):
        """Return where the value at position lies: 'pixel (column, row)'."""
        pixel = position // 3
        return 'pixel (%d, %d)' % (pixel % self.width, pixel // self.width)

    def _binary(self, count):
        """Return the next count values of a P6 raster."""
        data = self._read(count * self.value_bytes)
        if len(data) != count * self.value_bytes:
            raise ImageError('the image data is short')
        if self.value_bytes == 1:
            return data
        return struct.unpack('>%dH' % count, data)

    def _text(self, count, done):
        """Return the next count values of a P3 raster as a list (done of
        them were read before)."""
        values = []
        while len(values) < count:
            block = self._read(BLOCK_BYTES)
            text = self.pending + block
            # The last word may go on in the next block.
            cut = len(text) if not block else max(text.rfind(space) for space in _SPACES)
            text, self.pending = text[:cut + 1], text[cut + 1:]
            if len(self.pending) > _LONGEST_VALUE:
                raise ImageError('%s is not a whole number from 0 to %d'
                                 % (self._where(done + len(values)), self.maximum))
            if _DIGITS_AND_SPACE.fullmatch(text) is None:
                words = text.split()
                bad = next(k for k, word in enumerate(words) if not word.isdigit())
                raise ImageError('%s is not a whole number: %r'
                                 % (self._where(done + len(values) + bad),
                                    words[bad].decode('latin-1')))
            values.extend(map(int, text.split()))
            if not block and len(values) < count:
                raise ImageError('the image data is short: %s of %s values'
                                 % (format(done + len(values), ','),
                                    format(self.values, ',')))
        if len(values) > count:  # put the rest back, as text
            self.pending = b' '.join(b'%d' % v for v in values[count:]) + b' ' + self.pending
            del values[count:]
        return values

    def _check_the_end(self):
        """Raise ImageError when more than white space follows the pixels."""
        rest = self.pending + self._read(_TRAILING_BYTES)
        if rest.strip():
            raise ImageError('more data than %d x %d pixels' % (self.width, self.height))


# P3 text is read in blocks of this many bytes.
BLOCK_BYTES = 1 << 16
# No value of a P3 raster, leading zeros and all, is longer than this.
_LONGEST_VALUE = 1 << 10
_SPACES = (b' ', b'\t', b'\n', b'\r', b'\x0b', b'\x0c')
_DIGITS_AND_SPACE = re.compile(rb'[0-9 \t\n\r\x0b\x0c]*')


def read_ppm(data):
    """Return (width, height, pixels) of a P3 or P6 file's bytes, pixels a
    bytearray of r, g, b scaled to 0..255; raise ImageError when the bytes
    are not such an image."""
    reader = PpmReader(io.BytesIO(data), len(data))
    pixels = bytearray()
    for block in reader.blocks():
        pixels += block
    return reader.width, reader.height, pixels


# ---------------------------------------------------------------- comparing

def compare(first, second, picture=None, report=None, limit=10):
    """Compare two PpmReaders of the same size block by block; return
    (pixels that differ, largest channel difference).

    report(column, row, pixel, other) is called for the first limit
    differing pixels as they are found (pixel and other are r, g, b
    tuples); picture, a PictureWriter, gets the picture of where they
    differ: the first image faded to light grey, each differing pixel red,
    darker for a larger difference."""
    differing = largest = 0
    position = 0  # the pixel index of the block's start
    for a, b in zip(first.blocks(), second.blocks()):
        if a != b:
            for i in range(0, len(a), 3):
                if a[i:i + 3] != b[i:i + 3]:
                    gap = max(abs(a[i] - b[i]), abs(a[i + 1] - b[i + 1]),
                              abs(a[i + 2] - b[i + 2]))
                    largest = max(largest, gap)
                    differing += 1
                    if report is not None and differing <= limit:
                        pixel = position + i // 3
                        report(pixel % first.width, pixel // first.width,
                               tuple(a[i:i + 3]), tuple(b[i:i + 3]))
        if picture is not None:
            picture.write(difference_pixels(a, b))
        position += len(a) // 3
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
