"""Finding the package's shipped files: installed share/walker_ros, else the source tree."""

from __future__ import annotations

from pathlib import Path

_SOURCE_ROOT = Path(__file__).resolve().parents[2]


def share_dir() -> Path:
    try:
        from ament_index_python.packages import get_package_share_directory

        return Path(get_package_share_directory("walker_ros"))
    except Exception:  # not installed (running from the source tree)
        return _SOURCE_ROOT


def scenario_path(name_or_path: str) -> Path:
    """A scenario file path, or the name of a shipped scenario (``paper_1_push``)."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or "/" in name_or_path:
        return p
    return share_dir() / "config" / "scenarios" / f"{name_or_path}.yaml"


def shipped_scenarios() -> list[str]:
    return sorted(p.stem for p in (share_dir() / "config" / "scenarios").glob("*.yaml"))
