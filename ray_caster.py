"""The ray caster: reads a file of spheres, casts the scene and writes the
image, image.ppm (P3) in the current directory unless -o names another file.

    python ray_caster.py <filename> [flags]

The flags, the --explain and --compare modes and the exit codes are in
commandline.HELP (python ray_caster.py --help).

Each line of the scene file is one sphere: eleven numbers,
x y z radius r g b ambient diffuse specular roughness. A line that is not
exactly eleven finite numbers is reported and skipped.

This file is the program's edge: the settings come from commandline.py,
and the work is the engine's (engine/): the scene read once
(engine/scene.py), rebuilt from its decimal text where its doubles lose
what matters (engine/exact.py), rendered by the fast renderer and written
safely (engine/output.py): a run that fails or is interrupted leaves the
previous image as it was. Every problem ends in one line on standard
error (engine/messages.py).
"""

import sys

import commandline
from commandline import shown
from engine import exact, messages, output, processes, scene

EXIT_OK, EXIT_ERROR, EXIT_USAGE = 0, 1, 2

VOICE = messages.Voice('ray_caster')


def main(argv=None):
    """Run the ray caster on argv (the arguments after the program name,
    sys.argv[1:] by default) and return the exit code. Ctrl-C, SIGTERM and
    a closed terminal (SIGHUP) end it after the cleanup with one line and
    130, 143 or 129; a signal the caller ignores (nohup) stays ignored."""
    argv = sys.argv[1:] if argv is None else argv

    def stopped(stop):
        VOICE.plain(stop.message)
        return stop.code

    return processes.run_stoppable(lambda: run(argv), stopped)


def run(argv):
    """Do what argv asks; return the exit code."""
    try:
        settings = commandline.parse_arguments(argv)
    except commandline.UsageError as error:
        if str(error).startswith('usage'):
            VOICE.plain(str(error))
        else:
            VOICE.warn(str(error))
        return EXIT_USAGE
    if settings.mode == 'help':
        return EXIT_OK if VOICE.say(commandline.HELP) else EXIT_ERROR
    for warning in settings.warnings:
        VOICE.warn(warning)
    if settings.mode == 'compare':
        from engine import compare  # only this mode needs it
        return compare.compare_images(*settings.compare, settings.output, VOICE)
    try:
        output.refuse_overwriting(settings.output, [settings.filename])
        spheres = read_scene(settings.filename, settings.jobs)
        if spheres is None:
            return EXIT_ERROR
        texts = scene.reachable(settings.texts, VOICE.warn)
        prepared = exact.prepare(settings.view, settings.eye, settings.light,
                                 settings.ambient, spheres, texts)
        if settings.mode == 'explain':
            return explain(settings, prepared, prepared.spheres is not spheres)
        output.render_image(prepared, settings.output, settings.jobs,
                            settings.quiet, VOICE.plain)
    except output.SameFile as error:
        VOICE.warn(str(error))
        return EXIT_ERROR
    except OSError as error:
        VOICE.warn(messages.cannot('write', settings.output, error))
        return EXIT_ERROR
    except MemoryError:
        VOICE.warn('out of memory rendering %s' % shown(settings.filename))
        return EXIT_ERROR
    return EXIT_OK


def read_scene(filename, jobs=1):
    """Return the spheres of the scene file filename (a large one read by
    jobs processes, None: one a core), warning about each malformed line
    and about a scene with none; None, after saying why, when it cannot be
    read or would not fit in memory."""
    try:
        spheres = scene.load_scene(filename, VOICE.plain,
                                   processes.available_cores() if jobs is None else jobs)
    except processes.NoRoom as error:
        VOICE.warn(shown(filename), str(error))
        return None
    except (OSError, ValueError) as error:  # ValueError: "embedded null byte"
        VOICE.warn(messages.cannot('read', filename, error))
        return None
    if not spheres:
        VOICE.warn('%s holds no spheres; the image is all background' % filename)
    return spheres


def explain(settings, prepared, moved):
    """Say how the pixel settings.explain of the prepared scene is made,
    step by step (engine/explain.py); moved: the scene was rebuilt from its
    decimal text. Return the exit code."""
    from engine import explain as steps, render  # only this mode needs it
    column, row = settings.explain
    made = render.pixel_channels(render.ScenePlan(prepared), column, row)
    lines = steps.explain_pixel(prepared, column, row, moved, made)
    return EXIT_OK if VOICE.say('\n'.join(lines)) else EXIT_ERROR


if __name__ == '__main__':
    messages.end(main())
