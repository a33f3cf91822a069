"""Benchmark: how fast the ray caster renders, measured in one run.

    python samples/bench.py            # everything (about eight minutes)
    python samples/bench.py --quick    # one repetition, no 4096x3072 run
    python samples/bench.py --class [N]  # grade.py on a class of N students (100)

Prints Markdown tables:
1. whole processes at the default 512x384: `python ray_caster.py SCENE` for
   the course scenes; then on sphere.in, taking turns, the program with one
   process a core and with one process, samples/textbook.py (a textbook
   ray caster, written as the fastest public solutions are) and the
   teaching path (cast_all_rays on cast_ray), with the ratios;
2. growth: scenes of 1,000 to 1,000,000 small random spheres in front of
   the eye and a floor, made by samples/large_scene.py (radius shrinking as
   1/sqrt(n), so that they cover about the same share of the picture), with
   parsing the file, building the plan (the kinds of sphere, screen bins,
   light buffer) and casting the rays timed apart, in this process (and,
   as the program does, its workers), and the spheres a primary ray tests
   and a shadow ray tries on average (counted in one process);
3. large scenes as whole processes, taking turns with bunny_large.in:
   seconds, the times bunny_large's, and the peak memory of the program
   and its workers together (proportional set size, where the system
   tells it: a page they share counts once) and of its largest process;
4. the plan's choice of culling for the course scenes and generated ones,
   among them samples/large_scene.py's dense clouds (--radius 0.1, 10,000
   to 300,000 spheres): the boxes' mean depth, whether the nearer spheres
   hide the farther, and, each way, the spheres a primary ray tests and
   the seconds to build and cast, taking turns;
5. peak memory of a 4096x3072 render of sphere.in.
With --class, instead: grade.py on a class folder of N correct students
(copies of this project's modules), one whole process, every core.
Each time is the median of the repetitions. Nothing here is asserted: the
numbers are for reading (README keeps a copy with the machine named).
"""

import contextlib
import csv
import math
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SAMPLES = os.path.join(ROOT, 'samples')
sys.path.insert(0, ROOT)

import large_scene  # noqa: E402  (samples/, beside this file)
from engine import culling  # noqa: E402  (after the path is set)
from engine.image import P3_TEXT  # noqa: E402
from engine.processes import available_cores  # noqa: E402
from engine.render import ScenePlan, cast_chunks  # noqa: E402
from engine.scene import Scene, load_scene  # noqa: E402

COURSE_SCENES = ('sphere.in', 'bunny_small.in', 'bunny_large.in', 'dragon.in')
PIXELS = 512 * 384

# The teaching path in a process of its own, as the fast one runs.
TEACHING = '''
import sys
sys.path.insert(0, %r)
import cast
from data import Color, Light, Point
from engine.scene import load_scene
spheres = list(load_scene(sys.argv[1], print))
with open('image.ppm', 'w') as out:
    cast.cast_all_rays(-10.0, 10.0, -7.5, 7.5, 512, 384, Point(0.0, 0.0, -14.0),
                       spheres, Color(1.0, 1.0, 1.0),
                       Light(Point(-100.0, 100.0, -100.0), Color(1.5, 1.5, 1.5)),
                       out)
''' % ROOT


