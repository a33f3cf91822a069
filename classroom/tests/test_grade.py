"""Tests of the grader (classroom/grade.py) on a class: this project as a
student, and students with one deliberate bug each; the exact verdict of
every check, the messages, the reports, the pictures, the gradebook, the
limits of one check, and the signals that end a grading."""

import contextlib
import csv
import html.parser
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
import urllib.parse

from classroom import contract, grade, judge, sandbox
from classroom.reference import References

from engine.tests.support import (children, _command_line, decode_png, read_bytes, ROOT,
                                  SAMPLES, setUpModule, tearDownModule, wait_for_child)
from .students import files_of, make_project, make_student

# The class: this project, and students each with a deliberate bug, made
# from the corpus's (students.py) with edits: (the student, [(file, text,
# what replaces it)]).
CLASS = {
    'loops': ('devon', [('data.py', '    return all(', '    while True: pass\n'
                                                       '    return all(')]),
    'exits_at_import': ('alex', [('utility.py', 'epsilon = 0.00001\n',
                                  'import sys\nepsilon = 0.00001\nsys.exit(3)\n')]),
    'prints_at_import': ('alex', [('vector_math.py', 'import math\n',
                                   'import math\nprint("vector_math here")\n')]),
    'one_argument': ('casey', [('vector_math.py', 'def scale_vector(vector, scalar):',
                                'def scale_vector(vector, *, scalar=1.0):')]),
    'alex-python2': ('alex-python2', []),
    'alex-rounds': ('alex-rounds', []),
}
SUBSET = ('data.py', 'utility.py', 'vector_math.py')


def make_class(folder):
    """Make the class in folder; return {name: the student's folder}."""
    made = {'project': make_project(folder)}
    for name, (student, edits) in CLASS.items():
        made[name] = make_student(folder, student, edits)
        if name != student:
            os.rename(made[name], os.path.join(folder, name))
            made[name] = os.path.join(folder, name)
    subset = made['subset'] = os.path.join(folder, 'subset')
    os.mkdir(subset)
    for module in SUBSET:
        shutil.copyfile(os.path.join(made['prints_at_import'], module),
                        os.path.join(subset, module))
    with open(os.path.join(subset, 'vector_math.py')) as stream:
        text = stream.read().replace('print("vector_math here")\n', '')
    with open(os.path.join(subset, 'vector_math.py'), 'w') as stream:
        stream.write(text)
    return made


def line_of(path, text):
    """Return the number of the line of a file that text starts on."""
    with open(path) as stream:
        return stream.read().split(text)[0].count('\n') + 1


