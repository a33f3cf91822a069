"""What the tests of every package share: the project's folders and
samples, assertions for the data classes, scene helpers, the processes
the tests start, and the signals the suite takes while it runs.

Nothing here is a test. tests.py and the packages' test modules import
what they need from here, so that no test module imports another.
"""

import contextlib
import io
import os
import signal
import struct
import sys
import tempfile
import time
import zlib

import ray_caster
from data import Color, Finish, Light, Point, Sphere, Vector
from engine import processes, render
from engine.scene import from_objects
from vector_math import normalize_vector


# The project's folder (engine/tests/ is two below it) and its samples.
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SAMPLES = os.path.join(ROOT, 'samples')
# The samples' scripts (the exact reference, the stiff families, the
# textbook ray caster) are imported by the tests under their own names.
sys.path.insert(0, SAMPLES)


SMALL_VIEW = ['-view', '0.05859357', '0.44921857', '2.03125', '2.421875',
              '20', '20']


def sample(*parts):
    """Return the path of a file in samples/."""
    return os.path.join(SAMPLES, *parts)


def read_bytes(path):
    """Return the contents of a file as bytes."""
    with open(path, 'rb') as stream:
        return stream.read()


class VectorAssertions:
    """assertVectorAlmostEqual and friends for the data classes."""

    def assertVectorAlmostEqual(self, actual, x, y, z, places=7):
        self.assertAlmostEqual(actual.x, x, places=places)
        self.assertAlmostEqual(actual.y, y, places=places)
        self.assertAlmostEqual(actual.z, z, places=places)

    def assertColorAlmostEqual(self, actual, r, g, b, places=7):
        self.assertIsInstance(actual, Color)
        self.assertAlmostEqual(actual.r, r, places=places)
        self.assertAlmostEqual(actual.g, g, places=places)
        self.assertAlmostEqual(actual.b, b, places=places)


def plain_sphere(x, y, z, radius, color=(1.0, 1.0, 1.0),
                 finish=(0.2, 0.4, 0.5, 0.05)):
    """Return a Sphere from plain numbers."""
    return Sphere(Point(x, y, z), radius, Color(*color), Finish(*finish))


def random_scene(rng, count):
    """Return count random spheres of plain numbers in front of the default
    eye, of random colours and finishes (some with no highlight), from the
    random.Random rng."""
    return [plain_sphere(rng.uniform(-8, 8), rng.uniform(-6, 6),
                         rng.uniform(-6, 20), rng.uniform(0.2, 3),
                         color=(rng.random(), rng.random(), rng.random()),
                         finish=(rng.random() * 0.5, rng.random(),
                                 rng.choice([0.0, rng.random()]),
                                 rng.choice([0.05, 0.5, rng.random()])))
            for _ in range(count)]


def decode_png(data):
    """Return (width, height, pixels) of an 8-bit RGB PNG, checking the
    signature, every chunk's CRC and every row's filter byte (0): a small
    reader written from the PNG specification for these tests."""
    assert data[:8] == b'\x89PNG\r\n\x1a\n', 'signature'
    position, chunks = 8, []
    while position < len(data):
        length, = struct.unpack('>I', data[position:position + 4])
        kind = data[position + 4:position + 8]
        body = data[position + 8:position + 8 + length]
        crc, = struct.unpack('>I', data[position + 8 + length:position + 12 + length])
        assert zlib.crc32(kind + body) & 0xffffffff == crc, 'CRC of %r' % kind
        chunks.append((kind, body))
        position += 12 + length
    assert chunks[0][0] == b'IHDR' and chunks[-1] == (b'IEND', b'')
    width, height, depth, colour, _, _, interlace = struct.unpack('>IIBBBBB',
                                                                  chunks[0][1])
    assert (depth, colour, interlace) == (8, 2, 0)
    raw = zlib.decompress(b''.join(body for kind, body in chunks if kind == b'IDAT'))
    stride = 1 + 3 * width
    assert len(raw) == stride * height
    assert all(raw[y * stride] == 0 for y in range(height)), 'filter bytes'
    pixels = b''.join(raw[y * stride + 1:(y + 1) * stride] for y in range(height))
    return width, height, pixels


def ppm_values(path):
    """Return (width, height, values) of a P3 file in the course layout."""
    words = read_bytes(path).split()
    return int(words[1]), int(words[2]), bytes(int(w) for w in words[4:])


