"""Tests of the image formats (engine/image.py, engine/ppm.py): channel
bytes, P3, PNG, reading PPM and comparing, on values worked by hand."""

import io
import math
import random
import unittest
import unittest.mock

from engine import image, ppm

from engine.tests.support import (decode_png)


class TestImage(unittest.TestCase):
    """Bytes of channels, the P3 text, PNG, reading PPM and comparing."""

    def test_channel_byte_clamps_both_ends(self):
        # Each row: a channel value and its byte (value * 255, truncated).
        rows = [(0.0, 0), (1.0, 255), (0.5, 127), (1.1, 255), (-0.5, 0),
                (0.999, 254), (math.inf, 255), (-math.inf, 0), (math.nan, 0),
                (1e308, 255)]
        for value, expected in rows:
            with self.subTest(value=value):
                self.assertEqual(image.channel_byte(value), expected)

    def test_header_and_row_text(self):
        self.assertEqual(image.p3_header(512, 384), 'P3\n512 384\n255\n')
        self.assertEqual(image.row_text([(1.0, 0.5, 0.0), (2.0, -1.0, 0.2)]),
                         '255\n127\n0\n255\n0\n51\n')

    def test_png_writer_decodes_to_the_same_bytes(self):
        # Two rows of two pixels, written in two pieces, each row behind
        # its filter byte 0.
        out = io.BytesIO()
        writer = image.PngWriter(out, 2, 2)
        writer.write(bytes([0, 255, 127, 0, 255, 0, 51]))
        writer.write(bytes([0, 0, 0, 0, 0, 255, 254]))
        writer.close()
        self.assertEqual(decode_png(out.getvalue()),
                         (2, 2, bytes([255, 127, 0, 255, 0, 51, 0, 0, 0, 0, 255, 254])))

    def test_png_spans_several_idat_chunks(self):
        # Noise does not compress: 200 x 200 x 3 bytes need two 64 KiB chunks.
        rng = random.Random(5)
        pixels = bytes(rng.randrange(256) for _ in range(200 * 200 * 3))
        out = io.BytesIO()
        writer = image.PngWriter(out, 200, 200)
        writer.write(b''.join(b'\x00' + pixels[y * 600:(y + 1) * 600] for y in range(200)))
        writer.close()
        self.assertGreater(out.getvalue().count(b'IDAT'), 1)
        self.assertEqual(decode_png(out.getvalue()), (200, 200, pixels))

    def test_picture_writer_takes_pieces_of_any_length(self):
        # 3 x 2 pixels given in pieces of 1, 4 and 13 values: the same
        # P3 text and the same PNG pixels.
        values = bytes(range(18))
        for kind in ('ppm', 'png'):
            for size in (1, 4, 13):
                with self.subTest(kind=kind, size=size):
                    out = io.BytesIO()
                    writer = image.PictureWriter(out, 3, 2, kind)
                    for start in range(0, 18, size):
                        writer.write(values[start:start + size])
                    writer.close()
                    if kind == 'png':
                        self.assertEqual(decode_png(out.getvalue()), (3, 2, values))
                    else:
                        self.assertEqual(out.getvalue(), b'P3\n3 2\n255\n'
                                         + b''.join(b'%d\n' % v for v in values))

    def test_encodings(self):
        # The fast renderer's tokens are the bytes channel_byte makes.
        self.assertEqual(image.P3_TEXT.base[51], '51\n')
        self.assertEqual(image.PNG_DATA.base[51], '3')
        self.assertEqual(image.PNG_DATA.finish('3'), b'3')
        self.assertEqual((image.P3_TEXT.row_start, image.PNG_DATA.row_start), (None, '\x00'))

    # Each row: the bytes of a file, its width and height, its pixels.
    LAYOUTS = [
        (b'P3\n2 1\n255\n1\n2\n3\n4\n5\n6\n', 2, 1, [1, 2, 3, 4, 5, 6]),
        (b'P3 1 2 255 1 2 3 4 5 6', 1, 2, [1, 2, 3, 4, 5, 6]),          # one line
        (b'P3\n# made by hand\n2 1 # size\n255\n1 2 3\t4 5 6\n', 2, 1,
         [1, 2, 3, 4, 5, 6]),                                           # comments
        (b'P3\r\n1 1\r\n255\r\n007 08 9\r\n', 1, 1, [7, 8, 9]),        # CRLF, zeros
        (b'P3\n1 1\n15\n15 0 1\n', 1, 1, [255, 0, 17]),              # max 15
        (b'P6\n2 1\n255\n' + bytes([9, 8, 7, 6, 5, 4]), 2, 1, [9, 8, 7, 6, 5, 4]),
        (b'P6\n2 1\n255\n' + bytes([9, 8, 7, 6, 5, 32]) + b'\n', 2, 1,
         [9, 8, 7, 6, 5, 32]),                                          # a newline after
        (b'P6\n1 1\n65535\n' + bytes([255, 255, 0, 0, 128, 0]), 1, 1,
         [255, 0, 128]),                                                # 16 bits
    ]

    def test_read_ppm_any_layout(self):
        for data, width, height, pixels in self.LAYOUTS:
            with self.subTest(data=data):
                self.assertEqual(ppm.read_ppm(data), (width, height, bytes(pixels)))

    def test_ppm_reader_in_blocks_of_any_size(self):
        # Blocks of 1 pixel, text read 1, 2 or 5 bytes at a time: the same
        # pixels, however the words fall across the reads.
        for data, width, height, pixels in self.LAYOUTS:
            for read_size in (1, 2, 5):
                with self.subTest(data=data, read_size=read_size):
                    with unittest.mock.patch.object(ppm, 'BLOCK_BYTES', read_size):
                        reader = ppm.PpmReader(io.BytesIO(data), len(data))
                        blocks = list(reader.blocks(pixels=1))
                    self.assertEqual(b''.join(blocks), bytes(pixels))
                    self.assertEqual([len(block) for block in blocks],
                                     [3] * (width * height))

    def test_read_ppm_refuses_what_is_not_an_image(self):
        # Each row: bytes that are not an image, and the message.
        rows = [
            (b'', 'not a PPM image (P3 or P6)'),
            (b'\x00' * 1000, 'not a PPM image (P3 or P6)'),
            (b'hello', 'not a PPM image (P3 or P6)'),
            (b'P5\n1 1\n255\n\x00', 'not a PPM image (P3 or P6)'),
            (b'P3\n2 2\n255\n1 2 3\n',
             'the image data is short: 2 x 2 needs 34 bytes or more, the file has 17'),
            (b'P3 1 1 255 1 2 x', 'pixel (0, 0) is not a whole number: \'x\''),
            (b'P3 1 1 255 1 2 -1', 'pixel (0, 0) is not a whole number: \'-1\''),
            (b'P3 2 1 255 1 2 3 4 5 300',
             'the value 300 of pixel (1, 0) exceeds the maximum 255'),
            (b'P3 1 1 255 1 2 3 4', 'more data than 1 x 1 pixels'),
            (b'P6\n2 2\n255\n\x00',
             'the image data is short: 2 x 2 needs 23 bytes or more, the file has 12'),
            (b'P3\n1 1\n0\n0 0 0\n', 'bad PPM maximum value 0'),
            (b'P3\n0 1\n255\n', 'a PPM image cannot be 0 x 1'),
            (b'P3 1 ' + b'1' * 30, 'bad PPM header: the height is too long'),
            (b'P3 1 1', 'bad PPM header: no maximum value'),
            (b'P3 # ' + b'x' * 70000, 'bad PPM header: too long'),
        ]
        for data, message in rows:
            with self.subTest(data=data[:30]):
                with self.assertRaises(image.ImageError) as raised:
                    ppm.read_ppm(data)
                self.assertEqual(str(raised.exception), message)

    def test_a_huge_header_is_refused_before_any_pixel_is_read(self):
        # 100,000 x 100,000 pixels claimed by a file of 21 bytes: refused
        # from the header and the file size alone.
        stream = io.BytesIO(b'P6 100000 100000 255\n')
        with self.assertRaises(image.ImageError) as raised:
            ppm.PpmReader(stream, 21)
        self.assertIn('needs 30,000,000,021 bytes or more', str(raised.exception))
        self.assertEqual(stream.tell(), 21)  # no more was asked for

    def test_text_without_an_end_is_refused_in_bounded_memory(self):
        # A raster whose one word goes on and on (as from a device).
        class Endless(io.RawIOBase):
            def readable(self):
                return True

            def readinto(self, buffer):
                buffer[:] = b'1' * len(buffer)
                return len(buffer)
        stream = io.BufferedReader(Endless())
        stream.read(0)
        reader = ppm.PpmReader(io.BytesIO(b'P3 1 1 255 '), None)
        reader.stream = stream
        with self.assertRaises(image.ImageError) as raised:
            list(reader.blocks())
        self.assertEqual(str(raised.exception),
                         'pixel (0, 0) is not a whole number from 0 to 255')

    def readers(self, first, second):
        return (ppm.PpmReader(io.BytesIO(first), len(first)),
                ppm.PpmReader(io.BytesIO(second), len(second)))

    def test_compare(self):
        # Each row: two images of 2 x 1 pixels, the pixels that differ and
        # the largest channel difference, and the pixels reported.
        same = b'P3 2 1 255 1 2 3 4 5 6'
        rows = [(same, same, (0, 0), []),
                (same, b'P3 2 1 255 1 2 3 4 5 7', (1, 1), [(1, 0, (4, 5, 6), (4, 5, 7))]),
                (same, b'P6 2 1 255\n' + bytes([0, 2, 3, 4, 9, 6]), (2, 4),
                 [(0, 0, (1, 2, 3), (0, 2, 3)), (1, 0, (4, 5, 6), (4, 9, 6))])]
        for first, second, expected, reported in rows:
            with self.subTest(second=second):
                seen = []
                self.assertEqual(ppm.compare(*self.readers(first, second),
                                               report=lambda *pixel: seen.append(pixel)),
                                 expected)
                self.assertEqual(seen, reported)

    def test_compare_reports_only_the_first_few(self):
        # 100 x 1 pixels, every one different: 100 counted, 10 reported,
        # also across blocks of 7 pixels.
        first = b'P3 100 1 255 ' + b'0 0 0 ' * 100
        second = b'P3 100 1 255 ' + b'0 0 9 ' * 100
        seen = []
        with unittest.mock.patch.object(ppm, 'BLOCK_PIXELS', 7):
            result = ppm.compare(*self.readers(first, second),
                                   report=lambda *pixel: seen.append(pixel[:2]))
        self.assertEqual(result, (100, 9))
        self.assertEqual(seen, [(column, 0) for column in range(10)])

    def test_difference_picture(self):
        # Equal pixels fade to light grey (192 + sum // 12); a differing one
        # is red, 255 - difference // 2.
        out = io.BytesIO()
        picture = image.PictureWriter(out, 2, 1, 'ppm')
        ppm.compare(*self.readers(b'P3 2 1 255 12 12 12 0 0 0',
                                    b'P3 2 1 255 12 12 12 0 100 0'), picture=picture)
        picture.close()
        self.assertEqual(out.getvalue(), b'P3\n2 1\n255\n195\n195\n195\n205\n0\n0\n')
