"""The students the classroom's tests grade: four correct implementations
of the assignment (samples/students/: alex, blair, casey, devon, each in
a style students write it, each doing something the assignment allows
that a grader may take for a bug), and variants of them, each with one
bug a student makes (its twin, the student it is made from, is without
it) or with one more thing the assignment allows.

Nothing here is a test: the test modules make these students with
make_student and grade them.
"""

import os
import shutil

from engine.tests.support import ROOT, SAMPLES

STUDENTS = os.path.join(SAMPLES, 'students')
BASES = ('alex', 'blair', 'casey', 'devon')

_ALEX_HIGHLIGHT = '''        reflection = difference_vector(L_dir, scale_vector(N, 2 * L_dot_N))
        V_dir = normalize_vector(vector_from_to(point, pe))
        intensity = dot_vector(reflection, V_dir)
        if intensity > 0:
            amount = intensity ** (1 / sphere.finish.roughness)
            r += light.color.r * sphere.finish.specular * amount
            g += light.color.g * sphere.finish.specular * amount
            b += light.color.b * sphere.finish.specular * amount
'''
# The same lines one level out: outside the test of the light reaching p_e.
_ALEX_HIGHLIGHT_ALWAYS = ''.join(line[4:] + '\n' for line in _ALEX_HIGHLIGHT.splitlines())

# Each variant: its twin, and its edits as (file, the text, what replaces
# it); a file whose text is None is taken away.
VARIANTS = {
    # Bugs.
    'alex-dot-sign': ('alex', [('vector_math.py', '+ vector1.z * vector2.z',
                                '- vector1.z * vector2.z')]),
    # Python 3 gives != the negation of __eq__, which here reads other.x of None.
    'alex-ne-none': ('alex', [('collisions.py', 'if point is not None:', 'if point != None:')]),
    'alex-python2': ('alex', [('cast.py', 'def convert(value):',
                               "def convert(value):\n    print 'converting'")]),
    'alex-rounds': ('alex', [('cast.py', 'return min(int(value * 255), 255)',
                              'return min(int(round(value * 255)), 255)')]),
    'alex-highlight-in-shadow': ('alex', [('cast.py', _ALEX_HIGHLIGHT, _ALEX_HIGHLIGHT_ALWAYS)]),
    'alex-eye-plus-14': ('alex', [('ray_caster.py', "'-eye', [0.0, 0.0, -14.0]",
                                   "'-eye', [0.0, 0.0, 14.0]")]),
    'alex-view-1024': ('alex', [('ray_caster.py', '[-10.0, 10.0, -7.5, 7.5, 512, 384]',
                                 '[-10.0, 10.0, -7.5, 7.5, 1024, 768]')]),
    # Two bugs: pixels from one dx on, and a header without its maximum.
    'alex-shift-and-header': ('alex', [('cast.py', '            x = min_x + i * dx',
                                        '            x = min_x + (i + 1) * dx'),
                                       ('ray_caster.py', '    print(255)\n', '')]),
    # argv misspelt in main's first line: every run of ray_caster.py raises.
    'alex-argv-typo': ('alex', [('ray_caster.py', 'if len(argv) < 2:', 'if len(arvg) < 2:')]),
    'alex-reflection-sign': ('alex', [('cast.py',
                                       'difference_vector(L_dir, scale_vector(N, 2 * L_dot_N))',
                                       'translate_point(L_dir, scale_vector(N, 2 * L_dot_N))')]),
    'blair-pe-of-first-hit': ('blair', [(
        'cast.py', 'comp(sphere_list, light, closest_sphere, closest_int, eye_point)',
        'comp(sphere_list, light, closest_sphere, inter[0][1], eye_point)')]),
    'blair-shadow-any-distance': ('blair', [(
        'cast.py', '\t\tif vector_math.length_vector(vector_math.vector_from_to(Pe, p)) '
                   '< light_dist:\n', '\t\tif True:\n')]),
    'blair-usage-cut': ('blair', [('commandline.py', " [-light x y z r g b] [-ambient r g b]'",
                                   "'")]),
    'blair-lines-from-0': ('blair', [('commandline.py', '\t\tcounter += 1\n', ''),
                                     ('commandline.py', '\t\t\tsphere_list.append(',
                                      '\t\t\tcounter += 1\n\t\t\tsphere_list.append(')]),
    'blair-roughness-power': ('blair', [('cast.py',
                                         'math.pow(intensity, 1 / sphere.finish.roughness)',
                                         'math.pow(intensity, sphere.finish.roughness)')]),
    'casey-no-cap': ('casey', [('cast.py', '    if value >= 1.0:\n        return 255\n', '')]),
    'casey-no-l-dot-n-test': ('casey', [('cast.py', 'if l_dot_n <= 0.0 or blocked(',
                                         'if blocked(')]),
    'casey-normal-not-unit': ('casey', [(
        'collisions.py', 'return normalize_vector(vector_from_to(sphere.center, point))',
        'return vector_from_to(sphere.center, point)')]),
    'casey-no-commandline': ('casey', [('commandline.py', None, None)]),
    'devon-nearest-by-order': ('devon', [(
        'cast.py', 'return min(hits, key=lambda hit: squared(ray.pt, hit[1]))',
        'return hits[0]')]),
    'devon-v-dir-to-hit': ('devon', [('cast.py', 'v_dir = normalize_vector(vector_from_to('
                                                 'point, pe))',
                                      'v_dir = normalize_vector(vector_from_to(point, p))')]),
    'devon-shadow-from-hit': ('devon', [('cast.py',
                                         'block = first_hit(Ray(pe, l_dir), sphere_list)',
                                         'block = first_hit(Ray(p, l_dir), sphere_list)')]),
    # Right, as the assignment allows.
    'alex-header-one-line': ('alex', [('casting_test.py',
                                       '    print("P3")\n    print(512, 384)\n    print(255)\n',
                                       '    print("P3 512 384 255")\n')]),
    'casey-usage-on-stderr': ('casey', [('ray_caster.py', '        print(USAGE)\n',
                                         '        print(USAGE, file=sys.stderr)\n')]),
    # The diffuse term's factors in another order: the same sums, rounded
    # apart where the exact value lies within rounding of an integer.
    'blair-other-order': ('blair', [
        ('cast.py', 'diff_%s = dot_product * light.color.%s * sphere.color.%s * '
                    'sphere.finish.diffuse' % (c, c, c),
         'diff_%s = sphere.color.%s * sphere.finish.diffuse * dot_product * '
         'light.color.%s' % (c, c, c)) for c in 'rgb']),
}


