"""Check a student's implementation of the assignment, or a whole class.

    python -m classroom.grade STUDENT_DIR [-o DIR] [-t SECONDS] [-j N] [--memory MB]
                              [--points FILE]
    python -m classroom.grade CLASS_DIR [-o DIR] ...   (a folder of student folders)
    python -m classroom.grade --gradescope-bundle FILE.zip [--points FILE]
                              [--hidden-visibility WHEN]

A student's folder holds some of the assignment's files (data.py,
utility.py, vector_math.py, collisions.py, cast.py, commandline.py,
ray_caster.py, casting_test.py), or one folder inside it does. Each check
of the assignment's contract (contract.py: the very checks the project's
own tests run on the project) runs in a process of its own, in an empty
folder beside a temporary copy of the student's files, with a CPU time
limit, a memory cap and a file size cap where the platform has them; the
process only answers, and the grader decides each verdict in its own
process. A broken file costs only the checks that need it.

The report leads with what to fix first, each root cause once, then has a
line a check by the assignment's parts: pass, FAIL (what was called, what
was expected, what came back), ERROR (the exception's last line and
where), MISSING, or TIMED OUT; a check that fails through another says
what it depends on. An image that differs names the pixels that differ
most, each with the command that explains how this project makes it;
-o DIR writes the student's image and a picture of where it differs. A
class folder is graded several checks at a time on every core, with a
report for each student, their pictures, a CSV gradebook and a class page
(index.html) in DIR (grades by default).

--gradescope-bundle writes the zip a Gradescope programming assignment
takes as its autograder; Gradescope runs it as python -m classroom.grade
--gradescope, which grades $AUTOGRADER_ROOT/submission (/autograder by
default) and writes results/results.json there.

Exit codes: 0 every check passes, 1 some check does not, 2 the grader
could not run (no such folder, no assignment files, a bad flag, an
output it cannot write), 129 hung up, 130 interrupted, 143 terminated:
after each of these no check's process is left running and no temporary
copy is left behind.
"""

import collections
import concurrent.futures
import contextlib
import os
import re
import shutil
import sys
import tempfile

from engine import image, processes
from engine.messages import Voice

from . import classpage, contract, pictures, report, sandbox
from .gradebook import Points, PointsError, write_gradebook
from .judge import Outcome, judge, wall_seconds
from .reference import References
from .text import file_name, name_shown, one_line

# The project's folder (this module's parent's parent): its samples/ and
# its ray_caster.py, which the explain commands name.
HERE = sandbox.ROOT
SAMPLES = os.path.join(HERE, 'samples')

USAGE = ('usage: python -m classroom.grade STUDENT_DIR|CLASS_DIR [-o DIR] [-t SECONDS] '
         '[-j N] [--memory MB] [--points FILE]\n'
         '       python -m classroom.grade --gradescope-bundle FILE.zip [--points FILE] '
         '[--hidden-visibility WHEN]')
EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2

# Each function check may use this many CPU seconds (-t); a program check
# (a whole render) PROGRAM_FACTOR times as many.
TIME_LIMIT = 5
PROGRAM_FACTOR = 12
MEMORY_MB = 1024
# The largest file a check may write (the assignment's own ulimit -f
# advice), and the processes a check's user may have beyond those it has.
FILE_SIZE = 64 << 20
PROCESS_MARGIN = 256
# A student's file larger than this is not copied (it cannot be code);
# packages beside a student's files are copied this many levels deep, and
# the assignment's files are looked for this many folders down.
COPY_MOST = 16 << 20
PACKAGE_DEPTH = 3
FOLDER_DEPTH = 2
# The flags that take a whole number: (option, least, most).
NUMBER_FLAGS = {'-t': ('time_limit', 1, 86400), '--time-limit': ('time_limit', 1, 86400),
                '-j': ('jobs', 1, 256), '--memory': ('memory_mb', 64, 1 << 40)}
VISIBILITIES = ('hidden', 'after_due_date', 'after_published', 'visible')
# Folders of a class that are nobody's work.
_NOT_STUDENTS = re.compile(r'^(\.|__MACOSX$|__pycache__$)')


