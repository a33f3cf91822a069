"""Tests of the program (ray_caster.py and what it hands off to): reading
scene lines, the messages and exit codes, robustness with a fuzz test, the
user interface, and the system tests against the course's images."""

import contextlib
import errno
import io
import os
import random
import signal
import subprocess
import sys
import tempfile
import unittest
import unittest.mock

import commandline
import ray_caster
from engine import image, output, processes, render
from engine.scene import load_scene, read_spheres, sphere_from_line
from classroom import contract

from engine.tests.support import (case_count, decode_png, ENDINGS, hidden,
                                  EXPLAIN_HINT, in_temporary_directory,
                                  plain_sphere, ppm_values, processes_naming,
                                  read_bytes, ROOT, run_main, sample,
                                  setUpModule, SMALL_VIEW, tearDownModule,
                                  wait_for_child)

import textbook  # noqa: E402  (samples/, put on the path by support)


class TestRayCaster(unittest.TestCase):
    """Reading scene lines, the messages, the exit codes, the output file."""

    def test_sphere_from_line(self):
        sphere = sphere_from_line(
            '1.0 1.0 0.0 2.0 1.0 0.0 1.0 0.2 0.4 0.5 0.05\n')
        self.assertEqual(sphere, plain_sphere(1.0, 1.0, 0.0, 2.0, (1.0, 0.0, 1.0),
                                              (0.2, 0.4, 0.5, 0.05)))
        # Integers, tabs and a CRLF end are fine.
        self.assertEqual(sphere_from_line('1\t1 0 2 1 0 1 .2 .4 .5 .05\r\n'),
                         sphere)

    def test_malformed_lines(self):
        # Each row: a line that is not a sphere, and why.
        rows = [
            '',                                                  # blank
            '   \n',                                             # only spaces
            '1.0 1.0 0.0',                                       # too few
            '1.0 1.0 0.0 2.0 1.0 0.0 1.0 0.2 0.4 0.5 0.05 3',    # too many
            '4.7 1.0 2.0 2.0 2.0 bob 2.0 0.2 0.4 0.8 0.0',       # a word
            'nan 1.0 0.0 2.0 1.0 0.0 1.0 0.2 0.4 0.5 0.05',      # nan
            '1.0 inf 0.0 2.0 1.0 0.0 1.0 0.2 0.4 0.5 0.05',      # infinity
            '1.0 1.0 1e400 2.0 1.0 0.0 1.0 0.2 0.4 0.5 0.05',    # overflows
            '1.0,1.0,0.0,2.0,1.0,0.0,1.0,0.2,0.4,0.5,0.05',      # commas
        ]
        for line in rows:
            with self.subTest(line=line):
                self.assertIsNone(sphere_from_line(line))

    def test_read_spheres_reports_each_malformed_line(self):
        messages = []
        with open(sample('malformed.in'), 'rb') as scene:
            lines = [line.decode('latin-1') for line in scene]
        spheres = read_spheres(lines, messages.append)
        with open(sample('malformed.expected')) as expected:
            self.assertEqual(messages, expected.read().splitlines())
        self.assertEqual(len(spheres), 2)

    def test_reading_in_bulk_is_reading_line_by_line(self):
        # load_scene reads runs of plain lines whole and the rest line by
        # line; on random files mixing plain lines with every kind of line
        # that is not plain (read in small blocks, so that lines, CRLFs and
        # long lines straddle them), it must give what sphere_numbers
        # gives line by line: the numbers, the texts kept, whether every
        # line was moderate, and each message with its line number.
        plain = '%.5f %.5f %.5f %.5f %.3f %.3f %.3f 0.2 0.4 0.5 0.05'
        others = ['', ' ', '1 2 3', '\t' + plain % (1, 2, 3, 4, 5, 6, 7),
                  ' ' + plain % (1, 2, 3, 4, 5, 6, 7), plain % (1, 2, 3, 4, 5, 6, 7) + ' ',
                  plain.replace(' ', '  ', 1) % (1, 2, 3, 4, 5, 6, 7),
                  '1e3 0 0 1 1 1 1 0.2 0.4 0.5 0.05', '1E-320 0 0 1 1 1 1 0.2 0.4 0.5 0.05',
                  '131072 0 0 1 1 1 1 0.2 0.4 0.5 0.05', '131071.9 0 0 1 1 1 1 0.2 0.4 0.5 0.05',
                  '-131072 0 0 1 1 1 1 0.2 0.4 0.5 0.05', '2000000 0 0 1 1 1 1 0.2 0.4 0.5 0.05',
                  '1.2.3 0 0 1 1 1 1 0.2 0.4 0.5 0.05', '+-1 0 0 1 1 1 1 0.2 0.4 0.5 0.05',
                  '. 0 0 1 1 1 1 0.2 0.4 0.5 0.05', '- 0 0 1 1 1 1 0.2 0.4 0.5 0.05',
                  '1 0 0 1 1 1 1 0.2 0.4 0.5 0.05 7', 'nan 0 0 1 1 1 1 0.2 0.4 0.5 0.05',
                  '0.' + '0' * 90 + '1 0 0 1 1 1 1 0.2 0.4 0.5 0.05',
                  '1 0 0 1 1 1 1 0.2 0.4 0.5 \xe90.05', '7' * 70000,
                  # a word of 16 characters, one of 17 digits, one beyond reach
                  '0.00000000000025 0 0 1 1 1 1 0.2 0.4 0.5 0.05',
                  '0.12345678901234567 0 0 1 1 1 1 0.2 0.4 0.5 0.05',
                  '1e-99999 0 0 1 1 1 1 0.2 0.4 0.5 0.05']
        ends = ['\n', '\r\n', '\r']
        rng = random.Random(22)
        for trial in range(case_count(12)):
            lines = []
            for _ in range(rng.choice([1, 5, 300, 2000])):
                if rng.random() < 0.03:
                    lines.append(rng.choice(others))
                else:
                    lines.append(plain % tuple(rng.uniform(-99, 99) for _ in range(7)))
            end = rng.choice(ends) if trial % 3 else '\n'
            data = end.join(lines).encode('latin-1')
            data = (b'\xef\xbb\xbf' if trial % 4 == 1 else b'') + data + (
                end.encode() if trial % 2 else b'')
            block = rng.choice([7, 100, 4096, 1 << 20])
            with self.subTest(trial=trial, block=block), in_temporary_directory():
                with open('scene.in', 'wb') as scene:
                    scene.write(data)
                bulk, line_by_line = [], []
                with unittest.mock.patch('engine.scene._READ_BLOCK', block):
                    read = load_scene('scene.in', bulk.append)
                text = data[3:] if data.startswith(b'\xef\xbb\xbf') else data
                expected = read_spheres(
                    [None if len(line) > 1 << 16 else line.decode('latin-1')
                     for line in text.splitlines()], line_by_line.append)
                self.assertEqual(bulk, line_by_line)
                self.assertEqual(read.numbers, expected.numbers)
                self.assertEqual(read.texts, expected.texts)
                self.assertEqual(read.moderate, expected.moderate)
                # Read by two and by three processes, each a range of the
                # lines (the size from which a file is shared out lowered
                # to none): the same spheres and messages.
                for jobs in (2, 3):
                    shared = []
                    with unittest.mock.patch('engine.scene._SHARED_READ_LEAST', 0), \
                            unittest.mock.patch('engine.scene._READ_BLOCK', block):
                        read = load_scene('scene.in', shared.append, jobs)
                    self.assertEqual(shared, line_by_line)
                    self.assertEqual(read.numbers, expected.numbers)
                    self.assertEqual(read.texts, expected.texts)
                    self.assertEqual(read.moderate, expected.moderate)

    def test_line_endings_do_not_matter(self):
        expected = load_scene(sample('sphere.in'), self.fail)
        for name in ('sphere_crlf.in', 'sphere_no_final_newline.in'):
            with self.subTest(name=name):
                self.assertEqual(load_scene(sample(name), self.fail),
                                 expected)

    def test_scene_files_from_other_editors(self):
        # Each row: sphere.in's bytes as another editor saves them. A UTF-8
        # byte-order mark (Notepad) used to make line 1 malformed, and lone
        # CR line ends (old Mac editors) the whole file one malformed line.
        text = read_bytes(sample('sphere.in'))
        expected = load_scene(sample('sphere.in'), self.fail)
        rows = {'byte-order mark': b'\xef\xbb\xbf' + text,
                'CR line ends': text.replace(b'\n', b'\r'),
                'both, and CRLF': b'\xef\xbb\xbf' + text.replace(b'\n', b'\r\n'),
                'a blank CR line': text.replace(b'\n', b'\r\r', 1)}
        for name, data in rows.items():
            with self.subTest(name=name), in_temporary_directory():
                with open('scene.in', 'wb') as scene:
                    scene.write(data)
                messages = []
                self.assertEqual(load_scene('scene.in', messages.append), expected)
                self.assertEqual(messages, ['malformed sphere on line 2 ... skipping']
                                 if name == 'a blank CR line' else [])

    def test_no_arguments_prints_usage_and_exits_2(self):
        code, errors = run_main([])
        self.assertEqual(code, 2)
        self.assertEqual(errors, commandline.USAGE + '\n')

    def test_missing_file_exits_1_and_writes_nothing(self):
        with in_temporary_directory():
            code, errors = run_main(['no-such-scene.in'])
            self.assertEqual(code, 1)
            self.assertEqual(errors.count('\n'), 1)
            self.assertIn('no-such-scene.in', errors)
            self.assertIn('No such file', errors)
            self.assertEqual(os.listdir('.'), [])

    def test_directory_as_scene_exits_1(self):
        with in_temporary_directory():
            os.mkdir('scene')
            code, errors = run_main(['scene'])
            self.assertEqual(code, 1)
            self.assertIn('scene', errors)
            self.assertEqual(os.listdir('.'), ['scene'])

    def test_writes_image_and_messages(self):
        # The sample's two valid lines are sphere.in's two spheres, so the
        # image is the independent rendering of sphere.in.
        with in_temporary_directory():
            code, errors = run_main([sample('malformed.in')])
            self.assertEqual(code, 0)
            with open(sample('malformed.expected')) as expected:
                self.assertEqual(errors, expected.read())
            self.assertEqual(sorted(os.listdir('.')), ['image.ppm'])
            self.assertTrue(read_bytes('image.ppm')
                            == read_bytes(sample('independent', 'sphere.ppm')))

    def test_unknown_flag_is_reported_on_stderr(self):
        with in_temporary_directory():
            code, errors = run_main([sample('sphere.in'), '-fish'] + SMALL_VIEW)
            self.assertEqual(code, 0)
            self.assertIn("'-fish'", errors)


