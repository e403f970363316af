"""A disk cache of continued branches: the arrays a process computed, for the next process.

A node that looks up passive gaits (the gait supervisor) continues the long branch over its whole
slope range at start (``poincare.prepare``, about 1.5 s of a start-up that is otherwise 1 s), and
the bifurcation figure and ``walker_gait bifurcation`` continue every branch to both of its ends
(``poincare.branch_data``: about 15 s for the five, read back in milliseconds as
``<gait>-complete``).
Every process computes exactly the same points (the branch is extended through fixed chunk
boundaries), so the arrays are kept in a file beside the compiled kernels' cache
(``__pycache__`` of this package, like numba's) and read back bit for bit by the next process.

The file's name, and a field inside it, carry a key over everything the numbers depend on: the
bytes of every source file of ``walker_ros.core.dynamics`` and ``walker_ros.core.gait`` as they
were when this module was imported, the numpy and Python versions, the machine and its CPU, the
numba and LLVM versions (or that the kernels run interpreted) and the environment variables that
change them. A change of the physics is a new key, so a stale file is never read; files of old
keys are removed when a new one is written; without sources to key on there is no cache. The
file is ``np.savez`` (no pickle: loading runs no code), written to a temporary name and renamed
(two processes writing at once each leave a whole file). A file that cannot be read, or whose
arrays are not what was asked for, is ignored: the branch is then computed as if there were no
cache. ``WALKER_ROS_BRANCH_CACHE`` names another directory, or ``0`` turns the cache off.
"""

from __future__ import annotations

import hashlib
import os
import platform
import sys
import tempfile
from pathlib import Path

import numpy as np

ENV = "WALKER_ROS_BRANCH_CACHE"
_PREFIX = "branch-"
_KEY_FIELD = "_key"  # the key, also inside the file


def source_key() -> str | None:
    """The key of this installation's sources as they were when this module was imported (an
    edit after that is not the code running), or None where there are no sources to key on."""
    return _KEY_AT_IMPORT


def key_of(core: Path) -> str | None:
    """sha256 (16 hex digits) of the sources under ``core`` the branches are computed by
    (``dynamics/*.py``, ``gait/*.py``: names and bytes), and the platform; None if there are no
    such sources (an install without them: no key covers the code, so no cache)."""
    h = hashlib.sha256()
    found = False
    for pkg in ("dynamics", "gait"):
        for path in sorted((core / pkg).glob("*.py")):
            h.update(path.name.encode())
            h.update(path.read_bytes())
            found = True
    if not found:
        return None
    for part in (np.__version__, sys.version, platform.machine(), *_compiler()):
        h.update(part.encode())
    return h.hexdigest()[:16]


def _compiler() -> tuple[str, ...]:
    """What the floats depend on besides the sources: whether the kernels are compiled (numba's
    and LLVM's versions), the CPU (numba targets the host's features; numpy and BLAS dispatch on
    them too) and the environment variables that change either."""
    from walker_ros.core.dynamics import jit

    env = tuple(
        f"{k}={os.environ.get(k, '')}"
        for k in ("NUMBA_DISABLE_JIT", "OPENBLAS_CORETYPE", "NPY_DISABLE_CPU_FEATURES")
    )
    try:
        import llvmlite
        import llvmlite.binding as ll

        cpu = ll.get_host_cpu_name() + ll.get_host_cpu_features().flatten()
        llvm = llvmlite.__version__
    except ImportError:
        cpu, llvm = platform.processor() or platform.platform(), "no llvmlite"
    if not jit.AVAILABLE:  # the kernels run interpreted
        return ("interpreted", cpu, *env)
    import numba

    return (numba.__version__, llvm, cpu, *env)


_KEY_AT_IMPORT = key_of(Path(__file__).resolve().parent.parent)


def cache_dir() -> Path | None:
    """Where branch files live; None when the cache is off."""
    where = os.environ.get(ENV, "")
    if where == "0":
        return None
    return Path(where) if where else Path(__file__).resolve().parent / "__pycache__"


def path_for(name: str) -> Path | None:
    d, key = cache_dir(), source_key()
    return None if d is None or key is None else d / f"{_PREFIX}{name}-{key}.npz"


def load(name: str) -> dict[str, np.ndarray] | None:
    """The arrays stored for ``name`` under the current key, or None (no file, or unreadable)."""
    path = path_for(name)
    if path is None or not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as f:
            if not isinstance(f, np.lib.npyio.NpzFile):  # a bare .npy under the name
                return None
            arrays = {k: f[k] for k in f.files}
    except Exception:  # whatever a damaged or foreign file raises: not used, computed again
        return None
    if str(arrays.pop(_KEY_FIELD, "")) != source_key():  # renamed, or of other sources
        return None
    return arrays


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
            np.savez(f, allow_pickle=False, **arrays, **{_KEY_FIELD: np.array(source_key())})
        os.replace(tmp, path)
        tmp = None
        # (the key is 16 characters: "long" must not match the files of "long-complete")
        for old in path.parent.glob(f"{_PREFIX}{name}-{'?' * 16}.npz"):
            if old != path:
                old.unlink(missing_ok=True)
        return path
    except OSError:
        return None
    finally:
        if tmp is not None:
            Path(tmp).unlink(missing_ok=True)