def main(argv=None):
    """Run the grader on argv (sys.argv[1:] by default); return the exit
    code. Ctrl-C, SIGTERM and SIGHUP end every check's process and remove
    the temporary copies first."""
    argv = sys.argv[1:] if argv is None else argv
    voice = Voice('grade')

    def stopped(stop):
        voice.warn(stop.message)
        return stop.code
    return processes.run_stoppable(lambda: _main(argv, voice), stopped)


def _main(argv, voice):
    """main's work, where an ending signal raises processes.Stopped."""
    try:
        options = parse_arguments(argv)
        if options.help:
            return EXIT_OK if voice.say(__doc__.strip() + '\n\n' + USAGE) else EXIT_FAILED
        if options.bundle is not None:
            from . import gradescope
            return EXIT_OK if gradescope.write_bundle(options, voice) else EXIT_USAGE
        if options.gradescope:
            from . import gradescope
            written = gradescope.run_autograder(options, voice, grade_one)
            return EXIT_OK if written else EXIT_USAGE
        return grade(options, voice)
    except UsageError as error:
        if str(error):
            voice.warn(str(error))
        Voice(None).plain(USAGE)
        return EXIT_USAGE
    except OSError as error:
        voice.warn(one_line(error.strerror or error))
        return EXIT_USAGE


def grade(options, voice):
    """Grade what options names; return the exit code."""
    output = options.output
    entries, class_mode = students_in(options.path, output)
    if class_mode and output is None:
        output = 'grades'
    for entry in entries:
        if output is not None and _inside(output, entry.folder):
            raise UsageError('-o %s is inside the folder of %s: choose another'
                             % (name_shown(output), name_shown(entry.name)))
    if output is not None:
        try:
            os.makedirs(output, exist_ok=True)
        except OSError as error:
            raise UsageError('cannot make %s: %s' % (name_shown(output), error.strerror))
        if class_mode:
            _refuse_others(output)
    out = Output(output, class_mode, voice, References(SAMPLES))
    summaries = []

    def on_graded(entry, outcomes):
        lines, causes = student_report(entry, outcomes, out.hints(entry.name))
        summaries.append((entry, outcomes, causes))
        if class_mode:
            out.write(os.path.join(output, 'students', file_name(entry.name) + '.txt'),
                      '\n'.join(lines) + '\n')
            voice.say('%s: %s' % (name_shown(entry.name),
                                  report.summary(report.tally(outcomes), causes)))
        else:
            voice.say('\n'.join(lines))
    grade_all(entries, options, out.references, on_graded)
    if class_mode:
        _write_class(output, summaries, options, out, voice)
    if out.failed:
        return EXIT_USAGE
    passing = sum(1 for _, outcomes, _ in summaries
                  if all(o.verdict == 'pass' for _, o in outcomes))
    return EXIT_OK if passing == len(summaries) else EXIT_FAILED


def grade_one(folder, options):
    """Return (outcomes, note) of the one student in folder (as the
    Gradescope autograder grades a submission): outcomes None, and note
    why, where it holds none of the assignment's files."""
    files, note = find_files(folder)
    if files is None:
        return None, note
    entry = Entry('submission', folder, files, note)
    graded = grade_all([entry], options, References(SAMPLES), lambda entry, outcomes: None)
    return graded[0][1], note


def _refuse_others(output):
    """Raise UsageError when the output folder holds a gradebook.csv or an
    index.html that the grader did not write: they are someone's."""
    for name, ours in (('gradebook.csv', GRADEBOOK_START), ('index.html', classpage.START)):
        path = os.path.join(output, name)
        if os.path.lexists(path):
            try:
                with open(path, 'rb') as stream:
                    mine = stream.read(len(ours)) == ours
            except OSError:
                mine = False
            if not mine:
                raise UsageError('%s is not the grader\'s: choose another -o'
                                 % name_shown(path))


# How the grader's gradebook starts: its byte order mark, its first column.
GRADEBOOK_START = '\ufeffstudent,'.encode('utf-8')