def timed_run(argv, directory):
    """Run argv in directory; return its wall-clock seconds."""
    start = time.perf_counter()
    subprocess.run(argv, cwd=directory, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def median_run(argv, directory, repeat):
    """Return the median seconds of repeat runs of argv."""
    return statistics.median(timed_run(argv, directory) for _ in range(repeat))


def whole_process_table(directory, repeat):
    """Print the course scenes' whole-process times, then sphere.in's
    against its baselines.

    On sphere.in the program with two processes and with one, the textbook
    ray caster (samples/textbook.py) and the teaching path take turns, so
    that a change in the machine's load touches all alike: the ratios are
    the numbers to read."""
    program = [sys.executable, os.path.join(ROOT, 'ray_caster.py')]
    sphere = os.path.join(SAMPLES, 'sphere.in')
    contenders = [
        ('this program (one process a core)', program + [sphere]),
        ('this program, one process (`-j 1`)', program + [sphere, '-j', '1']),
        ('samples/textbook.py', [sys.executable, os.path.join(SAMPLES, 'textbook.py'),
                                 sphere]),
        ('the teaching path (cast_all_rays)', [sys.executable, '-c', TEACHING, sphere]),
    ]
    runs = {name: [] for name, _ in contenders}
    for _ in range(repeat):
        for name, argv in contenders:
            runs[name].append(timed_run(argv, directory))
    seconds = {name: statistics.median(times) for name, times in runs.items()}
    print('| scene | spheres | pixels | seconds | pixels/s |')
    print('|---|---|---|---|---|')
    for name in COURSE_SCENES:
        scene = os.path.join(SAMPLES, name)
        took = (seconds[contenders[0][0]] if name == 'sphere.in' else
                median_run(program + [scene], directory, repeat))
        spheres = len(load_scene(scene, print))
        print('| %s | %d | %d | %.2f | %.0f |'
              % (name, spheres, PIXELS, took, PIXELS / took))
    print()
    fastest = seconds[contenders[0][0]]
    print('| sphere.in, 512x384 | seconds | its time / this program\'s |')
    print('|---|---|---|')
    for name, _ in contenders:
        print('| %s | %.2f | %.1fx |' % (name, seconds[name], seconds[name] / fastest))


def random_scene(path, count):
    """Write samples/large_scene.py's scene of count small random spheres
    and a floor to path."""
    with open(path, 'w') as scene:
        large_scene.write_scene(scene, count)


# The sizes of the growth table, and of the large scenes run whole.
GROWTH = (1000, 10000, 100000, 1000000)
LARGE = (100000, 1000000)


def default_plan(spheres, jobs=None):
    """Return the plan of spheres at the default view, eye, ambient and
    light, built by jobs processes (None: one a core)."""
    return ScenePlan(Scene((-10.0, 10.0, -7.5, 7.5, 512, 384), 0.0, (0.0, 0.0, -14.0),
                           spheres, (1.0, 1.0, 1.0), (-100.0, 100.0, -100.0, 1.5, 1.5, 1.5)),
                     jobs=jobs)


def build_and_cast_seconds(spheres, jobs=None):
    """Return the seconds to build the plan of spheres at 512x384 (compile
    the spheres, screen bins, light buffer) and to cast its rays, with
    jobs processes (None: one a core), as the program builds and casts."""
    start = time.perf_counter()
    plan = default_plan(spheres, jobs)
    built = time.perf_counter()
    for _ in cast_chunks(plan, P3_TEXT, jobs):
        pass
    return built - start, time.perf_counter() - built


# The scenes of the hiding table: the course's, then samples/large_scene.py's
# (count, radius: None for its shrinking radius).
HIDING_SCENES = COURSE_SCENES + ((100000, None), (10000, 0.1), (100000, 0.1), (300000, 0.1))


@contextlib.contextmanager
def hiding_above(deep):
    """Let the plans made in the body hide spheres where the boxes pile
    more than deep deep (culling.DEEP: 0 always, inf never)."""
    chosen, culling.DEEP = culling.DEEP, deep
    try:
        yield
    finally:
        culling.DEEP = chosen


def held_per_pixel(plan):
    """Return the mean number of spheres a pixel's list holds: the spheres
    its primary ray tests."""
    return sum(len(pixel) for pixels in plan.bins.rows(0, plan.height)
               for pixel in pixels if pixel) / (plan.width * plan.height)


def hiding_table(directory, repeat):
    """Print, for the course scenes and generated ones, the plan's choice
    (culling.ScreenBins: whether the nearer spheres hide the farther, by
    the boxes' mean depth), and, for each way, the spheres a primary ray
    tests and the seconds to build and cast (medians, in this process and
    its workers, taking turns)."""
    print('| scene | spheres | boxes\' mean depth | the plan hides | '
          'spheres a primary ray tests, every sphere its box holds / hidden | '
          'build + cast seconds, every sphere / hidden | hidden / every sphere |')
    print('|---|---|---|---|---|---|---|')
    for scene in HIDING_SCENES:
        if isinstance(scene, str):
            name, path = scene, os.path.join(SAMPLES, scene)
        else:
            count, radius = scene
            name = 'large_scene.py %d%s' % (count, '' if radius is None else
                                             ' --radius %g' % radius)
            path = os.path.join(directory, 'random%d-%s.in' % scene)
            if not os.path.exists(path):
                with open(path, 'w') as made:
                    large_scene.write_scene(made, count, radius=radius)
        spheres = load_scene(path, print, available_cores())
        chosen = default_plan(spheres).bins
        boxes = chosen.boxes
        mean_depth = sum((i1 - i0 + 1) * (j1 - j0 + 1)
                         for _, i0, i1, j0, j1 in boxes) / PIXELS
        held, seconds = {}, {}
        for way, deep in (('every', math.inf), ('hidden', 0)):
            with hiding_above(deep):
                held[way] = held_per_pixel(default_plan(spheres))
                seconds[way] = []
        for _ in range(repeat):
            for way, deep in (('every', math.inf), ('hidden', 0)):
                with hiding_above(deep):
                    seconds[way].append(sum(build_and_cast_seconds(spheres)))
        every, hidden = (statistics.median(seconds[way]) for way in ('every', 'hidden'))
        print('| {} | {:,} | {:.2f} | {} | {:.2f} / {:.2f} | {:.2f} / {:.2f} | {:.2f} |'.format(
            name, len(spheres), mean_depth, 'yes' if chosen.hiding else 'no',
            held['every'], held['hidden'], every, hidden, hidden / every))


def per_ray(spheres):
    """Return (the spheres a primary ray tests, the spheres a shadow ray
    tries) on average at the default view: the lengths of the lists the
    bins and the light buffer give, counted in one process."""
    primary = held_per_pixel(default_plan(spheres, 1))
    plan = default_plan(spheres, 1)
    counts = [0, 0]
    buffer = plan.light_buffer
    if buffer is not None:
        ask = buffer.candidates

        def counted(x, y, z):
            groups = ask(x, y, z)
            counts[0] += 1
            counts[1] += len(plan.shadow) if groups is None else sum(map(len, groups))
            return groups
        buffer.candidates = counted
    for _ in cast_chunks(plan, P3_TEXT, 1):
        pass
    return primary, counts[1] / max(1, counts[0])


def growth_table(directory, repeat):
    """Print parse, build and cast times for generated scenes of growing
    size, and the spheres a primary and a shadow ray try."""
    print('| spheres | parse seconds | build seconds | cast seconds '
          '| cast / cast at 1,000 | spheres a primary ray tests | a shadow ray tries |')
    print('|---|---|---|---|---|---|---|')
    first = None
    for count in GROWTH:
        path = os.path.join(directory, 'random%d.in' % count)
        if not os.path.exists(path):
            random_scene(path, count)
        start = time.perf_counter()
        spheres = load_scene(path, print, available_cores())  # (as the program reads it)
        parse = time.perf_counter() - start
        repeats = repeat if count < 10 ** 6 else 1  # a million: once
        runs = [build_and_cast_seconds(spheres) for _ in range(repeats)]
        build = statistics.median(run[0] for run in runs)
        cast = statistics.median(run[1] for run in runs)
        first = first or cast
        primary, shadow = per_ray(spheres)
        print('| {:,} | {:.2f} | {:.2f} | {:.2f} | {:.1f}x | {:.2f} | {:.2f} |'.format(
            count, parse, build, cast, cast / first, primary, shadow))


def tree_memory(pid):
    """Return (proportional set size summed, resident size of the largest)
    in kilobytes of the process pid and its descendants, as Linux's /proc
    tells them; None where it does not."""
    try:
        names = [name for name in os.listdir('/proc') if name.isdigit()]
    except OSError:
        return None
    children = {}
    for name in names:
        try:
            with open('/proc/%s/stat' % name) as stat:
                parent = int(stat.read().rsplit(')', 1)[1].split()[1])
        except (OSError, IndexError, ValueError):
            continue  # it has just ended
        children.setdefault(parent, []).append(int(name))
    tree, total, largest = [pid], 0, 0
    for process in tree:
        tree.extend(children.get(process, []))
        fields = {}
        try:
            with open('/proc/%d/smaps_rollup' % process) as rollup:
                for line in rollup:
                    key, _, rest = line.partition(':')
                    fields[key] = rest.split()[0] if rest.split() else '0'
        except OSError:
            continue  # it has just ended
        total += int(fields.get('Pss', 0))
        largest = max(largest, int(fields.get('Rss', 0)))
    return total, largest


def measured_run(argv, directory):
    """Run argv in directory; return (wall seconds, peak summed PSS in
    MB or None, peak RSS of its largest process in MB), sampling the
    memory every 20 ms (ru_maxrss gives the largest where /proc does not
    tell)."""
    start = time.perf_counter()
    process = subprocess.Popen(argv, cwd=directory, stdout=subprocess.DEVNULL)
    together, largest = None, 0
    while process.poll() is None:
        memory = tree_memory(process.pid)
        if memory is not None:
            together = max(together or 0, memory[0])
            largest = max(largest, memory[1])
        time.sleep(0.02)
    seconds = time.perf_counter() - start
    if process.returncode:
        raise subprocess.CalledProcessError(process.returncode, argv)
    if together is None:  # no /proc: the largest of every child so far
        largest = resource_peak()
    return seconds, together and together / 1024, largest / 1024


def resource_peak():
    """Return the largest peak resident size, in KB, of the children
    waited for (0 where the resource module is not there)."""
    try:
        import resource
    except ImportError:
        return 0
    return resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss


def large_table(directory, repeat):
    """Print the large scenes as whole processes, each run taking turns
    with bunny_large.in (so that the machine's load touches both alike):
    median seconds, the median of the ratios, and the peak memory of a run
    of its own (sampling /proc every 20 ms takes a share of the cores the
    timed runs need)."""
    program = [sys.executable, os.path.join(ROOT, 'ray_caster.py')]
    bunny = program + [os.path.join(SAMPLES, 'bunny_large.in')]
    print('| scene | spheres | seconds | its time / bunny_large\'s '
          '| peak memory, program and workers | peak memory, largest process |')
    print('|---|---|---|---|---|---|')
    bunny_seconds = []
    for count in LARGE:
        path = os.path.join(directory, 'random%d.in' % count)
        if not os.path.exists(path):
            random_scene(path, count)
        runs, ratios = [], []
        for _ in range(repeat):
            bunny_seconds.append(timed_run(bunny, directory))
            runs.append(timed_run(program + [path], directory))
            ratios.append(runs[-1] / bunny_seconds[-1])
        _, together, largest = measured_run(program + [path], directory)
        print('| large_scene.py %s | %s | %.2f | %.1fx | %s | %.0f MB |'
              % (count, format(count + 1, ','), statistics.median(runs),
                 statistics.median(ratios),
                 '%.0f MB' % together if together is not None else 'not told', largest))
    print('| bunny_large.in | 8,171 | %.2f | 1.0x | | |' % statistics.median(bunny_seconds))


# Runs ray_caster.py and prints the largest peak memory of it and its
# workers, in kilobytes (Linux reports ru_maxrss in kilobytes).
MEASURE_MEMORY = '''
import resource, subprocess, sys
subprocess.run(sys.argv[1:], check=True)
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
'''


def memory_table(directory):
    """Print the peak memory of a 4096x3072 render of sphere.in."""
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, '-c', MEASURE_MEMORY, sys.executable,
         os.path.join(ROOT, 'ray_caster.py'), os.path.join(SAMPLES, 'sphere.in'),
         '-view', '-10', '10', '-7.5', '7.5', '4096', '3072'],
        cwd=directory, check=True, stdout=subprocess.PIPE, text=True)
    seconds = time.perf_counter() - start
    peak = int(done.stdout.split()[-1]) / 1024
    print('| render | seconds | peak memory of the largest process |')
    print('|---|---|---|')
    print('| sphere.in at 4096x3072 | %.1f | %.0f MB |' % (seconds, peak))


