"""A large scene, made by a seeded generator: n small random spheres in
front of the default eye, and a floor sphere under them.

    python samples/large_scene.py N [FILE] [--seed S]   # FILE: standard output

The spheres' centres are uniform in the box x -10..10, y -7.5..7.5,
z 0..20 (in front of the default eye and view), their radius 5/sqrt(n), so
that whatever n they cover about the same share of the picture (n r**2
stays 25), each of its own colour. The floor is the first line: a sphere
of radius 10,000 whose top is the plane y = -10, below the box, which the
small spheres shade. The same n and seed give the same file, byte for
byte.

Key: n is the number of small spheres (the file has n + 1 lines).
"""

import random
import sys

# The floor: the first line of every scene made here.
FLOOR = '0 -10010 10 10000 0.8 0.8 0.7 0.2 0.4 0.5 0.05\n'

# The seed when none is given.
SEED = 101


def sphere_lines(count, seed=SEED):
    """Yield the count + 1 lines of the scene: the floor, then count small
    random spheres."""
    rng = random.Random(seed)
    radius = 5.0 / count ** 0.5 if count else 1.0
    yield FLOOR
    for _ in range(count):
        yield ('%.5f %.5f %.5f %.5f %.3f %.3f %.3f 0.2 0.4 0.5 0.05\n'
               % (rng.uniform(-10, 10), rng.uniform(-7.5, 7.5),
                  rng.uniform(0, 20), radius, rng.random(), rng.random(),
                  rng.random()))


def write_scene(stream, count, seed=SEED):
    """Write the scene of count small spheres to the text stream, a block
    of lines at a time."""
    lines = sphere_lines(count, seed)
    while True:
        block = [line for _, line in zip(range(1 << 14), lines)]
        if not block:
            return
        stream.write(''.join(block))


def main(argv):
    words = [word for word in argv if not word.startswith('--seed')]
    seed = SEED
    if '--seed' in argv:
        seed = int(argv[argv.index('--seed') + 1])
        words.remove(str(seed))
    if not words or not words[0].isdigit():
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    count = int(words[0])
    if len(words) > 1:
        with open(words[1], 'w') as stream:
            write_scene(stream, count, seed)
    else:
        write_scene(sys.stdout, count, seed)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
