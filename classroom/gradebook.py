"""Points and the gradebook: what each check is worth (one point by
default, or as a small file the instructor edits says), a student's score
by part, and the class's CSV, which a spreadsheet imports as it is.

A points file holds lines 'PART [CHECK] = POINTS [hidden]', # comments and
blank lines:

    D4 = 2                                   # every check of Part D4
    E ray_caster.py: the default view = 3 hidden

A later line overrides an earlier one; 'hidden' marks a check whose result
Gradescope shows a student only as --hidden-visibility says.

The CSV: a row a student; a column a check (its verdict); then each
part's points, the checks passed, the checks, the score, the most it can
be, the percent and a note (why a folder could not be graded). It is
UTF-8 with a byte order mark, so that a spreadsheet reads names as they
are, and a cell that would start a formula (=, +, -, @) starts with ' .
"""

import csv
import os

from . import contract
from .text import name_shown, one_line

POINTS_DEFAULT = 1


class PointsError(ValueError):
    """A points file that cannot be used: 'FILE line N: why'."""


class Points:
    """Points and visibility a check: {name: points}, {name: hidden}."""

    def __init__(self):
        self.points = {c.name: POINTS_DEFAULT for c in contract.all_checks()}
        self.hidden = dict.fromkeys(self.points, False)

    @classmethod
    def read(cls, path):
        """Return the Points of a points file, UTF-8 text; raise
        PointsError (OSError when it cannot be read, UnicodeDecodeError
        when it is not UTF-8)."""
        found = cls()
        with open(path, encoding='utf-8-sig') as stream:  # Notepad's byte order mark too
            for number, line in enumerate(stream, 1):
                found._take(line.split('#', 1)[0].strip(), '%s line %d' % (
                    name_shown(path), number))
        return found

    def _take(self, line, where):
        """Apply one line of a points file (where: its name and number)."""
        if not line:
            return
        names, equals, value = line.rpartition('=')
        words = value.split()
        if not equals or not words or words[1:] not in ([], ['hidden']):
            raise PointsError("%s: expected 'PART [CHECK] = POINTS [hidden]', got %s"
                              % (where, one_line(line, 80)))
        try:
            points = float(words[0])
        except ValueError:
            points = -1.0
        if not 0 <= points < 1e6:
            raise PointsError('%s: %s is not a number of points' % (where, one_line(words[0])))
        checks = self._named(names.strip(), where)
        for check in checks:
            self.points[check.name] = points
            self.hidden[check.name] = words[1:] == ['hidden']

    @staticmethod
    def _named(text, where):
        """Return the checks a points line's left side names: a part, or a
        part and a check's name."""
        part, _, name = text.partition(' ')
        checks = [c for c in contract.all_checks() if c.part == part
                  and (not name or c.name == name.strip())]
        if not checks:
            raise PointsError('%s: no check %s' % (where, one_line(text, 80)))
        return checks

    def score(self, outcomes):
        """Return ({part: points earned}, points earned, most points) of
        outcomes, [(check, Outcome)]."""
        by_part = dict.fromkeys(contract.PARTS, 0.0)
        for check, outcome in outcomes:
            if outcome.verdict == 'pass':
                by_part[check.part] += self.points[check.name]
        most = sum(self.points[check.name] for check, _ in outcomes)
        return by_part, sum(by_part.values()), most


def number(value):
    """Return a number of points as a spreadsheet reads it: 2, or 2.5."""
    return ('%.2f' % value).rstrip('0').rstrip('.')


def percent(score, most):
    """Return the percent of most that score is, to one decimal."""
    return '%.1f' % (100.0 * score / most) if most else '0.0'


def _cell(text):
    """Return a cell that a spreadsheet shows as text: one that would start
    a formula gets a ' in front."""
    return "'" + text if text[:1] in ('=', '+', '-', '@', '\t', '\r') else text


def write_gradebook(path, graded, points):
    """Write the CSV gradebook of graded, [(name, outcomes, note)],
    whole to a temporary file first, then renamed over path; raise OSError
    when it cannot be written."""
    checks = contract.all_checks()
    temporary = path + '.tmp'
    with open(temporary, 'w', newline='', encoding='utf-8-sig') as stream:
        writer = csv.writer(stream)
        writer.writerow(['student'] + ['%s %s' % (c.part, c.name) for c in checks]
                        + ['part %s' % part for part in contract.PARTS]
                        + ['passed', 'checks', 'score', 'max score', 'percent', 'note'])
        for name, outcomes, note in graded:
            by_part, score, most = points.score(outcomes)
            passed = sum(1 for _, outcome in outcomes if outcome.verdict == 'pass')
            writer.writerow([_cell(name_shown(name))]
                            + [outcome.verdict for _, outcome in outcomes]
                            + [number(by_part[part]) for part in contract.PARTS]
                            + [passed, len(outcomes), number(score), number(most),
                               percent(score, most), _cell(one_line(note or ''))])
    os.replace(temporary, path)
