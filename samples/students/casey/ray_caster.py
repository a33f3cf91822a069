import sys
from data import Point, Color, Light
from commandline import USAGE, parse_flags, parse_spheres
from cast import cast_all_rays


def main(argv):
    if len(argv) < 2:
        print(USAGE)
        sys.exit(1)
    try:
        with open(argv[1]) as scene:
            lines = scene.readlines()
    except IOError as error:
        print('ray_caster: cannot open %s: %s' % (argv[1], error.strerror))
        sys.exit(1)
    spheres, messages = parse_spheres(lines)
    for message in messages:
        print(message)
    s = parse_flags(argv[2:])
    min_x, max_x, min_y, max_y, width, height = s['-view']
    width, height = int(width), int(height)
    light = Light(Point(*s['-light'][:3]), Color(*s['-light'][3:]))
    with open('image.ppm', 'w') as image:
        image.write('P3\n%d %d\n255\n' % (width, height))
        cast_all_rays(min_x, max_x, min_y, max_y, width, height, Point(*s['-eye']), spheres,
                      Color(*s['-ambient']), light, image)


if __name__ == '__main__':
    main(sys.argv)
