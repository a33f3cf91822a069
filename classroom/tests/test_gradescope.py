"""Tests of the grader as a Gradescope autograder (classroom/gradescope.py):
the results file Gradescope's specification defines, written by the
grader whatever a submission writes or holds, and the bundle, unpacked
and run as Gradescope runs it, on a tree laid out as Gradescope lays it."""

import contextlib
import io
import json
import os
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import unittest
import unittest.mock
import zipfile

from classroom import contract, grade

from .students import make_student

SPEC_KEYS = {'score', 'execution_time', 'output', 'stdout_visibility', 'tests'}
TEST_KEYS = {'name', 'number', 'score', 'max_score', 'status', 'output', 'visibility'}


def autograder(root):
    """Make a tree as Gradescope lays it out: root/submission (empty) and
    root/results; return the submission's folder."""
    submission = os.path.join(root, 'submission')
    os.makedirs(submission)
    os.makedirs(os.path.join(root, 'results'))
    return submission


def small_submission(folder, inside=''):
    """Put data.py, utility.py and vector_math.py of a student in folder
    (in its subfolder inside): graded quickly, the rest missing."""
    with tempfile.TemporaryDirectory() as scratch:
        student = make_student(scratch, 'alex')
        os.makedirs(os.path.join(folder, inside), exist_ok=True)
        for module in ('data.py', 'utility.py', 'vector_math.py'):
            shutil.copyfile(os.path.join(student, module),
                            os.path.join(folder, inside, module))


def run(root, *flags):
    """Return (exit code, results.json's content) of --gradescope on root."""
    out = io.StringIO()
    with unittest.mock.patch.dict(os.environ, AUTOGRADER_ROOT=root), \
            contextlib.redirect_stdout(out):
        code = grade.main(['--gradescope', '-t', '1'] + list(flags))
    with open(os.path.join(root, 'results', 'results.json')) as stream:
        return code, json.load(stream)