# What --compare says after the summary when the images differ.
EXPLAIN_HINT = ('how the renderer makes a pixel, step by step: python ray_caster.py '
                '<scene> [flags that made the image] --explain COLUMN ROW\n')


# The signal tests signal the programs they start, which keep a signal
# their caller ignores (as under nohup): the suite, started with one
# ignored (a background job of a script), passes the ignoring on. For the
# suite's length it takes those signals itself, doing nothing, and its
# programs start with the default (an exec keeps an ignored signal, not a
# handler).
_INHERITED = {}


def _passed_over(signum, frame):
    """A signal the suite's caller ignores: still ignored."""


def setUpModule():
    """Take the signals the suite's caller ignores (see _INHERITED); a test
    module that signals its programs uses this as its own setUpModule."""
    for signum in processes.ending_signals():
        if signal.getsignal(signum) == signal.SIG_IGN:
            _INHERITED[signum] = signal.signal(signum, _passed_over)


def tearDownModule():
    """Give the signals back as the caller left them."""
    for signum, handler in _INHERITED.items():
        signal.signal(signum, handler)
    _INHERITED.clear()


@contextlib.contextmanager
def hidden(module, *names):
    """Run the block with the attributes names of module gone, as on a
    platform that lacks them (os.fork on Windows), and put them back."""
    saved = {name: getattr(module, name) for name in names if hasattr(module, name)}
    for name in saved:
        delattr(module, name)
    try:
        yield
    finally:
        for name, value in saved.items():
            setattr(module, name, value)


def case_count(count):
    """Return how many cases a random test runs: count, times the whole
    number in RAY_CASTER_TEST_CASES when it is set (for a longer run)."""
    factor = os.environ.get('RAY_CASTER_TEST_CASES', '1')
    return count * (int(factor) if factor.isdigit() and int(factor) > 0 else 1)


def fast_image(*scene, jobs=None, cull=True):
    """Return the P3 text the fast renderer gives for the same scene."""
    return render.image_text(render.ScenePlan(from_objects(*scene), cull=cull), jobs)


DEFAULT_LIGHT_AT = Light(Point(-100.0, 100.0, -100.0), Color(1.5, 1.5, 1.5))


@contextlib.contextmanager
def in_temporary_directory():
    """Run the body in a new empty directory, then go back and remove it."""
    previous = os.getcwd()
    with tempfile.TemporaryDirectory() as directory:
        os.chdir(directory)
        try:
            yield directory
        finally:
            os.chdir(previous)


def run_main(argv):
    """Return (exit code, standard error) of ray_caster.main(argv)."""
    errors = io.StringIO()
    with contextlib.redirect_stderr(errors):
        code = ray_caster.main(argv)
    return code, errors.getvalue()


# The signals that end a run: each with whether it goes to the whole
# process group (as a terminal sends Ctrl-C and the hang-up), and the exit
# code and the line the program ends with.
ENDINGS = [(signal.SIGINT, True, 130, b'interrupted\n'),
           (signal.SIGTERM, False, 143, b'terminated\n'),
           (signal.SIGHUP, True, 129, b'hung up\n')]


def children(pid):
    """Return the process ids whose parent is pid (from /proc)."""
    found = []
    for name in os.listdir('/proc'):
        if name.isdigit():
            try:
                with open('/proc/%s/stat' % name, 'rb') as stat:
                    fields = stat.read().rsplit(b')', 1)[1].split()
            except OSError:  # gone meanwhile
                continue
            if int(fields[1]) == pid:
                found.append(int(name))
    return found


def wait_for_child(process, timeout=60.0):
    """Wait until process has a child process; return True, or False when
    it ends first or none appears within timeout seconds."""
    deadline = time.monotonic() + timeout
    while process.poll() is None and time.monotonic() < deadline:
        if children(process.pid):
            return True
        time.sleep(0.002)
    return False


def _command_line(pid):
    """Return the command line of process pid, or b'' when it is gone."""
    try:
        with open('/proc/%s/cmdline' % pid, 'rb') as stream:
            return stream.read()
    except OSError:
        return b''


def processes_naming(text):
    """Return the ids of the processes whose command line holds text."""
    return [pid for pid in os.listdir('/proc') if pid.isdigit()
            and text.encode() in _command_line(pid)]
