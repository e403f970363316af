"""The disk cache of the prepared passive-gait branch and of the complete branches
(core/gait/branch_cache.py): a process that reads it looks up the same gaits, and draws the same
branches, bit for bit as one that computed them, a damaged or foreign file is never used, and a
change of the sources is a new key."""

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
    "import sys\n"
    "from walker_ros.core.gait import poincare as P\n"
    "for s in sys.argv[1:]:\n"
    "    P.prepare() if s == 'prepare' else P.passive_gait(float(s))\n"
    # within the prepared range, beyond it (the branch read back is extended), and the period-2
    # gait, which is born at the flip the long branch's events hold
    "g = [P.passive_gait(s) for s in (1e-4, 0.0031, 0.009, 0.0237, 0.0456, 0.08, 0.2)]\n"
    "p2 = P.periodic_gait(0.017)\n"
    "print(repr([(x.theta, x.theta_dot_mid, x.phi_dot) for x in g] + [p2.theta, p2.theta_dot]))\n"
    "print(P.prepared_from, file=sys.stderr)\n"
)


def _run(cache: str | Path, *order: str) -> tuple[str, str]:
    """The look-ups of a fresh process and where its ``prepare`` took the branch from."""
    env = dict(os.environ, **{branch_cache.ENV: str(cache)})
    out = subprocess.run(
        [sys.executable, "-c", LOOKUPS, *order], capture_output=True, text=True, check=True, env=env
    )
    return out.stdout, out.stderr.strip().splitlines()[-1]


def test_a_stored_branch_gives_the_computed_lookups_bit_for_bit(tmp_path):
    computed, _ = _run("0", "prepare")  # no cache at all
    on_demand, _ = _run("0", "0.05", "0.0009")
    first, where_first = _run(tmp_path, "prepare")  # computes and stores
    files = list(tmp_path.glob("branch-long-*.npz"))
    assert len(files) == 1
    again, where_again = _run(tmp_path, "prepare")  # reads back
    assert (where_first, where_again) == ("computed", "cache")
    assert computed == on_demand == first == again


COMPLETE = (
    "import hashlib, sys\n"
    "from walker_ros.core.gait import poincare as P\n"
    "h = hashlib.sha256()\n"
    "for g in sys.argv[1:]:\n"
    "    d = P.branch_data(g)\n"
    "    for a in (d.slope_rad, d.theta, d.theta_dot, d.eigenvalues):\n"
    "        h.update(a.tobytes())\n"
    "    h.update(repr(d.events).encode())\n"
    "print(h.hexdigest())\n"
    "print(sorted(P.completed_from.items()), file=sys.stderr)\n"
)


def test_a_stored_complete_branch_gives_the_computed_branch_bit_for_bit(tmp_path):
    """The complete branches (``branch_data``: the bifurcation figure, ``walker_gait``), a
    period-one and a doubled one (born at the long gait's flip): computed and stored by one
    process, read back by the next, the same arrays and events bit for bit."""
    env = dict(os.environ, **{branch_cache.ENV: str(tmp_path)})

    def run() -> tuple[str, str]:
        out = subprocess.run([sys.executable, "-c", COMPLETE, "short", "period2"],
                             capture_output=True, text=True, check=True, env=env)  # fmt: skip
        return out.stdout, out.stderr.strip().splitlines()[-1]

    first, where_first = run()
    assert where_first == "[('period2', 'computed'), ('short', 'computed')]"
    names = sorted(f.name.rsplit("-", 1)[0] for f in tmp_path.glob("branch-*.npz"))
    assert names == ["branch-period2-complete", "branch-short-complete"]
    again, where_again = run()
    assert where_again == "[('period2', 'cache'), ('short', 'cache')]"
    assert first == again
    # a stored branch is read back only as its own gait's
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(branch_cache.ENV, str(tmp_path))
        p2 = branch_cache.load("period2-complete")
        short = branch_cache.load("short-complete")
    assert p2 is not None and short is not None
    assert poincare._branch_from_arrays("period2", p2).born is not None
    for gait, arrays in (("period4", p2), ("long", p2), ("period2", short)):
        with pytest.raises(ValueError):
            poincare._branch_from_arrays(gait, arrays)
    # a damaged file is not read, and the process that computes the branch again replaces it
    damaged = next(tmp_path.glob("branch-short-complete-*.npz"))
    damaged.write_bytes(damaged.read_bytes()[:100])
    out = subprocess.run([sys.executable, "-c", COMPLETE, "short"],
                         capture_output=True, text=True, check=True, env=env)  # fmt: skip
    assert out.stderr.strip().splitlines()[-1] == "[('short', 'computed')]"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(branch_cache.ENV, str(tmp_path))
        assert branch_cache.load("short-complete") is not None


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
        with open(path, "wb") as f:  # with this key inside: the arrays themselves are refused
            np.savez(f, **a, _key=np.array(branch_cache.source_key()))
        assert branch_cache.load("long") is not None
    monkeypatch.setattr(poincare, "_BRANCHES", {})
    poincare.passive_gait.cache_clear()  # the look-ups below come from the new branch
    poincare.prepare()
    assert poincare._BRANCHES["long"] is not good and poincare.prepared_from == "computed"
    assert [poincare.passive_gait(s).theta_dot_mid for s in (0.0031, 0.0237)] == want
    again_arrays = poincare._branch_arrays(poincare._BRANCHES["long"])
    assert set(again_arrays) == set(stored_arrays)
    for k, v in stored_arrays.items():  # the branch computed again is the stored one, bit for bit
        assert np.array_equal(again_arrays[k], v), k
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


def test_the_key_holds_the_compiler_the_cpu_and_their_environment(monkeypatch):
    from walker_ros.core.dynamics import jit

    parts = branch_cache._compiler()
    if jit.AVAILABLE:
        import llvmlite.binding as ll
        import numba

        assert parts[0] == numba.__version__ and ll.get_host_cpu_name() in parts[2]
    core = Path(poincare.__file__).resolve().parent.parent
    here = branch_cache.key_of(core)
    monkeypatch.setenv("NUMBA_DISABLE_JIT", "1")  # interpreted kernels: another key
    assert branch_cache.key_of(core) != here
    monkeypatch.delenv("NUMBA_DISABLE_JIT")
    assert branch_cache.key_of(core) == here


def test_a_file_renamed_to_the_current_key_or_a_bare_array_is_not_read(tmp_path, monkeypatch):
    monkeypatch.setenv(branch_cache.ENV, str(tmp_path))
    path = branch_cache.path_for("long")
    assert path is not None
    with open(path, "wb") as f:  # arrays of the right shape, without this key inside
        np.savez(f, sweeps=np.array(2))
    assert branch_cache.load("long") is None
    with open(path, "wb") as f:
        np.save(f, np.zeros(3))  # a .npy, not an archive
    assert branch_cache.load("long") is None


def test_no_key_and_no_cache_without_sources(tmp_path):
    (tmp_path / "dynamics").mkdir()
    (tmp_path / "gait").mkdir()
    assert branch_cache.key_of(tmp_path) is None
