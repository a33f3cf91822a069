"""Check a student's implementation of the assignment, or a whole class.

    python -m classroom.grade STUDENT_DIR [-o DIR] [-t SECONDS] [-j N] [--memory MB]
    python -m classroom.grade CLASS_DIR [-o DIR] ...   (a folder of student folders)

A student's directory holds some of the assignment's files (data.py,
utility.py, vector_math.py, collisions.py, cast.py, commandline.py,
ray_caster.py, casting_test.py). Each check of contract.py (the
assignment's contract, the very checks the project's own tests run on the
project) runs in a process of its own, with a time limit in CPU seconds, a
memory cap and a file size cap where the platform has them, in a
temporary copy of the directory: nothing outside the copy is written by
the grader's doing, and a broken file costs only the checks that need it.
The student's code runs with the user's permissions, as any program does.

The report is a table by the assignment's parts: pass, fail (what was
called, what was expected, what came back), error (the exception's last
line), missing, or timed out; for an image, the pixels that differ, the
largest difference and the first differing pixels, each with the command
that explains how this project makes it; -o DIR writes a picture of where
each image differs. A class folder is graded several checks at a time on
every core, with a report for each student and a CSV gradebook in DIR
(grades by default).

Exit codes: 0 every check passes, 1 some check does not, 2 the grader
could not run (no such directory, no assignment files, a bad flag, an
output it cannot write), 129 hung up, 130 interrupted, 143 terminated:
after each of these no check's process is left running and no temporary
copy is left behind.
"""

import concurrent.futures
import contextlib
import csv
import io
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading

from engine import image, processes

from . import contract
from commandline import shown

# The project's folder (this module's parent's parent): its samples/ and
# its ray_caster.py, which the explain commands name.
HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SAMPLES = os.path.join(HERE, 'samples')
CONTRACT = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'contract.py')

USAGE = ('usage: python -m classroom.grade STUDENT_DIR|CLASS_DIR [-o DIR] [-t SECONDS] [-j N] '
         '[--memory MB]')
EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130

# Each function check may use this many CPU seconds (-t); a program check
# (a whole render) PROGRAM_FACTOR times as many. The wall clock allows
# WALL_FACTOR times the CPU time and WALL_SPARE seconds more, for a check
# that waits instead of computing.
TIME_LIMIT = 5
PROGRAM_FACTOR = 12
WALL_FACTOR, WALL_SPARE = 4, 10
MEMORY_MB = 1024
# The largest file a check may write (the assignment's own ulimit -f
# advice), and the most of its output the grader reads.
FILE_SIZE = 64 << 20
READ_MOST = 8 << 20
# A student's file larger than this is not copied (it cannot be code).
COPY_MOST = 16 << 20
# Packages beside a student's files are copied this many levels deep.
PACKAGE_DEPTH = 3

PART_TITLES = {'1': 'the data classes', '2': 'equality and the vector functions',
               '3': 'collisions', 'D1': 'casting: hit or miss', 'D2': 'colour',
               'D3': 'ambient light', 'D4': 'diffuse light and shadows',
               'D5': 'specular light', 'E': 'the programs'}


class UsageError(ValueError):
    """The command line cannot be used."""


class HelpAsked(Exception):
    """-h or --help: the help goes to standard output."""


class Options:
    """What the command line asks for."""

    def __init__(self):
        self.path = None
        self.output = None
        self.time_limit = TIME_LIMIT
        self.jobs = os.cpu_count() or 1
        self.memory_mb = MEMORY_MB


def parse_arguments(argv):
    """Return the Options of argv; raise UsageError when it names no
    directory or a flag's value is not a positive whole number."""
    options, words = Options(), list(argv)
    numbers = {'-t': 'time_limit', '--time-limit': 'time_limit', '-j': 'jobs',
               '--memory': 'memory_mb'}
    while words:
        word = words.pop(0)
        if word in ('-h', '--help'):
            raise HelpAsked()
        if word == '-o' or word in numbers:
            if not words:
                raise UsageError('%s needs a value\n%s' % (word, USAGE))
            value = words.pop(0)
            if word == '-o':
                options.output = value
                continue
            if not value.isdigit() or int(value) < 1:
                raise UsageError('%s takes a whole number from 1, not %s\n%s'
                                 % (word, shown(value), USAGE))
            setattr(options, numbers[word], int(value))
        elif word.startswith('-') or options.path is not None:
            raise UsageError('unknown argument %s\n%s' % (shown(word), USAGE))
        else:
            options.path = word
    if options.path is None:
        raise UsageError(USAGE)
    return options