def _write_class(output, summaries, options, out, voice):
    """Write the gradebook and the class page, and say where they are."""
    book = os.path.join(output, 'gradebook.csv')
    try:
        write_gradebook(book, [(entry.name, outcomes, entry.note)
                               for entry, outcomes, _ in summaries], options.points)
    except OSError as error:
        out.failed = True
        voice.warn('cannot write %s' % name_shown(book), error.strerror or str(error))
    index = os.path.join(output, 'index.html')
    try:
        page = classpage.page([(entry.name, outcomes, causes)
                               for entry, outcomes, causes in summaries],
                              options.points, out.pictures)
    except Exception as error:  # a fault of the grader's: the rest is written
        out.failed = True
        voice.warn('cannot make %s' % name_shown(index), one_line(error))
    else:
        out.write(index, page)
    passing = sum(1 for _, outcomes, _ in summaries
                  if all(o.verdict == 'pass' for _, o in outcomes))
    voice.say('%d students, %d passing every check; gradebook: %s, class page: %s, '
              'reports in %s' % (len(summaries), passing, name_shown(book), name_shown(index),
                                 name_shown(os.path.join(output, 'students'))))


# ---------------------------------------------------------------- the command line

class UsageError(ValueError):
    """The command line cannot be used: the message says why."""


class Options:
    """What the command line asks for."""

    def __init__(self):
        self.path = self.output = self.points_file = self.bundle = None
        self.gradescope = self.help = False
        self.time_limit, self.memory_mb = TIME_LIMIT, MEMORY_MB
        self.jobs = processes.available_cores()
        self.hidden_visibility = 'after_due_date'
        self.points = Points()


def parse_arguments(argv):
    """Return the Options of argv; raise UsageError when it names no
    folder, a flag lacks its value, or a value is not one the flag takes."""
    options, words = Options(), list(argv)
    while words:
        word = words.pop(0)
        if word in ('-h', '--help'):
            options.help = True
        elif word == '--gradescope':
            options.gradescope = True
        elif word in ('-o', '--points', '--gradescope-bundle', '--hidden-visibility') \
                or word in NUMBER_FLAGS:
            if not words:
                raise UsageError('%s needs a value' % word)
            _take_value(options, word, words.pop(0))
        elif word.startswith('-') or options.path is not None:
            raise UsageError('unknown argument %s' % name_shown(word))
        else:
            options.path = word
    if options.points_file is not None:
        try:
            options.points = Points.read(options.points_file)
        except OSError as error:
            raise UsageError('cannot read %s: %s' % (name_shown(options.points_file),
                                                     error.strerror or error))
        except UnicodeDecodeError:
            raise UsageError('cannot read %s: it is not UTF-8 text'
                             % name_shown(options.points_file))
        except PointsError as error:
            raise UsageError(one_line(error))
    if options.path is None and not (options.help or options.gradescope or options.bundle):
        raise UsageError('')
    return options


def _take_value(options, flag, value):
    """Set the option flag takes to value; raise UsageError when it is not
    one flag takes."""
    if flag == '-o':
        options.output = value
    elif flag == '--points':
        options.points_file = value
    elif flag == '--gradescope-bundle':
        options.bundle = value
    elif flag == '--hidden-visibility':
        if value not in VISIBILITIES:
            raise UsageError('--hidden-visibility takes one of %s, not %s'
                             % (', '.join(VISIBILITIES), name_shown(value)))
        options.hidden_visibility = value
    else:
        name, least, most = NUMBER_FLAGS[flag]
        if not re.fullmatch(r'[0-9]{1,20}', value) or not least <= int(value) <= most:
            raise UsageError('%s takes a whole number from %d to %d, not %s'
                             % (flag, least, most, name_shown(value)))
        setattr(options, name, int(value))


# ---------------------------------------------------------------- the students

# A student to grade: the name (their folder's), their folder, the folder
# that holds the assignment's files (None when there is none to grade), and
# a note saying why not, or where the files were found.
Entry = collections.namedtuple('Entry', 'name folder files note')


