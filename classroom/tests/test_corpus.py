"""Tests of the grader's word on students' implementations: each bug a
student makes is found and named once, as the root of what it costs, and
its twin without it passes; what the assignment allows passes (no false
alarm). The students are in samples/students and students.py; each is
graded on the few checks its bug or its allowance concerns."""

import os
import shutil
import tempfile
import unittest

from classroom import grade, report
from classroom.reference import References

from engine.tests.support import SAMPLES
from .students import BASES, make_student

EVERY_FLAG = 'ray_caster.py: Part 5, every flag given'

# Each student: {check: verdict} of the checks it is graded on, and the
# root causes the report leads with (a check's part and name, or the
# start of a file's cause), worked out from the assignment and the bug.
EXPECTED = {
    'alex-dot-sign': ({'dot_vector': 'fail', 'length_vector': 'error', 'scale_vector': 'pass'},
                      ['2 dot_vector']),
    'alex-ne-none': ({'find_intersection_points': 'error', 'cast_ray: hit or miss': 'error',
                      'sphere_intersection_point': 'pass'}, ['3 find_intersection_points']),
    'alex-python2': ({'cast_ray: hit or miss': 'error', 'casting_test.py prints Part 5': 'error',
                      'dot_vector': 'pass'},
                     ['cast.py is Python 2 code: print statement at line 50']),
    'alex-rounds': ({'cast_all_rays: Part 3, small view': 'pass',
                     'cast_all_rays: Part 4, small view': 'fail',
                     'cast_all_rays: Part 5, small view': 'fail'},
                    ['D4 cast_all_rays: Part 4, small view']),
    'alex-highlight-in-shadow': ({'cast_ray: specular': 'pass', 'cast_ray: shadow': 'pass',
                                  'cast_ray: no highlight where unlit': 'fail'},
                                 ['D5 cast_ray: no highlight where unlit']),
    'alex-shift-and-header': ({'cast_all_rays: Part 1, small view': 'pass',
                               'cast_all_rays: Part 2, small view': 'fail', EVERY_FLAG: 'fail',
                               'ray_caster.py: the default eye': 'fail'},
                              ['D2 cast_all_rays: Part 2, small view', 'E ' + EVERY_FLAG]),
    # One NameError, before the arguments are read: one cause, whatever the
    # arguments, though no run of the program builds on another.
    'alex-argv-typo': ({EVERY_FLAG: 'error', 'ray_caster.py: no arguments': 'error',
                        'ray_caster.py: a scene file not there': 'error',
                        'casting_test.py prints Part 5': 'pass'}, ['E ' + EVERY_FLAG]),
    # A default's bug costs the default's check, not the check of the
    # malformed lines' messages too.
    'alex-eye-plus-14': ({'ray_caster.py: the default eye': 'fail', EVERY_FLAG: 'pass',
                          'ray_caster.py: malformed lines': 'pass'},
                         ['E ray_caster.py: the default eye']),
    'alex-reflection-sign': ({'cast_ray: specular': 'fail', 'cast_ray: diffuse': 'pass'},
                             ['D5 cast_ray: specular']),
    # p_e from the first point found, not the nearest: dark where the light is.
    'blair-pe-of-first-hit': ({'cast_all_rays: Part 3, small view': 'pass',
                               'cast_ray: diffuse': 'fail',
                               'cast_all_rays: Part 4, small view': 'fail'},
                              ['D4 cast_ray: diffuse']),
    'blair-shadow-any-distance': ({'cast_ray: shadow': 'fail', 'cast_ray: diffuse': 'pass'},
                                  ['D4 cast_ray: shadow']),
    'blair-usage-cut': ({'ray_caster.py: no arguments': 'fail',
                         'ray_caster.py: a scene file not there': 'pass'},
                        ['E ray_caster.py: no arguments']),
    'blair-lines-from-0': ({'ray_caster.py: malformed lines': 'fail', EVERY_FLAG: 'pass'},
                           ['E ray_caster.py: malformed lines']),
    'blair-roughness-power': ({'cast_ray: specular': 'fail'}, ['D5 cast_ray: specular']),
    'casey-no-cap': ({'cast_all_rays: Part 4, small view': 'pass',
                      'cast_all_rays: Part 5, small view': 'fail'},
                     ['D5 cast_all_rays: Part 5, small view']),
    'casey-no-l-dot-n-test': ({'cast_ray: diffuse': 'fail', 'cast_ray: ambient': 'pass'},
                              ['D4 cast_ray: diffuse']),
    # A unit sphere's normal is its own length whether normalized or not:
    # the images' spheres (of radius 2 and 0.5) show it.
    'casey-normal-not-unit': ({'sphere_normal_at_point': 'fail', 'cast_ray: diffuse': 'pass',
                               'cast_all_rays: Part 4, small view': 'fail'},
                              ['3 sphere_normal_at_point']),
    'casey-no-commandline': ({'ray_caster.py: no arguments': 'error', 'Point': 'pass'},
                             ['there is no commandline.py, which ray_caster.py imports']),
    'devon-nearest-by-order': ({'cast_ray: the nearest sphere': 'fail',
                                'cast_ray: hit or miss': 'pass'},
                               ['D2 cast_ray: the nearest sphere']),
    'devon-v-dir-to-hit': ({'cast_ray: specular': 'pass',
                            'cast_all_rays: Part 5, small view': 'fail'},
                           ['D5 cast_all_rays: Part 5, small view']),
    'devon-shadow-from-hit': ({'cast_ray: diffuse': 'fail', 'cast_ray: shadow': 'fail',
                               'cast_ray: specular': 'fail'}, ['D4 cast_ray: diffuse']),
    # What the assignment allows.
    'alex': ({'ray_caster.py: no arguments': 'pass',  # exit(), a builtin of site's
              'ray_caster.py: a scene file not there': 'pass'}, []),
    'blair': ({'cast_all_rays: Part 5, small view': 'pass',  # writes image.ppm itself
               'casting_test.py prints Part 5': 'pass',  # so this writes it too
               'Sphere.__eq__': 'pass',  # compares centre and radius, as Part 2's
               'ray_caster.py: no arguments': 'pass'}, []),  # "Usage:", then quit()
    'casey': ({'cast_all_rays: Part 1, small view': 'pass'}, []),  # one more argument, a file
    'devon': ({'ray_caster.py: flags in another order': 'pass'}, []),  # a file left open
    'alex-header-one-line': ({'casting_test.py prints Part 5': 'pass'}, []),
    'casey-usage-on-stderr': ({'ray_caster.py: no arguments': 'pass'}, []),
    'blair-other-order': ({'cast_all_rays: Part 4, small view': 'pass',
                           'cast_all_rays: Part 5, small view': 'pass',
                           'ray_caster.py: flags in another order': 'pass'}, []),
}

