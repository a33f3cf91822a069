"""Tests of the verdicts the grader decides in its own process
(classroom/judge.py, report.py, text.py), from answers and outputs made
here by hand: what a program must print and write, what a process that
ends early gets, how a failing check is tied to its root, and that every
line of a report stays one line."""

import signal
import unittest

from classroom import contract, judge, report
from classroom.reference import References
from classroom.sandbox import Ran
from classroom.text import file_name, name_shown, one_line

from engine.tests.support import SAMPLES

REFERENCES = References(SAMPLES)
USAGE = ('usage: python ray_caster.py <filename> [-eye x y z] [-view min_x max_x min_y max_y '
         'width height] [-light x y z r g b] [-ambient r g b]')


def ran(stdout=b'', stderr=b'', image=None, records=(), code=0, cpu=0.1, wall_out=None):
    """Return what a check's process left, made by hand."""
    return Ran(list(records), code, cpu, wall_out, stdout, stderr, image)


def program(name):
    return contract.check_named(name)


class TestJudge(unittest.TestCase):
    """The grader's verdicts from what a check's process left."""

    def test_the_usage_message(self):
        # "a usage message like the following": it names the file, then the
        # four flags in the course's order.
        cases = [
            (USAGE, 'pass'),
            ('Usage: python ray_caster.py <filename> [-eye x y z] [-view ...] [-light ...] '
             '[-ambient r g b]', 'pass'),
            ('usage: ray_caster.py scene_file -eye -view -light -ambient', 'pass'),
            ('Error: no input file\n' + USAGE.replace('usage: ', ''), 'pass'),
            ('usage: python ray_caster.py <filename> [-eye x y z] [-view min_x max_x min_y '
             'max_y width height', 'fail'),  # -light and -ambient missing
            ('usage: python ray_caster.py <filename> [-view ...] [-eye x y z] [-light ...] '
             '[-ambient r g b]', 'fail'),  # not the course's order
            ('usage: python -eye -view -light -ambient', 'fail'),  # no file named
            ('', 'fail'),
        ]
        check = program('ray_caster.py: no arguments')
        for said, verdict in cases:
            for stdout, stderr in ((said.encode(), b''), (b'', said.encode())):
                with self.subTest(said=said, on='stdout' if stdout else 'stderr'):
                    got = judge.judge(check, ran(stdout, stderr), REFERENCES, 60)
                    self.assertEqual(got.verdict, verdict, got.detail)

    def test_a_program_that_ends_in_an_exception_errs_whatever_it_printed(self):
        # A SyntaxError's text, or a traceback after a usage line, is no
        # message of the program's.
        raised = {'raised': {'kind': 'SyntaxError', 'where': None,
                             'line': "SyntaxError: Missing parentheses in call to 'print'",
                             'syntax': ['commandline.py', 4, "print 'usage: ...'",
                                        "Missing parentheses in call to 'print'"]}}
        for name in ('ray_caster.py: a scene file not there', 'ray_caster.py: no arguments'):
            with self.subTest(check=name):
                got = judge.judge(program(name), ran(USAGE.encode(), b'File "x"',
                                                     records=[raised]), REFERENCES, 60)
                self.assertEqual((got.verdict, got.detail),
                                 ('error', "it raised SyntaxError: Missing parentheses in call to "
                                           "'print' (commandline.py line 4)"))
                self.assertEqual(got.broken[0], 'commandline.py')

    def test_a_scene_file_not_there(self):
        check = program('ray_caster.py: a scene file not there')
        cases = [(ran(b'cannot open no_such_scene.in'), 'pass'),
                 (ran(b'', b'No such file: no_such_scene.in', code=1), 'pass'),
                 (ran(b''), 'fail'),
                 (ran(b'oops', image='P3\n1 1\n255\n0 0 0\n'), 'fail')]
        for made, verdict in cases:
            with self.subTest(stdout=made.stdout, image=made.image):
                self.assertEqual(judge.judge(check, made, REFERENCES, 60).verdict, verdict)

    def test_the_default_view_is_512_by_384(self):
        # ray_caster.py with every flag but -view: the course's Part 5 image.
        check = program('ray_caster.py: the default view')
        self.assertNotIn('-view', check.args)
        big = 'P3\n1024 768\n255\n' + '255 255 255\n' * 1000
        got = judge.judge(check, ran(image=big), REFERENCES, 60)
        self.assertEqual((got.verdict, got.detail),
                         ('fail', 'the image is 1024 x 768, expected 512 x 384'))
        course = REFERENCES['casting_test/part5.ppm'].image.decode('ascii')
        self.assertEqual(judge.judge(check, ran(image=course), REFERENCES, 60).verdict, 'pass')

    def test_casting_test_may_print_the_image_or_write_image_ppm(self):
        check = program('casting_test.py prints Part 5')
        course = REFERENCES['casting_test/part5.ppm'].image
        for made in (ran(stdout=course), ran(image=course.decode('ascii'))):
            with self.subTest(printed=bool(made.stdout)):
                self.assertEqual(judge.judge(check, made, REFERENCES, 60).verdict, 'pass')
        self.assertEqual(judge.judge(check, ran(), REFERENCES, 60).detail,
                         'it printed nothing and wrote no image.ppm')
        self.assertEqual(judge.judge(check, ran(stdout=b'rendering...\n'), REFERENCES,
                                     60).detail.split('; ')[0],
                         'the image does not start with P3 (no P3 header)')

    def test_a_process_that_ends_before_it_answers(self):
        check = contract.check_named('Point')
        sigkill = -getattr(signal, 'SIGKILL', 9)
        cases = [
            (ran(wall_out=30), ('timed out', 'over 30 s of wall-clock time (it waited rather '
                                             'than computed: input(), sleep?)')),
            # killed at the CPU limit: SIGXCPU, or SIGKILL at the hard one
            (ran(code=-getattr(signal, 'SIGXCPU', 24), cpu=4.99),
             ('timed out', 'over 5 s of CPU time')),
            (ran(code=sigkill, cpu=6.0), ('timed out', 'over 5 s of CPU time')),
            (ran(code=sigkill, cpu=0.1),
             ('error', "the check's process ended before it answered (killed by signal "
                       "SIGKILL)")),
            (ran(code=5), ('error', "the check's process ended before it answered (exit code "
                                    "5)")),
            (ran(records=[{'q': 0, 'timed out': ['data.py', 3, '__init__']}]),
             ('timed out', 'over 5 s of CPU time, in data.py line 3 (__init__)')),
            (Ran(None, 0, 0.1, None, b'', b'', None),
             ('error', "the check's process sent something that is not an answer")),
        ]
        for made, expected in cases:
            with self.subTest(made=made):
                got = judge.judge(check, made, REFERENCES, 5)
                self.assertEqual((got.verdict, got.detail), expected)

    def test_python_2_code_is_named_once_with_its_construct(self):
        def syntax(text, message='invalid syntax'):
            return {'kind': 'SyntaxError', 'line': 'SyntaxError: ' + message, 'where': None,
                    'syntax': ['cast.py', 7, text, message]}
        cases = [
            (syntax("print 'x'", "Missing parentheses in call to 'print'"),
             'print statement at line 7'),
            (syntax('    print >>f, x'), 'print statement at line 7'),
            (syntax('except ValueError, e:'), 'except X, e at line 7'),
            (syntax('raise ValueError, "bad"'), 'raise X, message at line 7'),
            (syntax('if a <> b:'), 'the operator <> at line 7'),
            (syntax('x = 0777', 'leading zeros in decimal integer literals are not permitted'),
             'an octal literal at line 7'),
            ({'kind': 'NameError', 'line': "NameError: name 'xrange' is not defined",
              'where': ['cast.py', 12, 'cast_all_rays']}, 'xrange at line 12'),
            (syntax('def f(:'), None),
            ({'kind': 'NameError', 'line': "NameError: name 'spam' is not defined",
              'where': ['cast.py', 12, 'f']}, None),
        ]
        for error, construct in cases:
            with self.subTest(error=error['line']):
                self.assertEqual(report.python2(error), construct)

    def test_a_check_that_fails_through_another_says_so_and_the_root_leads(self):
        def outcome(verdict, called=(), broken=None):
            return judge.Outcome(verdict, 'why' if verdict != 'pass' else '', None,
                                 frozenset(called), broken)
        named = contract.check_named
        outcomes = [
            (named('dot_vector'), outcome('fail')),
            (named('length_vector'), outcome('error', ['vector_math.dot_vector'])),
            (named('scale_vector'), outcome('pass')),
            (named('cast_ray: hit or miss'), outcome('error', broken=(
                'cast.py', {'kind': 'SyntaxError', 'line': 'SyntaxError: invalid syntax',
                            'syntax': ['cast.py', 3, 'print x', 'invalid syntax']}))),
            (named('cast_all_rays: Part 1, small view'), outcome('error', broken=(
                'cast.py', {'kind': 'SyntaxError', 'line': 'SyntaxError: invalid syntax',
                            'syntax': ['cast.py', 3, 'print x', 'invalid syntax']}))),
            # builds on the check before it, which fails through dot_vector
            (named('ray_caster.py: Part 5, every flag given'),
             outcome('fail', ['vector_math.length_vector'])),
            (named('ray_caster.py: the default eye'), outcome('fail')),
        ]
        causes, depends = report.root_causes(outcomes)
        self.assertEqual([(c.text, c.costs) for c in causes], [
            ('2 dot_vector: why', ['length_vector', 'ray_caster.py: Part 5, every flag given',
                                   'ray_caster.py: the default eye']),
            ('cast.py is Python 2 code: print statement at line 3',
             ['cast_ray: hit or miss', 'cast_all_rays: Part 1, small view'])])
        self.assertEqual(depends, {
            'length_vector': 'depends on dot_vector, which fails',
            'cast_ray: hit or miss': 'depends on cast.py, which is Python 2 code',
            'cast_all_rays: Part 1, small view': 'depends on cast.py, which is Python 2 code',
            'ray_caster.py: Part 5, every flag given': 'depends on dot_vector, which fails',
            'ray_caster.py: the default eye': 'depends on dot_vector, which fails'})

    def test_a_student_s_text_is_one_line(self):
        cases = [('a\nb', 'a\\nb'), ('\x1b[2J', '\\x1b[2J'), ('\udc80', '\\udc80'),
                 ('right\u202eleft', 'right\\u202eleft'), ('tab\t', 'tab\\t'),
                 ('x' * 400, 'x' * 300 + '...'), ('plain é', 'plain é')]
        for text, shown in cases:
            with self.subTest(text=text[:20]):
                self.assertEqual(one_line(text), shown)
        raw = b'caf\xe9'.decode('utf-8', 'surrogateescape')
        self.assertEqual(name_shown(raw), 'caf\\xe9')

    def test_a_folder_s_name_as_a_file_name(self):
        # Letters, digits, -, _ and . stay; the rest, and a first ., become
        # % and two hex digits a byte: no two names meet, none is hidden.
        cases = [('alice', 'alice'), ('a b', 'a%20b'), ('a%20b', 'a%2520b'), ('.git', '%2egit'),
                 ('José', 'José'), ('a_b', 'a_b'),
                 (b'\xff'.decode('utf-8', 'surrogateescape'), '%ff'),
                 ('gradebook.csv', 'gradebook.csv'), ('../x', '%2e.%2fx'), ('a\nb', 'a%0ab')]
        for name, made in cases:
            with self.subTest(name=name):
                self.assertEqual(file_name(name), made)
