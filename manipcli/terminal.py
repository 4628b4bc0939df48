"""What the command line asks of the terminal: the width to draw tables at, the encoding to write in.

The library never looks at the terminal: :func:`manipcli.render.render_tables` and
:func:`manipcli.result.dumps` take the width and the encoding as arguments, and the commands
pass what these functions find, so that a result gives the same text whatever calls it.
``tests/test_structure.py`` holds terminal probing (``$COLUMNS``, ``isatty``,
``sys.stdout.encoding``) to the command-line modules.
"""

from __future__ import annotations

import os
import sys


def output_width(to_file: bool = False) -> int:
    """The width to draw at: 120 in a file; on standard output ``$COLUMNS``, else the
    terminal's width, else 80."""
    if to_file:
        return 120
    columns = os.environ.get("COLUMNS", "")
    if columns.isdigit() and int(columns) > 0:
        return int(columns)
    if sys.stdout.isatty():
        try:
            return os.get_terminal_size(sys.stdout.fileno()).columns
        except OSError:
            pass
    return 80


def output_encoding(to_file: bool = False) -> str:
    """The encoding an output is written in: UTF-8 to a file (``-o``), else that of standard
    output (a console's code page, ``PYTHONIOENCODING``)."""
    if to_file:
        return "utf-8"
    return getattr(sys.stdout, "encoding", None) or "utf-8"