def class_table(directory, students):
    """Time grade.py on a class of that many students, each a copy of
    this project's modules."""
    names = [name for name in os.listdir(ROOT) if name.endswith('.py')]
    folder = os.path.join(directory, 'class')
    for number in range(students):
        student = os.path.join(folder, 'student%03d' % number)
        os.makedirs(student)
        for name in names:
            shutil.copyfile(os.path.join(ROOT, name), os.path.join(student, name))
        shutil.copytree(os.path.join(ROOT, 'engine'), os.path.join(student, 'engine'),
                        ignore=shutil.ignore_patterns('__pycache__', 'tests'))
    grades = os.path.join(directory, 'grades')
    start = time.perf_counter()
    done = subprocess.run([sys.executable, '-m', 'classroom.grade', folder,
                           '-o', grades], cwd=ROOT, stdout=subprocess.PIPE,
                          universal_newlines=True)
    seconds = time.perf_counter() - start
    last = done.stdout.strip().splitlines()[-1].split(';')[0]
    print('| students | checks each | seconds | seconds a student | the grader said |')
    print('|---|---|---|---|---|')
    with open(os.path.join(grades, 'gradebook.csv'), newline='', encoding='utf-8-sig') as book:
        checks = next(csv.reader(book)).index('part 1') - 1  # after student, before parts
    each = seconds / students
    print('| %d | %d | %.0f | %.2f | %s |' % (students, checks, seconds, each, last))


def main():
    if '--class' in sys.argv[1:]:
        after = sys.argv[sys.argv.index('--class') + 1:]
        students = int(after[0]) if after and after[0].isdigit() else 100
        print('Machine: %s, %d cores, Python %s\n'
              % (platform.machine(), os.cpu_count() or 1, platform.python_version()))
        with tempfile.TemporaryDirectory() as directory:
            class_table(directory, students)
        return
    quick = '--quick' in sys.argv[1:]
    repeat = 1 if quick else 3
    print('Machine: %s, %d cores, Python %s\n'
          % (platform.machine(), os.cpu_count() or 1, platform.python_version()))
    with tempfile.TemporaryDirectory() as directory:
        whole_process_table(directory, repeat)
        print()
        growth_table(directory, repeat)
        print()
        large_table(directory, repeat)
        print()
        hiding_table(directory, repeat)
        if not quick:
            print()
            memory_table(directory)


if __name__ == '__main__':
    main()