class TestGrade(unittest.TestCase):
    """The grader on a class: the exact verdict of every check for each
    student, the messages, the reports, the pictures, the gradebook, and
    the students' folders left alone."""

    @classmethod
    def setUpClass(cls):
        cls.directory = tempfile.mkdtemp()
        cls.class_folder = os.path.join(cls.directory, 'class')
        os.mkdir(cls.class_folder)
        cls.students = make_class(cls.class_folder)
        cls.before = {name: files_of(path) for name, path in cls.students.items()}
        cls.grades = os.path.join(cls.directory, 'grades')
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            # A CPU second for a function check: a hundred times what one
            # takes, and the loops student stops soon.
            cls.code = grade.main([cls.class_folder, '-o', cls.grades, '-t', '1'])
        cls.output = out.getvalue()
        with open(os.path.join(cls.grades, 'gradebook.csv'), newline='',
                  encoding='utf-8-sig') as stream:
            rows = list(csv.reader(stream))
        cls.header, cls.rows = rows[0], {row[0]: row for row in rows[1:]}

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.directory)

    def verdicts(self, student):
        """Return {check: verdict} of a student's row, the passes left out."""
        row, checks = self.rows[student], len(contract.all_checks())
        return {name: verdict for name, verdict in zip(self.header[1:checks + 1],
                                                       row[1:checks + 1])
                if verdict != 'pass'}

    def report(self, student):
        with open(os.path.join(self.grades, 'students', student + '.txt')) as stream:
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
        programs = [name for name, c in zip(every, checks) if isinstance(c, contract.Program)]
        casting = [name for name, c in zip(every, checks)
                   if isinstance(c, contract.Check) and c.subjects[0].startswith('cast.')]
        equality = [name for name in every if name.endswith('__eq__')]
        colliding = [name for name, c in zip(every, checks)
                     if isinstance(c, contract.Check) and c.subjects[0].startswith('collisions')]
        self.assertEqual((len(every), len(functions), len(programs), len(casting),
                          len(equality), len(colliding)), (47, 37, 10, 12, 7, 3))

        def each(names, verdict):
            return dict.fromkeys(names, verdict)
        images = ['D4 cast_all_rays: Part 4, small view', 'D5 cast_all_rays: Part 5, small view']
        expected = {
            'project': {},
            # devon's __eq__ all loop: every equality, nothing else.
            'loops': each(equality, 'timed out'),
            # utility.py ends the process as data.py imports it.
            'exits_at_import': dict(each(functions, 'error'), **each(programs, 'error')),
            # casting_test.py's image starts with what vector_math.py prints.
            'prints_at_import': each(['E casting_test.py prints Part 5'], 'fail'),
            'one_argument': dict(each(['2 scale_vector', '2 normalize_vector'] + colliding
                                      + casting + programs, 'error'),
                                 **{'E ray_caster.py: no arguments': 'pass',
                                    'E ray_caster.py: a scene file not there': 'pass'}),
            'alex-python2': each(casting + programs, 'error'),
            # Rounded: the images from Part 4 on, where values are not whole.
            'alex-rounds': each(images + programs[:8], 'fail'),
            'subset': each(colliding + casting + programs, 'missing'),
        }
        for student in expected:
            expected[student] = {k: v for k, v in expected[student].items() if v != 'pass'}
        self.assertEqual(set(self.rows), set(expected))
        for student, verdicts in expected.items():
            with self.subTest(student=student):
                self.assertEqual(self.verdicts(student), verdicts)
                row = self.rows[student]
                passed = 47 - len(verdicts)
                self.assertEqual(row[-6:-1], [str(passed), '47', str(passed), '47',
                                              '%.1f' % (100 * passed / 47)])

    def test_the_messages(self):
        lines = {name: line_of(os.path.join(self.students[name], module), text)
                 for name, module, text in (('loops', 'data.py', 'while True'),
                                            ('exits_at_import', 'utility.py', 'sys.exit(3)'))}
        cases = [
            ('loops', 'Point.__eq__',
             'over 1 s of CPU time, in data.py line %d (_same)' % lines['loops']),
            ('subset', 'cast_ray: shadow', 'no cast.py'),
            ('subset', 'no arguments', 'no ray_caster.py'),
            ('one_argument', 'scale_vector',
             'TypeError: scale_vector() takes 1 positional argument but 2 were given'),
            ('exits_at_import', 'Point', 'depends on utility.py, which cannot be imported'),
            ('exits_at_import', 'no arguments', 'depends on utility.py, which cannot be imported'),
            ('alex-python2', 'cast_ray: hit or miss', 'depends on cast.py, which is Python 2 code'),
        ]
        for student, check, detail in cases:
            with self.subTest(student=student, check=check):
                self.assertEqual(self.detail(student, check), detail)
        report = self.report('exits_at_import').splitlines()
        self.assertEqual(report[2:4], [
            'To fix first (each with the checks it also costs):',
            '  utility.py cannot be imported: SystemExit: 3 (utility.py line %d, in <module>) '
            '[47 checks]' % lines['exits_at_import']])
        self.assertIn('  cast.py is Python 2 code: print statement at line %d [22 checks]'
                      % line_of(os.path.join(self.students['alex-python2'], 'cast.py'),
                                "print 'converting'"),
                      self.report('alex-python2').splitlines())
        missing = self.detail('one_argument', 'normalize_vector')
        self.assertTrue(missing.startswith('depends on scale_vector, which fails; TypeError: '
                                           'scale_vector() takes 1 positional argument'),
                        missing)

    def test_images_that_differ_come_with_explanations_and_pictures(self):
        lines = self.report('alex-rounds').splitlines()
        at = next(i for i, line in enumerate(lines) if 'cast_all_rays: Part 4' in line
                  and line.startswith('  FAIL'))
        self.assertRegex(lines[at], r'FAIL +cast_all_rays: Part 4, small view +cast_all_rays'
                                    r'\(Part 4.s scene, the small view\): \d+ of 400 pixels '
                                    r'differ, largest difference 1; \(\d+, \d+\): got ')
        explained = [line.split('explain ', 1)[1] for line in lines[at + 1:at + 4]]
        for text in explained:
            column, row, program = re.match(r'\((\d+), (\d+)\): python (\S+) ', text).groups()
            # The project's ray_caster.py, as it can be typed from here.
            self.assertTrue(os.path.samefile(program, os.path.join(ROOT, 'ray_caster.py')))
            self.assertTrue(text.endswith('samples/casting_test/part4.in -view 0.05859357 '
                                          '0.44921857 2.03125 2.421875 20 20 --explain %s %s'
                                          % (column, row)), text)
        picture = lines[at + 4].split('difference picture: ')[1]
        folder = os.path.join(self.grades, 'students', 'alex-rounds')
        self.assertEqual(picture, os.path.join(folder, 'd4-cast-all-rays-part-4-small-view.png'))
        width, height, pixels = decode_png(read_bytes(picture))
        differing = int(re.search(r'(\d+) of 400 pixels differ', lines[at]).group(1))
        reds = sum(1 for i in range(0, len(pixels), 3)
                   if pixels[i + 1] == 0 and pixels[i + 2] == 0)
        self.assertEqual((width, height, reds), (20, 20, differing))
        # The student's own image, pixel for pixel, beside it.
        made = decode_png(read_bytes(picture[:-4] + '-made.png'))
        self.assertEqual(made[:2], (20, 20))
        # Every image that fails gets its pictures, and nothing else does.
        failing = [name for name, verdict in self.verdicts('alex-rounds').items()
                   if name.split(' ', 1)[1] not in ('ray_caster.py: no arguments',)]
        stems = [re.sub(r'[^a-z0-9]+', '-', name.lower()).strip('-') for name in failing]
        self.assertEqual(sorted(os.listdir(folder)),
                         sorted(stem + end for stem in stems for end in ('.png', '-made.png')))
        self.assertFalse(os.path.exists(os.path.join(self.grades, 'students', 'project')))

    def test_the_class_summary_and_gradebook(self):
        self.assertEqual(self.code, 1)
        lines = self.output.splitlines()
        self.assertEqual(lines[0], 'alex-python2: 25 of 47 checks pass: 22 error (1 to fix first)')
        self.assertIn('project: 47 of 47 checks pass', lines)
        self.assertEqual(lines[-1], '8 students, 1 passing every check; gradebook: %s, class '
                                    'page: %s, reports in %s'
                         % (os.path.join(self.grades, 'gradebook.csv'),
                            os.path.join(self.grades, 'index.html'),
                            os.path.join(self.grades, 'students')))
        self.assertEqual(self.header[:4], ['student', '1 Point', '1 Vector', '1 Ray'])
        self.assertEqual(self.header[48:], ['part %s' % p for p in contract.PARTS] + [
            'passed', 'checks', 'score', 'max score', 'percent', 'note'])
        # Per part: the checks passed (a point each), Part 2's 12 for the
        # one_argument student less scale_vector and normalize_vector.
        row = self.rows['one_argument']
        self.assertEqual(row[48:57], ['4', '10', '0', '0', '2', '2', '2', '0', '2'])
        with open(os.path.join(self.grades, 'gradebook.csv'), 'rb') as stream:
            self.assertEqual(stream.read(3), b'\xef\xbb\xbf')  # spreadsheets read UTF-8
        self.assertEqual(sorted(os.listdir(os.path.join(self.grades, 'students'))),
                         sorted([name + '.txt' for name in self.rows] + ['alex-rounds']))

    def test_the_class_page(self):
        # Read back as a browser reads it: every link and picture is there,
        # every student once, with the gradebook's numbers.
        page = ClassPage()
        with open(os.path.join(self.grades, 'index.html'), encoding='utf-8') as stream:
            page.feed(stream.read())
        self.assertEqual(page.scripts, [''])  # its own few lines only: no src=
        for link in page.links:
            with self.subTest(link=link):
                if link.startswith('#'):
                    self.assertIn(link[1:], page.ids | {''})
                else:
                    self.assertNotIn(':', link)  # nothing from anywhere
                    path = os.path.join(self.grades, *urllib.parse.unquote(link).split('/'))
                    self.assertTrue(os.path.isfile(path), path)
        names = [row[0] for row in page.rows]
        self.assertEqual(sorted(names), sorted(self.rows))
        self.assertEqual(len(names), len(set(names)))
        self.assertEqual(sorted(page.sections), sorted(self.rows))
        first = self.header.index('part 1')
        for row in page.rows:
            with self.subTest(student=row[0]):
                book = self.rows[row[0]]
                self.assertEqual(row[1:10], book[first:first + 9])  # each part's points
                self.assertEqual(row[10:12], ['%s of %s' % (book[-4], book[-3]), book[-2]])
        # The rounded student's failing images: three pictures each (theirs,
        # the course's, where they differ), each a link to itself.
        failing = len(self.verdicts('alex-rounds'))
        self.assertEqual(len(page.images), 3 * failing, page.images)
        self.assertLessEqual(set(page.images), set(page.links))

    def test_the_students_folders_are_left_as_they_were(self):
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
        self.assertEqual(lines[1:7], ['', 'To fix first (each with the checks it also costs):',
                                      '  there is no collisions.py [3 checks]',
                                      '  there is no cast.py [12 checks]',
                                      '  there is no casting_test.py [1 check]',
                                      '  there is no ray_caster.py [9 checks]'])
        self.assertIn('  MISSING    sphere_intersection_point                      '
                      'no collisions.py', lines)
        self.assertEqual(lines[-1], '22 of 47 checks pass: 25 missing (4 to fix first)')

    def test_usage(self):
        empty = os.path.join(self.directory, 'empty')
        os.makedirs(empty, exist_ok=True)
        theirs = os.path.join(self.directory, 'theirs')
        os.makedirs(theirs, exist_ok=True)
        with open(os.path.join(theirs, 'index.html'), 'w') as stream:
            stream.write('<p>my own page</p>\n')
        cases = [([], 'usage: python -m classroom.grade'),
                 ([os.path.join(self.directory, 'nowhere')], 'grade: %s is not a folder'
                  % os.path.join(self.directory, 'nowhere')),
                 ([empty], 'grade: %s holds none of the assignment\'s files' % empty),
                 ([empty, '-t', '0'], 'grade: -t takes a whole number from 1 to 86400, not 0'),
                 ([empty, '-t', '9999999999'], 'grade: -t takes a whole number from 1 to 86400'),
                 ([empty, '-t', '\u00b2'], 'grade: -t takes a whole number from 1 to 86400, '
                                           'not \u00b2'),
                 ([empty, '--memory', '99999999999999'],
                  'grade: --memory takes a whole number from 64 to 1099511627776'),
                 ([empty, '-j', '100000'], 'grade: -j takes a whole number from 1 to 256'),
                 ([empty, '--hidden-visibility', 'soon'], 'grade: --hidden-visibility takes '
                                                          'one of hidden, after_due_date'),
                 ([empty, '-o'], 'grade: -o needs a value'),
                 ([empty, '--fast'], "grade: unknown argument --fast"),
                 ([self.students['subset'], '-o', os.path.join(self.students['subset'], 'g')],
                  'grade: -o %s is inside the folder of subset'
                  % os.path.join(self.students['subset'], 'g')),
                 # a page the grader did not write is not written over
                 ([self.class_folder, '-o', theirs], "grade: %s is not the grader's: choose "
                  "another -o" % os.path.join(theirs, 'index.html'))]
        for argv, message in cases:
            with self.subTest(argv=argv):
                errors = io.StringIO()
                with contextlib.redirect_stderr(errors):
                    code = grade.main(argv)
                self.assertEqual(code, 2)
                said = errors.getvalue().splitlines()
                self.assertTrue(said[0].startswith(message), said)
                self.assertTrue(said[-1].startswith('       python -m classroom.grade '
                                                    '--gradescope-bundle'), said)
        with open(os.path.join(theirs, 'index.html')) as stream:
            self.assertEqual(stream.read(), '<p>my own page</p>\n')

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


