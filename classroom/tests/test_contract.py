"""Tests of the assignment's contract (classroom/contract.py), asked of
this project in this process: the project is its own first student, each
check can fail, and the contract's and the probe's modules import
nothing of the project (they run beside the student's modules)."""

import ast
import contextlib
import io
import os
import unittest

from classroom import contract, judge, probe
from classroom.reference import References
from classroom.sandbox import PROBE_MODULES, Ran
from data import Color

from engine.tests.support import ROOT, SAMPLES, in_temporary_directory

REFERENCES = References(SAMPLES)


class Collected:
    """A channel that keeps what is sent to it."""

    def __init__(self):
        self.records = []

    def send(self, record):
        self.records.append(record)


def asked(check, student):
    """Return the Outcome of a function check asked of student here (in a
    folder of its own, as a check's process is)."""
    channel = Collected()
    with in_temporary_directory(), contextlib.redirect_stdout(io.StringIO()):
        probe.ask_questions(check, student, channel)
    return judge.judge(check, Ran(channel.records, 0, 0.0, None, b'', b'', None),
                       REFERENCES, 5)


class Replaced(probe.Student):
    """The project as a student, with one name of one module replaced (None:
    that name missing)."""

    def __init__(self, module, name, replacement):
        super().__init__(ROOT, SAMPLES)
        self.replaced = module, name, replacement

    def get(self, module, name):
        if (module, name) == self.replaced[:2]:
            if self.replaced[2] is None:
                raise probe.Missing('%s.py defines no %s' % (module, name))
            return self.replaced[2]
        return super().get(module, name)


class TestContract(unittest.TestCase):
    """contract.py, the assignment's contract that the grader puts a
    student's files to: this project is its own first student, and each
    check can fail."""

    def test_the_project_passes_every_function_check(self):
        student = probe.Student(ROOT, SAMPLES)
        for check in contract.CHECKS:
            with self.subTest(check=check.name):
                outcome = asked(check, student)
                self.assertEqual((outcome.verdict, outcome.detail), ('pass', ''))

    def test_the_checks_by_part(self):
        checks = contract.all_checks()
        self.assertEqual((len(contract.CHECKS), len(contract.PROGRAMS), len(checks)),
                         (37, 10, 47))
        parts = [check.part for check in checks]
        self.assertEqual(sorted(set(parts), key=contract.PARTS.index), list(contract.PARTS))
        self.assertEqual(parts, sorted(parts, key=contract.PARTS.index))
        names = [check.name for check in checks]
        self.assertEqual(len(set(names)), len(names))
        # What a check builds on comes before it.
        for check in checks:
            for name in check.after:
                self.assertLess(names.index(name), names.index(check.name), check.name)

    def test_questions_are_listed_without_asking_them(self):
        # The grader lists a check's questions (their texts and answers)
        # without a student: asking waits until the check's process runs.
        student = probe.Student(ROOT, SAMPLES)
        for check in contract.CHECKS:
            with self.subTest(check=check.name):
                listed = contract.questions(check)
                self.assertTrue(listed)
                self.assertEqual([q.text for q in listed],
                                 [q.text for q in check.ask(student)])

    def test_a_wrong_function_fails_with_what_it_was_given(self):
        # The project with one function replaced: the verdict names the
        # call, what was expected and what came back.
        cases = [
            ('vector_math', 'dot_vector', lambda a, b: a.x * b.x + a.y * b.y - a.z * b.z,
             'dot_vector', 'fail',
             'dot_vector(Vector(1, 2, 3), Vector(4, -5, 6)): expected 12, got -24'),
            ('vector_math', 'length_vector', _divides_by_zero, 'length_vector', 'error',
             'ZeroDivisionError: division by zero'),
            ('vector_math', 'scale_vector', _scales_in_place, 'scale_vector', 'fail',
             'the Vector given to scale_vector(Vector(1, 2, 3), 1.5), afterwards: expected '
             'the Vector <1, 2, 3>, got <1.5, 3, 4.5>'),
            ('collisions', 'sphere_intersection_point', lambda ray, sphere: None,
             'sphere_intersection_point', 'fail',
             'sphere_intersection_point(Ray((0, 0, -5), <0, 0, 1>), sphere at (0, 0, 0) '
             'radius 1) [in front: the near point]: expected the Point (0, 0, -1), got None'),
            ('collisions', 'find_intersection_points', lambda spheres, ray: (), 
             'find_intersection_points', 'fail',
             'find_intersection_points([spheres at z 0, at x 5, at z 5], ray along z from '
             '-10): expected [(sphere 1, (0, 0, -1)), (sphere 3, (0, 0, 3))], got ()'),
            ('cast', 'cast_ray', lambda *args: Color(1.0, 1.0, 1.0), 'cast_ray: shadow', 'fail',
             'cast_ray(a sphere between p_e and the light): expected Color(0.1, 0.08, 0.04), '
             'got Color(1, 1, 1)'),
            ('data', 'Point', None, 'Point', 'missing', 'data.py defines no Point'),
        ]
        for module, name, replacement, check_name, verdict, detail in cases:
            with self.subTest(name=name):
                outcome = asked(contract.check_named(check_name),
                                Replaced(module, name, replacement))
                self.assertEqual((outcome.verdict, outcome.detail), (verdict, detail))

    def test_a_cast_all_rays_that_leaves_the_header_to_its_caller_passes(self):
        # The assignment has casting_test.py print the P3 header, so a
        # cast_all_rays that prints only the pixels is right.
        import cast

        def pixels_only(*args):
            out = io.StringIO()
            cast.cast_all_rays(*args, out)
            print(out.getvalue().split('\n', 3)[3], end='')
        outcome = asked(contract.check_named('cast_all_rays: Part 5, small view'),
                        Replaced('cast', 'cast_all_rays', pixels_only))
        self.assertEqual((outcome.verdict, outcome.detail), ('pass', ''))

    def test_the_probe_and_the_contract_import_nothing_of_the_project(self):
        # They run in the student's process, where data, utility and the
        # rest are the student's own.
        project = {name[:-3] for name in os.listdir(ROOT) if name.endswith('.py')} | {
            'engine'}
        for _, file_name in PROBE_MODULES:
            with self.subTest(module=file_name):
                with open(os.path.join(ROOT, 'classroom', file_name)) as stream:
                    tree = ast.parse(stream.read())
                imported = {alias.name.split('.')[0] for node in ast.walk(tree)
                            if isinstance(node, (ast.Import, ast.ImportFrom))
                            for alias in (node.names if isinstance(node, ast.Import)
                                          else [ast.alias(name=node.module or '')])}
                self.assertEqual(imported & project, set())


def _divides_by_zero(vector):
    """A length_vector that divides by zero."""
    return 1 / 0


def _scales_in_place(vector, scalar):
    """A scale_vector that changes the vector it is given."""
    vector.x, vector.y, vector.z = vector.x * scalar, vector.y * scalar, vector.z * scalar
    return vector
