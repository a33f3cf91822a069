"""The pictures of an image that differs: the student's image, the course's,
and where they differ (the course's faded to grey, each differing pixel
red, darker for a larger difference), as PNG files; and the command that
explains, step by step, how the project makes a pixel of the course's.

    write_pictures(differs, reference, folder, stem) -> {kind: path}
    explain_command(reference_name)                  -> ray_caster.py's words
"""

import os

from engine import image, ppm

from . import contract
from .reference import SETTINGS

# The pictures of a failing image: file name endings, by kind.
KINDS = {'made': '-made.png', 'difference': '.png'}


def write_png(path, width, height, values):
    """Write values (r, g, b bytes, top row first) as a PNG file at path;
    raise OSError or image.ImageError when it cannot be written."""
    temporary = path + '.tmp'
    with open(temporary, 'wb') as stream:
        picture = image.PictureWriter(stream, width, height, 'png')
        picture.write(values)
        picture.close()
    os.replace(temporary, path)


def write_pictures(differs, reference, folder, stem):
    """Write the student's image and the difference picture of an image
    that differs (an images.Differs whose values could be read) into
    folder as stem-made.png and stem.png; return {kind: path}."""
    os.makedirs(folder, exist_ok=True)
    expected = bytes(reference.values())
    paths = {kind: os.path.join(folder, stem + ending) for kind, ending in KINDS.items()}
    write_png(paths['made'], differs.width, differs.height, differs.values)
    write_png(paths['difference'], differs.width, differs.height,
              ppm.difference_pixels(expected, differs.values))
    return paths


def write_reference(reference, folder):
    """Write the course's image as a PNG into folder once; return its path."""
    path = os.path.join(folder, slug(reference.name) + '.png')
    if not os.path.exists(path):
        os.makedirs(folder, exist_ok=True)
        write_png(path, reference.width, reference.height, bytes(reference.values()))
    return path


def slug(text):
    """Return a file name for a check or an image: its letters and digits,
    the rest dashes, lower case."""
    return '-'.join(''.join(c if c.isalnum() else ' ' for c in text).split()).lower()


def explain_command(reference_name):
    """Return the words after 'python ray_caster.py' that render the
    course's image reference_name with this project (so that --explain
    COLUMN ROW shows each step of a pixel), or None for an image this
    project does not make with ray_caster.py."""
    setting = SETTINGS.get(reference_name)
    if setting is None:
        return None
    words = [contract.SAMPLE + setting.scene]
    if setting.eye != contract.DEFAULT_EYE:
        words += ['-eye'] + _numbers(setting.eye)
    if setting.view == contract.SMALL_VIEW:
        words += ['-view'] + list(contract.SMALL_VIEW_WORDS)
    elif setting.view != contract.DEFAULT_VIEW:
        words += ['-view'] + _numbers(setting.view)
    if setting.light != contract.DEFAULT_LIGHT:
        words += ['-light'] + _numbers(setting.light[0] + setting.light[1])
    if setting.ambient != contract.DEFAULT_AMBIENT:
        words += ['-ambient'] + _numbers(setting.ambient)
    return words


def _numbers(values):
    """Return numbers as words that read back as themselves."""
    return ['%d' % v if isinstance(v, int) else repr(v) for v in values]