# Each bug's twin passes the checks its bug fails: the twins are the bases,
# graded on what their variants are graded on as well as their own.
TWINS = {base: sorted({check for name, (checks, _) in EXPECTED.items()
                       if name.startswith(base + '-') and name != 'blair-other-order'
                       for check in checks}) for base in BASES}


class TestCorpus(unittest.TestCase):
    """Every bug of the corpus named once, as the root of what it costs;
    its twin passes; what the assignment allows passes."""

    @classmethod
    def setUpClass(cls):
        cls.folder = tempfile.mkdtemp()
        wanted = {name: set(checks) for name, (checks, _) in EXPECTED.items()}
        for base, checks in TWINS.items():
            wanted[base] |= set(checks)
        entries = []
        for name in wanted:
            made = make_student(cls.folder, name)
            entries.append(grade.Entry(name, made, made, None))
        options = grade.Options()
        options.time_limit = 2
        graded = grade.grade_all(entries, options, References(SAMPLES), lambda *a: None,
                                 only=wanted)
        cls.graded = {entry.name: outcomes for entry, outcomes in graded}

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.folder)

    def test_each_student_gets_the_verdicts_a_reader_of_the_assignment_would(self):
        for name, (checks, _) in EXPECTED.items():
            with self.subTest(student=name):
                got = {check.name: outcome.verdict for check, outcome in self.graded[name]
                       if check.name in checks}
                self.assertEqual(got, checks)

    def test_each_bug_is_named_once_as_its_root(self):
        for name, (_, roots) in EXPECTED.items():
            with self.subTest(student=name):
                causes, depends = report.root_causes(self.graded[name])
                self.assertEqual(len(causes), len(roots), [c.text for c in causes])
                for cause, root in zip(causes, roots):
                    self.assertTrue(cause.text.startswith(root), (cause.text, root))
                failing = [c.name for c, o in self.graded[name] if o.verdict != 'pass']
                # Every failing check is a root or depends on one.
                self.assertEqual(len(failing),
                                 len([c for c in causes if c.check]) + len(depends), failing)

    def test_each_twin_passes_what_its_bugs_fail(self):
        for base, checks in TWINS.items():
            with self.subTest(twin=base):
                got = {check.name: outcome.verdict for check, outcome in self.graded[base]}
                self.assertEqual(got, dict.fromkeys(got, 'pass'))
                self.assertLessEqual(set(checks), set(got))

    def test_the_messages_say_what_the_bug_does(self):
        # The line of the root cause says, in the assignment's words, what
        # is wrong: a few, worked out by hand.
        cases = [
            ('alex-dot-sign', 'dot_vector',
             'dot_vector(Vector(1, 2, 3), Vector(4, -5, 6)): expected 12, got -24'),
            ('alex-highlight-in-shadow', 'cast_ray: no highlight where unlit',
             'cast_ray(specular 0.5, a sphere between p_e and the light): expected '
             'Color(0.1, 0.08, 0.04), got Color(0.42, 0.56, 0.68)'),
            ('blair-shadow-any-distance', 'cast_ray: shadow',
             'cast_ray(a sphere beyond the light): expected Color(0.3, 0.32, 0.2), got '
             'Color(0.1, 0.08, 0.04)'),
            ('devon-nearest-by-order', 'cast_ray: the nearest sphere',
             'cast_ray(two spheres in line, far first): expected Color(1, 0, 0), got '
             'Color(0, 0, 1)'),
        ]
        for name, check, detail in cases:
            with self.subTest(student=name):
                outcome = dict((c.name, o) for c, o in self.graded[name])[check]
                self.assertEqual(outcome.detail, detail)

    def test_an_image_rounded_instead_of_truncated_is_named_so(self):
        detail = dict((c.name, o) for c, o in self.graded['alex-rounds'])[
            'cast_all_rays: Part 4, small view'].detail
        self.assertIn('largest difference 1;', detail)
        self.assertTrue(detail.endswith('(rounded instead of truncated?)'), detail)

    def test_a_shift_behind_a_bad_header_is_named(self):
        outcomes = dict((c.name, o) for c, o in self.graded['alex-shift-and-header'])
        detail = outcomes[EVERY_FLAG].detail
        self.assertTrue(detail.startswith('the P3 header says "20 20", expected 20 20 255; '
                                          "the image is the course's moved one pixel left; "),
                        detail)


