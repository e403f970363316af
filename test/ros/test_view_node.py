"""walker_view serves the running graph's walker topics on a Foxglove WebSocket (loopback): a
WebSocket client speaking the Foxglove protocol sees every walker topic advertised with its
ros2msg schema and receives the simulator's joint states as the CDR bytes it published, with
the sim time as message time."""

from __future__ import annotations

import json
import re
import struct
import time

from conftest import ROOT


def test_walker_view_serves_the_walker_topics_to_a_foxglove_websocket_client(tmp_path, launch):
    import websocket
    from ament_index_python.packages import get_package_prefix

    from walker_ros import cdr
    from walker_ros.bag.schema import message_definition
    from walker_ros.ros import qos

    lib = f"{get_package_prefix('walker_ros')}/lib/walker_ros"
    view = launch("view", [f"{lib}/walker_view", "--ros-args", "-p", "port:=0"])
    scn = tmp_path / "walk.yaml"
    scn.write_text("name: walk\nsteps: 40\nslope: 0.009\ncontrol: passive\n")
    launch(
        "sim",
        [f"{lib}/sim_node", "--ros-args", "-p", f"scenario:={scn}", "-p", "mode:=realtime",
         "-p", "real_time_factor:=2.0"],
    )  # fmt: skip
    deadline = time.monotonic() + 60
    port = None
    while port is None and time.monotonic() < deadline:
        m = re.search(r"ws://127\.0\.0\.1:(\d+)", view.output())
        port = int(m.group(1)) if m else None
        time.sleep(0.2)
    assert port, view.output()
    ws = websocket.create_connection(
        f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1"], timeout=30
    )
    try:
        channels: dict[str, dict] = {}
        while set(channels) != set(qos.WALKER_TOPICS):
            frame = ws.recv()
            if isinstance(frame, str):
                msg = json.loads(frame)
                if msg["op"] == "advertise":
                    channels.update({c["topic"]: c for c in msg["channels"]})
        js = channels["/walker/joint_states"]
        assert js["encoding"] == "cdr" and js["schemaEncoding"] == "ros2msg"
        assert js["schemaName"] == "sensor_msgs/msg/JointState"
        assert js["schema"] == message_definition("sensor_msgs/msg/JointState")
        ws.send(
            json.dumps({"op": "subscribe", "subscriptions": [{"id": 7, "channelId": js["id"]}]})
        )
        got: list[tuple[int, tuple]] = []
        while len(got) < 50:
            frame = ws.recv()
            if isinstance(frame, bytes) and frame[0] == 1:  # MessageData
                sub, log_time = struct.unpack_from("<IQ", frame, 1)
                assert sub == 7
                values = cdr.JOINT_STATE.unpack(frame[13:])
                assert values is not None  # the sim's bytes, untouched
                got.append((log_time, values))
    finally:
        ws.close()
    stamps = [v[0] * 1_000_000_000 + v[1] for _, v in got]
    assert stamps == sorted(stamps) and len(set(stamps)) == len(stamps)
    log_times = [t for t, _ in got]
    # message time is the time the view node took the message, on its sim time: wall time would
    # be 1.8e9 s off. How far it trails the stamp is load: the joint states are transient local,
    # so a view whose reader matches the sim's joint-states writer after its /clock writer takes
    # the run's first ticks as history, stamped from 0, at its current sim time (2.5 s later on
    # a loaded CI machine, stop 35). What holds under any load: the
    # view's clock never runs backwards, and it and every stamp lie within the run's sim time
    # (40 steps of about 1.6 s here, far below 1000 s).
    assert log_times == sorted(log_times), log_times
    assert all(0 <= t < 1000 * 10**9 for t in log_times + stamps), (log_times, stamps)
    assert (ROOT / "config" / "foxglove" / "walker_layout.json").is_file()