# ---------------------------------------------------------------- the students

def students_in(path):
    """Return [(name, directory)] to grade: path itself when it holds an
    assignment file, else each of its subdirectories that holds one (a
    class); raise UsageError when there is none."""
    if not os.path.isdir(path):
        raise UsageError('%s is not a directory' % shown(path))
    if _holds_assignment(path):
        return [(os.path.basename(os.path.abspath(path)), path)]
    class_list = sorted((name, os.path.join(path, name)) for name in os.listdir(path)
                        if os.path.isdir(os.path.join(path, name))
                        and _holds_assignment(os.path.join(path, name)))
    if not class_list:
        raise UsageError('%s holds none of the assignment\'s files (%s), nor folders '
                         'that do' % (shown(path), ', '.join(contract.FILES)))
    return class_list


def _holds_assignment(directory):
    """Return True when directory holds one of the assignment's files."""
    return any(os.path.isfile(os.path.join(directory, name)) for name in contract.FILES)


def copy_student(directory, into, depth=0):
    """Copy the regular files at the top of a student's directory into the
    directory into, and the Python packages beside them (folders holding
    an __init__.py, which the student's modules may import), a few levels
    deep; links, other folders and huge files are left out."""
    for name in sorted(os.listdir(directory)):
        source = os.path.join(directory, name)
        if os.path.islink(source):
            continue
        if os.path.isfile(source) and os.path.getsize(source) <= COPY_MOST:
            with contextlib.suppress(OSError):
                shutil.copyfile(source, os.path.join(into, name))
        elif (depth < PACKAGE_DEPTH and os.path.isdir(source)
              and os.path.isfile(os.path.join(source, '__init__.py'))):
            with contextlib.suppress(OSError):
                os.mkdir(os.path.join(into, name))
                copy_student(source, os.path.join(into, name), depth + 1)


# ---------------------------------------------------------------- one check

