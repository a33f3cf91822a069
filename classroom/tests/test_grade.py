"""Tests of the grader (classroom/grade.py) on a class of students with one
bug each: the exact verdict of every check, the reports, the gradebook,
the limits, and signals."""

import contextlib
import csv
import io
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import unittest
import unittest.mock

from classroom import contract, grade

from engine.tests.support import (children, _command_line, decode_png,
                                  read_bytes, ROOT, setUpModule,
                                  tearDownModule, wait_for_child)


# Students the grading tests make: copies of this project's modules with
# one deliberate bug each, as (file, the text, what replaces it).
BUGGY_STUDENTS = {
    'correct': [],
    'dot_sign': [('vector_math.py', '+ vector1.z * vector2.z', '- vector1.z * vector2.z')],
    'far_root': [('collisions.py', '    if near >= 0.0:\n        return near\n', '')],
    'no_shadow': [('cast.py', 'if l_dot_n > 0.0 and not in_shadow(p_e, l_dir, light.pt, '
                              'sphere_list, sphere):', 'if l_dot_n > 0.0:')],
    'eye_not_p_e': [('cast.py', 'specular_highlight(l_dir, l_dot_n, normal, point, p_e,',
                     'specular_highlight(l_dir, l_dot_n, normal, point, point,')],
    'line_from_0': [('engine/scene.py', 'enumerate(lines, 1)', 'enumerate(lines)')],
    'no_length': [('vector_math.py', 'def length_vector(', 'def _length_vector(')],
    'python2': [('cast.py', 'import sys\n', 'import sys\nprint "casting"\n')],
    'loops': [('data.py', '    def __eq__(self, other):\n',
               '    def __eq__(self, other):\n        while True: pass\n')],
    'exits_at_import': [('utility.py', '\nEPSILON = ', '\nimport sys\nsys.exit(3)\n'
                                                        'EPSILON = ')],
    'prints_at_import': [('vector_math.py', '\nimport math\n',
                          '\nimport math\nprint("vector_math here")\n')],
    'one_argument': [('vector_math.py', 'def scale_vector(vector, scalar):',
                      'def scale_vector(vector, *, scalar=1.0):')],
    'writes_files': [('collisions.py', '\nimport math\n',
                      '\nimport math\nopen("junk.txt", "w").write("written")\n')],
}


def make_students(root):
    """Make a folder of students in root: BUGGY_STUDENTS, each a copy of
    this project's modules with its bug, and 'subset', only data.py,
    utility.py and vector_math.py; return {name: directory}."""
    modules = sorted(name for name in os.listdir(ROOT) if name.endswith('.py'))
    engine = os.path.join(ROOT, 'engine')
    made = {}
    for name, edits in list(BUGGY_STUDENTS.items()) + [('subset', None)]:
        directory = made[name] = os.path.join(root, name)
        os.mkdir(directory)
        for module in (modules if edits is not None
                       else ['data.py', 'utility.py', 'vector_math.py']):
            shutil.copyfile(os.path.join(ROOT, module), os.path.join(directory, module))
        if edits is not None:  # ray_caster.py hands off to the engine
            shutil.copytree(engine, os.path.join(directory, 'engine'),
                            ignore=shutil.ignore_patterns('__pycache__', 'tests'))
        for module, old, new in edits or []:
            path = os.path.join(directory, module)
            with open(path) as stream:
                text = stream.read()
            assert old in text, '%s: %r is not in %s' % (name, old, module)
            with open(path, 'w') as stream:
                stream.write(text.replace(old, new, 1))
    return made


def files_of(directory):
    """Return {name: bytes} of the files in directory and below."""
    found = {}
    for top, _, names in os.walk(directory):
        for name in names:
            path = os.path.join(top, name)
            found[os.path.relpath(path, directory)] = read_bytes(path)
    return found


