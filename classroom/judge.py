"""The grader's side of a check: what a check's process sent back (its
answers, its output, the image it wrote) compared with the contract, in
the grader's own process, becomes a verdict and one line.

    judge(check, ran, references, seconds) -> Outcome

Verdicts: 'pass'; 'fail' (what was called, what was expected, what came
back); 'error' (the exception's last line and where it was raised, or how
the process ended); 'missing' (the file or the name); 'timed out' (the
check's CPU or wall-clock time ran out). Every piece of the student's
text in a line is escaped and cut short (text.one_line).
"""

import collections
import re
import signal

from . import contract, images
from .text import one_line

VERDICTS = ('pass', 'fail', 'error', 'missing', 'timed out')

# A check's outcome: its verdict and one-line detail; differs, an
# images.Differs for an image that fails (None otherwise); called, the
# subjects the student's code called; broken, (the file, the exception)
# of a module of the student's that cannot be imported, or None.
Outcome = collections.namedtuple('Outcome', 'verdict detail differs called broken')

# Where the check's process ended by signal, at its CPU limit or past it.
_CPU_SIGNALS = tuple(-getattr(signal, name) for name in ('SIGXCPU', 'SIGKILL')
                     if hasattr(signal, name))

MALFORMED = re.compile(r'malformed\s+sphere\s+on\s+line\s+(\d+)\s*\.\.\.\s*skipping')
# What names the scene file in a usage message: <filename>, a word with
# file, scene or input in it, or the program itself.
_NAMES_THE_FILE = re.compile(r'file|scene|input|ray_caster', re.IGNORECASE)


def judge(check, ran, references, seconds):
    """Return the Outcome of a check (function or program) from what its
    process left (sandbox.Ran, None when it was not run); seconds is its
    CPU limit."""
    if ran is None:
        return Outcome('error', 'not run: the grading was stopped', None, frozenset(), None)
    if ran.records is None:
        return Outcome('error', "the check's process sent something that is not an answer",
                       None, frozenset(), None)
    called = frozenset(r['called'] for r in ran.records if isinstance(r.get('called'), str))
    if isinstance(check, contract.Program):
        verdict, detail, differs, broken = _judge_program(check, ran, references, seconds)
    else:
        verdict, detail, differs, broken = _judge_questions(check, ran, references, seconds)
    return Outcome(verdict, detail, differs, called, broken)


# ---------------------------------------------------------------- function checks

def _judge_questions(check, ran, references, seconds):
    """Return (verdict, detail, differs, broken): the first question whose
    answer is not the expected one decides."""
    answers = {r['q']: r for r in ran.records if isinstance(r.get('q'), int)}
    for number, question in enumerate(contract.questions(check)):
        record = answers.get(number)
        if record is None:
            return _ended_early(ran, seconds) + (None, None)
        found = _judge_answer(question, record, references, seconds)
        if found is not None:
            return found
    return 'pass', '', None, None


def _judge_answer(question, record, references, seconds):
    """Return None when the record answers question as expected, else
    (verdict, detail, differs, broken)."""
    if 'timed out' in record:
        return 'timed out', 'over %d s of CPU time%s' % (seconds, _in(record['timed out'])), \
            None, None
    if 'missing' in record:
        return 'missing', one_line(record['missing']), None, None
    if 'module' in record:
        error = record.get('error') or {}
        return 'error', '%s.py: %s' % (one_line(record['module']), error_line(error)), None, \
            (broken_file(record['module'], error), error)
    if 'raised' in record:
        return 'error', error_line(record['raised']), None, None
    expected, answer = question.expected, record.get('answer')
    if isinstance(expected, contract.Image):
        differs = _judge_printed(answer, references[expected.reference])
        if differs is None:
            return None
        return 'fail', '%s: %s' % (question.text, differs.message), differs, None
    failure = compare(expected, answer)
    if failure is None:
        return None
    return 'fail', '%s: %s' % (question.text, failure), None, None


def _judge_printed(answer, reference):
    """Return None when what cast_all_rays printed, or wrote to image.ppm,
    is the reference, else the images.Differs of the one it made (the
    file, when it wrote one)."""
    if not isinstance(answer, dict) or not isinstance(answer.get('printed'), str):
        return images.Differs('it printed nothing and wrote no image.ppm (got %s)'
                              % shown(answer), reference.name, reference.width,
                              reference.height, None, [], True)
    made = [text for text in (answer.get('wrote'), answer['printed'])
            if isinstance(text, str) and text.strip()]
    if not made:
        return images.Differs('it printed nothing and wrote no image.ppm', reference.name,
                              reference.width, reference.height, None, [], True)
    found = [images.judge_image(text, reference, header_optional=True) for text in made]
    return None if None in found else found[0]