class Runner:
    """Runs checks in processes of their own and keeps track of them, so
    that an interrupted grading ends every one."""

    def __init__(self, options):
        self.options = options
        self.running = set()
        self.lock = threading.Lock()
        self.stopped = False

    def limits(self, factor=1):
        """Return the CPU seconds, memory and file size of a check."""
        return (self.options.time_limit * factor, self.options.memory_mb << 20, FILE_SIZE)

    def environment(self, home):
        """Return the environment of a check's process: a HOME of its own,
        UTF-8 text, the PATH, nothing else."""
        return {'HOME': home, 'PATH': os.environ.get('PATH', os.defpath),
                'LC_ALL': 'C.UTF-8', 'LANG': 'C.UTF-8'}

    def start(self, command, cwd, stdout, stderr):
        """Start command; return the process (None once stopped)."""
        with self.lock:
            if self.stopped:
                return None
            process = subprocess.Popen(command, cwd=cwd, stdin=subprocess.DEVNULL,
                                       stdout=stdout, stderr=stderr,
                                       env=self.environment(cwd), start_new_session=True)
            self.running.add(process)
        return process

    def wait(self, process, seconds):
        """Wait for process at most seconds of wall clock (then kill it);
        return (ended in time, the CPU seconds it used, None where the
        platform does not tell)."""
        expired = threading.Event()

        def expire():
            expired.set()
            self.kill(process)
        timer = threading.Timer(seconds, expire)
        timer.start()
        try:
            if hasattr(os, 'wait4'):
                _, status, usage = os.wait4(process.pid, 0)
                process.returncode = (-os.WTERMSIG(status) if os.WIFSIGNALED(status)
                                      else os.WEXITSTATUS(status))
                used = usage.ru_utime + usage.ru_stime
            else:
                process.wait()
                used = None
        finally:
            timer.cancel()
            with self.lock:
                self.running.discard(process)
        return not expired.is_set(), used

    @staticmethod
    def kill(process):
        """End process and whatever it started (its session). The thread
        that waits for it reaps it: only one may wait for a process."""
        with contextlib.suppress(OSError):
            os.killpg(process.pid, signal.SIGKILL)
        with contextlib.suppress(OSError):
            process.kill()

    def stop(self):
        """End every check that runs, and start no more (their threads
        reap them)."""
        with self.lock:
            self.stopped = True
            running = list(self.running)
        for process in running:
            self.kill(process)

    def function_check(self, index, copy, work):
        """Run the function check all_checks()[index] on the copy of a
        student's files, in the empty directory work; return (verdict,
        detail, image)."""
        seconds, memory, file_size = self.limits()
        verdict_file = work + '.json'
        command = [sys.executable, '-E', '-s', '-S', CONTRACT, '--check', copy, str(index),
                   SAMPLES, verdict_file, str(seconds), str(memory), str(file_size)]
        process = self.start(command, work, subprocess.DEVNULL, subprocess.DEVNULL)
        if process is None:
            return 'error', 'not run: the grading was interrupted', None
        ended, used = self.wait(process, seconds * WALL_FACTOR + WALL_SPARE)
        try:
            with open(verdict_file) as stream:
                found = json.load(stream)
            return found['verdict'], found['detail'], found['image'] and tuple(found['image'])
        except (OSError, ValueError, KeyError, TypeError):
            return self.no_verdict(process, ended, used, seconds)

    def program_check(self, check, copy, work):
        """Run a program check (contract.PROGRAMS) on the copy of a
        student's files in the empty directory work; return (verdict,
        detail, image)."""
        program = os.path.join(copy, check.program)
        if not os.path.isfile(program):
            return 'missing', 'no %s' % check.program, None
        seconds, memory, file_size = self.limits(PROGRAM_FACTOR)
        args = [os.path.join(HERE, arg) if arg.startswith('samples/') else arg
                for arg in check.args]
        command = ([sys.executable, '-E', '-s', '-S', CONTRACT, '--exec', str(seconds),
                    str(memory), str(file_size), sys.executable, '-E', '-s', '-S', program]
                   + args)
        with open(work + '.out', 'w+b') as out, open(work + '.err', 'w+b') as err:
            process = self.start(command, work, out, err)
            if process is None:
                return 'error', 'not run: the grading was interrupted', None
            ended, used = self.wait(process, seconds * WALL_FACTOR + WALL_SPARE)
            if not ended or process.returncode in _CPU_SIGNALS:
                return self.no_verdict(process, ended, used, seconds)
            stdout, stderr = (_read_most(stream) for stream in (out, err))
        written = os.path.join(work, 'image.ppm')
        picture = None
        if os.path.isfile(written):
            with open(written, 'rb') as stream:
                picture = stream.read(READ_MOST * 8)
        result = contract.Result(process.returncode, stdout.decode('utf-8', 'replace'),
                                 stderr.decode('utf-8', 'replace'), picture)
        return contract.judge_program(check, result, SAMPLES)

    def no_verdict(self, process, ended, used, seconds):
        """Return the outcome of a check's process that gave no verdict:
        it ran out of wall-clock or CPU time (used, None where unknown),
        or it ended some other way."""
        if not ended:
            return ('timed out', 'over %d s of wall-clock time (it waited rather than '
                    'computed: input(), sleep?)' % (seconds * WALL_FACTOR + WALL_SPARE), None)
        code = process.returncode
        if code in _CPU_SIGNALS and (used is None or used >= seconds):
            return 'timed out', 'over %d s of CPU time' % seconds, None
        how = ('killed by signal %s' % _signal_name(-code) if code < 0
               else 'exit code %d' % code)
        return 'error', 'the check\'s process ended without a verdict (%s)' % how, None


_CPU_SIGNALS = tuple(-getattr(signal, name) for name in ('SIGXCPU', 'SIGKILL')
                     if hasattr(signal, name))


def _signal_name(number):
    try:
        return signal.Signals(number).name
    except ValueError:
        return str(number)


def _read_most(stream):
    """Return the first READ_MOST bytes written to a file."""
    stream.seek(0)
    return stream.read(READ_MOST)


# ---------------------------------------------------------------- a student's grading

class Grading:
    """One student's checks, submitted to a pool of threads that each wait
    for one check's process."""

    def __init__(self, name, directory, runner, pool):
        self.name, self.directory = name, directory
        self.temporary = tempfile.mkdtemp(prefix='grade-')
        self.copy = os.path.join(self.temporary, 'student')
        os.mkdir(self.copy)
        copy_student(directory, self.copy)
        self.checks = contract.all_checks()
        self.futures = [pool.submit(self._run, runner, index, check)
                        for index, check in enumerate(self.checks)]

    def _run(self, runner, index, check):
        work = os.path.join(self.temporary, 'check%02d' % index)
        os.mkdir(work)
        if isinstance(check, contract.ProgramCheck):
            return runner.program_check(check, self.copy, work)
        return runner.function_check(index, self.copy, work)

    def _unpathed(self, detail):
        """Return detail with the temporary copy's path taken out of the
        names of the student's files."""
        return detail.replace(self.copy + os.sep, '').replace(self.temporary + os.sep, '')

    def outcomes(self):
        """Wait for every check; return [(check, verdict, detail, image)]
        in the order of the parts, and remove the temporary copy."""
        try:
            return [(check, verdict, self._unpathed(detail), image)
                    for check, future in zip(self.checks, self.futures)
                    for verdict, detail, image in [future.result()]]
        finally:
            self.remove()

    def remove(self):
        """Remove the temporary copy and the checks' directories."""
        shutil.rmtree(self.temporary, ignore_errors=True)


