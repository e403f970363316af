"""Running scripts/walker_stack.sh from tests and reading its bags with rosbags (an independent
reader that uses only the schemas embedded in the bag)."""

from __future__ import annotations

import struct
import subprocess
import time
from collections.abc import Callable, Iterable
from pathlib import Path

import yaml
from conftest import ROOT

STACK = ROOT / "scripts" / "walker_stack.sh"


def poll_until(
    predicate: Callable[[], bool],
    timeout: float,
    what: str,
    alive: Iterable[subprocess.Popen] = (),
    detail: Callable[[], str] | None = None,
    period_s: float = 0.05,
) -> None:
    """Sleep until ``predicate()`` holds, for waits with no ROS graph to spin (files, logs,
    processes; with one, ``Graph.spin_until``). Fails naming ``what`` after ``timeout`` seconds,
    or at once when a process of ``alive`` has ended (then it cannot come true); ``detail()`` is
    added to the message (what the processes printed)."""
    alive = list(alive)
    deadline = time.monotonic() + timeout
    while not predicate():
        ended = [p for p in alive if p.poll() is not None]
        if ended or time.monotonic() > deadline:
            why = (
                f"{ended[0].args[0]} ended with status {ended[0].returncode}"
                if ended
                else f"timed out after {timeout} s"
            )
            more = f"\n{detail()}" if detail is not None else ""
            raise AssertionError(f"{why} while waiting for {what}{more}")
        time.sleep(period_s)


def run_stack(
    bag: Path,
    scenario: Path,
    steps: int | None = None,
    timeout: float = 240.0,
    extra: list[str] | None = None,
    env: dict | None = None,
) -> subprocess.CompletedProcess:
    cmd = [str(STACK), "--scenario", str(scenario), "--bag", str(bag)]
    if steps is not None:
        cmd += ["--steps", str(steps)]
    cmd += extra or []
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=ROOT, env=env)


def start_stack(
    bag: Path,
    scenario: Path,
    steps: int | None = None,
    extra_params: Path | None = None,
    env_extra: dict[str, str] | None = None,
) -> subprocess.Popen:
    import os

    cmd = [str(STACK), "--scenario", str(scenario), "--bag", str(bag)]
    if steps is not None:
        cmd += ["--steps", str(steps)]
    env = dict(os.environ)
    if extra_params is not None:
        env["WALKER_STACK_EXTRA_PARAMS"] = str(extra_params)
    env.update(env_extra or {})
    return subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=ROOT, env=env
    )


def run_walker_sim(out: Path, scenario: Path, steps: int | None = None) -> list[dict]:
    """walker_sim on ``scenario`` into ``out``; its steps.csv rows."""
    import csv

    from conftest import PYTHON

    cmd = [
        PYTHON,
        "-m",
        "walker_ros.cli.sim",
        "--scenario",
        str(scenario),
        "--out",
        str(out),
        "--quiet",
    ]
    if steps is not None:
        cmd += ["--steps", str(steps)]
    res = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert res.returncode == 0, res.stderr
    return list(csv.DictReader((out / "steps.csv").open()))


def read_topics(bag: Path) -> dict[str, list]:
    """Every message of the bag, decoded with the embedded schemas, by topic (in log order)."""
    from rosbags.highlevel import AnyReader

    out: dict[str, list] = {}
    with AnyReader([bag]) as reader:
        for c in reader.connections:
            out.setdefault(c.topic, [])
        for conn, _t, raw in reader.messages():
            out[conn.topic].append(reader.deserialize(raw, conn.msgtype))
    return out


def tick_stamps_s(got: dict[str, list]) -> dict[str, list[float]]:
    """The stamps (s) of the per-tick topics read from a bag (``read_topics``)."""
    return {
        "/clock": [m.clock.sec + m.clock.nanosec * 1e-9 for m in got["/clock"]],
        "/walker/joint_states": [
            m.header.stamp.sec + m.header.stamp.nanosec * 1e-9 for m in got["/walker/joint_states"]
        ],
    }


def ticks_missing(stamps_s: list[float], rate_hz: float) -> int:
    """Ticks missing between the first and last of ``stamps_s``, from the stamps alone
    (independently of a bag's gap records)."""
    ticks = sorted({round(s * rate_hz) for s in stamps_s})
    return ticks[-1] - ticks[0] + 1 - len(ticks)


def metadata_counts(bag: Path) -> dict[str, int]:
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    return {
        t["topic_metadata"]["name"]: t["message_count"] for t in meta["topics_with_message_count"]
    }


