"""Every promise README makes, kept under faults: workers that die, signals
at any moment, standard streams that close or fill, output files of every
kind, scene files from other editors, memory."""

import ast
import contextlib
import gc
import io
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import tracemalloc
import unittest
import unittest.mock

import ray_caster
from engine import image, render
from engine.scene import from_objects, load_scene, read_spheres
from data import Color, Point

from engine.tests.support import (random_scene, case_count, children, decode_png,
                                  DEFAULT_LIGHT_AT, ENDINGS, EXPLAIN_HINT,
                                  fast_image, ppm_values, processes_naming,
                                  read_bytes, ROOT, run_main, sample,
                                  setUpModule, SMALL_VIEW, tearDownModule,
                                  wait_for_child)


def without_privileges(function, *args):
    """Return function(*args) as a process without root's powers would
    compute it: in a forked child that has become the user nobody when this
    process is root (the child can use only the modules already imported),
    in this process otherwise. The result must be a str, int, list or
    tuple of those."""
    if os.geteuid() != 0:
        return function(*args)
    read_end, write_end = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(read_end)
        status = 1
        try:
            os.setgroups([])
            os.setgid(NOBODY)
            os.setuid(NOBODY)
            result = repr(function(*args)).encode()
            with os.fdopen(write_end, 'wb') as pipe:
                pipe.write(result)
            status = 0
        finally:
            os._exit(status)
    os.close(write_end)
    with os.fdopen(read_end, 'rb') as pipe:
        result = pipe.read()
    _, status = os.waitpid(pid, 0)
    if status != 0:
        raise AssertionError('the unprivileged child failed (status %d)' % status)
    return ast.literal_eval(result.decode())


NOBODY = 65534


def main_in(directory, argv):
    """Return (exit code, standard error) of ray_caster.main(argv) run in
    directory (the working directory is put back only where it can be: an
    unprivileged child may not enter it)."""
    previous = os.getcwd()
    os.chdir(directory)
    try:
        return run_main(argv)
    finally:
        with contextlib.suppress(OSError):
            os.chdir(previous)


def temporaries(directory):
    """Return the temporary files ray_caster leaves in directory, if any."""
    return [name for name in os.listdir(directory) if name.endswith('.tmp')]


# Runs a command in a process of its own session and reports, on the file
# descriptor it is given, the command's pid and then its wait status and
# peak memory. A process forked from this test process would count the
# test's own memory in its peak; one forked from this small one does not.
_MEASURING = r"""
import os, sys
report = os.fdopen(int(sys.argv[1]), 'w')
pid = os.fork()
if pid == 0:
    os.setsid()
    os.execv(sys.argv[2], sys.argv[2:])
report.write('%d\n' % pid)
report.flush()
_, status, usage = os.wait4(pid, 0)
report.write('%d %d\n' % (status, usage.ru_maxrss))
"""


class Measured:
    """A program of this package started through _MEASURING: pid is the
    program's own (signal it there), stdout and stderr are its pipes, and
    finish() waits for it."""

    def __init__(self, directory, argv, script='ray_caster.py', **options):
        read_end, write_end = os.pipe()
        options.setdefault('stdout', subprocess.PIPE)
        options.setdefault('stderr', subprocess.PIPE)
        self.wrapper = subprocess.Popen(
            [sys.executable, '-c', _MEASURING, str(write_end), sys.executable]
            + ([os.path.join(ROOT, script)] if isinstance(script, str) else script)
            + list(argv), cwd=directory,
            pass_fds=(write_end,), **options)
        os.close(write_end)
        self.report = os.fdopen(read_end)
        self.pid = int(self.report.readline())
        self.stdout, self.stderr = self.wrapper.stdout, self.wrapper.stderr

    def finish(self):
        """Wait for the program; return (exit code, standard output,
        standard error, peak memory in MiB of it and the workers it
        reaped)."""
        output, errors = self.wrapper.communicate(timeout=120)
        status, peak = map(int, self.report.read().split())
        self.report.close()
        code = -os.WTERMSIG(status) if os.WIFSIGNALED(status) else os.WEXITSTATUS(status)
        return code, output or b'', errors or b'', peak / 1024


