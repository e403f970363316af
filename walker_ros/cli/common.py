"""What the command-line tools share: the exit statuses, checking an output directory before any
work is done, one clear line for an error instead of a traceback, and the argparse parser and
types every numeric option is read with (``int_in``, ``float_in``, ``grid_in``: bounded, finite,
never wrapped)."""

from __future__ import annotations

import argparse
import errno
import math
import os
import re
import sys
import traceback
from collections.abc import Callable
from pathlib import Path
from typing import NoReturn

from walker_ros import exit_codes

#: errno values that mean "no room to write": the disk (or quota) is full, or the file may not grow
NO_SPACE = {errno.ENOSPC, errno.EFBIG, errno.EDQUOT}


def out_dir_problem(out: Path, flag: str = "--out") -> str | None:
    """Why ``out`` cannot be an output directory (it is a file, or under one), or None."""
    for p in (out, *out.parents):
        if p.exists():
            if not p.is_dir():
                what = "is a file" if p == out else f"is under {p}, which is a file"
                return f"{flag} {out} {what}; give a directory"
            if p == out and not os.access(p, os.W_OK | os.X_OK):
                return f"{flag} {out}: the directory is not writable"
            return None
    return None


def write_error(prog: str, what: str, exc: OSError) -> int:
    """One line for a failed write; DISK_FULL when there is no room, BAD_INPUT otherwise."""
    print(f"{prog}: cannot write {what}: {exc.strerror or exc}", file=sys.stderr)
    return exit_codes.DISK_FULL if exc.errno in NO_SPACE else exit_codes.BAD_INPUT


def crash(prog: str, exc: BaseException) -> int:
    """One line for an unexpected exception (a bug); the traceback with WALKER_TRACEBACK=1."""
    print(
        f"{prog}: internal error (a bug, please report it): {type(exc).__name__}: {exc}"
        + ("" if os.environ.get("WALKER_TRACEBACK") else " [WALKER_TRACEBACK=1 shows where]"),
        file=sys.stderr,
    )
    if os.environ.get("WALKER_TRACEBACK"):
        traceback.print_exception(exc, file=sys.stderr)
    return exit_codes.CRASH


# -- bad usage and numeric options ------------------------------------------------------------

#: the largest step number a message carries and a tool accepts (int32: it fits every field)
INT32_MAX = 2**31 - 1
#: the longest span of time, in seconds, a tool accepts (its nanoseconds stay well inside int64)
MAX_SECONDS = 1e9
#: digits an integer option may have (Python refuses to convert more than 4,300; no bound needs 20)
_MAX_INT_DIGITS = 20
_INT = re.compile(r"[+-]?[0-9]+")


class ArgumentParser(argparse.ArgumentParser):
    """argparse with bad usage told in one line, ``PROG: error: WHAT (PROG --help)``, and the
    BAD_INPUT status (argparse's own prints the usage block first)."""

    def error(self, message: str) -> NoReturn:
        self.exit(exit_codes.BAD_INPUT, f"{self.prog}: error: {message} ({self.prog} --help)\n")


def _shown(text: str) -> str:
    return repr(text) if len(text) <= 40 else repr(text[:37]) + "..."


def int_in(lo: int, hi: int) -> Callable[[str], int]:
    """An argparse ``type``: a decimal integer in [lo, hi], refused with one line otherwise
    (never wrapped to fit a message field, never a traceback for 5,000 digits or ``1e23``)."""

    def parse(text: str) -> int:
        t = text.strip()
        if not _INT.fullmatch(t) or len(t.lstrip("+-")) > _MAX_INT_DIGITS:
            raise argparse.ArgumentTypeError(
                f"expected an integer in [{lo}, {hi}], got {_shown(text)}"
            )
        value = int(t)
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"expected an integer in [{lo}, {hi}], got {value}")
        return value

    parse.__name__ = "integer"
    parse.bounds = (lo, hi)  # type: ignore[attr-defined]
    parse.sample = str(lo)  # type: ignore[attr-defined]
    return parse


def float_in(
    lo: float, hi: float, *, lo_open: bool = False, hi_open: bool = False
) -> Callable[[str], float]:
    """An argparse ``type``: a finite number in [lo, hi] (``lo_open``/``hi_open``: the bound
    itself excluded), refused with one line otherwise (nan, inf, 1e308 where it does not fit)."""
    left, right = "(" if lo_open else "[", ")" if hi_open else "]"
    span = f"{left}{lo:g}, {hi:g}{right}"

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(
                f"expected a number in {span}, got {_shown(text)}"
            ) from None
        if not math.isfinite(value):
            raise argparse.ArgumentTypeError(
                f"expected a finite number in {span}, got {_shown(text)}"
            )
        if value < lo or value > hi or (lo_open and value == lo) or (hi_open and value == hi):
            raise argparse.ArgumentTypeError(f"expected a number in {span}, got {value:g}")
        return value

    parse.__name__ = "number"
    parse.bounds = (lo, hi)  # type: ignore[attr-defined]
    inside = lo if not lo_open else (hi if not hi_open else (lo + hi) / 2)
    parse.sample = repr(float(inside))  # type: ignore[attr-defined]
    return parse


def lambda_in_range() -> Callable[[str], float]:
    """An argparse ``type`` for the DCLF rate: the range of its one declaration
    (``DclfParams.lambda_``)."""
    from walker_ros.core.control.dclf import LAMBDA

    lo, hi = LAMBDA.range or (0.0, 1.0)
    return float_in(lo, hi)


def lambda_grid() -> Callable[[str], str]:
    """An argparse ``type`` for a grid of DCLF rates (``grid_in``), each in the declared range."""
    from walker_ros.core.control.dclf import LAMBDA

    lo, hi = LAMBDA.range or (0.0, 1.0)
    return grid_in(lo, hi)


def grid_in(
    lo: float,
    hi: float,
    *,
    integer: bool = False,
    lo_open: bool = False,
    hi_open: bool = False,
    max_values: int = 100_000,
) -> Callable[[str], str]:
    """An argparse ``type`` for a grid of values, ``a:b:n`` (n values from a to b) or ``x,y,z``:
    every value a finite number in [lo, hi] (an integer with ``integer``), n in [1, max_values].
    Returns the text (checked), which the tool expands with ``walker_ros.analysis.sweep.grid``."""
    one = (
        int_in(int(lo), int(hi)) if integer else float_in(lo, hi, lo_open=lo_open, hi_open=hi_open)
    )
    left, right = "(" if lo_open else "[", ")" if hi_open else "]"
    count = int_in(1, max_values)

    def parse(text: str) -> str:
        parts = text.split(":")
        try:
            if len(parts) == 3:
                one(parts[0])
                one(parts[1])
                count(parts[2])
            elif len(parts) == 1 and 1 <= len(text.split(",")) <= max_values:
                for x in text.split(","):
                    one(x)
            else:
                raise argparse.ArgumentTypeError(f"got {_shown(text)}")
        except argparse.ArgumentTypeError as exc:
            raise argparse.ArgumentTypeError(
                f"expected a:b:n or x,y,z with values in {left}{lo:g}, {hi:g}{right}"
                f"{' (integers)' if integer else ''} and n in [1, {max_values}]: {exc}"
            ) from None
        return text

    parse.__name__ = "grid"
    parse.bounds = (lo, hi)  # type: ignore[attr-defined]
    parse.sample = one.sample  # type: ignore[attr-defined]
    return parse