def _ended_early(ran, seconds):
    """Return (verdict, detail) of a check's process that ended before it
    answered: out of time, or some other way."""
    if ran.wall_out is not None:
        return ('timed out', 'over %g s of wall-clock time (it waited rather than computed: '
                'input(), sleep?)' % ran.wall_out)
    if ran.code in _CPU_SIGNALS and (ran.code != -getattr(signal, 'SIGKILL', 0)
                                     or ran.cpu is None or ran.cpu >= seconds):
        return 'timed out', 'over %d s of CPU time' % seconds
    how = ('killed by signal %s' % _signal_name(-ran.code) if ran.code < 0
           else 'exit code %d' % ran.code)
    return 'error', "the check's process ended before it answered (%s)" % how


def wall_seconds(seconds):
    """Return the wall-clock seconds a check of seconds of CPU may take: a
    check that waits (input(), a sleep) instead of computing ends then."""
    return seconds * WALL_FACTOR + WALL_SPARE


WALL_FACTOR, WALL_SPARE = 4, 10


def _signal_name(number):
    """Return a signal's name (SIGKILL), or its number."""
    try:
        return signal.Signals(number).name
    except ValueError:
        return str(number)


def _in(where):
    """Return ', in FILE line N (FUNCTION)' for a [file, line, function]."""
    if isinstance(where, list) and len(where) == 3:
        return ', in %s line %s (%s)' % tuple(one_line(part, 80) for part in where)
    return ''


def error_line(error):
    """Return an exception the check described as one line: its last line,
    with where in the student's files it was raised."""
    if not isinstance(error, dict):
        return 'an exception'
    line = one_line(error.get('line') or error.get('kind') or 'an exception')
    syntax, where = error.get('syntax'), error.get('where')
    if isinstance(syntax, list) and len(syntax) == 4:
        if not syntax[0] or syntax[1] is None:  # null bytes: no file or line named
            return line
        return '%s (%s line %s)' % (line, one_line(syntax[0], 80), one_line(syntax[1], 20))
    if isinstance(where, list) and len(where) == 3:
        return '%s (%s line %s, in %s)' % ((line,) + tuple(one_line(p, 80) for p in where))
    return line


def broken_file(module, error):
    """Return the file whose code stops the module from being imported:
    the one a SyntaxError names, else where the exception was raised, else
    the module's own."""
    syntax, where = error.get('syntax'), error.get('where')
    if isinstance(syntax, list) and syntax and isinstance(syntax[0], str) and syntax[0]:
        return syntax[0]
    if isinstance(where, list) and where and isinstance(where[0], str):
        return where[0]
    return '%s.py' % module


# ---------------------------------------------------------------- answers

def compare(expected, answer):
    """Return None when the answer (a described value) is what expected
    says, else 'expected X, got Y'."""
    same = _same(expected, answer)
    if same:
        return None
    return 'expected %s, got %s' % (wanted(expected), shown(answer))


def _same(expected, answer):
    """Return True when answer is what expected (an expected answer of the
    contract) says."""
    if isinstance(expected, contract.Number):
        return _close(answer, expected.value)
    if isinstance(expected, contract.Is):
        return answer is expected.value
    if isinstance(expected, contract.Xyz):
        return ((expected.kind is None or _class_of(answer) == expected.kind)
                and _values(answer, 'xyz', expected[1:]))
    if isinstance(expected, contract.Rgb):
        return _values(answer, 'rgb', expected)
    if isinstance(expected, contract.Given):
        return answer == {'ref': expected.label} or _same(expected.like, answer)
    if isinstance(expected, contract.Attributes):
        attributes = _attributes(answer)
        return all(name in attributes and _same(value, attributes[name])
                   for name, value in expected.pairs)
    if isinstance(expected, contract.Pairs):
        return _same_pairs(expected.pairs, answer)
    raise TypeError('no comparison for %r' % (expected,))