def students_in(path, output=None):
    """Return (the Entries to grade, whether path is a class): path itself
    when it holds an assignment file, else each folder in it, skipping the
    output folder and hidden ones; raise UsageError when there is none."""
    if not os.path.isdir(path):
        raise UsageError('%s is not a folder' % name_shown(path))
    if _holds_assignment(path):
        return [Entry(os.path.basename(os.path.abspath(path)), path, path, None)], False
    entries = []
    try:
        names = sorted(os.listdir(path))
    except OSError as error:
        raise UsageError('cannot read %s: %s' % (name_shown(path), error.strerror))
    for name in names:
        folder = os.path.join(path, name)
        if (_NOT_STUDENTS.match(name) or os.path.islink(folder) or not os.path.isdir(folder)
                or (output is not None and _same_folder(folder, output))):
            continue
        files, note = find_files(folder)
        if files is not None or note != NO_FILES:
            entries.append(Entry(name, folder, files, note))
    if not entries:
        raise UsageError("%s holds none of the assignment's files (%s), nor folders that do"
                         % (name_shown(path), ', '.join(contract.FILES)))
    return entries, True


NO_FILES = "none of the assignment's files"


def find_files(folder):
    """Return (the folder that holds a student's files, a note): folder
    itself, or the folder in it, down to FOLDER_DEPTH, that holds the most
    assignment files (as students zip a folder); (None, why) when none
    does or folder cannot be read."""
    level = [folder]
    for depth in range(FOLDER_DEPTH + 1):
        holding = []
        for candidate in level:
            try:
                count = sum(1 for name in contract.FILES
                            if os.path.isfile(os.path.join(candidate, name)))
                os.listdir(candidate)
            except OSError as error:
                if depth == 0:
                    return None, 'cannot read the folder: %s' % (error.strerror or error)
                continue
            if count:
                holding.append((-count, candidate))
        if holding:
            found = min(holding)[1]
            return found, (None if found == folder else 'the files are in %s'
                           % name_shown(os.path.relpath(found, folder)))
        level = [os.path.join(candidate, name) for candidate in level
                 for name in _folders(candidate)]
    return None, NO_FILES


def _folders(folder):
    """Return the names of the folders in folder that may hold work."""
    try:
        names = sorted(os.listdir(folder))
    except OSError:
        return []
    return [name for name in names if not _NOT_STUDENTS.match(name)
            and os.path.isdir(os.path.join(folder, name))
            and not os.path.islink(os.path.join(folder, name))]


def _holds_assignment(folder):
    """Return True when folder holds one of the assignment's files."""
    return any(os.path.isfile(os.path.join(folder, name)) for name in contract.FILES)


def _same_folder(first, second):
    """Return True when both paths name the same folder."""
    return os.path.realpath(first) == os.path.realpath(second)


def _inside(path, folder):
    """Return True when path is folder or lies inside it."""
    path, folder = os.path.realpath(path), os.path.realpath(folder)
    return path == folder or path.startswith(folder.rstrip(os.sep) + os.sep)


def copy_student(folder, into, depth=0):
    """Copy the regular files at the top of a student's folder into the
    folder into, and the Python packages beside them (folders holding an
    __init__.py, which the student's modules may import), a few levels
    deep; links, other folders, huge files and unreadable ones are left
    out."""
    try:
        names = sorted(os.listdir(folder))
    except OSError:
        return
    for name in names:
        source = os.path.join(folder, name)
        if os.path.islink(source):
            continue
        if os.path.isfile(source):
            with contextlib.suppress(OSError):
                if os.path.getsize(source) <= COPY_MOST:
                    shutil.copyfile(source, os.path.join(into, name))
        elif (depth < PACKAGE_DEPTH and os.path.isdir(source)
              and os.path.isfile(os.path.join(source, '__init__.py'))):
            with contextlib.suppress(OSError):
                os.mkdir(os.path.join(into, name))
                copy_student(source, os.path.join(into, name), depth + 1)


# ---------------------------------------------------------------- a student's grading