class TestGrade(unittest.TestCase):
    """grade.py on a class of students with one bug each: the exact
    verdict of every check for each, the messages, the reports, the
    pictures, the gradebook, and the students' folders left alone."""

    @classmethod
    def setUpClass(cls):
        cls.directory = tempfile.mkdtemp()
        os.mkdir(os.path.join(cls.directory, 'class'))
        cls.students = make_students(os.path.join(cls.directory, 'class'))
        cls.before = {name: files_of(path) for name, path in cls.students.items()}
        cls.grades = os.path.join(cls.directory, 'grades')
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            # A CPU second for a function check: a hundred times what one
            # takes, and the loops student stops soon.
            cls.code = grade.main([os.path.join(cls.directory, 'class'), '-o', cls.grades,
                                   '-t', '1'])
        cls.output = out.getvalue()
        with open(os.path.join(cls.grades, 'gradebook.csv'), newline='') as stream:
            rows = list(csv.reader(stream))
        cls.header, cls.rows = rows[0], {row[0]: row for row in rows[1:]}

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.directory)

    def verdicts(self, student):
        """Return {check: verdict} of a student's row, the passes left out."""
        row = self.rows[student]
        return {name: verdict for name, verdict in zip(self.header[1:-2], row[1:-2])
                if verdict != 'pass'}

    def report(self, student):
        with open(os.path.join(self.grades, student + '.txt')) as stream:
            return stream.read()

    def detail(self, student, check):
        """Return the detail of the check whose name holds check in a
        student's report (a row: two spaces, the verdict in 10, a space,
        the name in 46, a space, the detail), or None."""
        for line in self.report(student).splitlines():
            if line[2:12].strip() in ('FAIL', 'ERROR', 'MISSING', 'TIMED OUT') \
                    and check in line[13:59]:
                return line[60:]
        return None

    def test_every_verdict(self):
        checks = contract.all_checks()
        every = ['%s %s' % (c.part, c.name) for c in checks]
        functions = [name for name, c in zip(every, checks) if isinstance(c, contract.Check)]
        programs = [name for name, c in zip(every, checks)
                    if isinstance(c, contract.ProgramCheck)]
        casting = [name for name, c in zip(every, checks)
                   if isinstance(c, contract.Check) and 'cast' in c.needs]
        equality = [name for name in every if name.endswith('__eq__')]
        colliding = [name for name, c in zip(every, checks)
                     if isinstance(c, contract.Check) and 'collisions' in c.needs]
        self.assertEqual((len(every), len(functions), len(programs), len(casting),
                          len(equality), len(colliding)), (43, 36, 7, 11, 7, 3))

        def each(names, verdict):
            return dict.fromkeys(names, verdict)
        casting_test = 'E casting_test.py prints Part 5'
        expected = {
            'correct': {},
            'dot_sign': dict(each(casting + [casting_test], 'fail'), **{
                '2 dot_vector': 'fail', '2 length_vector': 'error',
                '2 normalize_vector': 'error', '3 sphere_intersection_point': 'fail',
                '3 find_intersection_points': 'fail', '3 sphere_normal_at_point': 'error'}),
            # Hit from behind, a point is dark on the lit side: only the
            # diffuse and specular parts show it (Parts 1-3 are flat).
            'far_root': each(['3 sphere_intersection_point', '3 find_intersection_points',
                              'D4 cast_ray: diffuse', 'D4 cast_ray: shadow',
                              'D4 cast_all_rays: Part 4, small view', 'D5 cast_ray: specular',
                              'D5 cast_all_rays: Part 5, small view', casting_test], 'fail'),
            # ray_caster.py renders through render.py, which cast.py's bugs
            # do not reach; casting_test.py prints through cast_all_rays.
            'no_shadow': each(['D4 cast_ray: shadow', casting_test], 'fail'),
            'eye_not_p_e': each(['D5 cast_ray: specular', 'D5 cast_all_rays: Part 5, small view',
                                 casting_test], 'fail'),
            'line_from_0': each(['E ray_caster.py: malformed lines'], 'fail'),
            'no_length': dict(each(casting + programs, 'error'), **{
                '2 length_vector': 'missing'}),
            'python2': each(casting + programs, 'error'),
            'loops': each(equality, 'timed out'),
            'exits_at_import': dict(each(functions, 'error'), **each(programs, 'fail')),
            'prints_at_import': each([casting_test], 'fail'),
            'one_argument': each(['2 scale_vector', '2 normalize_vector'] + colliding
                                 + casting + [casting_test], 'error'),
            'writes_files': {},
            'subset': each(colliding + casting + programs, 'missing'),
        }
        self.assertEqual(set(self.rows), set(expected))
        for student, verdicts in expected.items():
            with self.subTest(student=student):
                self.assertEqual(self.verdicts(student), verdicts)
                row = self.rows[student]
                self.assertEqual(row[-2:], [str(43 - len(verdicts)), '43'])

    def test_the_messages(self):
        line_of = {}
        for student, module, text in (('loops', 'data.py', 'while True: pass'),
                                      ('python2', 'cast.py', 'print "casting"'),
                                      ('exits_at_import', 'utility.py', 'sys.exit(3)')):
            with open(os.path.join(self.students[student], module)) as stream:
                line_of[student] = stream.read().split(text)[0].count('\n') + 1
        said = ', '.join('"malformed sphere on line %d ... skipping"' % n for n in (1, 3, 4, 6, 7))
        zero = ', '.join('"malformed sphere on line %d ... skipping"' % n for n in (0, 2, 3, 5, 6))
        cases = [
            ('dot_sign', 'dot_vector',
             'dot_vector(Vector(1, 2, 3), Vector(4, -5, 6)): expected 12, got -24'),
            ('line_from_0', 'malformed lines', 'expected %s, got %s' % (said, zero)),
            ('loops', 'Point.__eq__',
             'over 1 s of CPU time, in data.py line %d (__eq__)' % line_of['loops']),
            ('no_length', 'length_vector', 'vector_math.py defines no length_vector'),
            ('subset', 'cast_ray: shadow', 'no cast.py'),
            ('subset', 'no arguments', 'no ray_caster.py'),
            ('one_argument', 'scale_vector',
             'TypeError: scale_vector() takes 1 positional argument but 2 were given'),
            ('exits_at_import', 'Point',
             'data.py: SystemExit: 3 (utility.py line %d, in <module>)'
             % line_of['exits_at_import']),
            ('prints_at_import', 'casting_test.py',
             'the output does not start with P3: vector_math'),
            ('far_root', 'sphere_intersection_point',
             'sphere_intersection_point(Ray((0, 0, -5), <0, 0, 1>), sphere at (0, 0, 0) '
             'radius 1) [in front: the near point]: expected the Point (0, 0, -1), got '
             '(0, 0, 1)'),
            ('no_shadow', 'cast_ray: shadow',
             'cast_ray(a sphere between p_e and the light): expected Color(0.1, 0.08, 0.04), '
             'got Color(0.3, 0.32, 0.2)'),
            ('eye_not_p_e', 'cast_ray: specular',
             'cast_ray(specular 0.5, roughness 0.5, R . V_dir = 0.8): expected '
             'Color(0.62, 0.8, 0.84), got Color(0.3, 0.32, 0.2)'),
        ]
        for student, check, detail in cases:
            with self.subTest(student=student, check=check):
                self.assertEqual(self.detail(student, check), detail)
        # A syntax error names the file and the line (its wording is the
        # interpreter's own, which changes between versions).
        python2 = self.detail('python2', 'cast_ray: hit or miss')
        self.assertTrue(python2.startswith('cast.py: SyntaxError: '), python2)
        self.assertTrue(python2.endswith('(cast.py line %d)' % line_of['python2']), python2)
        missing = self.detail('no_length', 'cast_ray: hit or miss')
        self.assertTrue(missing.startswith("cast.py: ImportError: cannot import name "
                                           "'length_vector' from 'vector_math' "
                                           "(vector_math.py)"), missing)

    def test_images_that_differ_come_with_explanations_and_pictures(self):
        report = self.report('eye_not_p_e')
        lines = report.splitlines()
        at = next(i for i, line in enumerate(lines) if 'cast_all_rays: Part 5' in line)
        self.assertRegex(lines[at], r'FAIL +cast_all_rays: Part 5, small view +cast_all_rays'
                                    r'\(Part 5.s scene, the small view\): \d+ of 400 pixels '
                                    r'differ, largest difference \d+; \(\d+, \d+\): got ')
        explained = [line.split('explain ', 1)[1] for line in lines[at + 1:at + 4]]
        for text in explained:
            column, row, program = re.match(r'\((\d+), (\d+)\): python (\S+) ', text).groups()
            # The project's ray_caster.py, as it can be typed from here.
            self.assertTrue(os.path.samefile(program, os.path.join(ROOT, 'ray_caster.py')))
            self.assertTrue(text.endswith('samples/casting_test/part5.in -view 0.05859357 '
                                          '0.44921857 2.03125 2.421875 20 20 --explain %s %s'
                                          % (column, row)), text)
        picture = lines[at + 4].split('difference picture: ')[1]
        self.assertEqual(picture, os.path.join(self.grades, 'eye_not_p_e',
                                               'd5-cast-all-rays-part-5-small-view.png'))
        width, height, pixels = decode_png(read_bytes(picture))
        differing = int(re.search(r'(\d+) of 400 pixels differ', lines[at]).group(1))
        reds = sum(1 for i in range(0, len(pixels), 3)
                   if pixels[i + 1] == 0 and pixels[i + 2] == 0)
        self.assertEqual((width, height, reds), (20, 20, differing))
        # Passing images get no picture; only failing ones do.
        self.assertEqual(sorted(os.listdir(os.path.join(self.grades, 'eye_not_p_e'))),
                         ['d5-cast-all-rays-part-5-small-view.png',
                          'e-casting-test-py-prints-part-5.png'])
        self.assertFalse(os.path.exists(os.path.join(self.grades, 'correct')))

    def test_the_class_summary_and_gradebook(self):
        self.assertEqual(self.code, 1)
        lines = self.output.splitlines()
        self.assertEqual(lines[:2], ['correct: 43 of 43 checks pass',
                                     'dot_sign: 25 of 43 checks pass: 15 fail, 3 error'])
        self.assertEqual(lines[-1], '14 students, 2 passing every check; gradebook: %s, '
                                    'reports beside it'
                         % os.path.join(self.grades, 'gradebook.csv'))
        self.assertEqual(self.header[0], 'student')
        self.assertEqual(self.header[-2:], ['passed', 'checks'])
        self.assertEqual(self.header[1:4], ['1 Point', '1 Vector', '1 Ray'])
        self.assertEqual(sorted(name for name in os.listdir(self.grades)
                                if name.endswith('.txt')),
                         sorted(name + '.txt' for name in self.rows))

    def test_the_students_folders_are_left_as_they_were(self):
        # writes_files wrote junk.txt where it ran: in a copy, not here.
        for name, path in self.students.items():
            with self.subTest(student=name):
                self.assertEqual(files_of(path), self.before[name])

    def test_one_student(self):
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            code = grade.main([self.students['subset']])
        lines = out.getvalue().splitlines()
        self.assertEqual(code, 1)
        self.assertEqual(lines[0], 'subset (%s): 3 of the 8 assignment files'
                         % self.students['subset'])
        self.assertEqual(lines[2:4], ['Part 1: the data classes', '  pass       Point'])
        self.assertIn('  MISSING    sphere_intersection_point                      '
                      'no collisions.py', lines)
        self.assertEqual(lines[-1], '22 of 43 checks pass: 21 missing')

    def test_usage(self):
        empty = os.path.join(self.directory, 'empty')
        os.makedirs(empty, exist_ok=True)
        cases = [([], 'usage: python -m classroom.grade'),
                 ([os.path.join(self.directory, 'nowhere')], 'grade: %s is not a directory'
                  % os.path.join(self.directory, 'nowhere')),
                 ([empty], 'grade: %s holds none of the assignment\'s files' % empty),
                 ([empty, '-t', '0'], 'grade: -t takes a whole number from 1, not 0'),
                 ([empty, '--fast'], "grade: unknown argument --fast")]
        for argv, message in cases:
            with self.subTest(argv=argv):
                errors = io.StringIO()
                with contextlib.redirect_stderr(errors):
                    code = grade.main(argv)
                self.assertEqual(code, 2)
                self.assertTrue(errors.getvalue().startswith(message), errors.getvalue())

    def test_help(self):
        for flag in ('-h', '--help'):
            with self.subTest(flag=flag):
                out, errors = io.StringIO(), io.StringIO()
                with contextlib.redirect_stdout(out), contextlib.redirect_stderr(errors):
                    code = grade.main([flag])
                self.assertEqual((code, errors.getvalue()), (0, ''))
                text = out.getvalue()
                self.assertTrue(text.startswith("Check a student's implementation"), text)
                self.assertIn('Exit codes: 0 every check passes', text)
                self.assertTrue(text.endswith(grade.USAGE + '\n'), text)

    def test_the_limits_of_one_check(self):
        # One check (Point) on a data.py that misbehaves as it is
        # imported: waiting, ending the process, taking too much memory.
        options = grade.Options()
        options.time_limit, options.memory_mb = 1, 256
        runner = grade.Runner(options)
        index = [c.name for c in contract.all_checks()].index('Point')
        # Each case: what data.py does, the wall clock's factor (a second
        # for the one that sleeps; for the one that computes, far more
        # than its two CPU seconds can take however busy the machine),
        # and the outcome.
        cases = [
            ('import time\ntime.sleep(120)\n', 1,
             ('timed out', 'over 1 s of wall-clock time (it waited rather than computed: '
                           'input(), sleep?)')),
            # one C call that never looks for signals: killed at the hard limit
            ('total = sum(range(10 ** 12))\n', 60, ('timed out', 'over 1 s of CPU time')),
            ('while True: pass\n', 60,
             ('timed out', 'over 1 s of CPU time, in data.py line 1 (<module>)')),
            ('import os\nos._exit(5)\n', 60,
             ('error', "the check's process ended without a verdict (exit code 5)")),
            ('import os\nos.kill(os.getpid(), 9)\n', 60,
             ('error', "the check's process ended without a verdict (killed by signal "
                       "SIGKILL)")),
            ('hoard = bytearray(512 << 20)\n', 60,
             ('error', 'data.py: MemoryError (data.py line 1, in <module>)')),
            ('name = input()\n', 60,
             ('error', 'data.py: EOFError: EOF when reading a line (data.py line 1, in '
                       '<module>)')),
        ]
        for text, factor, expected in cases:
            with self.subTest(data=text), tempfile.TemporaryDirectory() as copy, \
                    unittest.mock.patch.object(grade, 'WALL_FACTOR', factor), \
                    unittest.mock.patch.object(grade, 'WALL_SPARE', 0):
                with open(os.path.join(copy, 'data.py'), 'w') as stream:
                    stream.write(text)
                work = os.path.join(copy, 'work')
                os.mkdir(work)
                verdict, detail, _ = runner.function_check(index, copy, work)
                self.assertEqual((verdict, detail), expected)

    def test_a_signal_ends_every_check_and_leaves_nothing(self):
        # The loops student's checks run until their CPU time is up: a
        # signal meanwhile ends them all and removes the copies.
        for signum, code, said in ((signal.SIGINT, 130, 'interrupted'),
                                   (signal.SIGTERM, 143, 'terminated')):
            with self.subTest(signal=signum), tempfile.TemporaryDirectory() as scratch:
                environment = dict(os.environ, TMPDIR=scratch)
                process = subprocess.Popen(
                    [sys.executable, '-m', 'classroom.grade', self.students['loops'],
                     '-t', '60'], cwd=ROOT, env=environment, stdout=subprocess.DEVNULL,
                    stderr=subprocess.PIPE)
                self.assertTrue(wait_for_child(process))
                started = children(process.pid)
                process.send_signal(signum)
                try:
                    _, errors = process.communicate(timeout=60)
                except subprocess.TimeoutExpired:
                    process.kill()  # its checks end at their CPU limit
                    process.communicate()
                    self.fail('grade.py still runs a minute after the signal')
                self.assertEqual((process.returncode, errors),
                                 (code, ('grade: %s\n' % said).encode()))
                self.assertEqual(os.listdir(scratch), [])
                for pid in started:
                    self.assertFalse(os.path.exists('/proc/%d' % pid)
                                     and b'contract.py' in _command_line(pid))