def make_student(root, name, edits=()):
    """Make the student name (a base or a variant) in root, with edits
    more; return its folder."""
    base, variant_edits = VARIANTS.get(name, (name, []))
    folder = os.path.join(root, name)
    shutil.copytree(os.path.join(STUDENTS, base), folder,
                    ignore=shutil.ignore_patterns('__pycache__'))
    for module, old, new in list(variant_edits) + list(edits):
        path = os.path.join(folder, module)
        if old is None:
            os.remove(path)
            continue
        with open(path) as stream:
            text = stream.read()
        assert old in text, '%s: %r is not in %s' % (name, old, module)
        with open(path, 'w') as stream:
            stream.write(text.replace(old, new, 1))
    return folder


def make_project(root, name='project'):
    """Make this project, graded as a student, in root: its modules and
    the engine its ray_caster.py hands off to; return its folder."""
    folder = os.path.join(root, name)
    os.mkdir(folder)
    for module in sorted(os.listdir(ROOT)):
        if module.endswith('.py'):
            shutil.copyfile(os.path.join(ROOT, module), os.path.join(folder, module))
    shutil.copytree(os.path.join(ROOT, 'engine'), os.path.join(folder, 'engine'),
                    ignore=shutil.ignore_patterns('__pycache__', 'tests'))
    return folder


def files_of(folder):
    """Return {name: bytes} of the files in folder and below."""
    found = {}
    for top, _, names in os.walk(folder):
        for name in names:
            path = os.path.join(top, name)
            with open(path, 'rb') as stream:
                found[os.path.relpath(path, folder)] = stream.read()
    return found
