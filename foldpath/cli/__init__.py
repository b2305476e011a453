"""Command line: parse arguments → call the library → write files. Thin on purpose.

One module per command group registers its own subparser (``register(sub)``); the options they
share live in ``options``. Bad input never shows a traceback: one line on stderr naming the file
and the problem, exit 2 (``FOLDPATH_TRACEBACK=1`` raises instead, for a bug report).
"""

from __future__ import annotations

import argparse
import re
import sys

from .. import __version__
from ..errors import FoldpathError, RunError
from . import batch, compare, figures, fold, robots
from .fold import EXAMPLES

__all__ = ["main", "build_parser"]


class _Parser(argparse.ArgumentParser):
    """argparse's parser with its errors in one line (the problem and where the help is) instead
    of the whole usage before them; exit 2, as argparse's."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {' '.join(message.split())} "
                     f"(see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="foldpath",
        description="Protein folding pathways on artificial potential functions (Ulutaş 2008): "
                    "fold a native structure's C-alpha chain from an extended or perturbed start "
                    "and report the order in which its secondary and tertiary structure forms.",
        epilog=EXAMPLES, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"foldpath {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for command in (fold, batch, figures, robots, compare):
        command.register(sub)
    return parser


def _joined(argv: list[str]) -> list[str]:
    """``--residues -5-20`` as ``--residues=-5-20``: argparse takes a value that starts with "-"
    and is not a plain number for an option, and residue numbers can be negative (1YCC's start
    at -5), which left "argument --residues: expected one argument"."""
    out: list[str] = []
    for a in argv:
        if out and out[-1] == "--residues" and re.match(r"-\d", a):
            out[-1] = f"--residues={a}"
        else:
            out.append(a)
    return out


TRACEBACK_ENV = "FOLDPATH_TRACEBACK"  # "1": an error raises with its traceback (for bug reports)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(_joined(sys.argv[1:] if argv is None else list(argv)))
    if not getattr(args, "func", None):  # no command: what there is, and a usage error
        parser.print_help(sys.stderr)
        return 2
    if getattr(args, "out", None) is not None and not str(args.out).strip():
        # `--out "$DIR"` with DIR unset: not the default folder, silently
        print("foldpath: error: --out is empty (give a folder, or leave --out out for the "
              "default)", file=sys.stderr)
        return 2
    try:
        return int(args.func(args) or 0)
    except BrokenPipeError:  # the reader of our output went away: not an error
        return 0
    except (FoldpathError, OSError, UnicodeDecodeError):
        if _traceback_wanted():  # a bug report: the whole chain of causes
            raise
        return _one_line_error(sys.exc_info()[1])
    except KeyboardInterrupt:
        print("foldpath: interrupted", file=sys.stderr)
        return 130
    except MemoryError:
        if _traceback_wanted():
            raise
        print(f"foldpath: error: not enough memory for this {args.command} (is a size such as "
              "--max-steps, --starts or --runs far larger than needed?)", file=sys.stderr)
        return 1


def _traceback_wanted() -> bool:
    from ..meta import env_flag

    return env_flag(TRACEBACK_ENV)


def _one_line_error(e: BaseException) -> int:
    """Print ``e`` as one line on stderr; the exit code (2: the input or an option is wrong)."""
    if isinstance(e, FoldpathError):
        print(f"foldpath: error: {' '.join(str(e).split())}", file=sys.stderr)  # one line
        return 1 if isinstance(e, RunError) else 2
    if isinstance(e, OSError):  # a file or folder that cannot be read or written: its name, why
        where = e.filename if e.filename is not None else "(file)"
        print(f"foldpath: error: {where}: {e.strerror or e}", file=sys.stderr)
        return 2
    print(f"foldpath: error: an input is not a text file ({e.reason} at byte {e.start})",
          file=sys.stderr)
    return 2
