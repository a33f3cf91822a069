"""A student's report: what to fix first (each root cause once), then a
line a check by the assignment's parts, then the summary.

    causes = root_causes(outcomes)          -> [Cause], and who depends on what
    report_lines(name, directory, present, outcomes, causes, hints) -> [lines]

One root cause, one finding: a check that fails because a function of an
earlier check fails (the student's code called it), because a file cannot
be imported, or because a check it builds on fails (a program's defaults
on the program itself) says "depends on ..." and the report leads with the
root; a check that ends in the very exception or time-out of a root's, and
fails through no other, says "the same failure as ...". A file that is
Python 2 code is named once, with the construct and its line. Every line
is one line: the student's text in it is escaped and cut short
(text.one_line), and so are file and folder names.
"""

import collections
import re

from . import contract
from .judge import VERDICTS, error_line
from .text import name_shown

# A root cause: what it is (one line), the check it is (None for a file
# that cannot be imported), the names of the checks it also costs, and
# how a check that depends on it names it.
Cause = collections.namedtuple('Cause', 'text check costs label')

# The names of the assignment's functions that Python 2 code calls and
# Python 3 has not.
_PYTHON2_NAMES = ('xrange', 'raw_input', 'unicode', 'basestring', 'long', 'unichr',
                  'execfile', 'reduce', 'file', 'reload', 'cmp')
_PYTHON2_LINES = [
    (re.compile(r'^\s*print\s*(>>|[^\s(=.]|\(\s*\)\s*,)'), 'print statement'),
    (re.compile(r'^\s*exec\s+[^\s(=]'), 'exec statement'),
    (re.compile(r'except\s+[\w.]+\s*,\s*\w+\s*:'), 'except X, e'),
    (re.compile(r'raise\s+[\w.]+\s*,'), 'raise X, message'),
    (re.compile(r'`'), 'backquotes'),
    (re.compile(r'<>'), 'the operator <>'),
    (re.compile(r'\b\d+[lL]\b'), 'a long integer literal'),
    (re.compile(r'(?<![\w.])0\d+\b'), 'an octal literal'),
    (re.compile(r'\bur["\']', re.IGNORECASE), "a ur'' string"),
]
# An error that names a function of another check's: its name could not be
# imported, or it could not be called with the assignment's arguments (so
# that it was never entered, and no trace of the call was seen).
_NAMES_A_FUNCTION = re.compile(r"cannot import name '(\w+)'|(\w+)\(\) (?:takes|missing|got)")
_MISSING_FILE = re.compile(r'no (\S+\.py)$')

COLUMN = 46  # the width of a report line's check name
# The verdicts whose detail says what went wrong and where (an exception
# and its line, the time that ran out and where it was): checks that end
# in the very same one, and fail through no other, are one cause, as a
# program that raises before it reads its arguments errs alike on each.
SAME_FAILURE = ('error', 'timed out')


def root_causes(outcomes):
    """Return (causes, depends): the root causes of the failing checks of
    outcomes ([(check, Outcome)] in the order of the parts), in that
    order, and {check name: what it depends on} for each failing check
    that fails through another, named by the roots it comes down to, or
    that ends in the very error or time-out of a root (SAME_FAILURE)."""
    subject_failed, roots_of, found = {}, {}, collections.OrderedDict()
    depends, failures = {}, {}
    for check, outcome in outcomes:
        if outcome.verdict == 'pass':
            continue
        missing = _MISSING_FILE.match(outcome.detail) if outcome.verdict == 'missing' else None
        if outcome.broken is not None or missing:
            cause = (file_cause(outcome.broken) if outcome.broken is not None else
                     Cause('there is no %s' % missing.group(1), None, [],
                           '%s, which is missing' % missing.group(1)))
            roots = [found.setdefault(cause.text, cause).text]
        else:
            through = _depends_on(check, outcome, subject_failed, roots_of)
            roots = [root for root in found if any(root in roots_of[n] for n in through)]
        for subject in getattr(check, 'subjects', ()):
            subject_failed.setdefault(subject, check.name)
        if roots:
            roots_of[check.name] = roots
            labels = [found[root].label for root in roots]
            depends[check.name] = 'depends on %s' % ' and '.join(labels)
            for root in roots:
                found[root].costs.append(check.name)
        elif (outcome.verdict, outcome.detail) in failures:
            root = failures[outcome.verdict, outcome.detail]
            roots_of[check.name] = [root]
            depends[check.name] = 'the same failure as %s' % found[root].check
            found[root].costs.append(check.name)
        else:
            key = '%s %s: %s' % (check.part, check.name, outcome.detail)
            found[key] = Cause(key, check.name, [], '%s, which fails' % check.name)
            roots_of[check.name] = [key]
            if outcome.verdict in SAME_FAILURE:
                failures[outcome.verdict, outcome.detail] = key
    return list(found.values()), depends


