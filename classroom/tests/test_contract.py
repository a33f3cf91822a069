"""Tests of the assignment's contract (classroom/contract.py): the project
is its own first student, and each check can fail."""

import ast
import io
import os
import sys
import unittest
import unittest.mock

import cast
from classroom import contract
from data import Color

from engine.tests.support import (ROOT, SAMPLES)


class TestContract(unittest.TestCase):
    """contract.py, the assignment's contract that grade.py puts a
    student's files to: this project is its own first student, and each
    check can fail."""

    def test_the_project_passes_every_function_check(self):
        student = contract.Student(ROOT)
        for check in contract.CHECKS:
            with self.subTest(check=check.name):
                verdict, detail, _ = contract.run_check(check, student, SAMPLES)
                self.assertEqual((verdict, detail), ('pass', ''))
        self.assertEqual(len(contract.CHECKS), 36)
        self.assertEqual(len(contract.all_checks()), 36 + 7)

    def test_every_part_has_checks(self):
        parts = [check.part for check in contract.all_checks()]
        self.assertEqual(sorted(set(parts), key=contract.PARTS.index), list(contract.PARTS))
        self.assertEqual(parts, sorted(parts, key=contract.PARTS.index))

    def test_a_wrong_function_fails_with_what_it_was_given(self):
        # The project with one function replaced: the verdict names the
        # call, what was expected and what came back.
        cases = [
            ('vector_math', 'dot_vector', lambda a, b: a.x * b.x + a.y * b.y - a.z * b.z,
             'dot_vector', 'fail',
             'dot_vector(Vector(1, 2, 3), Vector(4, -5, 6)): expected 12, got -24'),
            ('vector_math', 'length_vector', _divides_by_zero, 'length_vector', 'error',
             'ZeroDivisionError: division by zero (test_contract.py line %d, in _divides_by_zero)'
             % (_divides_by_zero.__code__.co_firstlineno + 2)),
            ('collisions', 'sphere_intersection_point', lambda ray, sphere: None,
             'sphere_intersection_point', 'fail',
             'sphere_intersection_point(Ray((0, 0, -5), <0, 0, 1>), sphere at (0, 0, 0) '
             'radius 1) [in front: the near point]: expected the Point (0, 0, -1), got None'),
            ('cast', 'cast_ray', lambda *args: Color(1.0, 1.0, 1.0), 'cast_ray: shadow', 'fail',
             'cast_ray(a sphere between p_e and the light): expected Color(0.1, 0.08, 0.04), '
             'got Color(1, 1, 1)'),
            ('data', 'Point', None, 'Point', 'missing', 'data.py defines no Point'),
        ]
        for module, name, replacement, check_name, verdict, detail in cases:
            with self.subTest(name=name):
                student = _Replaced(module, name, replacement)
                check = next(c for c in contract.CHECKS if c.name == check_name)
                got = contract.run_check(check, student, SAMPLES)[:2]
                self.assertEqual(got, (verdict, detail))

    def test_a_module_that_will_not_import_is_an_error(self):
        with unittest.mock.patch('importlib.import_module',
                                 side_effect=SyntaxError('invalid syntax', ('cast.py', 3, 7,
                                                                            'def f(:'))):
            verdict, detail, _ = contract.run_check(
                next(c for c in contract.CHECKS if c.part == '1'), contract.Student(ROOT),
                SAMPLES)
        self.assertEqual((verdict, detail),
                         ('error', 'data.py: SyntaxError: invalid syntax (cast.py line 3)'))

    def test_images_pass_within_one_and_fail_beyond(self):
        expected = [10, 20, 30] * 4
        self.assertEqual(contract.compare_images([11, 20, 30] + [10, 20, 30] * 3, expected, 2),
                         (1, 1, [(0, 0, (11, 20, 30), (10, 20, 30))]))
        with self.assertRaises(contract.Failed) as failed:
            contract.compare_images([10, 20, 30] * 3 + [10, 22, 30], expected, 2)
        self.assertEqual(str(failed.exception), '1 of 4 pixels differ, largest difference 2; '
                                                '(1, 1): got 10 22 30, expected 10 20 30')

    def test_a_header_left_to_the_caller_is_accepted(self):
        # The assignment has casting_test.py print the P3 header, so a
        # cast_all_rays that prints only the pixels is right.
        original = cast.cast_all_rays

        def pixels_only(*args):
            out = io.StringIO()
            original(*args, out)
            sys.stdout.write(out.getvalue().split('\n', 3)[3])
        student = _Replaced('cast', 'cast_all_rays', pixels_only)
        check = next(c for c in contract.CHECKS if c.name.startswith('cast_all_rays: Part 5'))
        self.assertEqual(contract.run_check(check, student, SAMPLES)[:2], ('pass', ''))

    def test_it_imports_nothing_of_the_project(self):
        # It runs in the student's directory, where data, utility and the
        # rest are the student's own.
        with open(contract.__file__) as stream:
            tree = ast.parse(stream.read())
        imported = {alias.name.split('.')[0] for node in ast.walk(tree)
                    if isinstance(node, (ast.Import, ast.ImportFrom))
                    for alias in (node.names if isinstance(node, ast.Import)
                                  else [ast.alias(name=node.module)])}
        project = {name[:-3] for name in os.listdir(ROOT) if name.endswith('.py')} | {
            'engine', 'classroom'}
        self.assertEqual(imported & project, set())


def _divides_by_zero(vector):
    """A length_vector that divides by zero."""
    return 1 / 0


class _Replaced(contract.Student):
    """The project as a student, with one name of one module replaced
    (None: that name missing)."""

    def __init__(self, module, name, replacement):
        super().__init__(ROOT)
        self.replaced = module, name, replacement

    def get(self, module, name):
        if (module, name) == self.replaced[:2]:
            if self.replaced[2] is None:
                raise contract.Missing('%s.py defines no %s' % (module, name))
            return self.replaced[2]
        return super().get(module, name)