class ClassPage(html.parser.HTMLParser):
    """What the class page holds: its links (href and src), the ids, the
    table's rows (each cell's text), the students' sections, the scripts."""

    def __init__(self):
        super().__init__()
        self.links, self.images, self.ids, self.scripts = [], [], set(), []
        self.rows, self.sections = [], []
        self.row = self.text = self.heading = None

    def handle_starttag(self, tag, attributes):
        found = dict(attributes)
        self.ids.update([found['id']] if 'id' in found else [])
        self.links += [found[key] for key in ('href', 'src') if key in found]
        if tag == 'img':
            self.images.append(found['src'])
        if tag == 'script':
            self.scripts.append(found.get('src', ''))
        if tag == 'tr' and self.in_body:
            self.row = []
        if tag == 'td':
            self.text = ''
        if tag == 'h2':
            self.heading = ''
        if tag == 'tbody':
            self.in_body = True

    in_body = False

    def handle_endtag(self, tag):
        if tag == 'td' and self.row is not None:
            self.row.append(self.text)
            self.text = None
        if tag == 'tr' and self.row is not None:
            self.rows.append(self.row)
            self.row = None
        if tag == 'h2':
            self.sections.append(self.heading)
            self.heading = None
        if tag == 'tbody':
            self.in_body = False

    def handle_data(self, data):
        if self.text is not None:
            self.text += data
        if self.heading is not None:
            self.heading += data


