"""The grader as a Gradescope autograder: the bundle Gradescope takes, and
the run that grades one submission and writes the results it reads.

    write_bundle(options, voice)     --gradescope-bundle FILE.zip
    run_autograder(options, voice)   --gradescope (what the bundle runs)

Gradescope unpacks the bundle into ROOT/source, runs setup.sh there once
as it builds the image, and for each submission runs run_autograder,
which grades ROOT/submission and writes ROOT/results/results.json. ROOT is
AUTOGRADER_ROOT, /autograder by default. The results file holds a test a
check (name, number by part, score, max_score, status, output,
visibility), the score, the execution time and an output summary, as
Gradescope's autograder specification defines it; it is written by the
grader, whole and then renamed into place, after every process of the
submission's has ended, from the grader's own verdicts: a submission that
writes a results.json of its own changes nothing. A submission that cannot
be graded (empty, a zip, unreadable) gets a score of 0 and a one-line
reason, and the file is valid JSON whatever happens.
"""

import json
import os
import time
import zipfile

from engine import processes

from . import contract, report
from .gradebook import number
from .reference import SETTINGS
from .sandbox import ROOT
from .text import name_shown, one_line

DEFAULT_ROOT = '/autograder'

SETUP = '''#!/usr/bin/env bash
# Gradescope runs this once, as root, as it builds the autograder's image:
# the grader needs only Python 3's standard library.
set -euo pipefail
if ! command -v python3 > /dev/null; then
    apt-get update
    apt-get install -y python3
fi
'''

RUN = '''#!/usr/bin/env bash
# Gradescope runs this for each submission.
cd "${AUTOGRADER_ROOT:-/autograder}/source"
exec python3 -m classroom.grade --gradescope%s
'''


def run_autograder(options, voice, grade_one):
    """Grade AUTOGRADER_ROOT/submission by grade_one (grade.grade_one: a
    folder and the options to (outcomes, note), outcomes None where the
    folder holds none of the assignment's files) and write
    results/results.json; return True when the results were written."""
    root = os.environ.get('AUTOGRADER_ROOT', DEFAULT_ROOT)
    results = os.path.join(root, 'results', 'results.json')
    started = time.monotonic()
    try:
        found = _grade_submission(os.path.join(root, 'submission'), options, grade_one)
    except processes.Stopped as stopped:
        _write(results, _failed('the grading was stopped (%s)' % stopped.message, started),
               voice)
        raise
    except Exception as error:  # a fault of the grader's: still a valid result
        found = _failed('the autograder could not grade this submission: %s'
                        % one_line('%s: %s' % (type(error).__name__, error)), started)
    if 'execution_time' not in found:
        found['execution_time'] = round(time.monotonic() - started, 1)
    voice.say(found['output'])
    return _write(results, found, voice)


def _grade_submission(folder, options, grade_one):
    """Return the results of the submission in folder (a dict, as
    results.json holds it), graded by grade_one (see run_autograder)."""
    problem = _not_gradable(folder)
    if problem is not None:
        return _failed(problem, time.monotonic())
    outcomes, note = grade_one(folder, options)
    if outcomes is None:
        return _failed('the submission holds %s (%s)' % (note, ', '.join(contract.FILES)),
                       time.monotonic())
    return results(outcomes, options, note)


def _not_gradable(folder):
    """Return why the submission folder cannot be graded (it is missing or
    unreadable, empty, or holds a zip and nothing else), or None."""
    try:
        names = [name for name in os.listdir(folder) if not name.startswith('.')]
    except OSError as error:
        return 'the submission cannot be read: %s' % (error.strerror or error)
    if not names:
        return 'the submission is empty: upload the assignment\'s files (%s)' % (
            ', '.join(contract.FILES))
    if all(name.lower().endswith('.zip') for name in names):
        return ('the submission is a zip file (%s): upload the assignment\'s files '
                'themselves, or let Gradescope unpack the zip' % name_shown(names[0]))
    return None