def _same_pairs(pairs, answer):
    """Return True when answer is a list of (sphere, point) pairs: the
    spheres given as pairs' labels, in order, each with its point."""
    if not (isinstance(answer, dict) and isinstance(answer.get('list'), list)
            and answer.get('length') == len(pairs)):
        return False
    for (label, point), item in zip(pairs, answer['list']):
        items = item.get('tuple', item.get('list')) if isinstance(item, dict) else None
        if not (isinstance(items, list) and len(items) == 2 and item.get('length') == 2
                and items[0] == {'ref': label} and _same(point, items[1])):
            return False
    return True


def _close(answer, value):
    """Return True when answer is a number within EPSILON of value."""
    return (isinstance(answer, (int, float)) and not isinstance(answer, bool)
            and (answer == value or abs(answer - value) < contract.EPSILON))


def _attributes(answer):
    """Return a described object's attributes ({} for another answer)."""
    found = answer.get('attributes') if isinstance(answer, dict) else None
    return found if isinstance(found, dict) else {}


def _class_of(answer):
    """Return a described object's class name, or None."""
    return answer.get('class') if isinstance(answer, dict) else None


def _values(answer, names, values):
    """Return True when the attributes names hold values, each close."""
    attributes = _attributes(answer)
    return all(_close(attributes.get(name), value) for name, value in zip(names, values))


def wanted(expected):
    """Return an expected answer as a message says what was expected."""
    if isinstance(expected, contract.Number):
        return _number(expected.value)
    if isinstance(expected, contract.Is):
        return repr(expected.value)
    if isinstance(expected, contract.Xyz):
        return 'the %s %s' % (expected.kind, _xyz(expected.kind, expected[1:]))
    if isinstance(expected, contract.Rgb):
        return 'Color(%s)' % ', '.join(map(_number, expected))
    if isinstance(expected, contract.Given):
        return 'the %s given' % expected.label
    if isinstance(expected, contract.Attributes):
        return ', '.join('.%s %s' % (name, wanted(value)) for name, value in expected.pairs)
    if isinstance(expected, contract.Pairs):
        return '[%s]' % ', '.join('(%s, %s)' % (label, _xyz('Point', point[1:]))
                                  for label, point in expected.pairs)
    return repr(expected)


def _number(value):
    """Return a number as a message shows it, short."""
    return '%.10g' % value


def _xyz(kind, values):
    """Return x, y, z as a message shows a point (x, y, z) or vector <x, y, z>."""
    shape = '<%s>' if kind == 'Vector' else '(%s)'
    return shape % ', '.join(map(_number, values))


def shown(answer, depth=0):
    """Return a described value as a message shows it: a point as (x, y,
    z), a vector as <x, y, z>, a colour as Color(r, g, b), numbers short,
    the student's strings escaped and cut."""
    if answer is None or isinstance(answer, bool):
        return repr(answer)
    if isinstance(answer, (int, float)):
        return _number(answer)
    if not isinstance(answer, dict) or depth > 4:
        return '?'
    if 'ref' in answer:
        return 'the %s given' % one_line(answer['ref'], 40)
    if 'str' in answer:
        return one_line(repr(answer['str']), 80)
    if 'number' in answer:
        return one_line(answer['number'], 40)
    if 'raised' in answer:
        return 'an object whose attribute raised %s' % error_line(answer['raised'])
    for kind, shape in (('list', '[%s]'), ('tuple', '(%s)')):
        if isinstance(answer.get(kind), list):
            inner = [shown(item, depth + 1) for item in answer[kind][:6]]
            if len(answer[kind]) > 6 or answer.get('length', 0) > len(answer[kind]):
                inner.append('...')
            return shape % ', '.join(inner)
    return _shown_object(answer, depth)


def _shown_object(answer, depth):
    """Return a described object as a message shows it."""
    kind, attributes = one_line(answer.get('class', '?'), 40), _attributes(answer)
    if all(name in attributes for name in 'xyz'):
        values = ', '.join(shown(attributes[name], depth + 1) for name in 'xyz')
        return ('<%s>' if kind == 'Vector' else '(%s)') % values
    if all(name in attributes for name in 'rgb'):
        return '%s(%s)' % (kind, ', '.join(shown(attributes[n], depth + 1) for n in 'rgb'))
    if attributes:
        return '%s(%s)' % (kind, ', '.join('%s=%s' % (name, shown(value, depth + 1))
                                           for name, value in list(attributes.items())[:4]))
    return 'a %s' % kind if kind != '?' else 'an object'


