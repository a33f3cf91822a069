"""The course's images the checks compare with, and what the grader knows
of each: the scene and the flags that make it, its values, and each
channel's exact value before truncation.

    references = References(samples)      (read whole at once)
    references['casting_test/part5_small.ppm'].values()  -> [r, g, b, ...]
    references[name].exact(pixel, channel)  -> 255 x the colour, a float

The exact values come from the project's teaching cast_ray (cast.py, on
the data classes), which makes every one of these images byte for byte:
a float whose error is some 1e-13, far inside images.NEAR. They are asked
for only where a student's channel is one level off, a pixel at a time.

Every file is read when References is made, before any student's code
runs, so that nothing a check writes can change what it is compared with.
"""

import collections
import os

from . import contract

# What makes an image: the scene file (in the samples), the view (min_x,
# max_x, min_y, max_y, width, height), the eye, the light ((x, y, z), (r,
# g, b)) and the ambient colour.
Setting = collections.namedtuple('Setting', 'scene view eye light ambient')

_SMALL_64X48 = (-10.0, 10.0, -7.5, 7.5, 64, 48)


def _default(scene, view):
    """Return the Setting of scene at view with every other default."""
    return Setting(scene, view, contract.DEFAULT_EYE, contract.DEFAULT_LIGHT,
                   contract.DEFAULT_AMBIENT)


SETTINGS = dict(
    [('casting_test/part%d_small.ppm' % part, _default(contract.part_scene(part),
                                                       contract.SMALL_VIEW))
     for part in range(1, 6)]
    + [('casting_test/part5.ppm', _default(contract.part_scene(5), contract.DEFAULT_VIEW)),
       ('grading/sphere_64x48.ppm', _default('sphere.in', _SMALL_64X48)),
       ('grading/sphere_light_ambient_64x48.ppm',
        Setting('sphere.in', _SMALL_64X48, contract.DEFAULT_EYE,
                ((-100.0, 100.0, -100.0), (0.8, 1.5, 0.8)), (0.2, 1.0, 0.2)))])


class References(dict):
    """Every reference image by name (the keys of SETTINGS), read from the
    samples folder; raise OSError when one cannot be read."""

    def __init__(self, samples):
        super().__init__()
        for name, setting in SETTINGS.items():
            self[name] = Reference(name, setting, _read(samples, name),
                                   _read(samples, setting.scene))


def _read(samples, name):
    """Return the bytes of a file of the samples; raise OSError."""
    with open(os.path.join(samples, *name.split('/')), 'rb') as stream:
        return stream.read()


class Reference:
    """One reference image: its name, width and height, its values, and
    each channel's exact value."""

    def __init__(self, name, setting, image, scene):
        self.name, self.setting = name, setting
        self.width, self.height = setting.view[4], setting.view[5]
        self.image, self.scene = image, scene
        self._values, self._colours, self._objects = None, {}, None

    def values(self):
        """Return the image's r, g, b values, top left first."""
        if self._values is None:
            self._values = [int(word) for word in self.image.split()[4:]]
        return self._values

    def exact(self, pixel, channel):
        """Return 255 x the channel of the colour cast_ray gives pixel
        (counted from 0 at the top left, row by row) before truncation."""
        if pixel not in self._colours:
            colour = self._cast(pixel % self.width, pixel // self.width)
            self._colours[pixel] = (colour.r, colour.g, colour.b)
        return self._colours[pixel][channel] * 255

    def _cast(self, column, row):
        """Return the teaching cast_ray's Color of a pixel (the ray from the
        eye through min_x + column dx, max_y - row dy on the view)."""
        import cast
        from data import Point, Vector, Ray
        eye, spheres, ambient, light = self._scene_objects()
        min_x, max_x, min_y, max_y, width, height = self.setting.view
        x = min_x + column * ((max_x - min_x) / width)
        y = max_y - row * ((max_y - min_y) / height)
        ray = Ray(eye, Vector(x - eye.x, y - eye.y, 0.0 - eye.z))
        return cast.cast_ray(ray, spheres, ambient, light, Point(eye.x, eye.y, eye.z))

    def _scene_objects(self):
        """Return (eye, spheres, ambient, light) as the teaching path's
        objects, made once."""
        if self._objects is None:
            from data import Color, Finish, Light, Point, Sphere
            spheres = []
            for line in self.scene.decode('ascii').splitlines():
                n = [float(word) for word in line.split()]
                spheres.append(Sphere(Point(*n[0:3]), n[3], Color(*n[4:7]), Finish(*n[7:11])))
            (at, colour), setting = self.setting.light, self.setting
            self._objects = (Point(*setting.eye), spheres, Color(*setting.ambient),
                             Light(Point(*at), Color(*colour)))
        return self._objects
