"""The ``demisurv`` command line.

JSON commands read one object (stdin, or a file argument) and print one object. Bad input
prints ``<field path>: <rule>`` lines on stderr and exits with status 2, the same text the
gateway puts in its 422 problem document.
"""

from __future__ import annotations

import sys

from cli.io import EXIT_BAD_INPUT, BadInput
from cli.parser import build_parser
from services.platform.errors import InputError, format_error


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except BadInput as exc:
        for line in exc.lines:
            print(line, file=sys.stderr)
        return EXIT_BAD_INPUT
    except InputError as exc:
        for loc, msg in exc.errors:
            print(format_error(loc, msg), file=sys.stderr)
        return EXIT_BAD_INPUT
