"""--compare: two PPM images, compared as streams, block by block.

    python ray_caster.py --compare a.ppm b.ppm [-o difference.png]

compare_images says the first differing pixels as they are found, then
the size, the number of pixels that differ and the largest channel
difference, and with -o writes a picture of where they differ (see
ppm.compare). Memory stays within a block of pixels whatever the images'
size.
"""

import contextlib
import os
import stat

from commandline import shown

from . import image, ppm
from .messages import cannot
from .output import SameFile, image_kind, refuse_overwriting, replacing

# The exit codes of the compare mode: the images are the same, they differ,
# or they could not be compared (or the result not reported).
SAME, DIFFERENT, UNCOMPARED = 0, 1, 2

# What --compare says after the summary when the images differ.
EXPLAIN_HINT = ('how the renderer makes a pixel, step by step: python ray_caster.py '
                '<scene> [flags that made the image] --explain COLUMN ROW')


def compare_images(first, second, output, voice):
    """Compare the images first and second, saying the first differing
    pixels as they are found and then the result through voice (a
    messages.Voice), and writing the picture of where they differ to the
    file output unless it is None; return SAME, DIFFERENT or UNCOMPARED."""

    def report(column, row, pixel, other):
        if not voice.say('(%d, %d): %s has %d %d %d, %s has %d %d %d   [--explain %d %d]'
                         % ((column, row, shown(first)) + pixel + (shown(second),) + other
                            + (column, row))):
            raise _Unreported()

    try:
        with contextlib.ExitStack() as files:
            if output is not None:
                refuse_overwriting(output, [first, second])
            a, b = open_image(first, files), open_image(second, files)
            if (a.width, a.height) != (b.width, b.height):
                reported = voice.say('the sizes differ: %s is %d x %d, %s is %d x %d'
                                     % (shown(first), a.width, a.height,
                                        shown(second), b.width, b.height))
                return DIFFERENT if reported else UNCOMPARED
            if output is None:
                pixels, largest = ppm.compare(a, b, report=report)
            else:
                with replacing(output) as stream:
                    picture = image.PictureWriter(stream, a.width, a.height,
                                                  image_kind(output))
                    pixels, largest = ppm.compare(a, b, picture, report)
                    picture.close()
    except (SameFile, image.ImageError) as error:
        voice.warn(str(error))
        return UNCOMPARED
    except _Unreported:
        return UNCOMPARED
    except OSError as error:
        voice.warn(cannot('write', output, error))
        return UNCOMPARED
    if not voice.say(summary(a.width, a.height, pixels, largest)):
        return UNCOMPARED
    return SAME if pixels == 0 else DIFFERENT


def summary(width, height, pixels, largest):
    """Return the lines that end a comparison of images of width x height
    in which pixels differ, by largest at the most."""
    if pixels == 0:
        return 'identical: %d x %d' % (width, height)
    return ('%d x %d: %d pixel%s, largest channel difference %d\n%s'
            % (width, height, pixels, ' differs' if pixels == 1 else 's differ',
               largest, EXPLAIN_HINT))


def open_image(path, files):
    """Return a PpmReader of the file path, which files (an ExitStack)
    closes; raise image.ImageError (naming it) when it cannot be opened or
    read, or is not a PPM image."""
    try:
        stream = files.enter_context(open(path, 'rb'))
        status = os.fstat(stream.fileno())
    except (OSError, ValueError) as error:  # ValueError: "embedded null byte"
        raise image.ImageError(cannot('read', path, error)) from None
    size = status.st_size if stat.S_ISREG(status.st_mode) else None
    return ppm.PpmReader(stream, size, shown(path))


class _Unreported(OSError):
    """Standard output could not take the comparison's report."""