class Grading:
    """One student's checks (those named in only, or all), submitted to a
    pool of threads that each run one check's process and judge what it
    left."""

    def __init__(self, entry, context, only=None):
        self.entry, self.context = entry, context
        self.checks = [(index, check) for index, check in enumerate(contract.all_checks())
                       if only is None or check.name in only]
        self.temporary = self.copy = self.futures = None

    def start(self, pool):
        """Copy the student's files and submit each check to pool (nothing
        to run for a student without files: every check says why)."""
        if self.entry.files is None:
            return
        self.temporary = tempfile.mkdtemp(prefix='grade-')
        self.copy = os.path.join(self.temporary, 'student')
        os.mkdir(self.copy)
        copy_student(self.entry.files, self.copy)
        self.futures = [pool.submit(self._run, index, check) for index, check in self.checks]

    def _run(self, index, check):
        """Run and judge one check; return its Outcome (an error outcome when
        the grader itself cannot run it, so that it costs only this check)."""
        try:
            return self._unpathed(self._check(index, check))
        except Exception as error:  # a full disk, or a fault of the grader's
            return Outcome('error', 'the grader could not run this check: %s'
                           % one_line('%s: %s' % (type(error).__name__, error)), None,
                           frozenset(), None)

    def _check(self, index, check):
        """Return the Outcome of one check, run and judged."""
        context = self.context
        work = os.path.join(self.temporary, 'check%02d' % index)
        os.mkdir(work)
        seconds = context.options.time_limit
        settings = {'mode': 'check', 'student': self.copy, 'index': index, 'samples': SAMPLES}
        if isinstance(check, contract.Program):
            program = os.path.join(self.copy, check.program)
            if not os.path.isfile(program):
                return Outcome('missing', 'no %s' % check.program, None, frozenset(), None)
            seconds *= PROGRAM_FACTOR
            settings.update(mode='program', program=program, args=[
                os.path.join(SAMPLES, *arg.split('/')[1:]) if arg.startswith(contract.SAMPLE)
                else arg for arg in check.args])
        limits = sandbox.Limits(seconds, context.options.memory_mb << 20, FILE_SIZE,
                                context.processes)
        ran = context.sandbox.run(settings, work, limits, wall_seconds(seconds))
        return judge(check, ran, context.references, seconds)

    def _unpathed(self, outcome):
        """Return outcome with the temporary copy's path taken out of its
        detail (the student's files are named as in their folder)."""
        detail = outcome.detail.replace(self.copy + os.sep, '').replace(
            self.temporary + os.sep, '')
        return outcome._replace(detail=detail)

    def outcomes(self):
        """Wait for every check; return [(check, Outcome)] in the order of
        the parts, and remove the temporary copy."""
        if self.futures is None:
            failed = Outcome('error', 'not graded: %s' % one_line(self.entry.note), None,
                             frozenset(), None)
            return [(check, failed) for _, check in self.checks]
        try:
            return [(check, future.result()) for (_, check), future in zip(self.checks,
                                                                            self.futures)]
        finally:
            self.remove()

    def remove(self):
        """Remove the temporary copy and the checks' folders."""
        if self.temporary is not None:
            shutil.rmtree(self.temporary, ignore_errors=True)


# What every grading shares: the options, the sandbox, the course's images
# and the processes limit.
Context = collections.namedtuple('Context', 'options sandbox references processes')


def grade_all(entries, options, references, on_graded, only=None):
    """Grade every entry, several checks at a time, against references (of
    each, only the checks only[entry.name] names, when only is given);
    call on_graded(entry, outcomes) for each in order as it finishes (in
    this thread); return [(entry, outcomes)]."""
    graded, gradings = [], []
    box, pool = sandbox.Sandbox(), None
    try:
        # The pool's threads start with the ending signals held, and keep
        # them held, so that Ctrl-C and the rest reach this thread, which
        # waits for the outcomes, and never a thread waiting for a check;
        # until all has started, a signal waits, so that all is ended.
        with processes.signals_held():
            box.__enter__()
            pool = concurrent.futures.ThreadPoolExecutor(max_workers=options.jobs)
            context = Context(options, box, references,
                              sandbox.processes_limit(PROCESS_MARGIN))
            for entry in entries:
                gradings.append(Grading(entry, context,
                                        None if only is None else only[entry.name]))
                gradings[-1].start(pool)
        for grading in gradings:
            outcomes = grading.outcomes()
            graded.append((grading.entry, outcomes))
            on_graded(grading.entry, outcomes)
    except BaseException:
        with processes.signals_held():
            box.stop()
        raise
    finally:
        # Only once no thread runs a check are the copies removed (one that
        # ran on would write into a folder being removed); a further signal
        # waits until then.
        with processes.signals_held():
            if pool is not None:
                pool.shutdown(wait=True)
            box.__exit__(None, None, None)
            for grading in gradings:
                grading.remove()
    return graded


