"""A large scene, made by a seeded generator: n small random spheres in
front of the default eye, and a floor sphere under them.

    python samples/large_scene.py N [FILE] [--seed S] [--radius R]   # FILE: standard output

The spheres' centres are uniform in the box x -10..10, y -7.5..7.5,
z 0..20 (in front of the default eye and view), their radius 5/sqrt(n), so
that whatever n they cover about the same share of the picture (n r**2
stays 25), each of its own colour; with --radius, R whatever n, so that
the cloud grows denser with n (a deep scene: at R 0.1 and n 10**5, the
spheres' screen boxes pile six deep on average). The floor is the first line: a sphere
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


def sphere_lines(count, seed=SEED, radius=None):
    """Yield the count + 1 lines of the scene: the floor, then count small
    random spheres (of this radius; by default 5 / sqrt(count))."""
    rng = random.Random(seed)
    if radius is None:
        radius = 5.0 / count ** 0.5 if count else 1.0
    yield FLOOR
    for _ in range(count):
        yield ('%.5f %.5f %.5f %.5f %.3f %.3f %.3f 0.2 0.4 0.5 0.05\n'
               % (rng.uniform(-10, 10), rng.uniform(-7.5, 7.5),
                  rng.uniform(0, 20), radius, rng.random(), rng.random(),
                  rng.random()))


def write_scene(stream, count, seed=SEED, radius=None):
    """Write the scene of count small spheres (of this radius) to the text
    stream, a block of lines at a time."""
    lines = sphere_lines(count, seed, radius)
    while True:
        block = [line for _, line in zip(range(1 << 14), lines)]
        if not block:
            return
        stream.write(''.join(block))


def main(argv):
    words, options = [], {'--seed': SEED, '--radius': None}
    argv = list(argv)
    while argv:
        word = argv.pop(0)
        if word in options:
            try:
                options[word] = (int if word == '--seed' else float)(argv.pop(0))
            except (IndexError, ValueError):
                words = []
                break
        else:
            words.append(word)
    radius = options['--radius']
    if (not words or not words[0].isdigit() or len(words) > 2
            or radius is not None and not 0.0 < radius < float('inf')):
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    count, seed = int(words[0]), options['--seed']
    if len(words) > 1:
        with open(words[1], 'w') as stream:
            write_scene(stream, count, seed, radius)
    else:
        write_scene(sys.stdout, count, seed, radius)
    return 0

if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