class TestRobustness(unittest.TestCase):
    """Never lose an image, never show a traceback: output that cannot be
    written, hostile input, sizes, signals, and a fuzz test."""

    PREVIOUS = b'P3\n1 1\n255\n1\n2\n3\n'

    def test_a_platform_without_fork_resource_or_sighup(self):
        # Windows has no os.fork, no resource module, no SIGHUP and no
        # signal masks; macOS no sched_getaffinity. The program renders
        # in one process there, the course's image byte for byte, with
        # Ctrl-C and SIGTERM its ending signals.
        before = {signum: signal.getsignal(signum) for signum in (signal.SIGINT,
                                                                  signal.SIGTERM)}
        with hidden(os, 'fork', 'sched_getaffinity'), \
                hidden(signal, 'SIGHUP', 'pthread_sigmask'), \
                unittest.mock.patch.dict(sys.modules, {'resource': None}), \
                in_temporary_directory():
            self.assertFalse(processes.can_fork())
            self.assertEqual(processes.ending_signals(), (signal.SIGINT, signal.SIGTERM))
            code, errors = run_main([sample('casting_test', 'part5.in'), '-j', '2'])
            self.assertEqual((code, errors), (0, ''))
            self.assertEqual(read_bytes('image.ppm'),
                             read_bytes(sample('casting_test', 'part5.ppm')))
        self.assertEqual({signum: signal.getsignal(signum) for signum in before}, before)
        self.assertTrue(hasattr(os, 'fork') and hasattr(signal, 'SIGHUP'))

    def run_in_directory(self, argv, before=PREVIOUS):
        """Return (exit code, standard error) of main(argv) in a new
        directory holding image.ppm with the bytes before, and that
        directory's files (name -> bytes) afterwards."""
        with in_temporary_directory():
            if before is not None:
                with open('image.ppm', 'wb') as previous:
                    previous.write(before)
            code, errors = run_main(argv)
            files = {}
            for name in os.listdir('.'):
                files[name] = read_bytes(name) if os.path.isfile(name) else None
        return code, errors, files

    def test_failed_write_keeps_the_previous_image_and_no_temporary(self):
        # The disk fills up half way through the image.
        real = render.cast_chunks

        def filling_up(plan, encoding, jobs=None):
            chunks = real(plan, encoding, jobs)
            yield next(chunks)
            chunks.close()
            raise OSError(errno.ENOSPC, 'No space left on device')

        render.cast_chunks = filling_up
        try:
            code, errors, files = self.run_in_directory(
                [sample('sphere.in'), '-view', '-10', '10', '-7.5', '7.5', '512', '64'])
        finally:
            render.cast_chunks = real
        self.assertEqual(code, 1)
        self.assertEqual(errors, 'ray_caster: cannot write image.ppm: '
                                 'No space left on device\n')
        self.assertEqual(files, {'image.ppm': self.PREVIOUS})

    def test_full_device_through_a_symlink(self):
        with in_temporary_directory():
            os.symlink('/dev/full', 'image.ppm')
            code, errors = run_main([sample('sphere.in')] + SMALL_VIEW)
            self.assertEqual(code, 1)
            self.assertEqual(errors, 'ray_caster: cannot write image.ppm: '
                                     'No space left on device\n')
            self.assertEqual(os.readlink('image.ppm'), '/dev/full')
            self.assertEqual(os.listdir('.'), ['image.ppm'])

    def test_symlink_to_a_file_is_followed(self):
        with in_temporary_directory():
            with open('real.ppm', 'wb') as real:
                real.write(self.PREVIOUS)
            os.symlink('real.ppm', 'image.ppm')
            self.assertEqual(run_main([sample('sphere.in')] + SMALL_VIEW)[0], 0)
            self.assertTrue(os.path.islink('image.ppm'))
            self.assertTrue(read_bytes('real.ppm').startswith(b'P3\n20 20\n'))

    def test_directory_named_image_ppm(self):
        with in_temporary_directory():
            os.mkdir('image.ppm')
            code, errors = run_main([sample('sphere.in')] + SMALL_VIEW)
            self.assertEqual(code, 1)
            self.assertEqual(errors, 'ray_caster: cannot write image.ppm: '
                                     'Is a directory\n')
            self.assertEqual(os.listdir('.'), ['image.ppm'])

    def test_output_directory_missing(self):
        code, errors, files = self.run_in_directory(
            [sample('sphere.in'), '-o', 'no/such/place.ppm'] + SMALL_VIEW)
        self.assertEqual(code, 1)
        self.assertIn('cannot write no/such/place.ppm', errors)
        self.assertEqual(errors.count('\n'), 1)
        self.assertEqual(files, {'image.ppm': self.PREVIOUS})

    def test_output_over_the_scene_is_refused(self):
        with in_temporary_directory():
            with open('scene.in', 'wb') as scene:
                scene.write(read_bytes(sample('sphere.in')))
            code, errors = run_main(['scene.in', '-o', './scene.in'])
            self.assertEqual(code, 1)
            self.assertEqual(errors, 'ray_caster: ./scene.in is the input scene.in: '
                                     'choose another -o\n')
            self.assertEqual(read_bytes('scene.in'), read_bytes(sample('sphere.in')))
            code, errors = run_main(['--compare', 'scene.in', 'scene.in', '-o', 'scene.in'])
            self.assertEqual(code, 2)
            self.assertEqual(read_bytes('scene.in'), read_bytes(sample('sphere.in')))

    def test_written_image_keeps_the_previous_permissions(self):
        with in_temporary_directory():
            with open('image.ppm', 'wb') as previous:
                previous.write(self.PREVIOUS)
            os.chmod('image.ppm', 0o640)
            self.assertEqual(run_main([sample('sphere.in')] + SMALL_VIEW)[0], 0)
            self.assertEqual(os.stat('image.ppm').st_mode & 0o777, 0o640)

    def test_hostile_scene_files(self):
        # Each row: the bytes of a scene, the exit code, and what standard
        # error must say. Every one leaves a valid image or the old one.
        valid = b'1.0 1.0 0.0 2.0 1.0 0.0 1.0 0.2 0.4 0.5 0.05\n'
        rng = random.Random(17)
        rows = [
            (bytes(rng.randrange(256) for _ in range(5000)), 0, 'malformed sphere on line 1 '),
            (b'\xff\xfe1.0 1.0\n' + valid, 0, 'malformed sphere on line 1 '),
            (valid.replace(b' ', b'\x00', 1) + valid, 0, 'malformed sphere on line 1 '),
            (b'', 0, 'holds no spheres'),
            (b'x\n' * 1000000 + valid, 0, 'malformed sphere on line 1000000 '),
            (b'1 ' * 1000000 + b'\n' + valid, 0, 'malformed sphere on line 1 '),
            (valid.replace(b'\n', b'\r\n') + valid.rstrip(), 0, ''),
            (b'1.0 1.0 0.0 2.0 1.0 0.0 1.0 0.2 0.4 0.5 nan\n', 0, 'line 1 '),
        ]
        for data, expected_code, expected in rows:
            with self.subTest(data=data[:40]):
                with in_temporary_directory():
                    with open('scene.in', 'wb') as scene:
                        scene.write(data)
                    code, errors = run_main(['scene.in', '-view', '-10', '10', '-7.5',
                                             '7.5', '8', '6'])
                    self.assertEqual(code, expected_code)
                    self.assertNotIn('Traceback', errors)
                    self.assertIn(expected, errors)
                    self.assertTrue(read_bytes('image.ppm').startswith(b'P3\n8 6\n255\n'))

    def test_sizes(self):
        # Each row: width and height words and the size of the image.
        rows = [('0', '0', (512, 384)), ('-5', '7', (512, 7)), ('2.5', '3', (512, 3)),
                ('3', '1e400', (3, 384)), ('4.0', '2', (4, 2))]
        for width, height, size in rows:
            with self.subTest(width=width, height=height):
                code, errors, files = self.run_in_directory(
                    [sample('sphere.in'), '-view', '-1', '1', '-1', '1', width, height])
                self.assertEqual(code, 0)
                self.assertTrue(files['image.ppm'].startswith(
                    ('P3\n%d %d\n' % size).encode()))

    def test_absurd_size_is_refused_before_any_work(self):
        # Not even the (missing) scene file is looked at.
        code, errors, files = self.run_in_directory(
            ['no-such-scene.in', '-view', '-10', '10', '-7.5', '7.5',
             '100000000', '100000000'])
        self.assertEqual(code, 2)
        self.assertEqual(errors, 'ray_caster: a view of 100000000 x 100000000 pixels '
                                 'is over the limit of 100,000,000 pixels\n')
        self.assertEqual(files, {'image.ppm': self.PREVIOUS})

    def test_signals_while_workers_run(self):
        for signum, group, expected_code, line in ENDINGS:
            with self.subTest(signum=signum):
                code, errors, names, kept, left = interrupted_render(signum, group)
                self.assertEqual((code, errors), (expected_code, line))
                self.assertEqual(sorted(names), ['bunny.in', 'image.ppm'])
                self.assertEqual(kept, self.PREVIOUS)
                self.assertEqual(left, [])

    def test_ctrl_c_then_sigterm_during_the_cleanup(self):
        # A second signal in the middle of the cleanup: still one line, no
        # traceback, the old image and no process left. (The exit code is
        # 130, or the SIGTERM's own if it lands after main has returned.)
        code, errors, names, kept, left = interrupted_render(
            signal.SIGINT, group=True, then=signal.SIGTERM)
        self.assertIn(code, (130, 143, -signal.SIGTERM))
        self.assertIn(errors, (b'interrupted\n', b'terminated\n'))
        self.assertEqual(sorted(names), ['bunny.in', 'image.ppm'])
        self.assertEqual(kept, self.PREVIOUS)
        self.assertEqual(left, [])

    def test_regression_nul_in_a_file_name(self):
        # main(['\x00']) once let open()'s ValueError escape.
        code, errors, files = self.run_in_directory(['scene\x00.in'])
        self.assertEqual(code, 1)
        self.assertIn('embedded null byte', errors)
        code, errors, files = self.run_in_directory([sample('sphere.in'), '-o', 'a\x00b'])
        self.assertEqual(code, 1)
        self.assertEqual(files, {'image.ppm': self.PREVIOUS})

    def test_regression_light_1e308_away(self):
        # A light 1e308 away from the spheres once divided by zero building
        # the light buffer (its axis had an infinite length).
        spheres = read_bytes(sample('bunny_small.in'))[:2000].rsplit(b'\n', 1)[0]
        with in_temporary_directory():
            with open('scene.in', 'wb') as scene:
                scene.write(spheres + b'\n')
            code, errors = run_main(['scene.in', '-view', '-10', '10', '-7.5', '7.5',
                                     '16', '12', '-light', '-100', '-1e308', '-100',
                                     '1.5', '1.5', '1.5'])
            self.assertEqual((code, errors), (0, ''))

    def test_fuzz(self):
        # Scene files and flag lists mutated at random (fixed seeds): for
        # every case the exit code is 0, 1 or 2, nothing escapes main, a
        # success leaves a valid P3 of the size asked for, and a failure the
        # previous image.
        rng = random.Random(2024)
        base = read_bytes(sample('sphere.in')) + read_bytes(sample('bunny_small.in'))[:3000]
        values = ['0', '-1', '1.5', '7', 'nan', 'inf', '-inf', '1e400', '1e-400',
                  '1e308', '-1e308', 'bob', '', '0x10', '1_0', '16', '3', '\x00', '-eye']
        flags = [['-eye', '0', '0', '-14'], ['-light', '-100', '100', '-100', '1.5', '1.5', '1.5'],
                 ['-ambient', '1', '1', '1'], ['-j', '1'], ['-q'], ['-fish', '2']]
        with in_temporary_directory():
            for _ in range(case_count(300)):
                data = bytearray(base)
                for _ in range(rng.randrange(4)):
                    kind = rng.randrange(5)
                    at = rng.randrange(len(data) + 1)
                    if kind == 0:
                        data[at:at] = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 30)))
                    elif kind == 1:
                        del data[at:at + rng.randrange(1, 200)]
                    elif kind == 2:
                        data[at:at] = rng.choice(values).encode('latin-1') + b' '
                    elif kind == 3:
                        data[at:at] = data[:rng.randrange(200)]
                    else:
                        data = data[:at]
                with open('scene.in', 'wb') as scene:
                    scene.write(data)
                argv = ['scene.in', '-view', '-10', '10', '-7.5', '7.5',
                        rng.choice(['16', '8', '1', rng.choice(values)]),
                        rng.choice(['12', '6', '1', rng.choice(values)])]
                for flag in rng.sample(flags, rng.randrange(len(flags) + 1)):
                    flag = list(flag)
                    if rng.random() < 0.5 and len(flag) > 1:
                        flag[rng.randrange(1, len(flag))] = rng.choice(values)
                    if rng.random() < 0.2:
                        flag = flag[:rng.randrange(len(flag) + 1)]
                    argv += flag * rng.choice([1, 1, 2])
                if rng.random() < 0.1:
                    argv = rng.sample(argv, len(argv))
                with open('image.ppm', 'wb') as previous:
                    previous.write(self.PREVIOUS)
                try:
                    code, errors = run_main(argv)
                except BaseException as error:  # a traceback, for a user
                    self.fail('%r escaped main for %r' % (error, argv))
                self.assertIn(code, (0, 1, 2), argv)
                self.assertNotIn('Traceback', errors)
                written = read_bytes('image.ppm')
                if code != 0:
                    self.assertEqual(written, self.PREVIOUS, argv)
                    continue
                settings = commandline.parse_arguments(argv)
                words = written.split()
                width, height = settings.view[4:]
                self.assertEqual(words[:4], [b'P3', b'%d' % width, b'%d' % height, b'255'])
                numbers = [int(word) for word in words[4:]]
                self.assertEqual(len(numbers), width * height * 3, argv)
                self.assertTrue(all(0 <= n <= 255 for n in numbers), argv)
                self.assertEqual(sorted(os.listdir('.')), ['image.ppm', 'scene.in'])