def report_lines(name, directory, present, outcomes, causes, depends, hints=None):
    """Return the report of one student as lines: who, what to fix first,
    a table by part, the summary. hints(check, outcome) gives the lines
    under a failing image (explain commands, the picture), or none."""
    lines = ['%s (%s): %d of the %d assignment files'
             % (name_shown(name), name_shown(directory), len(present), len(contract.FILES))]
    if causes:
        lines += ['', 'To fix first (each with the checks it also costs):']
        for cause in causes:
            plural = '' if len(cause.costs) == 1 else 's'
            also = (' [and %d more check%s]' % (len(cause.costs), plural) if cause.costs
                    else '') if cause.check else ' [%d check%s]' % (len(cause.costs), plural)
            lines.append('  %s%s' % (cause.text, also))
    part = None
    for check, outcome in outcomes:
        if check.part != part:
            part = check.part
            lines += ['', 'Part %s: %s' % (part, contract.PART_TITLES[part])]
        mark = outcome.verdict if outcome.verdict == 'pass' else outcome.verdict.upper()
        detail = shown_detail(check, outcome, depends)
        lines.append(('  %-10s %-*s %s' % (mark, COLUMN, check.name, detail)).rstrip())
        if hints is not None and outcome.differs is not None:
            lines += hints(check, outcome)
    lines += ['', summary(tally(outcomes), causes)]
    return lines


def shown_detail(check, outcome, depends):
    """Return the detail of a check's outcome as a report shows it: what it
    depends on first, when it fails through another (a file that cannot
    be imported or is missing is said once, in what to fix first)."""
    if check.name not in depends:
        return outcome.detail
    if outcome.broken:
        return depends[check.name]
    if outcome.verdict == 'missing':
        return outcome.detail
    return '%s; %s' % (depends[check.name], outcome.detail)


def tally(outcomes):
    """Return {verdict: count} of outcomes, every verdict present."""
    counts = dict.fromkeys(VERDICTS, 0)
    for _, outcome in outcomes:
        counts[outcome.verdict] += 1
    return counts


def summary(counts, causes=()):
    """Return the summary line of a tally."""
    total = sum(counts.values())
    others = ['%d %s' % (counts[v], v) for v in VERDICTS[1:] if counts[v]]
    text = '%d of %d checks pass%s' % (counts['pass'], total,
                                       ': ' + ', '.join(others) if others else '')
    if causes:
        text += ' (%d to fix first)' % len(causes)
    return text


# ---------------------------------------------------------------- what a cause is

def python2(error):
    """Return the Python 2 construct an exception description shows (its
    name and line, as 'print statement at line 5'), or None."""
    syntax = error.get('syntax') if isinstance(error, dict) else None
    if isinstance(syntax, list) and len(syntax) == 4:
        _, line, text, message = syntax
        if "Missing parentheses in call to 'print'" in str(message):
            return 'print statement at line %s' % line
        for pattern, construct in _PYTHON2_LINES:
            if pattern.search(str(text)):
                return '%s at line %s' % (construct, line)
        return None
    found = re.match(r"NameError: name '(\w+)' is not defined", str(error.get('line', '')))
    if found and found.group(1) in _PYTHON2_NAMES and error.get('where'):
        return '%s at line %s' % (found.group(1), error['where'][1])
    return None


def file_cause(broken):
    """Return the Cause of a file that cannot be imported, costing nothing
    yet."""
    name, error = broken
    construct = python2(error)
    missing = re.match(r"ModuleNotFoundError: No module named '(\w+)'", str(error.get('line')))
    if missing and missing.group(1) + '.py' in contract.FILES:
        module = missing.group(1) + '.py'
        return Cause('there is no %s, which %s imports' % (module, name_shown(name)), None, [],
                     '%s, which is missing' % module)
    if construct:
        return Cause('%s is Python 2 code: %s' % (name_shown(name), construct), None, [],
                     '%s, which is Python 2 code' % name_shown(name))
    return Cause('%s cannot be imported: %s' % (name_shown(name), error_line(error)), None, [],
                 '%s, which cannot be imported' % name_shown(name))


def _depends_on(check, outcome, subject_failed, earlier):
    """Return the names of the earlier failing checks (the keys of
    earlier; subject_failed: the first failing check of each subject)
    this failing check fails through: those it builds on (check.after),
    those whose subjects the student's code called, the one whose
    function its error names (_NAMES_A_FUNCTION)."""
    own = set(getattr(check, 'subjects', ()))
    through = [name for name in check.after if name in earlier]
    if isinstance(check, contract.Program) and outcome.differs and outcome.differs.form:
        return through  # a program's header or words are its own doing
    for subject in sorted(outcome.called - own):
        name = subject_failed.get(subject)
        if name is not None and name not in through:
            through.append(name)
    for found in _NAMES_A_FUNCTION.finditer(outcome.detail):
        function = found.group(1) or found.group(2)
        for subject, name in subject_failed.items():
            if (subject.split('.')[-1] == function and subject not in own
                    and name not in through):
                through.append(name)
    return through