class TestLimits(unittest.TestCase):
    """One check (Point) on a data.py that misbehaves as it is imported:
    waiting, ending its process, taking too much CPU time or memory."""

    def test_the_limits_of_one_check(self):
        limits = sandbox.Limits(1, 256 << 20, 1 << 20, None)
        references = References(SAMPLES)
        index = [c.name for c in contract.all_checks()].index('Point')
        # Each case: what data.py does, the wall clock (a second for the one
        # that sleeps; for the others, far more than their CPU second can
        # take however busy the machine), and the outcome.
        cases = [
            ('import time\ntime.sleep(120)\n', 1,
             ('timed out', 'over 1 s of wall-clock time (it waited rather than computed: '
                           'input(), sleep?)')),
            # one C call that never looks for signals: killed at the hard limit
            ('total = sum(range(10 ** 12))\n', 60, ('timed out', 'over 1 s of CPU time')),
            ('while True: pass\n', 60,
             ('timed out', 'over 1 s of CPU time, in data.py line 1 (<module>)')),
            ('import os\nos._exit(5)\n', 60,
             ('error', "the check's process ended before it answered (exit code 5)")),
            ('import os\nos.kill(os.getpid(), 9)\n', 60,
             ('error', "the check's process ended before it answered (killed by signal "
                       "SIGKILL)")),
            ('hoard = bytearray(512 << 20)\n', 60,
             ('error', 'data.py: MemoryError (data.py line 1, in <module>)')),
            ('name = input()\n', 60,
             ('error', 'data.py: EOFError: EOF when reading a line (data.py line 1, in '
                       '<module>)')),
        ]
        with sandbox.Sandbox() as box:
            for text, wall, expected in cases:
                with self.subTest(data=text), tempfile.TemporaryDirectory() as copy:
                    with open(os.path.join(copy, 'data.py'), 'w') as stream:
                        stream.write(text)
                    work = os.path.join(copy, 'work')
                    os.mkdir(work)
                    ran = box.run({'mode': 'check', 'student': copy, 'index': index,
                                   'samples': SAMPLES}, work, limits, wall)
                    got = judge.judge(contract.all_checks()[index], ran, references, 1)
                    self.assertEqual((got.verdict, got.detail), expected)