def write_scenario(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def _nodes() -> dict[str, tuple[str, str]]:
    from walker_ros.cli.stack_params import STACK_NODES

    return {n.name: (n.executable, n.params_file) for n in STACK_NODES}


NODES = _nodes()  # the stack's one table


def make_overlay(tmp: Path, scenario: Path, bag: Path, steps: int | None = None) -> Path:
    """The launcher's scenario overlay, made by the same executable."""
    from conftest import PYTHON

    out = tmp / "overlay.yaml"
    cmd = [
        PYTHON,
        "-m",
        "walker_ros.cli.stack_params",
        "--scenario",
        str(scenario),
        "--bag",
        str(bag),
        "--out",
        str(out),
    ]
    if steps is not None:
        cmd += ["--steps", str(steps)]
    subprocess.run(cmd, check=True, cwd=ROOT, capture_output=True)
    return out


def node_cmd(name: str, overlay: Path, *params: str) -> list[str]:
    """The command line the launcher uses for node ``name`` (plus ``-p`` overrides)."""
    from ament_index_python.packages import get_package_prefix

    exe, cfg = NODES[name]
    prefix = Path(get_package_prefix("walker_ros"))
    config = prefix / "share" / "walker_ros" / "config"
    cmd = [
        str(prefix / "lib" / "walker_ros" / exe),
        "--ros-args",
        "--params-file",
        str(config / "walker.yaml"),
        "--params-file",
        str(config / cfg),
        "--params-file",
        str(overlay),
    ]
    if params:  # a file of its own, last: a later --params-file wins over -p in rcl
        values = {}
        for p in params:
            key, val = p.split(":=", 1)
            values[key] = yaml.safe_load(val)
        extra = overlay.parent / f"extra_{name}.yaml"
        extra.write_text(yaml.safe_dump({f"/**/{name}": {"ros__parameters": values}}))
        cmd += ["--params-file", str(extra)]
    return cmd


def read_topics_tolerant(bag: Path) -> dict[str, list]:
    """Like read_topics, but skips messages that do not decode (counted under 'undecodable')."""
    from rosbags.highlevel import AnyReader

    out: dict[str, list] = {"undecodable": []}
    with AnyReader([bag]) as reader:
        for c in reader.connections:
            out.setdefault(c.topic, [])
        for conn, _t, raw in reader.messages():
            try:
                out[conn.topic].append(reader.deserialize(raw, conn.msgtype))
            except Exception:
                out["undecodable"].append(conn.topic)
    return out


def diagnostics_values(msgs: list, name: str) -> list[dict[str, str]]:
    """The key/values of every DiagnosticStatus called ``name`` (e.g. '/walker/sim'), in order."""
    return [
        {kv.key: kv.value for kv in st.values}
        | {
            "_message": st.message,
            "_level": int.from_bytes(st.level, "little")
            if isinstance(st.level, bytes)
            else int(st.level),
        }
        for arr in msgs
        for st in arr.status
        if st.name == name
    ]


def descendants(pid: int) -> dict[int, str]:
    """Every process below ``pid`` in the process tree (read from /proc): pid -> command line."""
    children: dict[int, list[int]] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        children.setdefault(ppid, []).append(int(entry.name))
    found: dict[int, str] = {}
    todo = list(children.get(pid, []))
    while todo:
        p = todo.pop()
        try:
            found[p] = (
                (Path("/proc") / str(p) / "cmdline").read_bytes().replace(b"\0", b" ").decode()
            )
        except OSError:
            continue
        todo.extend(children.get(p, []))
    return found


def running(pid: int) -> bool:
    """Whether ``pid`` exists and has not exited (a zombie that no one reaped has)."""
    try:
        stat = (Path("/proc") / str(pid) / "stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


def assert_walked_its_own_run(bag, scenario, steps, tmp_path, forged=lambda m: False) -> dict:
    """The bag holds exactly one run, message for message the one walker_sim walks (less the
    ``forged`` messages a test sent, which the recorder records as what was on the wire)."""
    rows = run_walker_sim(tmp_path / f"sim_{bag.parent.name}", scenario, steps)
    msgs = read_topics(bag)
    real = {t: [m for m in lst if not forged(m)] for t, lst in msgs.items()}
    mids = real["/walker/mid_stance"]
    assert [m.step for m in mids] == list(range(steps + 1))
    assert [m.step for m in real["/walker/step_command"]] == list(range(steps + 1))
    assert [m.step for m in real["/walker/foot_strike"]] == list(range(steps))
    for m, row in zip(mids, rows, strict=True):
        assert abs(m.theta_dot_true - float(row["theta_dot_mid"])) <= 1e-9, m.step
    diag_sim = [
        {kv.key: kv.value for kv in s.values}
        for d in msgs["/diagnostics"]
        for s in d.status
        if s.name == "/walker/sim"
    ]
    assert diag_sim and all(v.get("fallback active for") == "none" for v in diag_sim)
    return msgs


def rejected_by(msgs: dict, node: str) -> dict[str, int]:
    """What ``node`` last said on /diagnostics it rejected, by topic."""
    last: dict[str, int] = {}
    for d in msgs["/diagnostics"]:
        for st in d.status:
            if st.name == f"/walker/{node}":
                last = {
                    kv.key[len("rejected ") :]: int(kv.value)
                    for kv in st.values
                    if kv.key.startswith("rejected ")
                }
    return last


def shm_health_check_ms(port: Path) -> set[int]:
    """The health-check timeouts found in a Fast DDS shared-memory port segment. Fast DDS 3's
    ``PortNode`` stores ``healthy_check_timeout_ms`` and, next to it, ``port_wait_timeout_ms`` (a
    third of it), both uint32: the pair is looked for as it is set for 1 s and for 30 s."""
    data = port.read_bytes()
    return {ms for ms in (1000, 30000) if struct.pack("<II", ms, ms // 3) in data}
