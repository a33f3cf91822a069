"""Tests of what a student's code cannot do to the grader (classroom/
sandbox.py, probe.py, server.py): leave a process running, forge an
answer or a line of a report, shadow the grader's modules, lift its
limits, make it read what it must not, or cost the class its gradebook;
and what the grader does where the platform lacks os.fork, resource or
SIGHUP."""

import contextlib
import csv
import io
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import unittest
import unittest.mock

from classroom import grade, sandbox
from classroom.reference import References

from engine.tests.support import (ROOT, SAMPLES, processes_naming, setUpModule,
                                  tearDownModule)
from .students import make_student

POINT = 'Point'


def write(folder, name, text):
    """Write a file of a student's."""
    with open(os.path.join(folder, name), 'w', encoding='utf-8') as stream:
        stream.write(text)


def graded(folder, checks, **options):
    """Return {check: Outcome} of the student in folder on checks."""
    settings = grade.Options()
    settings.time_limit = 2
    for name, value in options.items():
        setattr(settings, name, value)
    entry = grade.Entry('student', folder, folder, None)
    found = grade.grade_all([entry], settings, References(SAMPLES), lambda *a: None,
                            only={'student': set(checks)})
    return {check.name: outcome for check, outcome in found[0][1]}


def tiny_class(folder, names):
    """Make a class of students that hold only data.py, utility.py and
    vector_math.py (graded quickly: the rest is missing), named names;
    return the class's folder."""
    made = os.path.join(folder, 'class')
    os.mkdir(made)
    for name in names:
        student = make_student(folder, 'alex')
        os.makedirs(os.path.join(made, name))
        for module in ('data.py', 'utility.py', 'vector_math.py'):
            shutil.copyfile(os.path.join(student, module), os.path.join(made, name, module))
        shutil.rmtree(student)
    return made


# A data.py that starts, as it is imported, a child that stays (Popen) and
# a daemon in a session of its own (forked twice), each named by MARKER,
# and waits until both run, so that the check ends with them running.
LEAVER = '''import os, subprocess, sys, time
MARKER = %r
subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(600)', MARKER])
if os.fork() == 0:
    os.setsid()
    if os.fork() == 0:
        os.execv(sys.executable, [sys.executable, '-c',
                 'import time; open("daemon.pid", "w").write("x"); time.sleep(600)', MARKER])
    os._exit(0)
while not os.path.exists('daemon.pid'):
    time.sleep(0.01)
'''


