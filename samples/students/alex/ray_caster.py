import sys
from data import *
from commandline import *
from cast import *

USAGE = ('usage: python ray_caster.py <filename> [-eye x y z] '
         '[-view min_x max_x min_y max_y width height] [-light x y z r g b] '
         '[-ambient r g b]')

def main(argv):
    if len(argv) < 2:
        print(USAGE)
        exit()
    try:
        file = open(argv[1], 'r')
    except IOError:
        print('cannot open', argv[1])
        exit()
    spheres = read_spheres(file)
    file.close()
    eye = get_numbers(argv, '-eye', [0.0, 0.0, -14.0])
    view = get_numbers(argv, '-view', [-10.0, 10.0, -7.5, 7.5, 512, 384])
    light = get_numbers(argv, '-light', [-100.0, 100.0, -100.0, 1.5, 1.5, 1.5])
    ambient = get_numbers(argv, '-ambient', [1.0, 1.0, 1.0])
    width, height = int(view[4]), int(view[5])
    saved = sys.stdout
    sys.stdout = open('image.ppm', 'w')
    print('P3')
    print(width, height)
    print(255)
    cast_all_rays(view[0], view[1], view[2], view[3], width, height,
                  Point(eye[0], eye[1], eye[2]), spheres, Color(ambient[0], ambient[1], ambient[2]),
                  Light(Point(light[0], light[1], light[2]), Color(light[3], light[4], light[5])))
    sys.stdout.close()
    sys.stdout = saved

if __name__ == '__main__':
    main(sys.argv)
