"""Every numeric option of every walker tool is read with its bounds by one shared argparse type
(``walker_ros.cli.common``): a value that does not fit - nan, inf, 1e308, an integer beyond
int32 (``--at-step 2**32+20`` used to be scheduled at step 20), ``1e23`` for an integer (a
traceback), 5,001 digits, text - is refused in one line with status 2 before anything runs.

The options are found by walking each tool's argparse parser (every ``walker_ros.cli`` console
script of setup.py, and the ``ros2`` verbs), so a new option that reads numbers any other way
fails here."""

from __future__ import annotations

import argparse
import importlib
import math
import re
import subprocess
import sys

import pytest
from conftest import ROOT

from walker_ros import exit_codes
from walker_ros.cli import common


def _cli_modules() -> list[str]:
    text = (ROOT / "setup.py").read_text()
    mods = sorted(set(re.findall(r'"(walker_ros\.cli\.\w+):main"', text)))
    assert len(mods) >= 9, mods  # walker_push, walker_replay, walker_sim, walker_gait, ...
    return [*mods, "walker_ros.cli.ros2_verbs"]


class _Captured(Exception):
    def __init__(self, parser: argparse.ArgumentParser) -> None:
        self.parser = parser


def _parser_of(module: str) -> argparse.ArgumentParser:
    """The parser a tool's ``main`` builds, taken as it starts parsing (nothing runs)."""
    main = importlib.import_module(module).main
    original = argparse.ArgumentParser.parse_known_args

    def capture(self, args=None, namespace=None):
        raise _Captured(self)

    argparse.ArgumentParser.parse_known_args = capture  # type: ignore[method-assign]
    try:
        main(["--help"])
    except _Captured as c:
        return c.parser
    finally:
        argparse.ArgumentParser.parse_known_args = original  # type: ignore[method-assign]
    raise AssertionError(f"{module}.main never parsed its arguments")


def _walk(parser: argparse.ArgumentParser, path: tuple[str, ...] = ()):
    """(sub-command path, parser, action) of every action, sub-commands included."""
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                yield from _walk(sub, (*path, name))
        else:
            yield path, parser, action


_SKIP = (argparse._HelpAction, argparse._StoreTrueAction, argparse._StoreFalseAction)
_NUMBERS = re.compile(r"^(?=.*[0-9])[-+0-9.,:eE]+$")  # numbers, lists, grids (a digit in it)


def _options():
    out = []
    for module in _cli_modules():
        parser = _parser_of(module)
        assert isinstance(parser, common.ArgumentParser), f"{module}: not common.ArgumentParser"
        for path, sub, action in _walk(parser):
            if isinstance(action, _SKIP):
                continue
            out.append((module, path, sub, action))
    return out


OPTIONS = _options()
NUMERIC = [o for o in OPTIONS if hasattr(o[3].type, "bounds")]


def _id(o) -> str:
    module, path, _sub, action = o
    return " ".join([module.rsplit(".", 1)[-1], *path, action.dest])


def test_the_walk_finds_the_options_of_the_issue():
    names = {_id(o) for o in NUMERIC}
    expected = ("push at_step", "push impulse", "replay duration", "replay start", "sim steps",
                "stack_params steps", "sweep terrain_steps", "push domain")  # fmt: skip
    for name in expected:
        assert name in names, sorted(names)


@pytest.mark.parametrize("option", OPTIONS, ids=_id)
def test_every_option_that_reads_numbers_has_a_bounded_type(option):
    """No plain ``type=int``/``float`` (wraps, nan, tracebacks), no number read from a string
    option later: every typed option is one of the shared bounded types."""
    _module, _path, _sub, action = option
    if action.type is not None:
        assert hasattr(action.type, "bounds"), f"{_id(option)}: type {action.type!r} has no bounds"
        return
    default = action.default
    assert not (isinstance(default, int | float) and not isinstance(default, bool)), _id(option)
    assert not (isinstance(default, str) and _NUMBERS.match(default)), (
        f"{_id(option)}: a string option with a numeric default {default!r}: give it a type"
    )


