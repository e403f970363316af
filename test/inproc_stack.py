"""The node stack in the test's own process (the in-process tier, #20): every node of a run built
as a component with the launcher's parameter files and overlay, all on one EventsExecutor - real
nodes, real DDS, the session's domain - and spun here, with the test's own node beside them to
listen, forge or push. No process starts, so a run costs its ticks, not six interpreters."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from conftest import ROOT

CONFIG = ROOT / "config"


class InProcessStack:
    """``InProcessStack(tmp_path, scenario, steps=...)``: build; ``run()``: spin until every node
    has ended (they end on /walker/run_end) or ``timeout``; ``close()``: each node's
    ``on_shutdown`` (the recorder last: the bag is closed) and the nodes destroyed."""

    def __init__(
        self,
        tmp_path: Path,
        scenario: Path,
        steps: int | None = None,
        mode: str | None = None,
        extra_params: Path | None = None,
        lambda_: float | None = None,
        bag: Path | None = None,
    ) -> None:
        import rclpy
        from rclpy.experimental import EventsExecutor

        from walker_ros.cli.stack_params import SHARED_PARAMS_FILE, dump_params, nodes_for, overlay
        from walker_ros.ros.container import component

        self.bag = bag if bag is not None else tmp_path / "bag"
        data, control = overlay(scenario, str(self.bag), steps, mode, lambda_)
        ov = tmp_path / "inproc_overlay.yaml"
        ov.write_text(dump_params(data))
        nodes = nodes_for(control)
        files = [CONFIG / SHARED_PARAMS_FILE, *(CONFIG / n.params_file for n in nodes), ov]
        if extra_params is not None:
            files.append(extra_params)
        args = ["--ros-args"]
        for f in files:
            args += ["--params-file", str(f)]
        self.rclpy = rclpy
        self.owns_context = not rclpy.ok()  # then close() shuts it down again
        if self.owns_context:
            rclpy.init()
        # the recorder first (it must see every topic from the start), the simulator last
        self.nodes = {n.name: component(n.name)(cli_args=args) for n in nodes}
        self.executor = EventsExecutor()
        for node in self.nodes.values():
            self.executor.add_node(node)
        self.closed = False

    def add_node(self, node) -> None:
        """A node of the test's, spun with the stack (same process, same executor)."""
        self.executor.add_node(node)

    def spin_until(self, predicate: Callable[[], bool], timeout: float, what: str) -> None:
        deadline = time.monotonic() + timeout
        while not predicate():
            if time.monotonic() > deadline:
                raise TimeoutError(f"timed out after {timeout} s waiting for {what}")
            self.executor.spin_once(timeout_sec=0.05)

    def done(self) -> bool:
        return all(n.exit_code is not None for n in self.nodes.values())

    def run(self, timeout: float = 300.0) -> dict[str, int]:
        """Spin until every node has ended; each node's status."""
        self.spin_until(self.done, timeout, "every node of the run to end")
        return self.close()

    def close(self) -> dict[str, int]:
        if self.closed:
            return {}
        self.closed = True
        order = sorted(self.nodes.values(), key=lambda n: n.get_name() == "recorder")
        for node in order:
            node.on_shutdown()
        codes = {name: n.exit_code for name, n in self.nodes.items()}
        for node in self.nodes.values():
            self.executor.remove_node(node)
            node.destroy_node()
        self.executor.shutdown()
        return codes

    def run_with(self, *nodes, timeout: float = 600.0) -> dict[str, int]:
        """``run`` with the test's own ``nodes`` spun beside the stack; afterwards the stack is
        closed, those nodes destroyed and the context ended (``shutdown``). Each node's status."""
        for node in nodes:
            self.add_node(node)
        try:
            return self.run(timeout)
        finally:
            self.close()
            for node in nodes:
                node.destroy_node()
            self.shutdown()

    def shutdown(self) -> None:
        """Close, and end the default context if this stack started it (the test's own nodes on
        it must be destroyed first)."""
        self.close()
        if self.owns_context and self.rclpy.ok():
            self.rclpy.shutdown()


def record_bag(directory: Path, scenario: Path, steps: int | None = None) -> Path:
    """A run of ``scenario`` recorded in process to ``directory/bag`` (what the launcher's run
    records, without starting a process): for tests about bags, the analysis and replay. Every
    node must end with status 0 (the sim's run done, the recorder's bag complete)."""
    stack = InProcessStack(directory, scenario, steps, bag=directory / "bag")
    try:
        codes = stack.run()
    finally:
        stack.shutdown()
    assert codes and all(c == 0 for c in codes.values()), codes
    return stack.bag