class TestHostile(unittest.TestCase):
    """Student code that does what it should not: each kind a test."""

    def setUp(self):
        self.folder = tempfile.mkdtemp()
        self.student = make_student(self.folder, 'alex')

    def tearDown(self):
        shutil.rmtree(self.folder)

    def test_no_process_outlives_its_check(self):
        marker = 'left-behind-%d' % os.getpid()
        with open(os.path.join(self.student, 'data.py')) as stream:
            data = stream.read()
        write(self.student, 'data.py', LEAVER % marker + data)
        outcomes = graded(self.student, [POINT])
        self.assertEqual(outcomes[POINT].verdict, 'pass')
        self.assertEqual(processes_naming(marker), [])

    def test_an_answer_the_student_s_code_writes_is_not_a_pass(self):
        # It writes an answer to every file it has open (the answers file
        # among them) and leaves no Point to make: no pass, and no forged
        # answer taken.
        forged = ('{"q": 0, "answer": {"class": "Point", "attributes": '
                  '{"x": 1.5, "y": -2.0, "z": 3.25}}}\n')
        write(self.student, 'data.py', 'import os\nfor name in os.listdir("/proc/self/fd"):\n'
                                       '    try:\n        os.write(int(name), %r)\n'
                                       '    except OSError:\n        pass\nPoint = None\n'
              % forged.encode())
        outcome = graded(self.student, [POINT])[POINT]
        self.assertEqual((outcome.verdict, outcome.detail),
                         ('error', "the check's process sent something that is not an answer"))

    def test_a_student_s_text_cannot_forge_a_line_or_reach_the_terminal_raw(self):
        write(self.student, 'data.py', 'class Point:\n    def __init__(self, x, y, z):\n'
                                       '        raise ValueError("no\\n  pass       Vector\\n'
                                       '\\x1b[2J\\udc80")\n')
        outcome = graded(self.student, [POINT])[POINT]
        self.assertEqual(outcome.detail, 'ValueError: no\\n  pass       Vector\\n\\x1b[2J'
                                         '\\udc80 (data.py line 3, in __init__)')
        self.assertTrue(outcome.detail.isprintable())

    def test_a_student_resource_module_changes_nothing(self):
        # One comment line: the grader's own resource is the one it uses.
        write(self.student, 'resource.py', '# my own resource\n')
        self.assertEqual(graded(self.student, [POINT])[POINT].verdict, 'pass')
        # One whose setrlimit does nothing: the memory limit still holds.
        write(self.student, 'resource.py', 'def setrlimit(*args):\n    pass\n')
        with open(os.path.join(self.student, 'data.py')) as stream:
            data = stream.read()
        write(self.student, 'data.py', 'hoard = bytearray(600 << 20)\n' + data)
        outcome = graded(self.student, [POINT], memory_mb=256)[POINT]
        self.assertEqual((outcome.verdict, outcome.detail),
                         ('error', 'data.py: MemoryError (data.py line 1, in <module>)'))

    def test_an_image_that_is_a_link_or_has_a_foreign_comment(self):
        check = 'ray_caster.py: Part 5, every flag given'
        copy = ('import os, sys\n'
                'reference = os.path.join(os.path.dirname(sys.argv[1]), "part5_small.ppm")\n'
                'text = open(reference).read()\n')
        cases = [
            # a link to the grader's own memory: not followed
            (copy + 'os.symlink("/proc/self/mem", "image.ppm")\n',
             ('fail', 'it wrote no image.ppm')),
            # a P3 comment in UTF-8, and one in no encoding at all
            (copy + 'open("image.ppm", "wb").write(b"P3\\n# caf\\xc3\\xa9 \\xff\\xfe\\n" + '
                    'text[3:].encode())\n', ('pass', '')),
        ]
        for program, expected in cases:
            with self.subTest(program=program.splitlines()[-1]):
                write(self.student, 'ray_caster.py', program)
                outcome = graded(self.student, [check])[check]
                self.assertEqual((outcome.verdict, outcome.detail), expected)

    def test_limits_are_capped_to_what_the_platform_takes(self):
        outcome = graded(self.student, [POINT], time_limit=86400, memory_mb=1 << 40)[POINT]
        self.assertEqual(outcome.verdict, 'pass')