def _bad_values(parse) -> list[str]:
    lo, hi = parse.bounds
    integer = parse.__name__ == "integer"
    bad = ["nan", "inf", "-inf", "1e308", "-1e308", "abc", "", "9" * 5001]
    bad += [str(hi + 1) if integer else repr(hi + max(1.0, abs(hi)))]
    bad += [str(lo - 1) if integer else repr(lo - max(1.0, abs(lo)))]
    if integer:
        bad += ["1e23", "0.5", str(2**32 + 20), str(2**64)]
    return bad


def _argv(path, sub: argparse.ArgumentParser, action, value: str) -> list[str]:
    """A command line that is valid but for ``action``'s ``value``."""
    argv = list(path)
    for a in sub._actions:
        if a is action or isinstance(a, (*_SKIP, argparse._SubParsersAction)):
            continue
        if a.option_strings and not a.required:
            continue
        sample = getattr(a.type, "sample", None) or (a.choices and next(iter(a.choices))) or "x"
        if a.nargs in ("?", "*"):
            continue
        n = a.nargs if isinstance(a.nargs, int) else 1
        argv += ([a.option_strings[0]] if a.option_strings else []) + [str(sample)] * n
    flag = max(action.option_strings, key=len) if action.option_strings else None
    return [*argv, f"{flag}={value}" if flag else value]


@pytest.mark.parametrize("option", NUMERIC, ids=_id)
def test_out_of_bounds_values_are_refused_in_one_line_with_status_2(option, capsys):
    _module, _path, sub, action = option
    for bad in _bad_values(action.type):
        with pytest.raises(argparse.ArgumentTypeError):
            action.type(bad)
        with pytest.raises(SystemExit) as stop:
            sub.parse_args(_argv((), sub, action, bad))
        err = capsys.readouterr().err
        assert stop.value.code == exit_codes.BAD_INPUT, (_id(option), bad, err)
        assert len(err.strip().splitlines()) == 1, (_id(option), bad, err)
        assert "Traceback" not in err and len(err) < 400, err
        assert max(action.option_strings, key=len) in err, err


@pytest.mark.parametrize("option", NUMERIC, ids=_id)
def test_the_bounds_themselves_and_the_sample_are_accepted(option):
    parse = option[3].type
    assert parse(parse.sample) is not None
    lo, hi = parse.bounds
    if parse.__name__ == "integer":
        assert parse(str(lo)) == lo and parse(str(hi)) == hi
    elif parse.__name__ == "number":
        inside = [v for v in (lo, hi) if _accepts(parse, repr(float(v)))]
        assert all(math.isfinite(parse(repr(float(v)))) for v in inside)


def _accepts(parse, text: str) -> bool:
    try:
        parse(text)
        return True
    except argparse.ArgumentTypeError:
        return False


@pytest.mark.parametrize(
    "argv",
    [
        ["walker_ros.cli.push", "--impulse", "0.1", "--at-step", str(2**32 + 20)],
        ["walker_ros.cli.push", "--impulse", "0.1", "--at-step", "1e23"],
        ["walker_ros.cli.push", "--impulse", "nan"],
        ["walker_ros.cli.replay", "bag", "--duration", "-1"],
        ["walker_ros.cli.replay", "bag", "--start", "nan"],
        ["walker_ros.cli.replay", "bag", "--duration", "1e308"],
        ["walker_ros.cli.sim", "--scenario", "x", "--out", "y", "--steps", "9" * 5001],
        ["walker_ros.cli.param", "get", "/walker/sim", "steps", "--domain", "4294967338"],
    ],
)
def test_the_issues_command_lines_get_one_line_and_status_2(argv):
    p = subprocess.run(
        [sys.executable, "-m", *argv], capture_output=True, text=True, cwd=ROOT, timeout=120
    )
    assert p.returncode == exit_codes.BAD_INPUT, p.stdout + p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and "Traceback" not in p.stderr, p.stderr
    assert p.stdout == ""  # nothing was scheduled or sent