def explain_command(check):
    """Return the words of ray_caster.py's command line that made a check's
    reference image (for --explain), or None."""
    if isinstance(check, contract.ProgramCheck):
        if check.program == 'casting_test.py':
            return ['samples/casting_test/part5.in']
        if check.args and check.args[0].startswith('samples/'):
            return list(check.args)
        return None
    if check.name.startswith('cast_all_rays: Part '):
        part = check.name.split()[2].rstrip(',')
        return (['samples/casting_test/part%s.in' % part, '-view']
                + list(contract.SMALL_VIEW_WORDS))
    return None


def write_picture(made, reference, path):
    """Write the picture of where the P3 text made differs from the
    reference (the reference faded to grey, differences in red)."""
    with open(os.path.join(SAMPLES, reference), 'rb') as stream, open(path, 'wb') as out:
        expected = image.PpmReader(stream)
        picture = image.PictureWriter(out, expected.width, expected.height, 'png')
        image.compare(expected, image.PpmReader(io.BytesIO(made.encode('latin-1'))), picture)
        picture.close()


def report_lines(name, directory, outcomes, pictures=None):
    """Return the report of one student's outcomes as lines: a table by
    part, then the summary. pictures: the directory to write a difference
    picture of each image that differs into (None: none)."""
    present = [f for f in contract.FILES if os.path.isfile(os.path.join(directory, f))]
    lines = ['%s (%s): %d of the %d assignment files'
             % (shown(name), shown(directory), len(present), len(contract.FILES))]
    part = None
    for check, verdict, detail, made in outcomes:
        if check.part != part:
            part = check.part
            lines.append('')
            lines.append('Part %s: %s' % (part, PART_TITLES[part]))
        mark = verdict if verdict == 'pass' else verdict.upper()
        lines.append(('  %-10s %-46s %s' % (mark, check.name, detail)).rstrip())
        if made is not None and verdict != 'pass':
            lines += _image_lines(check, made, pictures)
    counts = tally(outcomes)
    lines += ['', summary(counts)]
    return lines


def _image_lines(check, made, pictures):
    """Return the lines under an image check that failed: the command that
    explains each differing pixel, and the difference picture written."""
    text, reference, first = made
    lines = []
    if not first:  # the image could not be read: no pixel to show
        return lines
    command = explain_command(check)
    for column, row in first:
        if command is not None:
            lines.append('%13s explain (%d, %d): python %s %s --explain %d %d'
                         % ('', column, row, _relative('ray_caster.py'),
                            ' '.join(_relative(w) for w in command), column, row))
    if pictures is not None:
        path = os.path.join(pictures, '%s.png' % _slug(check))
        try:
            os.makedirs(pictures, exist_ok=True)
            write_picture(text, reference, path)
            lines.append('%13s difference picture: %s' % ('', shown(path)))
        except (image.ImageError, OSError) as error:
            lines.append('%13s no difference picture: %s' % ('', error))
    return lines


def _relative(word):
    """Return a file of this project (ray_caster.py, samples/...) as the
    user can type it from here; any other word as it is."""
    if not (word.startswith('samples/') or word == 'ray_caster.py'):
        return word
    path = os.path.relpath(os.path.join(HERE, word))
    return path if not path.startswith('..') else os.path.join(HERE, word)


def _slug(check):
    """Return a file name for a check: part and name, letters and digits."""
    text = '%s %s' % (check.part, check.name)
    return '-'.join(''.join(c if c.isalnum() else ' ' for c in text).split()).lower()


def tally(outcomes):
    """Return {verdict: count} of outcomes, every verdict present."""
    counts = dict.fromkeys(contract.VERDICTS, 0)
    for outcome in outcomes:
        counts[outcome[1]] += 1
    return counts


def summary(counts):
    """Return the summary line of a tally."""
    total = sum(counts.values())
    others = ['%d %s' % (counts[v], v) for v in contract.VERDICTS[1:] if counts[v]]
    return '%d of %d checks pass%s' % (counts['pass'], total,
                                       ': ' + ', '.join(others) if others else '')