def results(outcomes, options, note=None):
    """Return results.json's content for one submission's outcomes."""
    causes, depends = report.root_causes(outcomes)
    points = options.points
    tests, counts = [], {}
    for check, outcome in outcomes:
        counts[check.part] = counts.get(check.part, 0) + 1
        most = points.points[check.name]
        passed = outcome.verdict == 'pass'
        detail = report.shown_detail(check, outcome, depends)
        tests.append({'name': '%s %s' % (check.part, check.name),
                      'number': '%s.%d' % (check.part, counts[check.part]),
                      'score': most if passed else 0, 'max_score': most,
                      'status': 'passed' if passed else 'failed',
                      'output': ('%s %s' % (outcome.verdict.upper(), detail)).strip()
                      if not passed else 'pass',
                      'visibility': (options.hidden_visibility if points.hidden[check.name]
                                     else 'visible')})
    _, score, _ = points.score(outcomes)
    summary = [report.summary(report.tally(outcomes), causes)]
    if note:
        summary.append('(%s)' % one_line(note))
    summary += ['To fix first: %s' % one_line(cause.text) for cause in causes]
    return {'score': float(number(score)), 'output': '\n'.join(summary),
            'stdout_visibility': 'hidden', 'tests': tests}


def _failed(reason, started):
    """Return the results of a submission that could not be graded."""
    return {'score': 0.0, 'output': one_line(reason), 'stdout_visibility': 'hidden',
            'execution_time': round(time.monotonic() - started, 1), 'tests': []}


def _write(path, found, voice):
    """Write found as JSON to path: a regular file, whole, renamed over
    whatever is there (a link a submission left becomes the file); return
    False, after saying why, when it cannot be written."""
    folder = os.path.dirname(path)
    try:
        if os.path.islink(folder) or (os.path.exists(folder) and not os.path.isdir(folder)):
            os.remove(folder)
        os.makedirs(folder, exist_ok=True)
        temporary = path + '.tmp'
        if os.path.lexists(temporary):
            os.remove(temporary)
        with open(temporary, 'x', encoding='ascii') as stream:
            json.dump(found, stream, indent=1, ensure_ascii=True, allow_nan=False)
        os.replace(temporary, path)
        return True
    except OSError as error:
        voice.warn('cannot write %s' % name_shown(path), error.strerror or str(error))
        return False


# ---------------------------------------------------------------- the bundle

def bundle_files():
    """Return [(path in the bundle, path here)] of what the grader needs:
    the teaching files it imports (cast_ray gives the exact values), the
    engine (images, messages, processes), the classroom package, and the
    course's images and scenes the checks use; tests are left out."""
    found = [(name, os.path.join(ROOT, name)) for name in sorted(os.listdir(ROOT))
             if name.endswith('.py') and name != 'tests.py']
    for package in ('engine', 'classroom'):
        for name in sorted(os.listdir(os.path.join(ROOT, package))):
            if name.endswith('.py'):
                found.append(('%s/%s' % (package, name), os.path.join(ROOT, package, name)))
    samples = set(SETTINGS) | {setting.scene for setting in SETTINGS.values()}
    samples |= {arg[len(contract.SAMPLE):] for check in contract.PROGRAMS for arg in check.args
                if arg.startswith(contract.SAMPLE)}
    found += [(contract.SAMPLE + name, os.path.join(ROOT, 'samples', *name.split('/')))
              for name in sorted(samples)]
    return found


def write_bundle(options, voice):
    """Write the Gradescope bundle options.bundle names; return the exit
    code."""
    flags = ''
    if options.points_file is not None:
        flags += ' --points points.txt'
    flags += ' --hidden-visibility %s' % options.hidden_visibility
    temporary = options.bundle + '.tmp'
    try:
        with zipfile.ZipFile(temporary, 'w', zipfile.ZIP_DEFLATED) as bundle:
            _add_script(bundle, 'setup.sh', SETUP)
            _add_script(bundle, 'run_autograder', RUN % flags)
            for inside, here in bundle_files():
                bundle.write(here, inside)
            if options.points_file is not None:
                bundle.write(options.points_file, 'points.txt')
        os.replace(temporary, options.bundle)
    except OSError as error:
        voice.warn('cannot write %s' % name_shown(options.bundle), error.strerror or str(error))
        return False
    voice.say('wrote %s: upload it as the autograder of a Gradescope programming assignment'
              % name_shown(options.bundle))
    return True


def _add_script(bundle, name, text):
    """Add an executable script to the bundle."""
    info = zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0))
    info.external_attr = 0o755 << 16
    info.compress_type = zipfile.ZIP_DEFLATED
    bundle.writestr(info, text)
