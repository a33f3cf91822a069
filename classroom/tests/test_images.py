"""Tests of how a student's image is compared with the course's
(classroom/images.py and reference.py): read as far as it can be read,
one level of difference allowed only where the exact value lies within
rounding of an integer, and what differs named (a shift, a flip, the
worst pixels)."""

import random
import unittest

from classroom import images
from classroom.reference import References

from engine.tests.support import SAMPLES

REFERENCES = References(SAMPLES)
PART5 = REFERENCES['casting_test/part5_small.ppm']


class Made:
    """A reference image of width x height whose values and exact values
    are given (the exact ones by pixel and channel; the truncation of the
    value otherwise), for comparing with by hand."""

    name, image = 'made', b''

    def __init__(self, width, height, values, exact=None):
        self.width, self.height = width, height
        self._values, self._exact = values, exact or {}

    def values(self):
        return self._values

    def exact(self, pixel, channel):
        return self._exact.get((pixel, channel), self._values[3 * pixel + channel] + 0.5)


def p3(width, height, values, header=None):
    """Return a P3 image's text, r g b a line, as students write it."""
    head = 'P3\n%d %d\n255\n' % (width, height) if header is None else header
    return head + ''.join('%d %d %d\n' % tuple(values[i:i + 3])
                          for i in range(0, len(values), 3))


class TestImages(unittest.TestCase):
    """judge_image: None when the image is the course's within rounding,
    else what differs, in one line."""

    def test_the_course_s_images_pass_in_any_layout(self):
        for name, reference in REFERENCES.items():
            with self.subTest(image=name):
                text = reference.image.decode('ascii')
                self.assertIsNone(images.judge_image(text, reference))
                values = reference.values()
                self.assertIsNone(images.judge_image(
                    p3(reference.width, reference.height, values), reference))

    def test_the_reference_s_exact_values_truncate_to_its_pixels(self):
        # The teaching cast_ray's colours, truncated, are the course's
        # images: checked on every pixel of the small ones and on a random
        # sample of the large ones.
        rng = random.Random(19)
        for name, reference in REFERENCES.items():
            count = reference.width * reference.height
            pixels = range(count) if count <= 3072 else rng.sample(range(count), 300)
            with self.subTest(image=name):
                for pixel in pixels:
                    for channel in range(3):
                        exact = reference.exact(pixel, channel)
                        self.assertEqual(min(255, max(0, int(exact))) if exact < 255 else 255,
                                         reference.values()[3 * pixel + channel])

    def test_within_rounding(self):
        cases = [
            (202.6329, 203, False),        # rounded: 202.6 truncates to 202
            (202.6329, 201, False),        # two levels from 202.6 + 1
            (202.0000000001, 201, True),   # just above 202: another order gives 201.99..
            (201.9999999999, 202, True),   # just below 202: another order gives 202.00..
            (202.1, 201, False),           # 0.1 above: no order of the sums gets there
            (255.0, 254, True),            # exactly the cap
            (300.0, 254, False),           # far above the cap: 255, nothing else
            (0.0000000001, 1, False),      # above 0 by a hair: 0; 1 is no rounding of it
            (float('nan'), 1, False),
        ]
        for exact, got, allowed in cases:
            with self.subTest(exact=exact, got=got):
                self.assertEqual(images.within_rounding(exact, got), allowed)

    def test_one_level_off_passes_only_within_rounding_of_an_integer(self):
        values = [10, 20, 30] * 4
        # Pixel 1's green is 20 where the exact value is 20.0000000001: 19
        # is what another order of the same sums may truncate it to.
        reference = Made(2, 2, values, {(1, 1): 20.0000000001})
        self.assertIsNone(images.judge_image(p3(2, 2, [10, 20, 30, 10, 19, 30] + values[6:]),
                                             reference))
        # Pixel 2's blue off by one where the exact value is 30.5: rounded.
        found = images.judge_image(p3(2, 2, values[:6] + [10, 20, 31] + values[9:]),
                                   reference)
        self.assertEqual(found.message, '1 of 4 pixels differ, largest difference 1; (0, 1): '
                                        'got 10 20 31, expected 10 20 30; (0, 1) blue is 31 '
                                        'where the exact value, 30.5000, truncates to 30 '
                                        '(rounded instead of truncated?)')
        self.assertEqual(found.worst, [(0, 1)])

    def test_the_pixels_that_differ_most_are_named(self):
        values = [100] * 12
        made = [101, 100, 100, 100, 100, 160, 100, 100, 100, 30, 100, 100]
        found = images.judge_image(p3(2, 2, made), Made(2, 2, values))
        # (0, 1) is the same; the worst is (1, 1) by 70, then (1, 0) by 60,
        # then (0, 0) by 1: not in scan order.
        self.assertEqual(found.worst, [(1, 1), (1, 0), (0, 0)])
        self.assertTrue(found.message.startswith('3 of 4 pixels differ, largest difference 70; '
                                                 '(1, 1): got 30 100 100, expected 100 100 100'),
                        found.message)

    def test_a_header_that_is_wrong_still_lets_the_pixels_be_compared(self):
        values = PART5.values()
        cases = [
            # the width and height as floats, the pixels right
            ('P3\n20.0 20.0\n255\n', 'the P3 header says "20.0 20.0 255", expected 20 20 255'),
            # no maximum value: the pixels start a word earlier, still read
            ('P3\n20 20\n', 'the P3 header says "20 20", expected 20 20 255'),
            ('P3\n', 'the P3 header says nothing, expected 20 20 255'),
            ('', 'the image does not start with P3 (no P3 header)'),
            # what a module prints as it is imported, before the image
            ('loading vector_math\nP3\n20 20\n255\n',
             'it printed "loading vector_math" before the image'),
        ]
        for header, message in cases:
            with self.subTest(header=header):
                found = images.judge_image(p3(20, 20, values, header), PART5)
                self.assertEqual(found.message, message)
                self.assertTrue(found.form)
                self.assertEqual(found.values, bytes(values))

    def test_an_image_moved_by_a_pixel_or_upside_down_is_named(self):
        values, width = PART5.values(), 20
        rows = [values[3 * width * r:3 * width * (r + 1)] for r in range(20)]
        left = [v for row in rows for v in row[3:] + row[-3:]]  # each row from its second pixel
        up = [v for row in rows[1:] + rows[-1:] for v in row]
        flipped = [v for row in rows[::-1] for v in row]
        for made, said in ((left, "the image is the course's moved one pixel left"),
                           (up, "the image is the course's moved one row up"),
                           (flipped, "the image is the course's upside down")):
            with self.subTest(said=said):
                found = images.judge_image(p3(20, 20, made), PART5)
                self.assertTrue(found.message.startswith(said), found.message)

    def test_an_image_of_another_size_is_named(self):
        found = images.judge_image('P3\n1024 768\n255\n0 0 0\n', REFERENCES[
            'casting_test/part5.ppm'])
        self.assertEqual(found.message, 'the image is 1024 x 768, expected 512 x 384')
        found = images.judge_image(p3(20, 20, PART5.values()[:-3]), PART5)
        self.assertEqual(found.message, '1197 numbers after the header, expected 1200 '
                                        '(20 x 20 pixels)')

    def test_words_that_are_not_whole_numbers(self):
        values = [0, 0, 0] * 3 + [255, 255, 255]
        text = 'P3\n2 2\n255\n0.0 0 0\n0 0 0\n0 0 0\nbob 255 255\n'
        found = images.judge_image(text, Made(2, 2, values))
        self.assertEqual(found.message.split('; ')[0],
                         'the image holds words that are not whole numbers ("0.0 bob")')
