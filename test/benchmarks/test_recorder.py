"""The recorder benchmark's flood (benchmarks/recorder.py) survives a middleware that refuses to
publish (rclpy's RCLError 'Failed to publish: cannot publish data', which ended `make bench`'s
recorder line here) and reports the refusals instead."""

from __future__ import annotations

import importlib.util
import sys

from conftest import ROOT

sys.path.insert(0, str(ROOT / "benchmarks"))  # its sibling modules, as benchmarks/run.py does
_spec = importlib.util.spec_from_file_location(
    "bench_recorder", ROOT / "benchmarks" / "recorder.py"
)
assert _spec is not None and _spec.loader is not None
recorder = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(recorder)


class FakeClock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        self.t += 1e-4  # 0.1 ms per look at the clock
        return self.t


def test_a_flood_goes_on_when_the_middleware_refuses_a_publish():
    from rclpy._rclpy_pybind11 import RCLError

    got: list[int] = []

    def publish(msg) -> None:
        if len(got) % 4 == 3 and not getattr(publish, "refused_once", False):
            publish.refused_once = True  # type: ignore[attr-defined]
            raise RCLError("Failed to publish: cannot publish data")
        publish.refused_once = False  # type: ignore[attr-defined]
        got.append(msg)

    sent, refused, achieved, why = recorder.flood(publish, 7, 10_000.0, 0.5, FakeClock())
    assert sent == len(got) and refused > 0 and sent > 0
    assert sent + refused >= 0.99 * 10_000 * 0.5  # the rate was kept up to the end
    assert why == "RCLError: Failed to publish: cannot publish data"
    assert achieved > 0 and set(got) == {7}
