"""The disk cache of the prepared passive-gait branch (core/gait/branch_cache.py): a process that
reads it looks up the same gaits bit for bit as one that computed the branch, a damaged or
foreign file is never used, and a change of the sources is a new key."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from walker_ros.core.gait import branch_cache, poincare

LOOKUPS = (
    "import sys, time\n"
    "from walker_ros.core.gait import poincare as P\n"
    "t = time.perf_counter()\n"
    "for s in sys.argv[1:]:\n"
    "    P.prepare() if s == 'prepare' else P.passive_gait(float(s))\n"
    "took = time.perf_counter() - t\n"
    "g = [P.passive_gait(s) for s in (1e-4, 0.0031, 0.009, 0.0237, 0.0456)]\n"
    "print(repr([(x.theta, x.theta_dot_mid, x.phi_dot) for x in g]))\n"
    "print(took, file=sys.stderr)\n"
)


def _run(cache: str | Path, *order: str) -> tuple[str, float]:
    env = dict(os.environ, **{branch_cache.ENV: str(cache)})
    out = subprocess.run(
        [sys.executable, "-c", LOOKUPS, *order], capture_output=True, text=True, check=True, env=env
    )
    return out.stdout, float(out.stderr.strip().splitlines()[-1])


def test_a_stored_branch_gives_the_computed_lookups_bit_for_bit(tmp_path):
    computed, _ = _run("0", "prepare")  # no cache at all
    on_demand, _ = _run("0", "0.05", "0.0009")
    first, t_first = _run(tmp_path, "prepare")  # computes and stores
    files = list(tmp_path.glob("branch-long-*.npz"))
    assert len(files) == 1
    again, t_again = _run(tmp_path, "prepare")  # reads back
    assert computed == on_demand == first == again
    # the point of the cache: reading it back is much cheaper than continuing the branch
    assert t_again < 0.25 * t_first, (t_first, t_again)


@pytest.fixture(scope="module")
def stored_arrays(tmp_path_factory) -> dict[str, np.ndarray]:
    """The prepared branch as this process computes and stores it (once for the module)."""
    where = tmp_path_factory.mktemp("branch")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(branch_cache.ENV, str(where))
        mp.setattr(poincare, "_BRANCHES", {})
        poincare.prepare()
        arrays = branch_cache.load("long")
    assert arrays is not None
    return arrays


def _store(tmp_path, monkeypatch, arrays) -> Path:
    """The stored branch in ``tmp_path``, which the cache now uses; no branch in memory."""
    monkeypatch.setenv(branch_cache.ENV, str(tmp_path))
    monkeypatch.setattr(poincare, "_BRANCHES", {})
    path = branch_cache.save("long", arrays)
    assert path is not None
    return path


@pytest.mark.parametrize("damage", ["truncated", "garbage", "wrong_shape", "not_finite", "empty"])
def test_a_damaged_file_is_ignored_and_replaced(tmp_path, monkeypatch, damage, stored_arrays):
    path = _store(tmp_path, monkeypatch, stored_arrays)
    poincare.prepare()  # read back
    good = poincare._BRANCHES["long"]
    want = [poincare.passive_gait(s).theta_dot_mid for s in (0.0031, 0.0237)]
    if damage == "truncated":
        path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    elif damage == "garbage":
        path.write_bytes(os.urandom(4000))
    elif damage == "empty":
        path.write_bytes(b"")
    else:
        a = branch_cache.load("long")
        assert a is not None
        if damage == "wrong_shape":
            a["s0_u"] = a["s0_u"][:, :2]
        else:
            a["s1_tangent"][3, 1] = np.nan
        with open(path, "wb") as f:
            np.savez(f, **a)
    monkeypatch.setattr(poincare, "_BRANCHES", {})
    poincare.prepare()
    assert poincare._BRANCHES["long"] is not good  # computed again
    assert [poincare.passive_gait(s).theta_dot_mid for s in (0.0031, 0.0237)] == want
    # ... and the file holds the branch again
    again = branch_cache.load("long")
    assert again is not None
    poincare._branch_from_arrays("long", again)


def test_a_file_of_another_key_is_never_read_and_goes_when_the_new_one_is_written(
    tmp_path, monkeypatch, stored_arrays
):
    path = _store(tmp_path, monkeypatch, stored_arrays)
    stale = tmp_path / "branch-long-0000000000000000.npz"
    a = branch_cache.load("long")
    assert a is not None
    a["s0_u"] = a["s0_u"] + 0.01  # a branch of some other physics
    with open(stale, "wb") as f:
        np.savez(f, **a)
    path.unlink()
    monkeypatch.setattr(poincare, "_BRANCHES", {})
    poincare.prepare()
    assert not stale.exists()
    assert path.exists()
    assert poincare._BRANCHES["long"].sweeps[0].points[0].u.tolist() != a["s0_u"][0].tolist()


def test_the_key_changes_with_any_byte_of_the_dynamics_or_gait_sources(tmp_path):
    core = Path(poincare.__file__).resolve().parent.parent
    copy = tmp_path / "core"
    for pkg in ("dynamics", "gait"):
        shutil.copytree(core / pkg, copy / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    assert branch_cache.key_of(copy) == branch_cache.source_key()
    for pkg, name in (("dynamics", "impact.py"), ("gait", "stride.py")):
        f = copy / pkg / name
        original = f.read_bytes()
        f.write_bytes(original.replace(b"0", b"1", 1))
        assert branch_cache.key_of(copy) != branch_cache.source_key()
        f.write_bytes(original)
    (copy / "gait" / "new_module.py").write_text("")
    assert branch_cache.key_of(copy) != branch_cache.source_key()


def test_no_cache_is_written_when_it_is_off_or_the_directory_is_not_writable(tmp_path, monkeypatch):
    monkeypatch.setenv(branch_cache.ENV, "0")
    assert branch_cache.path_for("long") is None
    assert branch_cache.save("long", {"x": np.zeros(1)}) is None
    assert branch_cache.load("long") is None
    blocker = tmp_path / "a_file"  # a directory that cannot be made, whoever runs the test
    blocker.write_bytes(b"not a directory")
    monkeypatch.setenv(branch_cache.ENV, str(blocker / "sub"))
    assert branch_cache.save("long", {"x": np.zeros(1)}) is None
    assert branch_cache.load("long") is None
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]
    assert blocker.read_bytes() == b"not a directory"


def test_the_key_changes_with_the_compiler_and_the_cpu(monkeypatch):
    core = Path(poincare.__file__).resolve().parent.parent
    here = branch_cache.key_of(core)
    monkeypatch.setattr(branch_cache, "_compiler", lambda: ("0.0.0", "0.0.0", "another cpu"))
    assert branch_cache.key_of(core) != here