def write_gradebook(path, graded):
    """Write the CSV gradebook: a row a student, a column a check (its
    verdict), then the checks passed and the total; written whole to a
    temporary file first, then renamed over path."""
    checks = contract.all_checks()
    temporary = path + '.tmp'
    with open(temporary, 'w', newline='') as stream:
        writer = csv.writer(stream)
        writer.writerow(['student'] + ['%s %s' % (c.part, c.name) for c in checks]
                        + ['passed', 'checks'])
        for name, outcomes in graded:
            counts = tally(outcomes)
            writer.writerow([name] + [outcome[1] for outcome in outcomes]
                            + [counts['pass'], len(outcomes)])
    os.replace(temporary, path)


# ---------------------------------------------------------------- main

def grade(options, say):
    """Grade what options names; return the exit code."""
    students = students_in(options.path)
    class_mode = len(students) > 1 or os.path.abspath(students[0][1]) != os.path.abspath(
        options.path)
    output = options.output if options.output is not None or not class_mode else 'grades'
    if output is not None:
        try:
            os.makedirs(output, exist_ok=True)
        except OSError as error:
            raise UsageError('cannot make %s: %s' % (shown(output), error.strerror))
    runner = Runner(options)
    graded, gradings = [], []
    pool = concurrent.futures.ThreadPoolExecutor(max_workers=options.jobs)
    try:
        # The pool's threads start with the ending signals held, and keep
        # them held, so that Ctrl-C and the rest reach this thread, which
        # waits for the outcomes, and never a thread waiting for a check.
        with processes.signals_held():
            for name, directory in students:
                gradings.append(Grading(name, directory, runner, pool))
        for grading in gradings:
            outcomes = grading.outcomes()
            graded.append((grading.name, outcomes))
            if class_mode:
                pictures = os.path.join(output, grading.name)
                lines = report_lines(grading.name, grading.directory, outcomes, pictures)
                with open(os.path.join(output, grading.name + '.txt'), 'w') as stream:
                    stream.write('\n'.join(lines) + '\n')
                say('%s: %s' % (shown(grading.name), summary(tally(outcomes))))
            else:
                say('\n'.join(report_lines(grading.name, grading.directory, outcomes,
                                           output)))
    except BaseException:
        runner.stop()
        raise
    finally:
        pool.shutdown(wait=True)
        for grading in gradings:
            grading.remove()
    passing = sum(1 for _, outcomes in graded if tally(outcomes)['pass'] == len(outcomes))
    if class_mode:
        book = os.path.join(output, 'gradebook.csv')
        write_gradebook(book, graded)
        say('%d students, %d passing every check; gradebook: %s, reports beside it'
            % (len(graded), passing, shown(book)))
    return EXIT_OK if passing == len(graded) else EXIT_FAILED


class Stopped(BaseException):
    """A signal that ends the grading (SIGTERM, SIGHUP)."""


def main(argv=None):
    """Run the grader on argv (sys.argv[1:] by default); return the exit
    code. Ctrl-C, SIGTERM and SIGHUP end every check's process and remove
    the temporary copies first."""
    argv = sys.argv[1:] if argv is None else argv

    def stop(signum, frame):
        raise Stopped(signum)
    saved = {}
    for name in ('SIGTERM', 'SIGHUP'):
        number = getattr(signal, name, None)
        if number is not None and threading.current_thread() is threading.main_thread():
            saved[number] = signal.signal(number, stop)
    try:
        options = parse_arguments(argv)
        return grade(options, say)
    except HelpAsked:
        try:
            print(__doc__.strip() + '\n\n' + USAGE, flush=True)
        except OSError:  # a reader that stopped (| head), or a full disk
            return EXIT_FAILED
        return EXIT_OK
    except UsageError as error:
        text = str(error)
        print(text if text.startswith('usage') else 'grade: %s' % text, file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print('grade: interrupted', file=sys.stderr)
        return EXIT_INTERRUPTED
    except Stopped as stopped:
        hung_up = stopped.args[0] == getattr(signal, 'SIGHUP', None)
        print('grade: %s' % ('hung up' if hung_up else 'terminated'), file=sys.stderr)
        return 128 + stopped.args[0]
    except OSError as error:
        print('grade: %s' % error, file=sys.stderr)
        return EXIT_USAGE
    finally:
        for number, handler in saved.items():
            signal.signal(number, handler)


def say(text):
    """Print text, flushed (a class's lines appear as students finish)."""
    print(text, flush=True)


if __name__ == '__main__':
    sys.exit(main())
