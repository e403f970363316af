"""A disk cache of continued branches: the arrays a process computed, for the next process.

A node that looks up passive gaits (the gait supervisor) continues the long branch over its whole
slope range at start (``poincare.prepare``, about 1.5 s of a start-up that is otherwise 1 s).
Every process computes exactly the same points (the branch is extended through fixed chunk
boundaries), so the arrays are kept in a file beside the compiled kernels' cache
(``__pycache__`` of this package, like numba's) and read back bit for bit by the next process.

The file's name carries a key over everything the numbers depend on: the bytes of every source
file of ``walker_ros.core.dynamics`` and ``walker_ros.core.gait``, the numpy and Python versions,
the machine, and the numba and LLVM versions and host CPU the kernels were compiled for. A change
of the physics is a new key, so a stale file is never read; files of old keys are removed when a
new one is written. The file is ``np.savez`` (no pickle: loading
runs no code), written to a temporary name and renamed (two processes writing at once each leave
a whole file). A file that cannot be read, or whose arrays are not what was asked for, is
ignored: the branch is then computed as if there were no cache. ``WALKER_ROS_BRANCH_CACHE``
names another directory, or ``0`` turns the cache off.
"""

from __future__ import annotations

import hashlib
import os
import platform
import sys
import tempfile
import zipfile
from functools import cache
from pathlib import Path

import numpy as np

ENV = "WALKER_ROS_BRANCH_CACHE"
_PREFIX = "branch-"


@cache
def source_key() -> str:
    """The key of this installation's sources (``key_of`` of ``walker_ros.core``)."""
    return key_of(Path(__file__).resolve().parent.parent)


def key_of(core: Path) -> str:
    """sha256 (16 hex digits) of the sources under ``core`` the branches are computed by
    (``dynamics/*.py``, ``gait/*.py``: names and bytes), and the platform."""
    h = hashlib.sha256()
    for pkg in ("dynamics", "gait"):
        for path in sorted((core / pkg).glob("*.py")):
            h.update(path.name.encode())
            h.update(path.read_bytes())
    for part in (np.__version__, sys.version, platform.machine(), *_compiler()):
        h.update(part.encode())
    return h.hexdigest()[:16]


def _compiler() -> tuple[str, ...]:
    """What the compiled kernels' floats depend on besides their source: numba's and LLVM's
    versions and the CPU they were compiled for (numba targets the host's features)."""
    from walker_ros.core.dynamics import jit

    if not jit.AVAILABLE:  # the kernels run interpreted
        return ("interpreted",)
    import llvmlite
    import llvmlite.binding as ll
    import numba

    cpu = ll.get_host_cpu_name() + ll.get_host_cpu_features().flatten()
    return (numba.__version__, llvmlite.__version__, cpu)


def cache_dir() -> Path | None:
    """Where branch files live; None when the cache is off."""
    where = os.environ.get(ENV, "")
    if where == "0":
        return None
    return Path(where) if where else Path(__file__).resolve().parent / "__pycache__"


def path_for(name: str) -> Path | None:
    d = cache_dir()
    return None if d is None else d / f"{_PREFIX}{name}-{source_key()}.npz"


def load(name: str) -> dict[str, np.ndarray] | None:
    """The arrays stored for ``name`` under the current key, or None (no file, or unreadable)."""
    path = path_for(name)
    if path is None or not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as f:
            return {k: f[k] for k in f.files}
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        return None


def save(name: str, arrays: dict[str, np.ndarray]) -> Path | None:
    """Store ``arrays`` for ``name``; the path written, or None where the directory is not
    writable (the cache is then simply not used). Files of other keys for ``name`` go."""
    path = path_for(name)
    if path is None:
        return None
    tmp = None
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
        with os.fdopen(fd, "wb") as f:
            np.savez(f, allow_pickle=False, **arrays)
        os.replace(tmp, path)
        tmp = None
        for old in path.parent.glob(f"{_PREFIX}{name}-*.npz"):
            if old != path:
                old.unlink(missing_ok=True)
        return path
    except OSError:
        return None
    finally:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