class TestFileSavedAsUtf16(unittest.TestCase):
    """A student's file saved as UTF-16 (as Notepad's "Unicode" saves it)
    holds null bytes, which no Python imports: the report names that file,
    once, as what stops every check that needs it, and its twin passes."""

    def test_the_file_is_named_as_the_root(self):
        with tempfile.TemporaryDirectory() as folder:
            entries = []
            for name in ('alex', 'alex-utf16'):
                os.mkdir(os.path.join(folder, name))
                made = make_student(os.path.join(folder, name), 'alex')
                if name != 'alex':
                    path = os.path.join(made, 'data.py')
                    with open(path, encoding='utf-8') as stream:
                        text = stream.read()
                    with open(path, 'wb') as stream:
                        stream.write(text.encode('utf-16'))
                entries.append(grade.Entry(name, made, made, None))
            options = grade.Options()
            options.time_limit = 2
            checks = {'Point', 'dot_vector'}
            graded = dict(grade.grade_all(entries, options, References(SAMPLES),
                                          lambda *a: None,
                                          only={'alex': checks, 'alex-utf16': checks}))
        by_name = {entry.name: outcomes for entry, outcomes in graded.items()}
        self.assertEqual({c.name: o.verdict for c, o in by_name['alex']},
                         {'Point': 'pass', 'dot_vector': 'pass'})
        self.assertEqual({c.name: o.verdict for c, o in by_name['alex-utf16']},
                         {'Point': 'error', 'dot_vector': 'error'})
        causes, _ = report.root_causes(by_name['alex-utf16'])
        # Python 3.8 raises ValueError, later ones SyntaxError, with no file
        # or line named: the grader names the file it imported.
        self.assertEqual([c.text.split(': ', 1)[0] for c in causes],
                         ['data.py cannot be imported'])
        self.assertTrue(causes[0].text.endswith(': source code string cannot contain null '
                                                'bytes'), causes[0].text)
