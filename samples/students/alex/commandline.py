from data import *

def get_numbers(argv, flag, defaults):
    if flag not in argv:
        return defaults
    start = argv.index(flag) + 1
    values = []
    for k in range(len(defaults)):
        try:
            values.append(float(argv[start + k]))
        except (ValueError, IndexError):
            values.append(defaults[k])
    return values

def read_spheres(file):
    spheres = []
    line_number = 0
    for line in file:
        line_number += 1
        try:
            n = [float(word) for word in line.split()]
            if len(n) != 11:
                raise ValueError
            spheres.append(Sphere(Point(n[0], n[1], n[2]), n[3], Color(n[4], n[5], n[6]),
                                  Finish(n[7], n[8], n[9], n[10])))
        except ValueError:
            print('malformed sphere on line', line_number, '... skipping')
    return spheres
