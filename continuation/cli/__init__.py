"""The ``motility`` command (the command-line contract: README, "Command line").

Exit status: 0 success; 1 a derivation check failed; 2 bad input (one line on stderr naming
the parameter and its valid range), including a model without what the command needs; 3
numerical failure (a diagnostic on stderr), an arithmetic error deep in a computation, or a
disk that refuses the output (full, read-only), one line.
"""
from __future__ import annotations

import argparse
import errno
import sys
from importlib.metadata import entry_points

from continuation.errors import NumericalFailure


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors: one line, exit 2
        sys.stderr.write(f"motility: {message}\n")
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    from continuation.cli import analysis, atlas, info, orbits, simulate
    parser = _Parser(prog="motility", description="Bifurcation and continuation analysis of delay models.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    info.register(sub)
    analysis.register(sub)
    simulate.register(sub)
    atlas.register(sub)
    orbits.register(sub)
    for ep in entry_points(group="motility.commands"):
        ep.load()(sub)
    return parser


#: options whose values may start with a minus sign (``--box -6,1,0,60``)
_SIGNED = ("--box", "--range", "--at", "--x-range", "--y-range", "--grid", "--set", "--t-end")


def _join_signed_values(argv: list[str]) -> list[str]:
    out, i = [], 0
    while i < len(argv):
        if argv[i] in _SIGNED and i + 1 < len(argv) and argv[i + 1][:1] == "-" and argv[i + 1][1:2].isdigit():
            out.append(f"{argv[i]}={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(_join_signed_values(list(sys.argv[1:] if argv is None else argv)))
    try:
        return int(args.handler(args) or 0)
    except BrokenPipeError:  # output piped into head & co.
        sys.stderr.close()
        return 0
    except NumericalFailure as exc:
        sys.stderr.write(f"motility: numerical failure: {str(exc).strip() or type(exc).__name__}\n")
        return 3
    except (ValueError, NotImplementedError) as exc:  # bad input; a model without the feature
        sys.stderr.write(f"motility: {_first_line(exc)}\n")
        return 2
    except ArithmeticError as exc:  # overflow, division by zero deep in a computation
        sys.stderr.write(f"motility: numerical failure: {type(exc).__name__}: {_first_line(exc)} "
                         f"(the parameter values are beyond what double precision resolves)\n")
        return 3
    except OSError as exc:  # a full or read-only disk, a vanished folder: not the input's fault
        what = "cannot write" if exc.errno in _DISK_FULL_OR_READ_ONLY else "file system error"
        sys.stderr.write(f"motility: {what}: {_first_line(exc)}\n")
        return 3


_DISK_FULL_OR_READ_ONLY = {errno.ENOSPC, errno.EROFS, errno.EDQUOT, errno.EFBIG}


def _first_line(exc: BaseException) -> str:
    """The first non-empty line of the exception's message, or its type's name (some
    libraries' messages open with a blank line, which alone would read as no message)."""
    return next((line.strip() for line in str(exc).splitlines() if line.strip()), type(exc).__name__)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