class TestFaults(unittest.TestCase):
    """Every promise README makes, kept under faults: workers that die,
    signals at any moment, standard streams that close or fill, output
    files of every kind, scene files from other editors, and the messages
    for odd command lines."""

    PREVIOUS = b'P3\n1 1\n255\n1\n2\n3\n'

    def program(self, directory, *argv, script='ray_caster.py', **options):
        """Start a program of this package in directory (a session of its
        own, standard output and error piped unless options say else)."""
        options.setdefault('stdout', subprocess.PIPE)
        options.setdefault('stderr', subprocess.PIPE)
        return subprocess.Popen([sys.executable, os.path.join(ROOT, script)]
                                + list(argv), cwd=directory,
                                start_new_session=True, **options)

    def scene_directory(self, scene='sphere.in'):
        """Return a new directory (removed after the test) holding scene
        (as scene.in) and the previous image.ppm."""
        directory = tempfile.mkdtemp()
        self.addCleanup(shutil.rmtree, directory, True)
        with open(os.path.join(directory, 'scene.in'), 'wb') as copy:
            copy.write(read_bytes(sample(scene)))
        with open(os.path.join(directory, 'image.ppm'), 'wb') as previous:
            previous.write(self.PREVIOUS)
        return directory

    def assertKeptOrComplete(self, directory, expected):
        """image.ppm holds the previous bytes or all of expected, and no
        temporary file is left."""
        written = read_bytes(os.path.join(directory, 'image.ppm'))
        self.assertIn(written, (self.PREVIOUS, expected))
        self.assertEqual(temporaries(directory), [])

    # Workers that die.

    def test_a_worker_that_dies_leaves_its_blocks_to_the_parent(self):
        # 15 blocks of 32 rows over 3 processes; one worker or both killed
        # by SIGKILL or SIGTERM, before the first block reaches the parent
        # or after 7: the image is the one-process image, and every worker
        # is reaped.
        rng = random.Random(5)
        spheres = random_scene(rng, 30)
        plan = render.ScenePlan(from_objects(-10.0, 10.0, -7.5, 7.5, 128, 480,
                                             Point(0.0, 0.0, -14.0), spheres,
                                             Color(1.0, 1.0, 1.0), DEFAULT_LIGHT_AT))
        expected = render.image_text(plan, 1)
        for signum in (signal.SIGKILL, signal.SIGTERM):
            for which in ('one', 'all'):
                for after in (0, 7):
                    with self.subTest(signum=signum, which=which, after=after):
                        texts = []
                        for number, (_, text) in enumerate(
                                render.cast_chunks(plan, image.P3_TEXT, 3)):
                            texts.append(text)
                            if number == after:
                                workers = children(os.getpid())
                                self.assertEqual(len(workers), 2)
                                for pid in workers[:1] if which == 'one' else workers:
                                    os.kill(pid, signum)
                        self.assertEqual(image.p3_header(128, 480) + ''.join(texts),
                                         expected)
                        self.assertEqual(children(os.getpid()), [])

    def test_a_worker_killed_from_outside_costs_only_time(self):
        # As from htop, where workers carry the parent's command line: the
        # render ends with the whole image and says nothing.
        expected = fast_image(-10.0, 10.0, -7.5, 7.5, 640, 480, Point(0.0, 0.0, -14.0),
                              load_scene(sample('bunny_small.in'), self.fail),
                              Color(1.0, 1.0, 1.0), DEFAULT_LIGHT_AT, jobs=1)
        for signum in (signal.SIGKILL, signal.SIGTERM):
            with self.subTest(signum=signum):
                directory = self.scene_directory('bunny_small.in')
                process = self.program(directory, 'scene.in', '-view', '-10', '10',
                                       '-7.5', '7.5', '640', '480', '-j', '3')
                self.assertTrue(wait_for_child(process), 'no worker started')
                os.kill(children(process.pid)[0], signum)
                _, errors = process.communicate(timeout=120)
                self.assertEqual((process.returncode, errors), (0, b''))
                self.assertEqual(read_bytes(os.path.join(directory, 'image.ppm')),
                                 expected.encode())

    # Signals at any moment.

    def signal_while_forking(self, signum, group):
        """Start a render of 200 blocks with -j 200 and send signum as soon
        as the first worker exists, while the rest are being forked; return
        the exit code, standard error and the directory."""
        directory = self.scene_directory()
        process = self.program(directory, 'scene.in', '-view', '-10', '10', '-7.5',
                               '7.5', '64', '12800', '-j', '200')
        self.assertTrue(wait_for_child(process), 'no worker started')
        (os.killpg if group else os.kill)(process.pid, signum)
        _, errors = process.communicate(timeout=120)
        self.assertEqual(processes_naming(directory), [])
        return process.returncode, errors, directory

    def test_signals_while_the_workers_start(self):
        # Each of the ENDINGS; the render takes many seconds, so it cannot
        # have finished.
        for signum, group, code, line in ENDINGS:
            with self.subTest(signum=signum):
                returned, errors, directory = self.signal_while_forking(signum, group)
                self.assertEqual((returned, errors), (code, line))
                self.assertEqual(read_bytes(os.path.join(directory, 'image.ppm')),
                                 self.PREVIOUS)
                self.assertEqual(temporaries(directory), [])

    def test_an_ignored_signal_stays_ignored(self):
        # Under nohup (SIGHUP ignored) a hang-up changes nothing.
        directory = self.scene_directory()
        process = self.program(directory, 'scene.in', '-view', '-10', '10', '-7.5',
                               '7.5', '256', '1536', '-j', '2',
                               preexec_fn=lambda: signal.signal(signal.SIGHUP,
                                                                signal.SIG_IGN))
        self.assertTrue(wait_for_child(process), 'no worker started')
        os.killpg(process.pid, signal.SIGHUP)
        _, errors = process.communicate(timeout=120)
        self.assertEqual((process.returncode, errors), (0, b''))
        self.assertTrue(read_bytes(os.path.join(directory, 'image.ppm'))
                        .startswith(b'P3\n256 1536\n255\n'))

    # Standard streams that close or fill.

    def closed_reader(self):
        """Return the write end of a pipe whose reader has gone."""
        read_end, write_end = os.pipe()
        os.close(read_end)
        self.addCleanup(os.close, write_end)
        return write_end

    def test_standard_output_that_closes_or_fills(self):
        # Each row: arguments, where standard output goes, and the exit
        # code. A reader that stops early (| true) gets no message; a full
        # disk gets one line. With --compare a failure to report is 2, not
        # the 1 of "the images differ".
        course = sample('casting_test', 'part5_small.ppm')
        other = sample('casting_test', 'part4_small.ppm')
        full = open('/dev/full', 'wb')
        self.addCleanup(full.close)
        rows = [(['--help'], 'closed pipe', 1, b''),
                (['--help'], 'full', 1,
                 b'ray_caster: cannot write standard output: No space left on device\n'),
                (['--compare', course, other], 'closed pipe', 2, b''),
                (['--compare', course, course], 'full', 2,
                 b'ray_caster: cannot write standard output: No space left on device\n')]
        for argv, where, code, expected in rows:
            with self.subTest(argv=argv, where=where):
                out = self.closed_reader() if where == 'closed pipe' else full
                process = self.program(ROOT, *argv, stdout=out)
                _, errors = process.communicate(timeout=60)
                self.assertEqual((process.returncode, errors), (code, expected))

    def test_casting_test_on_closed_full_and_interrupted_output(self):
        full = open('/dev/full', 'wb')
        self.addCleanup(full.close)
        rows = [('closed', {'preexec_fn': lambda: os.close(1), 'stdout': None}, 1,
                 b'casting_test: cannot write standard output: Bad file descriptor\n'),
                ('full', {'stdout': full}, 1,
                 b'casting_test: cannot write standard output: No space left on device\n'),
                ('closed pipe', {'stdout': self.closed_reader()}, 1, b'')]
        for name, options, code, expected in rows:
            with self.subTest(output=name):
                process = self.program(ROOT, script='casting_test.py', **options)
                _, errors = process.communicate(timeout=60)
                self.assertEqual((process.returncode, errors), (code, expected))
        # Ctrl-C once the image has begun to arrive.
        process = self.program(ROOT, script='casting_test.py')
        self.assertEqual(process.stdout.read(3), b'P3\n')
        os.killpg(process.pid, signal.SIGINT)
        _, errors = process.communicate(timeout=60)
        self.assertEqual((process.returncode, errors), (130, b'interrupted\n'))

    def test_standard_error_that_closes_early_costs_no_image(self):
        # 2>&1 | head -1: the first warning is read, then the reader goes;
        # the later warnings cannot be written, and the image still is.
        directory = self.scene_directory()
        with open(os.path.join(directory, 'scene.in'), 'ab') as scene:
            scene.write(b'junk\n' * 2000)
        read_end, write_end = os.pipe()
        process = self.program(directory, 'scene.in', '-view', '-10', '10', '-7.5',
                               '7.5', '64', '48', stdout=write_end, stderr=write_end)
        os.close(write_end)
        with os.fdopen(read_end, 'rb') as reader:
            self.assertEqual(reader.readline(), b'malformed sphere on line 3 ... skipping\n')
        self.assertEqual(process.wait(timeout=60), 0)
        self.assertTrue(read_bytes(os.path.join(directory, 'image.ppm'))
                        .startswith(b'P3\n64 48\n255\n'))

    def test_output_to_standard_output(self):
        # -o /dev/stdout into a pipe, and into a file (> file) written
        # through the descriptor, not swapped for a new file.
        expected = read_bytes(sample('casting_test', 'part5_small.ppm'))
        argv = [sample('casting_test', 'part5.in'), '-o', '/dev/stdout'] + SMALL_VIEW
        process = self.program(ROOT, *argv)
        output, errors = process.communicate(timeout=60)
        self.assertEqual((process.returncode, output, errors), (0, expected, b''))
        directory = self.scene_directory()
        path = os.path.join(directory, 'out.ppm')
        with open(path, 'wb') as out:
            inode = os.fstat(out.fileno()).st_ino
            process = self.program(directory, *argv, stdout=out)
            _, errors = process.communicate(timeout=60)
            self.assertEqual((process.returncode, errors), (0, b''))
        self.assertEqual((os.stat(path).st_ino, read_bytes(path)), (inode, expected))

    # Memory that grows with the input only where it must.

    def test_wide_and_tall_views_render_in_bounded_memory(self):
        # 1 x 500,000 and 500,000 x 1 pixels: the image goes out a block of
        # about 4,096 pixels at a time and the pixel coordinates are made
        # when needed (they were lists of the whole width or height: about
        # 130 bytes a pixel).
        for width, height in ((1, 500000), (500000, 1)):
            with self.subTest(width=width, height=height):
                directory = self.scene_directory()
                code, _, errors, peak = Measured(
                    directory, ['scene.in', '-view', '-10', '10', '-7.5', '7.5',
                                str(width), str(height)]).finish()
                self.assertEqual((code, errors), (0, b''))
                self.assertLess(peak, 40)
                written = read_bytes(os.path.join(directory, 'image.ppm'))
                self.assertTrue(written.startswith(b'P3\n%d %d\n255\n' % (width, height)))
                self.assertEqual(written.count(b'\n'), 3 + 3 * 500000)

    def test_a_scene_too_large_for_the_memory_is_refused(self):
        # Under a limit of 250 MB of address space, 140,000 spheres (which
        # need about 2.6 KB each to render) are refused with one line, at
        # the latest once 131,072 of them are read; the image stays.
        directory = self.scene_directory()
        rng = random.Random(9)
        with open(os.path.join(directory, 'scene.in'), 'w') as scene:
            for _ in range(140000):
                scene.write('%.4f %.4f %.4f 0.01 1 1 1 0.2 0.4 0.5 0.05\n'
                            % (rng.uniform(-9, 9), rng.uniform(-7, 7), rng.uniform(0, 9)))

        def limited():
            import resource
            resource.setrlimit(resource.RLIMIT_AS, (250 << 20, 250 << 20))

        process = self.program(directory, 'scene.in', '-view', '-10', '10', '-7.5',
                               '7.5', '16', '12', preexec_fn=limited)
        _, errors = process.communicate(timeout=120)
        self.assertEqual(process.returncode, 1)
        self.assertRegex(errors.decode(), r'^ray_caster: scene.in: (65,536|131,072) spheres '
                                          r'and more need about \d+ MB of memory to render, '
                                          r'and \d+ MB are available\n$')
        self.assertEqual(read_bytes(os.path.join(directory, 'image.ppm')), self.PREVIOUS)
        self.assertEqual(temporaries(directory), [])

    def test_memory_per_sphere(self):
        # 5,000 small spheres of as many colours: the scene as read and
        # its plan take 2.18 KB a sphere (tracemalloc), 3.12 at the build's
        # peak, of which about 0.8 KB are the error bounds of a sphere of a
        # colour of its own (decide.SphereBounds: spheres of one colour and
        # radius share them); 1.35 and 1.67 before there were bounds, 1.57
        # and 1.98 while the scene was kept as data.Sphere objects.
        rng = random.Random(21)
        lines = ['%.5f %.5f %.5f 0.03 %.3f %.3f %.3f 0.2 0.4 0.5 0.05'
                 % (rng.uniform(-10, 10), rng.uniform(-7.5, 7.5), rng.uniform(0, 20),
                    rng.random(), rng.random(), rng.random()) for _ in range(5000)]
        gc.collect()
        tracemalloc.start()
        try:
            spheres = read_spheres(lines, self.fail)
            plan = render.ScenePlan(from_objects(-10.0, 10.0, -7.5, 7.5, 64, 48,
                                                 Point(0.0, 0.0, -14.0), spheres,
                                                 Color(1.0, 1.0, 1.0), DEFAULT_LIGHT_AT))
            kept, peak = tracemalloc.get_traced_memory()
        finally:
            tracemalloc.stop()
        self.assertEqual(len(plan.primary), 5000)
        self.assertLess(kept / 5000, 2300)
        self.assertLess(peak / 5000, 3300)

    def test_running_out_of_memory_is_one_line(self):
        # Where the system refuses memory that it said was there.
        def refused(*args, **options):
            raise MemoryError()

        directory = self.scene_directory()
        with unittest.mock.patch.object(render, 'ScenePlan', refused):
            code, errors = main_in(directory, ['scene.in'])
        self.assertEqual((code, errors), (1, 'ray_caster: out of memory rendering scene.in\n'))
        self.assertEqual(read_bytes(os.path.join(directory, 'image.ppm')), self.PREVIOUS)
        self.assertEqual(temporaries(directory), [])

    # --compare on hostile files.

    def compare_files(self, directory, first, second, *more):
        """Run --compare on two files of directory in a process of its own;
        return the exit code, standard output and error, and peak MiB."""
        return Measured(directory, ['--compare', first, second] + list(more)).finish()

    def test_compare_streams_large_images_in_bounded_memory(self):
        # Two P3 files of 1536 x 1024 pixels (17 MiB each, one value a
        # line as the course writes them) that differ in their last pixel:
        # the whole file read once used to take 22 times its size.
        directory = tempfile.mkdtemp()
        self.addCleanup(shutil.rmtree, directory, True)
        values = 3 * 1536 * 1024
        body = b'200\n' * (values - 1)
        for name, last in (('a.ppm', b'200\n'), ('b.ppm', b'201\n')):
            with open(os.path.join(directory, name), 'wb') as out:
                out.write(b'P3\n1536 1024\n255\n' + body + last)
        code, output, errors, peak = self.compare_files(directory, 'a.ppm', 'b.ppm',
                                                        '-o', 'd.png')
        self.assertEqual((code, errors), (1, b''))
        self.assertEqual(output, b'(1535, 1023): a.ppm has 200 200 200, b.ppm has 200 200 201'
                                 b'   [--explain 1535 1023]\n'
                                 b'1536 x 1024: 1 pixel differs, largest channel difference 1\n'
                                 + EXPLAIN_HINT.encode())
        self.assertLess(peak, 60)
        width, height, pixels = decode_png(read_bytes(os.path.join(directory, 'd.png')))
        self.assertEqual((width, height, pixels[-3:]), (1536, 1024, bytes([255, 0, 0])))

    def test_compare_refuses_what_cannot_be_an_image_at_once(self):
        # Each row: a file (or a device), and the one line it gets. /dev/zero
        # used to be read whole (24 GB before the kernel killed it).
        directory = tempfile.mkdtemp()
        self.addCleanup(shutil.rmtree, directory, True)
        files = {'huge.ppm': b'P6 100000 100000 255\n' + bytes(300),
                 'minus.ppm': b'P3 1 1 255 0 -1 0\n',
                 'good.ppm': b'P3 1 1 255 0 0 0\n'}
        for name, data in files.items():
            with open(os.path.join(directory, name), 'wb') as out:
                out.write(data)
        rows = [('/dev/zero', b'ray_caster: /dev/zero: not a PPM image (P3 or P6)\n'),
                ('huge.ppm', b'ray_caster: huge.ppm: the image data is short: '
                             b'100000 x 100000 needs 30,000,000,021 bytes or more, '
                             b'the file has 321\n'),
                ('minus.ppm', b"ray_caster: minus.ppm: pixel (0, 0) is not a whole "
                              b"number: '-1'\n"),
                ('missing.ppm', b'ray_caster: cannot read missing.ppm: '
                                b'No such file or directory\n')]
        for name, expected in rows:
            with self.subTest(name=name):
                code, output, errors, peak = self.compare_files(directory, name, 'good.ppm')
                self.assertEqual((code, output, errors), (2, b'', expected))
                self.assertLess(peak, 60)

    def test_compare_of_an_endless_stream_stops_on_a_signal(self):
        # Two FIFOs that go on giving pixels of a vast image: the compare
        # reads them in bounded memory and ends on SIGTERM, as a render
        # does (it used to ignore SIGTERM while it read a file whole).
        directory = tempfile.mkdtemp()
        self.addCleanup(shutil.rmtree, directory, True)
        fifos = [os.path.join(directory, name) for name in ('a.ppm', 'b.ppm')]
        for fifo in fifos:
            os.mkfifo(fifo)
        fed = [0, 0]

        def feed(number):
            with open(fifos[number], 'wb') as out, \
                    contextlib.suppress(BrokenPipeError):
                out.write(b'P6 100000 100000 255\n')
                for _ in range(1 << 16):  # until the reader goes (or 4 GiB)
                    out.write(bytes(1 << 16))
                    fed[number] += 1

        feeders = [threading.Thread(target=feed, args=(number,)) for number in (0, 1)]
        for feeder in feeders:
            feeder.start()
        program = Measured(directory, ['--compare', 'a.ppm', 'b.ppm'])
        while min(fed) < 64:  # 4 MiB each: far past a block
            time.sleep(0.01)
        os.kill(program.pid, signal.SIGTERM)
        code, output, errors, peak = program.finish()
        for feeder in feeders:
            feeder.join(timeout=60)
        self.assertEqual((code, output, errors), (143, b'', b'terminated\n'))
        self.assertLess(peak, 60)

    # Fuzzing: faults at random moments, hostile images.

    def test_fuzz_signals_and_dying_workers(self):
        # Seeded cases: a render of random size with 1 to 4 processes, and
        # at a random moment of it, one of: Ctrl-C to the group, SIGTERM to
        # the parent, a hang-up to the group, SIGKILL or SIGTERM to a
        # worker, nothing. The moment is a random share of the image
        # written, seen in the temporary file's size, so that it falls
        # within the render however fast the machine is. Each case ends
        # with its exit code and at most its one line, no traceback, the
        # previous image or the whole new one (exactly the image, where
        # only workers died), no temporary file, no process left, and
        # under 100 MB at its peak.
        rng = random.Random(77)
        endings = {signum.name: (code, line) for signum, _, code, line in ENDINGS}
        stopped = 0
        for case in range(case_count(10)):
            event = rng.choice(['SIGINT', 'SIGTERM', 'SIGHUP', 'kill worker',
                                'term worker', 'nothing'])
            jobs = rng.randrange(2, 5) if 'worker' in event else rng.randrange(1, 5)
            width, height = rng.choice([(160, 960), (320, 480), (640, 240)])
            share = rng.uniform(0.0, 0.8)
            argv = ['scene.in', '-view', '-10', '10', '-7.5', '7.5', str(width),
                    str(height), '-j', str(jobs)]
            with self.subTest(case=case, event=event, jobs=jobs, share=share):
                directory = self.scene_directory('bunny_small.in')
                program = Measured(directory, argv)
                # Two bytes a channel at the least ("0\n").
                written_enough = share * 6 * width * height
                while program.wrapper.poll() is None:
                    sizes = [os.path.getsize(os.path.join(directory, name))
                             for name in temporaries(directory)
                             if os.path.exists(os.path.join(directory, name))]
                    if sizes and sizes[0] >= written_enough:
                        break
                    time.sleep(0.001)
                workers = children(program.pid)
                with contextlib.suppress(ProcessLookupError):
                    if event in endings:
                        signum = getattr(signal, event)
                        (os.kill if event == 'SIGTERM' else os.killpg)(program.pid, signum)
                    elif 'worker' in event and workers:
                        os.kill(rng.choice(workers),
                                signal.SIGKILL if event == 'kill worker' else signal.SIGTERM)
                code, _, errors, peak = program.finish()
                self.assertNotIn(b'Traceback', errors)
                self.assertLess(peak, 100)
                self.assertEqual(processes_naming(directory), [])
                self.assertEqual(temporaries(directory), [])
                written = read_bytes(os.path.join(directory, 'image.ppm'))
                if event in endings and code != 0:
                    stopped += 1
                    self.assertEqual((code, errors), endings[event])
                    self.assertEqual(written, self.PREVIOUS)
                    continue
                self.assertEqual((code, errors), (0, b''))
                scene = load_scene(os.path.join(directory, 'scene.in'), self.fail)
                self.assertEqual(written.decode(), fast_image(
                    -10.0, 10.0, -7.5, 7.5, width, height, Point(0.0, 0.0, -14.0), scene,
                    Color(1.0, 1.0, 1.0), DEFAULT_LIGHT_AT, jobs=1))
        self.assertGreater(stopped, 0)

    def test_fuzz_compare_on_hostile_images(self):
        # Seeded mutations of a P3 and a P6 image (bytes inserted, cut or
        # changed, headers rewritten, the file cut short), compared with
        # the image and with each other in one process of its own: every
        # case exits 0, 1 or 2, says at most one line on standard error and
        # no traceback, and the whole run stays under 60 MB.
        rng = random.Random(101)
        directory = tempfile.mkdtemp()
        self.addCleanup(shutil.rmtree, directory, True)
        course = read_bytes(sample('casting_test', 'part5_small.ppm'))
        p6 = b'P6\n20 20\n255\n' + ppm_values(sample('casting_test', 'part5_small.ppm'))[2]
        headers = [b'P3\n20 20\n255\n', b'P6 20 20 255 ', b'P3 2000000000 2 255 ',
                   b'P3 20 20 65535 ', b'P3 20 20 0 ', b'P3 -20 20 255 ', b'P7 ',
                   b'P3 20 20 # x\n255 ', b'P6 20 20 255\n']
        names = []
        for number in range(case_count(60)):
            data = bytearray(rng.choice([course, p6]))
            for _ in range(rng.randrange(1, 4)):
                kind, at = rng.randrange(5), rng.randrange(len(data) + 1)
                if kind == 0:
                    data[at:at] = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 9)))
                elif kind == 1:
                    del data[at:at + rng.randrange(1, 50)]
                elif kind == 2 and at < len(data):
                    data[at] = rng.choice(b'0123456789 -#\n\x00')
                elif kind == 3:
                    data = bytearray(rng.choice(headers)) + data[16:]
                else:
                    data = data[:at]
            names.append('case%d.ppm' % number)
            with open(os.path.join(directory, names[-1]), 'wb') as out:
                out.write(data)
        with open(os.path.join(directory, 'course.ppm'), 'wb') as out:
            out.write(course)
        pairs = [(name, 'course.ppm') for name in names] + list(zip(names, names[1:]))
        code, output, errors, peak = Measured(
            directory, [json.dumps(pairs)], script=['-m', 'engine.tests.test_faults'],
            env=dict(os.environ, PYTHONPATH=ROOT)).finish()
        self.assertEqual((code, errors), (0, b''))
        results = json.loads(output)
        self.assertEqual(len(results), len(pairs))
        for (first, second), (returned, said) in zip(pairs, results):
            with self.subTest(first=first, second=second):
                self.assertIn(returned, (0, 1, 2))
                self.assertNotIn('Traceback', said)
                self.assertLessEqual(said.count('\n'), 1)
                self.assertEqual(returned == 2, said.count('\n') == 1)
        self.assertLess(peak, 60)
        self.assertTrue(any(returned == 2 for returned, _ in results))
        self.assertTrue(any(returned != 2 for returned, _ in results))

    # Output files of every kind.

    def test_a_write_protected_output_is_refused(self):
        # As the shell refuses "> image.ppm": the file stays as it was.
        # (Root may write any file, and so may this program as root.)
        directory = self.scene_directory()
        os.chmod(directory, 0o777)
        path = os.path.join(directory, 'image.ppm')
        os.chmod(path, 0o444)
        if os.geteuid() == 0:
            os.chown(path, NOBODY, NOBODY)
        code, errors = without_privileges(main_in, directory, ['scene.in'] + SMALL_VIEW)
        self.assertEqual((code, errors),
                         (1, 'ray_caster: cannot write image.ppm: Permission denied\n'))
        self.assertEqual(read_bytes(path), self.PREVIOUS)
        self.assertEqual(temporaries(directory), [])

    def test_a_read_only_directory(self):
        # A writable image.ppm there is written in place; a new file cannot
        # be, and the message names the directory, not the file.
        directory = self.scene_directory(os.path.join('casting_test', 'part5.in'))
        path = os.path.join(directory, 'image.ppm')
        if os.geteuid() == 0:
            os.chown(path, NOBODY, NOBODY)
        os.chmod(path, 0o666)
        os.chmod(directory, 0o555)
        self.addCleanup(os.chmod, directory, 0o755)
        argv = ['scene.in'] + SMALL_VIEW
        code, errors = without_privileges(main_in, directory, argv)
        self.assertEqual((code, errors), (0, ''))
        self.assertEqual(read_bytes(path),
                         read_bytes(sample('casting_test', 'part5_small.ppm')))
        code, errors = without_privileges(main_in, directory, argv + ['-o', 'new.ppm'])
        self.assertEqual(code, 1)
        self.assertEqual(errors, 'ray_caster: cannot write new.ppm: cannot create a file '
                                 'in %s: Permission denied\n' % os.path.realpath(directory))
        self.assertEqual(sorted(os.listdir(directory)), ['image.ppm', 'scene.in'])

    def test_hard_links_all_see_the_new_image(self):
        directory = self.scene_directory()
        path = os.path.join(directory, 'image.ppm')
        os.link(path, os.path.join(directory, 'kept.ppm'))
        inode = os.stat(path).st_ino
        code, errors = main_in(directory, [sample('casting_test', 'part5.in')] + SMALL_VIEW)
        self.assertEqual((code, errors), (0, ''))
        expected = read_bytes(sample('casting_test', 'part5_small.ppm'))
        self.assertEqual(read_bytes(path), expected)
        self.assertEqual(read_bytes(os.path.join(directory, 'kept.ppm')), expected)
        self.assertEqual(os.stat(path).st_ino, inode)
        self.assertEqual(temporaries(directory), [])

    def test_the_longest_file_name(self):
        # 255 bytes, the most a name may have here: the temporary file's
        # name is shortened to fit, the output keeps its own.
        directory = self.scene_directory()
        name = 'i' * 251 + '.ppm'
        code, errors = main_in(directory, ['scene.in', '-o', name] + SMALL_VIEW)
        self.assertEqual((code, errors), (0, ''))
        self.assertTrue(read_bytes(os.path.join(directory, name)).startswith(b'P3\n20 20\n'))
        self.assertEqual(temporaries(directory), [])

    def test_file_names_that_are_not_utf8(self):
        # Bytes such as \xff in a name: the messages show them escaped, to
        # standard error and standard output alike, and the files work.
        directory = os.fsencode(self.scene_directory())
        for argv, code, expected in (
                ([b'\xff.in'], 1, b"ray_caster: cannot read \\xff.in: No such file or directory\n"),
                ([b'scene.in', b'-o', b'\xfe\x1b.ppm', b'-view', b'-1', b'1', b'-1', b'1',
                  b'4', b'3'], 0, b'')):
            with self.subTest(argv=argv):
                process = subprocess.Popen([os.fsencode(sys.executable),
                                            os.fsencode(os.path.join(ROOT, 'ray_caster.py'))]
                                           + argv, cwd=directory, stdout=subprocess.PIPE,
                                           stderr=subprocess.PIPE)
                _, errors = process.communicate(timeout=60)
                self.assertEqual((process.returncode, errors), (code, expected))
        self.assertTrue(read_bytes(os.path.join(directory, b'\xfe\x1b.ppm'))
                        .startswith(b'P3\n4 3\n'))
        with open(os.path.join(directory, b'\xfd.ppm'), 'wb') as other:
            other.write(b'P3 2 1 255 0 0 0 0 0 0')
        process = subprocess.Popen([sys.executable, os.path.join(ROOT, 'ray_caster.py'),
                                    '--compare', b'\xfd.ppm', 'image.ppm'], cwd=directory,
                                   stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        output, errors = process.communicate(timeout=60)
        self.assertEqual((process.returncode, output, errors),
                         (1, b'the sizes differ: \\xfd.ppm is 2 x 1, image.ppm is 1 x 1\n', b''))


def compare_pairs(pairs):
    """Run ray_caster --compare on each pair of file names in this directory
    and print, as JSON, each one's exit code and standard error (for
    test_fuzz_compare_on_hostile_images, in a process of its own)."""
    results = []
    for first, second in pairs:
        with contextlib.redirect_stdout(io.StringIO()):
            code, errors = run_main(['--compare', first, second])
        results.append((code, errors))
    print(json.dumps(results))


if __name__ == '__main__':
    compare_pairs(json.loads(sys.argv[1]))