class TestSignals(unittest.TestCase):
    """A signal ends every check's process and leaves nothing behind."""

    def test_a_signal_ends_every_check_and_leaves_nothing(self):
        # The loops student's checks run until their CPU time is up: a
        # signal meanwhile ends them all and removes the copies.
        with tempfile.TemporaryDirectory() as folder:
            loops = make_student(folder, 'devon', CLASS['loops'][1])
            for signum, code, said in ((signal.SIGINT, 130, 'interrupted'),
                                       (signal.SIGTERM, 143, 'terminated'),
                                       (signal.SIGHUP, 129, 'hung up')):
                with self.subTest(signal=signum), tempfile.TemporaryDirectory() as scratch:
                    self._signalled(loops, scratch, signum, code, said)

    def _signalled(self, student, scratch, signum, code, said):
        environment = dict(os.environ, TMPDIR=scratch)
        process = subprocess.Popen(
            [sys.executable, '-m', 'classroom.grade', student, '-t', '60'], cwd=ROOT,
            env=environment, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        self.assertTrue(wait_for_child(process))
        started = children(process.pid)
        process.send_signal(signum)
        try:
            _, errors = process.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            process.kill()  # its checks end at their CPU limit
            process.communicate()
            self.fail('the grader still runs a minute after the signal')
        self.assertEqual((process.returncode, errors), (code, ('grade: %s\n' % said).encode()))
        self.assertEqual(os.listdir(scratch), [])
        for pid in started:
            self.assertFalse(os.path.exists('/proc/%d' % pid)
                             and b'classroom' in _command_line(pid))