# ---------------------------------------------------------------- output

class Output:
    """Where the reports, pictures, gradebook and class page go, and the
    voice that tells of them."""

    def __init__(self, folder, class_mode, voice, references):
        self.folder, self.class_mode, self.voice = folder, class_mode, voice
        self.references = references
        self.failed = False  # some output could not be written
        # {(student, check): {kind: path relative to folder}} of the class page
        self.pictures = {}

    def hints(self, name):
        """Return the hints(check, outcome) of report_lines for a student:
        the commands that explain the pixels that differ most, and the
        pictures written."""
        def hints(check, outcome):
            lines = _explain_lines(outcome.differs)
            if (self.folder is not None and outcome.differs.values is not None
                    and outcome.differs.worst):  # some pixel differs: a picture shows it
                folder = (os.path.join(self.folder, 'students', file_name(name))
                          if self.class_mode else self.folder)
                try:
                    written = self._pictures(name, check, outcome.differs, folder)
                    lines.append('%13s difference picture: %s' % (
                        '', name_shown(written['difference'])))
                except (image.ImageError, OSError) as error:
                    lines.append('%13s no difference picture: %s' % ('', one_line(error)))
            return lines
        return hints

    def _pictures(self, name, check, differs, folder):
        """Write the pictures of an image that differs into folder (and, for
        the class page, the course's into references/); return their paths."""
        reference = self.references[differs.reference]
        written = pictures.write_pictures(differs, reference, folder,
                                          pictures.slug('%s %s' % (check.part, check.name)))
        if self.class_mode:
            written['reference'] = pictures.write_reference(
                reference, os.path.join(self.folder, 'references'))
            self.pictures[name, check.name] = {
                kind: classpage.relative(path, self.folder) for kind, path in written.items()}
        return written

    def write(self, path, text):
        """Write text to path (whole, then renamed over it); on failure say
        why and note it."""
        try:
            os.makedirs(os.path.dirname(path) or '.', exist_ok=True)
            with open(path + '.tmp', 'w', encoding='utf-8', errors='replace') as stream:
                stream.write(text)
            os.replace(path + '.tmp', path)
        except OSError as error:
            self.failed = True
            self.voice.warn('cannot write %s' % name_shown(path), error.strerror or str(error))


def _explain_lines(differs):
    """Return the lines that explain the pixels of an image that differ
    most: how this project makes each, step by step."""
    command = pictures.explain_command(differs.reference)
    if command is None:
        return []
    return ['%13s explain (%d, %d): python %s %s --explain %d %d'
            % ('', column, row, _relative('ray_caster.py'),
               ' '.join(_relative(word) for word in command), column, row)
            for column, row in differs.worst]


def _relative(word):
    """Return a file of this project (ray_caster.py, samples/...) as the
    user can type it from here; any other word as it is."""
    if not (word.startswith(contract.SAMPLE) or word == 'ray_caster.py'):
        return word
    path = os.path.relpath(os.path.join(HERE, word))
    return path if not path.startswith('..') else os.path.join(HERE, word)


def student_report(entry, outcomes, hints):
    """Return (the report's lines, the causes) of one student."""
    present = ([f for f in contract.FILES if os.path.isfile(os.path.join(entry.files, f))]
               if entry.files is not None else [])
    causes, depends = report.root_causes(outcomes)
    lines = report.report_lines(entry.name, entry.folder, present, outcomes, causes, depends,
                                hints)
    if entry.note:
        lines.insert(1, '(%s)' % one_line(entry.note))
    return lines, causes


if __name__ == '__main__':
    sys.exit(main())
