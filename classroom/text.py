"""Text from a student (what their code raised, printed or returned, their
files' and folders' names) made safe to show: one printable line, cut
short, that cannot garble a terminal, forge a line of a report, or fail
to be written.

    one_line(text)       -> newlines, control characters, surrogates escaped
    name_shown(name)     -> a file name, bytes that are not UTF-8 as \\xff
    file_name(name)      -> a name for a file of the grader's output
"""

import os

# A student's text in a report line is cut to this many characters.
LINE_MOST = 300


def one_line(text, most=LINE_MOST):
    """Return text as one printable line: each character that does not
    print as itself (a newline, an escape, a lone surrogate, a right-to-
    left mark) as its Python escape, and cut to most characters."""
    text = str(text)
    if len(text) > most:
        text = text[:most] + '...'
    if text.isprintable():
        return text
    return ''.join(c if c.isprintable() else ascii(c)[1:-1] for c in text)


def name_shown(name):
    """Return a file or folder name as a message shows it: bytes of the
    name that are not UTF-8 as \\xff, then as one_line."""
    try:
        name = os.fsencode(name).decode('utf-8', 'backslashreplace')
    except (UnicodeError, TypeError):
        pass
    return one_line(name)


def file_name(name):
    """Return a file name for the grader's output made from name, a
    student's folder's name: its letters (any language's), digits, '-',
    '_' and '.' as they are, and each byte of anything else (a space, a
    control character, a byte that is not UTF-8, '%' itself, a first '.')
    as % and two hex digits, so that no two names meet and none is hidden
    or a path."""
    try:
        data = os.fsencode(name)
    except (UnicodeError, TypeError):
        data = str(name).encode('utf-8', 'backslashreplace')
    text = data.decode('utf-8', 'surrogateescape')
    kept = []
    for index, c in enumerate(text):
        if (c.isalnum() or c in '-_.') and c.isprintable() and not (index == 0 and c == '.') \
                and not 0xdc80 <= ord(c) <= 0xdcff:
            kept.append(c)
        else:
            kept.append(''.join('%%%02x' % byte for byte in
                                c.encode('utf-8', 'surrogateescape')))
    return ''.join(kept) or '%'