def interrupted_render(signum, group, then=None):
    """Start a long render with a worker process, signal it once the worker
    runs (and then again with then, at once), and return the exit code,
    standard error, the directory's files, image.ppm and the processes left
    (the render is many seconds of work, of which only the start is done)."""
    with tempfile.TemporaryDirectory() as directory:
        with open(os.path.join(directory, 'image.ppm'), 'wb') as previous:
            previous.write(TestRobustness.PREVIOUS)
        scene = os.path.join(directory, 'bunny.in')
        with open(scene, 'wb') as copy:
            copy.write(read_bytes(sample('bunny_large.in')))
        process = subprocess.Popen(
            [sys.executable, os.path.join(ROOT, 'ray_caster.py'), scene, '-view',
             '-10', '10', '-7.5', '7.5', '4096', '3072', '-j', '2'], cwd=directory,
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True)
        if not wait_for_child(process):
            process.kill()
            process.communicate()
            raise AssertionError('no worker started')
        (os.killpg if group else os.kill)(process.pid, signum)
        if then is not None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(process.pid, then)
        _, errors = process.communicate(timeout=60)
        return (process.returncode, errors, os.listdir(directory),
                read_bytes(os.path.join(directory, 'image.ppm')),
                processes_naming(scene))


class TestUserInterface(unittest.TestCase):
    """-o and PNG, --compare, --help, the progress line and the summary."""

    def test_png_output_has_the_course_pixels(self):
        with in_temporary_directory():
            code, errors = run_main([sample('casting_test', 'part5.in'), '-o', 'part5.PNG'])
            self.assertEqual((code, errors), (0, ''))
            self.assertEqual(os.listdir('.'), ['part5.PNG'])
            self.assertEqual(decode_png(read_bytes('part5.PNG')),
                             ppm_values(sample('casting_test', 'part5.ppm')))

    def test_other_names_get_p3(self):
        with in_temporary_directory():
            self.assertEqual(run_main([sample('casting_test', 'part5.in'), '-o',
                                       'part5.txt'] + SMALL_VIEW), (0, ''))
            self.assertEqual(read_bytes('part5.txt'),
                             read_bytes(sample('casting_test', 'part5_small.ppm')))

    def compare(self, first, second, *more):
        """Return (exit code, standard output, standard error) of
        --compare on two images given as bytes."""
        with in_temporary_directory():
            with open('a.ppm', 'wb') as a, open('b.ppm', 'wb') as b:
                a.write(first)
                b.write(second)
            out, errors = io.StringIO(), io.StringIO()
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(errors):
                code = ray_caster.main(['--compare', 'a.ppm', 'b.ppm'] + list(more))
            pictures = {name: read_bytes(name) for name in os.listdir('.')
                        if name not in ('a.ppm', 'b.ppm')}
        return code, out.getvalue(), errors.getvalue(), pictures

    def test_compare_identical(self):
        course = read_bytes(sample('casting_test', 'part5_small.ppm'))
        # the same pixels in P6 and in one line of P3 are still identical
        as_p6 = b'P6 20 20 255\n' + ppm_values(sample('casting_test', 'part5_small.ppm'))[2]
        self.assertEqual(self.compare(course, as_p6)[:3], (0, 'identical: 20 x 20\n', ''))

    def test_compare_off_by_one(self):
        course = read_bytes(sample('casting_test', 'part5_small.ppm'))
        words = course.split(b'\n')
        words[4 + 3 * 45] = b'%d' % (int(words[4 + 3 * 45]) ^ 1)  # one channel, by 1
        code, out, errors, pictures = self.compare(course, b'\n'.join(words), '-o', 'd.png')
        # Pixel 45 is column 5 of row 2; its green channel changed.
        red, green, blue = (int(word) for word in course.split(b'\n')[3 + 3 * 45:6 + 3 * 45])
        self.assertEqual((code, out, errors),
                         (1, '(5, 2): a.ppm has %d %d %d, b.ppm has %d %d %d   [--explain 5 2]\n'
                             '20 x 20: 1 pixel differs, largest channel difference 1\n'
                          % (red, green, blue, red, green ^ 1, blue) + EXPLAIN_HINT, ''))
        width, height, pixels = decode_png(pictures['d.png'])
        self.assertEqual((width, height), (20, 20))
        reds = [i // 3 for i in range(0, len(pixels), 3) if pixels[i + 1] == 0]
        self.assertEqual(reds, [45])

    def test_compare_different_sizes(self):
        code, out, errors, pictures = self.compare(
            read_bytes(sample('casting_test', 'part5_small.ppm')),
            read_bytes(sample('casting_test', 'part4.ppm')))
        self.assertEqual(code, 1)
        self.assertIn('the sizes differ', out)
        self.assertIn('20 x 20', out)
        self.assertIn('512 x 384', out)

    def test_compare_unreadable(self):
        code, out, errors, pictures = self.compare(b'not an image', b'P3 1 1 255 0 0 0')
        self.assertEqual(code, 2)
        self.assertEqual(errors, 'ray_caster: a.ppm: not a PPM image (P3 or P6)\n')
        self.assertEqual(run_main(['--compare', 'only-one.ppm'])[0], 2)

    def test_help(self):
        for flag in ('-h', '--help'):
            with self.subTest(flag=flag):
                out = io.StringIO()
                with contextlib.redirect_stdout(out):
                    code = ray_caster.main([sample('sphere.in'), flag])
                self.assertEqual(code, 0)
                text = out.getvalue()
                self.assertTrue(text.startswith(commandline.USAGE))
                # the first line also names this program's own flags
                self.assertIn('[-o FILE] [-j N] [-q]', text.splitlines()[0])
                for word in ('-eye', '-view', '-light', '-ambient', '-o', '-j', '-q',
                             '--compare', '(0 0 -14)', '(-10 10 -7.5 7.5 512 384)',
                             '(-100 100 -100 1.5 1.5 1.5)', '(1 1 1)', '129', '130',
                             '143'):
                    self.assertIn(word, text)

    # RAY_CASTER_PROGRESS_AFTER=0 shows the progress line from the first
    # block of rows on, however fast the machine renders.
    SHOW_AT_ONCE = dict(os.environ, RAY_CASTER_PROGRESS_AFTER='0')

    def test_no_progress_when_not_a_terminal(self):
        # Progress asked for at once, standard error a pipe: not a byte.
        with tempfile.TemporaryDirectory() as directory:
            done = subprocess.run([sys.executable, os.path.join(ROOT, 'ray_caster.py'),
                                   sample('sphere.in'), '-j', '1'],
                                  cwd=directory, stderr=subprocess.PIPE,
                                  env=self.SHOW_AT_ONCE)
        self.assertEqual((done.returncode, done.stderr), (0, b''))

    def on_terminal(self, *flags):
        """Return what a render of sphere.in in 48 blocks of rows, with the
        progress line asked for at once, writes to a terminal."""
        import pty
        master, slave = pty.openpty()
        with tempfile.TemporaryDirectory() as directory:
            process = subprocess.Popen(
                [sys.executable, os.path.join(ROOT, 'ray_caster.py'),
                 sample('sphere.in'), '-j', '1'] + list(flags), cwd=directory,
                stderr=slave, env=self.SHOW_AT_ONCE)
            os.close(slave)
            seen = b''
            while True:
                try:
                    more = os.read(master, 4096)
                except OSError:  # the terminal closed: the program ended
                    break
                if not more:
                    break
                seen += more
            process.wait()
            os.close(master)
        self.assertEqual(process.returncode, 0)
        return seen.decode()

    def test_progress_and_summary_on_a_terminal(self):
        seen = self.on_terminal()
        # The first block of 8 rows: 2% of 384.
        self.assertRegex(seen, r'^\rrendering   2%  8/384 rows  0:\d\d elapsed, '
                               r'about \d+:\d\d left')
        # The line is cleared, then one summary line follows.
        last = seen.rsplit('\r\x1b[K', 1)[1]
        self.assertRegex(last, r'^wrote image.ppm: 512 x 384, 2 spheres, '
                               r'[0-9.]+ s\r?\n$')

    def test_progress_after(self):
        # Each row: the setting and the seconds it gives.
        rows = [(None, 0.5), ('0', 0.0), ('2.5', 2.5), ('-1', 0.5), ('soon', 0.5)]
        for setting, expected in rows:
            with self.subTest(setting=setting):
                environment = dict(os.environ)
                environment.pop('RAY_CASTER_PROGRESS_AFTER', None)
                if setting is not None:
                    environment['RAY_CASTER_PROGRESS_AFTER'] = setting
                with unittest.mock.patch.dict(os.environ, environment, clear=True):
                    self.assertEqual(output.progress_after(), expected)

    def test_quiet_on_a_terminal(self):
        self.assertEqual(self.on_terminal('-q'), '')


class TestSystem(unittest.TestCase):
    """The programs as a user runs them, byte for byte against the course's
    reference images in samples/."""

    def run_program(self, *argv):
        """Run a program of this package in a new directory; return its
        exit code, standard output, standard error and image.ppm (or None)."""
        with tempfile.TemporaryDirectory() as directory:
            done = subprocess.run([sys.executable, os.path.join(ROOT, argv[0])]
                                  + list(argv[1:]), cwd=directory,
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE)
            image = os.path.join(directory, 'image.ppm')
            written = read_bytes(image) if os.path.exists(image) else None
        return done.returncode, done.stdout, done.stderr, written

    def assertRendersReference(self, reference, *argv):
        code, _, errors, image = self.run_program('ray_caster.py', *argv)
        self.assertEqual((code, errors), (0, b''))
        self.assertTrue(image == read_bytes(sample(reference)),
                        '%s differs from %s' % (' '.join(argv), reference))

    def test_the_textbook_baseline_gives_the_course_images(self):
        # bench.py's yardstick does the whole assignment: Part 5 at the
        # course's small and full views, byte for byte.
        spheres = textbook.read_spheres(sample('casting_test', 'part5.in'))
        for view, name in ((contract.SMALL_VIEW, 'part5_small.ppm'),
                           (textbook.VIEW, 'part5.ppm')):
            with self.subTest(name=name):
                self.assertTrue(textbook.render(spheres, view).encode()
                                == read_bytes(sample('casting_test', name)))

    def test_casting_test_prints_part5(self):
        code, output, errors, _ = self.run_program('casting_test.py')
        self.assertEqual((code, errors), (0, b''))
        self.assertTrue(output == read_bytes(sample('casting_test', 'part5.ppm')))

    def test_sphere_light_ambient(self):
        self.assertRendersReference(
            'sphere_light_ambient.ppm', sample('sphere.in'),
            '-light', '-100', '100', '-100', '0.8', '1.5', '0.8',
            '-ambient', '0.2', '1.0', '0.2')

    def test_casting_test_parts_through_ray_caster(self):
        # Parts 1 to 4 are Part 5's scene with the later terms switched off
        # in the finish (part1.in .. part4.in); part5.in is Part 5's scene.
        for part in range(1, 6):
            scene = sample('casting_test', 'part%d.in' % part)
            with self.subTest(part=part):
                self.assertRendersReference(
                    os.path.join('casting_test', 'part%d.ppm' % part), scene)
                self.assertRendersReference(
                    os.path.join('casting_test', 'part%d_small.ppm' % part),
                    scene, *SMALL_VIEW)

    def test_independent_references(self):
        self.assertRendersReference(os.path.join('independent', 'sphere.ppm'),
                                    sample('sphere.in'))
        self.assertRendersReference(os.path.join('independent', 'bunny_small.ppm'),
                                    sample('bunny_small.in'))