class TestClassOfHostileNames(unittest.TestCase):
    """A class whose folders' names are hostile, or one of which cannot be
    read, still gets every report and its gradebook."""

    def test_every_student_has_a_row(self):
        names = ['gradebook.csv', os.fsdecode(b'caf\xe9'), 'index.html', 'unreadable']
        with tempfile.TemporaryDirectory() as folder:
            made = tiny_class(folder, names)
            output = os.path.join(folder, 'grades')
            listdir = os.listdir

            def refusing(path):
                if os.path.basename(path) == 'unreadable':
                    raise PermissionError(13, 'Permission denied')
                return listdir(path)
            out = io.StringIO()
            with unittest.mock.patch('os.listdir', refusing), contextlib.redirect_stdout(out):
                code = grade.main([made, '-o', output, '-t', '1'])
            self.assertEqual(code, 1)
            with open(os.path.join(output, 'gradebook.csv'), newline='',
                      encoding='utf-8-sig') as stream:
                rows = {row[0]: row for row in list(csv.reader(stream))[1:]}
            self.assertEqual(sorted(rows), sorted(['caf\\xe9', 'gradebook.csv', 'index.html',
                                                   'unreadable']))
            self.assertEqual(rows['unreadable'][-1], 'cannot read the folder: Permission denied')
            self.assertEqual(set(rows['unreadable'][1:48]), {'error'})
            self.assertEqual(sorted(os.listdir(os.path.join(output, 'students'))),
                             ['caf%e9.txt', 'gradebook.csv.txt', 'index.html.txt',
                              'unreadable.txt'])
            said = out.getvalue().splitlines()
            self.assertEqual(said[0], 'caf\\xe9: 22 of 47 checks pass: 25 missing (4 to fix '
                                      'first)')
            self.assertEqual(len(said), 5)

    def test_a_reader_that_stops_early_costs_nothing_but_the_output(self):
        with tempfile.TemporaryDirectory() as folder:
            made = tiny_class(folder, ['first', 'second'])
            output = os.path.join(folder, 'grades')
            process = subprocess.Popen([sys.executable, '-m', 'classroom.grade', made, '-o',
                                        output, '-t', '1'], cwd=ROOT, stdout=subprocess.PIPE,
                                       stderr=subprocess.PIPE)
            first = process.stdout.readline()
            process.stdout.close()  # as | head -1 does
            errors = process.stderr.read()
            process.stderr.close()
            process.wait(120)
            self.assertEqual(first, b'first: 22 of 47 checks pass: 25 missing (4 to fix '
                                    b'first)\n')
            self.assertEqual((process.returncode, errors), (1, b''))
            with open(os.path.join(output, 'gradebook.csv'), encoding='utf-8-sig') as stream:
                self.assertEqual(len(stream.read().splitlines()), 3)


# In a check's process, before the probe: no resource module, no SIGXCPU,
# no setitimer, no register_at_fork, as on a platform without them.
_HIDING = ("import os, signal, sys\n"
           "sys.modules['resource'] = None\n"
           "for name in ('SIGXCPU', 'SIGPROF', 'setitimer', 'pthread_sigmask'):\n"
           "    if hasattr(signal, name):\n"
           "        delattr(signal, name)\n"
           "if hasattr(os, 'register_at_fork'):\n"
           "    del os.register_at_fork\n")


class TestPlatforms(unittest.TestCase):
    """Where os.fork, resource, SIGHUP (and the rest of what POSIX gives) are
    missing, the grader runs its checks with the limits the platform has."""

    def test_the_grader_without_fork_resource_or_sighup(self):
        hidden = [(os, 'fork'), (os, 'wait4'), (os, 'killpg'), (signal, 'SIGHUP')]
        saved = [(owner, name, getattr(owner, name)) for owner, name in hidden
                 if hasattr(owner, name)]
        with tempfile.TemporaryDirectory() as folder:
            student = make_student(folder, 'devon')
            write(student, 'utility.py', 'epsilon = 0.00001\n\ndef epsilon_equal(n, m, '
                                         'epsilon=0.00001):\n    while True:\n        pass\n')
            try:
                for owner, name, _ in saved:
                    delattr(owner, name)
                with unittest.mock.patch.object(sandbox, 'BOOT', _HIDING + sandbox.BOOT), \
                        unittest.mock.patch.object(grade, 'wall_seconds', lambda seconds: 3):
                    self.assertFalse(sandbox.can_serve())
                    outcomes = graded(student, [POINT, 'Point.__eq__', 'dot_vector'],
                                      time_limit=1)
                    out = io.StringIO()
                    with contextlib.redirect_stdout(out):  # its signals: no SIGHUP
                        self.assertEqual(grade.main(['--help']), 0)
            finally:
                for owner, name, value in saved:
                    setattr(owner, name, value)
        verdicts = {name: (o.verdict, o.detail) for name, o in outcomes.items()}
        # No CPU limit without resource: the wall clock ends the loop.
        self.assertEqual(verdicts, {
            POINT: ('pass', ''), 'dot_vector': ('pass', ''),
            'Point.__eq__': ('timed out', 'over 3 s of wall-clock time (it waited rather than '
                                          'computed: input(), sleep?)')})