# ---------------------------------------------------------------- programs

def _judge_program(check, ran, references, seconds):
    """Return (verdict, detail, differs, broken) of a program check."""
    if ran.wall_out is not None or ran.code in _CPU_SIGNALS:
        return _ended_early(ran, seconds) + (None, None)
    where = _timed_out(ran)
    if where is not None:
        return 'timed out', 'over %d s of CPU time%s' % (seconds, _in(where)), None, None
    exited = next((r['exited'] for r in ran.records if 'exited' in r), None)
    if isinstance(exited, dict):
        return 'error', 'it ended as it imported %s: %s' % (
            one_line(exited['where'][0], 80), error_line(exited)), None, \
            (broken_file('', exited), exited)
    raised = next((r['raised'] for r in ran.records if 'raised' in r), None)
    if raised is not None:
        broken = None
        if raised.get('kind') in ('SyntaxError', 'IndentationError', 'TabError',
                                  'ImportError', 'ModuleNotFoundError'):
            broken = (broken_file(check.program[:-3], raised), raised)
        return 'error', 'it raised %s' % error_line(raised), None, broken
    said = ran.stdout.decode('utf-8', 'replace') + '\n' + ran.stderr.decode('utf-8', 'replace')
    expected = check.expected
    if isinstance(expected, contract.ProgramImage):
        return _judge_program_image(expected, ran, references)
    if isinstance(expected, contract.MalformedLines):
        return _judge_malformed(expected, said, ran, references)
    if isinstance(expected, contract.UsageLine):
        return _judge_usage(expected, said)
    return _judge_refusal(expected, said, ran)


def _timed_out(ran):
    """Return where the program was when its CPU time ran out, if it said."""
    for record in ran.records:
        if 'timed out' in record:
            return record['timed out'] or True
    return None


def _judge_program_image(expected, ran, references):
    """An image printed (casting_test.py: or written to image.ppm, as Part
    E has cast_all_rays do) or written to image.ppm."""
    reference = references[expected.reference]
    made = ran.image
    if expected.printed:
        printed = ran.stdout.decode('latin-1')
        if printed.strip() or made is None:
            made = printed
    if made is None:
        return 'fail', 'it wrote no image.ppm', None, None
    if not made.strip():
        return 'fail', ('it printed nothing and wrote no image.ppm' if expected.printed
                        else 'its image.ppm is empty'), None, None
    differs = images.judge_image(made, reference)
    if differs is None:
        return 'pass', '', None, None
    return 'fail', differs.message, differs, None


def _judge_malformed(expected, said, ran, references):
    """The message of each malformed line, counted from 1, then the image
    of the good lines."""
    found = [int(n) for n in MALFORMED.findall(said)]
    if found != list(expected.lines):
        return 'fail', 'expected %s, got %s' % (
            _malformed_said(expected.lines), _malformed_said(found) or _first_words(said)), \
            None, None
    return _judge_program_image(expected.image, ran, references)


def _malformed_said(lines):
    """Return the course's messages for malformed lines."""
    return ', '.join('"malformed sphere on line %d ... skipping"' % n for n in lines)


def _judge_usage(expected, said):
    """A usage message like the course's: it names the file, then the
    four flags in the course's order."""
    words = ' '.join(said.split())
    place = 0
    for flag in expected.flags:
        place = words.find(flag, place)
        if place < 0:
            break
    if place >= 0 and _NAMES_THE_FILE.search(words[:words.find(expected.flags[0])]):
        return 'pass', '', None, None
    return 'fail', 'expected a usage message that names the file, then %s; got %s' % (
        ', '.join(expected.flags), _first_words(words)), None, None


def _judge_refusal(expected, said, ran):
    """A message that the file cannot be read, and no image."""
    if not said.strip():
        return 'fail', 'expected a message that %s cannot be read, got nothing' % (
            expected.name), None, None
    if ran.image is not None:
        return 'fail', 'expected the program to stop, but it wrote image.ppm', None, None
    return 'pass', '', None, None


def _first_words(text, count=12):
    """Return the start of what a program said, quoted, or 'nothing'."""
    words = text.split()
    if not words:
        return 'nothing'
    return '"%s%s"' % (one_line(' '.join(words[:count]), 200),
                       ' ...' if len(words) > count else '')
