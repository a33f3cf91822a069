"""Reading the command line and the scene file."""
from data import Point, Sphere, Color, Finish, Light

USAGE = ('usage: python ray_caster.py <filename> [-eye x y z] '
         '[-view min_x max_x min_y max_y width height] [-light x y z r g b] [-ambient r g b]')

FLAGS = {'-eye': [0.0, 0.0, -14.0],
         '-view': [-10.0, 10.0, -7.5, 7.5, 512.0, 384.0],
         '-light': [-100.0, 100.0, -100.0, 1.5, 1.5, 1.5],
         '-ambient': [1.0, 1.0, 1.0]}


def parse_flags(args):
    settings = {flag: list(values) for flag, values in FLAGS.items()}
    i = 0
    while i < len(args):
        if args[i] in settings:
            values = settings[args[i]]
            for k in range(len(values)):
                if i + 1 + k < len(args):
                    try:
                        values[k] = float(args[i + 1 + k])
                    except ValueError:
                        pass
            i += len(values)
        i += 1
    return settings


def parse_spheres(lines):
    spheres, messages = [], []
    for number, line in enumerate(lines, 1):
        words = line.split()
        try:
            if len(words) != 11:
                raise ValueError('wrong count')
            n = [float(w) for w in words]
        except ValueError:
            messages.append('malformed sphere on line %d ... skipping' % number)
            continue
        spheres.append(Sphere(Point(n[0], n[1], n[2]), n[3], Color(n[4], n[5], n[6]),
                              Finish(n[7], n[8], n[9], n[10])))
    return spheres, messages