class TestGradescope(unittest.TestCase):
    """results.json and the bundle."""

    def setUp(self):
        self.root = tempfile.mkdtemp()
        self.submission = autograder(self.root)

    def tearDown(self):
        shutil.rmtree(self.root)

    def test_the_results_follow_the_specification(self):
        small_submission(self.submission)
        # A submission that writes its own results, as each check imports it.
        forged = os.path.join(self.root, 'results', 'results.json')
        with open(os.path.join(self.submission, 'data.py'), 'a') as stream:
            stream.write('\nopen(%r, "w").write(\'{"score": 100}\')\n' % forged)
        code, found = run(self.root)
        self.assertEqual(code, 0)
        self.assertEqual(set(found), SPEC_KEYS)
        tests = found['tests']
        checks = contract.all_checks()
        self.assertEqual([t['name'] for t in tests], ['%s %s' % (c.part, c.name)
                                                     for c in checks])
        for test in tests:
            self.assertEqual(set(test), TEST_KEYS)
            self.assertIn(test['status'], ('passed', 'failed'))
            self.assertEqual(test['score'], test['max_score'] if test['status'] == 'passed'
                             else 0)
            self.assertEqual(test['visibility'], 'visible')
        # Numbered by part: the third check of Part 2, the last of Part E.
        self.assertEqual((tests[6]['number'], tests[-1]['number']), ('2.3', 'E.10'))
        # Parts 1 and 2 and the data classes of D2-D4 pass: 22 points.
        self.assertEqual(found['score'], 22.0)
        self.assertEqual(sum(t['score'] for t in tests), 22)
        self.assertEqual(tests[16]['output'], 'MISSING no collisions.py')
        self.assertTrue(found['output'].startswith('22 of 47 checks pass: 25 missing'),
                        found['output'])
        self.assertIsInstance(found['execution_time'], float)
        # The verdicts are the text report's, check for check.
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            grade.main([self.submission, '-t', '1'])
        marks = {line[13:59].strip(): line[2:12].strip() for line in out.getvalue().splitlines()
                 if line[2:12].strip() in ('pass', 'FAIL', 'ERROR', 'MISSING', 'TIMED OUT')}
        self.assertEqual(len(marks), 47)
        for test in tests:
            with self.subTest(test=test['name']):
                mark = marks[test['name'].split(' ', 1)[1]]
                self.assertEqual(test['status'], 'passed' if mark == 'pass' else 'failed')
                self.assertTrue(test['output'].startswith(mark), (test['output'], mark))

    def test_points_and_visibility_from_the_instructor_s_file(self):
        small_submission(self.submission)
        points = os.path.join(self.root, 'points.txt')
        # With a byte order mark, as Notepad saves UTF-8.
        with open(points, 'w', encoding='utf-8-sig') as stream:
            stream.write('# the data classes of Part 1 count more\n1 = 2\n'
                         '2 dot_vector = 5 hidden\nE = 0.5\n')
        _, found = run(self.root, '--points', points, '--hidden-visibility', 'after_published')
        tests = {t['name']: t for t in found['tests']}
        self.assertEqual((tests['1 Point']['max_score'], tests['1 Point']['score']), (2, 2))
        self.assertEqual((tests['2 dot_vector']['max_score'],
                          tests['2 dot_vector']['visibility']), (5, 'after_published'))
        self.assertEqual(tests['E ray_caster.py: no arguments']['max_score'], 0.5)
        # Part 1's 4 checks x 2, Part 2's 11 others x 1 and dot_vector's 5,
        # and the 6 data classes of D2-D4 x 1.
        self.assertEqual(found['score'], 30.0)

    def test_a_points_file_that_cannot_be_used_is_a_usage_error(self):
        points = os.path.join(self.root, 'points.txt')
        cases = [('1 Nothing = 2\n', 'grade: %s line 1: no check 1 Nothing' % points),
                 ('D4 = lots\n', 'grade: %s line 1: lots is not a number of points' % points),
                 ('D4 2\n', "grade: %s line 1: expected 'PART [CHECK] = POINTS [hidden]'"
                  % points),
                 # Saved as Notepad's "Unicode" saves it.
                 ('D4 = 2\n'.encode('utf-16'), 'grade: cannot read %s: it is not UTF-8 text'
                  % points)]
        for text, message in cases:
            with self.subTest(text=text):
                with open(points, 'wb') as stream:
                    stream.write(text if isinstance(text, bytes) else text.encode('utf-8'))
                errors = io.StringIO()
                with contextlib.redirect_stderr(errors):
                    code = grade.main(['--gradescope', '--points', points])
                self.assertEqual(code, 2)
                self.assertTrue(errors.getvalue().startswith(message), errors.getvalue())

    def test_a_submission_that_cannot_be_graded_gets_a_reason_and_no_score(self):
        cases = [
            ('empty', lambda folder: None, "the submission is empty: upload the assignment's "
                                           "files (data.py,"),
            ('a zip', lambda folder: open(os.path.join(folder, 'hw5.zip'), 'wb').close(),
             "the submission is a zip file (hw5.zip): upload the assignment's files"),
            ('other files', lambda folder: open(os.path.join(folder, 'notes.txt'), 'w').close(),
             "the submission holds none of the assignment's files"),
        ]
        for label, make, reason in cases:
            with self.subTest(submission=label):
                shutil.rmtree(self.submission)
                os.mkdir(self.submission)
                make(self.submission)
                code, found = run(self.root)
                self.assertEqual(code, 0)
                self.assertEqual((found['score'], found['tests']), (0.0, []))
                self.assertTrue(found['output'].startswith(reason), found['output'])
                self.assertNotIn('\n', found['output'])

    def test_an_unreadable_submission(self):
        listdir = os.listdir

        def refusing(path):
            if path == self.submission:
                raise PermissionError(13, 'Permission denied')
            return listdir(path)
        with unittest.mock.patch('os.listdir', refusing):
            code, found = run(self.root)
        self.assertEqual((code, found['score'], found['output']),
                         (0, 0.0, 'the submission cannot be read: Permission denied'))

    def test_a_grading_stopped_by_a_signal_still_leaves_valid_results(self):
        # Gradescope ends a run that takes too long with SIGTERM.
        from classroom import gradescope
        from engine import processes

        def stopped(folder, options, grade_one):
            raise processes.Stopped(signal.SIGTERM)
        small_submission(self.submission)
        errors = io.StringIO()
        with unittest.mock.patch.object(gradescope, '_grade_submission', stopped), \
                contextlib.redirect_stderr(errors):
            code, found = run(self.root)
        self.assertEqual((code, errors.getvalue()), (143, 'grade: terminated\n'))
        self.assertEqual((found['score'], found['tests'], found['output']),
                         (0.0, [], 'the grading was stopped (terminated)'))

    def test_files_in_a_folder_of_the_submission_are_graded(self):
        # As students zip the folder their files are in.
        small_submission(self.submission, 'hw5')
        _, found = run(self.root)
        self.assertEqual(found['score'], 22.0)
        self.assertIn('(the files are in hw5)', found['output'].splitlines())

    def test_the_bundle_runs_as_gradescope_runs_it(self):
        bundle = os.path.join(self.root, 'autograder.zip')
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            self.assertEqual(grade.main(['--gradescope-bundle', bundle]), 0)
        with zipfile.ZipFile(bundle) as opened:
            names = opened.namelist()
            modes = {info.filename: info.external_attr >> 16 for info in opened.infolist()}
            opened.extractall(os.path.join(self.root, 'source'))
        self.assertEqual(names[:2], ['setup.sh', 'run_autograder'])
        self.assertTrue(all(modes[name] & stat.S_IXUSR for name in names[:2]))
        for needed in ('classroom/grade.py', 'classroom/probe.py', 'engine/image.py',
                       'cast.py', 'samples/casting_test/part5.ppm', 'samples/malformed.in'):
            self.assertIn(needed, names)
        self.assertFalse([name for name in names if '/tests/' in name or
                          name.endswith('tests.py')])
        small_submission(self.submission)
        # Gradescope's python3, here the interpreter these tests run on.
        bin_folder = os.path.join(self.root, 'bin')
        os.mkdir(bin_folder)
        os.symlink(sys.executable, os.path.join(bin_folder, 'python3'))
        environment = dict(os.environ, AUTOGRADER_ROOT=self.root,
                           PATH=bin_folder + os.pathsep + os.environ.get('PATH', ''))
        done = subprocess.run(['bash', os.path.join(self.root, 'source', 'run_autograder')],
                              cwd=self.root, env=environment, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, timeout=300)
        self.assertEqual((done.returncode, done.stderr), (0, b''))
        with open(os.path.join(self.root, 'results', 'results.json')) as stream:
            found = json.load(stream)
        self.assertEqual((found['score'], len(found['tests'])), (22.0, 47))
