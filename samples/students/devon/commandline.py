import sys
from data import *


def numbers_after(args, flag, default):
    if flag not in args:
        return default
    at = args.index(flag)
    found = []
    for i, d in enumerate(default):
        try:
            found.append(float(args[at + 1 + i]))
        except (IndexError, ValueError):
            found.append(d)
    return found


def spheres_in(name):
    spheres = []
    with open(name) as f:
        for number, line in enumerate(f, start=1):
            parts = line.split()
            try:
                v = list(map(float, parts))
                assert len(v) == 11
            except (ValueError, AssertionError):
                print("malformed sphere on line %d ... skipping" % number)
                continue
            spheres.append(Sphere(Point(*v[0:3]), v[3], Color(*v[4:7]), Finish(*v[7:11])))
    return spheres
