"""The class page: one index.html beside the reports, the gradebook and
the pictures, to look at a whole class at once.

    page(graded, points, pictures) -> the HTML text

One table, a row a student: the score by part and overall (the
gradebook's numbers), the percent, what to fix first, and a link to the
student's report and to their pictures: each failing image small, beside
the course's and the picture of where they differ, each a link to itself
at full size. The page loads nothing from anywhere and runs no script but
its own few lines, which sort the table by a column when its heading is
clicked; with scripts off it reads the same, in the order of the names.
Every piece of a student's text is escaped.
"""

import html
import os
import urllib.parse

from . import contract
from .gradebook import number, percent
from .text import file_name, name_shown, one_line

# How wide a picture is shown on the page, in CSS pixels (its pixels drawn
# as squares: a 20 x 20 image is shown eight times its size).
SHOWN_WIDTH = 160
# A cause is shown whole on the page, up to this many characters.
CAUSE_MOST = 1000
# How the page starts (and how the grader tells a page of its own from
# someone else's, which it does not write over).
START = b'<!DOCTYPE html>\n<!-- the class page of python -m classroom.grade -->'


STYLE = '''
body { font-family: sans-serif; margin: 1.5em; color: #222; }
table { border-collapse: collapse; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: right; }
th, td { white-space: nowrap; }
td.short { background: #fbe9e7; }
td.name, td.fix { text-align: left; }
th a { color: inherit; }
tr.all td { background: #eef7ee; }
img { image-rendering: pixelated; border: 1px solid #999; }
figure { display: inline-block; margin: 0.3em 0.8em 0.3em 0; vertical-align: top; }
figcaption { font-size: 80%; max-width: 40em; }
section { border-top: 1px solid #ccc; margin-top: 1em; }
'''

# Sorts the table by the column whose heading is clicked: numbers as
# numbers, names as text; again, the other way.
SCRIPT = '''
document.querySelectorAll('th a').forEach(function (link, column) {
  link.addEventListener('click', function (event) {
    event.preventDefault();
    var body = document.querySelector('tbody'), rows = Array.from(body.rows);
    var key = function (row) { var t = row.cells[column].dataset.key; return isNaN(t) ? t : +t; };
    var up = link.dataset.up !== 'yes'; link.dataset.up = up ? 'yes' : 'no';
    rows.sort(function (a, b) { var x = key(a), y = key(b);
      return (x < y ? -1 : x > y ? 1 : 0) * (up ? 1 : -1); });
    rows.forEach(function (row) { body.appendChild(row); });
  });
});
'''


def page(graded, points, pictures):
    """Return the class page of graded, [(name, outcomes, causes)] in the
    order of the names; points, gradebook.Points; pictures, {(name, check
    name): {'made', 'difference', 'reference': path relative to the page}}."""
    parts = [START.decode('ascii'), '<html lang="en"><head><meta charset="utf-8">',
             '<title>Class report</title>', '<style>%s</style></head><body>' % STYLE,
             '<h1>Class report: %d students</h1>' % len(graded),
             '<p>The gradebook: <a href="gradebook.csv">gradebook.csv</a>. Click a heading '
             'to sort by it.</p>', _table(graded, points)]
    for number, (name, outcomes, causes) in enumerate(graded):
        parts.append(_section(number, name, outcomes, causes, pictures))
    parts += ['<script>%s</script>' % SCRIPT, '</body></html>']
    return '\n'.join(parts) + '\n'


def anchor(number):
    """Return the id of the section of the student number (from 0, in the
    order of the names)."""
    return 'student-%d' % number


def report_link(name):
    """Return the link to a student's report, relative to the page."""
    return link('students/%s.txt' % file_name(name))


def link(path):
    """Return a path relative to the page (its parts joined by /) as a
    link: each byte that is not plain in a URL as % and two hex digits."""
    return urllib.parse.quote(path)


# ---------------------------------------------------------------- the table

def _table(graded, points):
    """Return the table of the class: a row a student."""
    part_most = {part: sum(points.points[c.name] for c in contract.all_checks()
                           if c.part == part) for part in contract.PARTS}
    headings = [('student', '')] + [('part %s' % part, 'of %s' % number(part_most[part]))
                                    for part in contract.PARTS] + [
        ('score', ''), ('percent', ''), ('to fix', 'first')]
    rows = ['<table><thead><tr>%s</tr></thead><tbody>' % ''.join(
        '<th><a href="#">%s%s</a></th>' % (html.escape(heading), '<br>' + html.escape(below)
                                           if below else '') for heading, below in headings)]
    for number_, (name, outcomes, causes) in enumerate(graded):
        by_part, score, most = points.score(outcomes)
        passing = all(outcome.verdict == 'pass' for _, outcome in outcomes)
        cells = ['<td class="name" data-key="%s"><a href="#%s">%s</a></td>'
                 % (_attribute(name_shown(name)), anchor(number_),
                    html.escape(name_shown(name)))]
        cells += [_number_cell(by_part[part], short=by_part[part] < part_most[part])
                  for part in contract.PARTS]
        cells += [_number_cell(score, '%s of %s' % (number(score), number(most))),
                  _number_cell(float(percent(score, most)), percent(score, most)),
                  '<td class="fix" data-key="%d">%s</td>' % (len(causes), len(causes))]
        rows.append('<tr%s>%s</tr>' % (' class="all"' if passing else '', ''.join(cells)))
    rows.append('</tbody></table>')
    return '\n'.join(rows)


def _number_cell(value, text=None, short=False):
    """Return a cell of a number (short: fewer points than the part's)."""
    return '<td%s data-key="%s">%s</td>' % (' class="short"' if short else '', number(value),
                                            html.escape(text or number(value)))


def _attribute(text):
    """Return text escaped for an attribute's value."""
    return html.escape(text, quote=True)


# ---------------------------------------------------------------- a student

def _section(number_, name, outcomes, causes, pictures):
    """Return the section of the student number_: the report's link, what
    to fix first, and the pictures of each failing image."""
    shown = html.escape(name_shown(name))
    parts = ['<section id="%s"><h2>%s</h2>' % (anchor(number_), shown),
             '<p><a href="%s">the report</a></p>' % _attribute(report_link(name))]
    if causes:
        parts.append('<p>To fix first:</p><ul>%s</ul>' % ''.join(
            '<li>%s</li>' % html.escape(one_line(cause.text, CAUSE_MOST)) for cause in causes))
    for check, outcome in outcomes:
        found = pictures.get((name, check.name))
        if found:
            parts.append(_figures(check, outcome, found))
    parts.append('</section>')
    return '\n'.join(parts)


def _figures(check, outcome, found):
    """Return the three pictures of a failing image, under its check's name
    (what differs is said in what to fix first)."""
    width = outcome.differs.width
    scale = max(1, SHOWN_WIDTH // width)
    shown = min(width * scale, SHOWN_WIDTH * 2)
    figures = ['<p>%s %s</p>' % (html.escape(check.part), html.escape(check.name))]
    for kind, caption in (('made', 'made'), ('reference', "the course's"),
                          ('difference', 'where they differ')):
        path = _attribute(link(found[kind]))
        figures.append('<figure><a href="%s"><img src="%s" width="%d" alt="%s"></a>'
                       '<figcaption>%s</figcaption></figure>'
                       % (path, path, shown, html.escape(caption), html.escape(caption)))
    return '\n'.join(figures)


def relative(path, folder):
    """Return path relative to folder, with / between its parts (a URL)."""
    return '/'.join(os.path.relpath(path, folder).split(os.sep))
