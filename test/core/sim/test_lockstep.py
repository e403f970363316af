"""The simulator's protocol (lockstep and realtime) in process: answers matched to what was asked,
the passive fallback on timeouts, re-sent joint states, recorder pacing, disturbances, resets."""

from __future__ import annotations

import math
from typing import ClassVar

import pytest

from walker_ros.core.sim.closed_loop import LoopConfig, initial_simulator, run_scenario
from walker_ros.core.sim.hybrid_sim import FallEvent, Phase
from walker_ros.core.sim.lockstep import (
    APPLIED,
    DONE,
    DROPPED,
    EXIT_FELL,
    REFUSED,
    SCHEDULED,
    WAIT_COMMAND,
    WAIT_PUSH_OFF,
    WAIT_RECORDER,
    WAIT_TORQUE,
    DisturbanceOutcome,
    Finished,
    MidStanceOut,
    Note,
    ProtocolParams,
    Rejected,
    Resend,
    SimProtocol,
    TickOut,
)
from walker_ros.core.sim.runner import ContactReport, SimRunner, StrikeReport
from walker_ros.core.sim.scenario import parse_scenario
from walker_ros.core.sim.sensors import SensorModel

SCN = {"steps": 6, "lambda": 0.5, "slope": 0.009, "reference": "fixed"}


class FakeClock:
    def __init__(self) -> None:
        self.now = 100.0

    def __call__(self) -> float:
        return self.now


def _protocol(scenario=None, **params):
    scn = parse_scenario(scenario or SCN)
    cfg = LoopConfig()
    out: list = []
    clock = FakeClock()
    proto = SimProtocol(
        SimRunner(initial_simulator(scn, cfg), SensorModel(), cfg.tick),
        ProtocolParams(
            **{"steps": scn.steps, "controlled": True, "swing_planner": scn.swing_planner, **params}
        ),
        out.append,
        clock,
    )
    return proto, out, clock


def _of(out, kind):
    return [o for o in out if isinstance(o, kind)]


def test_lockstep_waits_for_the_command_then_for_each_torque():
    proto, out, _ = _protocol()
    proto.start()
    assert proto.waiting == WAIT_COMMAND and isinstance(out[-1], MidStanceOut)
    proto.step_command(0, 0.0)
    assert proto.waiting == WAIT_TORQUE and isinstance(out[-1], TickOut)
    tick = out[-1].request.tick
    t0 = proto.runner.sim.time
    proto.torque_answer(tick, 0, True, 0.1)
    assert proto.tau == 0.1 and proto.runner.sim.time > t0
    assert proto.waiting == WAIT_TORQUE and out[-1].request.tick == tick + 1
    assert out[-1].previous_tau == 0.1  # the joint state carries the torque of the tick before


@pytest.mark.parametrize(
    ("tick_offset", "step", "active", "counter"),
    [
        (-1, 0, True, "old torque answers"),
        (0, 1, True, "stale torque answers"),
        (0, 0, False, "stale torque answers"),
    ],
)
def test_answers_for_another_tick_or_plan_are_counted_and_ignored(
    tick_offset, step, active, counter
):
    proto, out, _ = _protocol()
    proto.start()
    proto.step_command(0, 0.0)
    req = out[-1].request
    time_before = proto.runner.sim.time
    proto.torque_answer(req.tick + tick_offset, step, active, 0.3)
    assert proto.counters[counter] == 1
    assert proto.waiting == WAIT_TORQUE and proto.runner.sim.time == time_before
    proto.torque_answer(req.tick, 0, True, 0.3)  # the right answer is still taken
    assert proto.runner.sim.time > time_before


def test_a_command_for_another_step_is_old():
    proto, _, _ = _protocol()
    proto.start()
    proto.step_command(3, 0.0)
    assert proto.counters["old step commands"] == 1 and proto.waiting == WAIT_COMMAND


@pytest.mark.parametrize("effort", [math.nan, math.inf, 1e3])
def test_unusable_torques_are_rejected(effort):
    proto, _, _ = _protocol(max_hip_torque=100.0)
    proto.start()
    proto.step_command(0, 0.0)
    with pytest.raises(Rejected, match="hip torque"):
        proto.torque_answer(0, 0, True, effort)
    assert proto.waiting == WAIT_TORQUE


def test_an_overdue_torque_is_asked_again_then_the_step_goes_passive_until_the_next_mid_stance():
    proto, out, clock = _protocol(command_timeout_s=2.0, reask_s=0.5)
    proto.start()
    proto.step_command(0, 0.2)
    tick = out[-1].request.tick
    clock.now += 0.6
    proto.check_timeouts()
    assert _of(out, Resend) == [Resend(tick)] and proto.counters["joint states re-sent"] == 1
    assert proto.waiting == WAIT_TORQUE
    clock.now += 2.0
    out.clear()
    proto.check_timeouts()
    notes = _of(out, Note)
    assert notes and notes[0].level == "warn" and "fallback" in notes[0].text
    assert notes[0].status is not None and notes[0].status[0] == "warn"
    assert proto.degraded == {WAIT_TORQUE} and proto.counters["torque timeouts"] == 1
    # the rest of step 0 ran passive (zero torque, the push-off dropped) up to mid-stance 1
    assert proto.waiting == WAIT_COMMAND and proto.last_mid_step == 1
    strikes = [o for o in out if type(o).__name__ == "StrikeReport"]
    assert len(strikes) == 1 and strikes[0].event.push_off == 0.0
    assert all(t.previous_tau == 0.0 for t in _of(out, TickOut)[1:])
    # control is tried again at step 1 and resumes with the first answer
    out.clear()
    proto.step_command(1, 0.0)
    assert proto.waiting == WAIT_TORQUE
    proto.torque_answer(out[-1].request.tick, 1, True, 0.05)
    back = [n for n in _of(out, Note) if "back" in n.text]
    assert back and back[0].status == ("info", "normal control") and not proto.degraded


def test_no_timeout_when_the_limit_is_zero():
    proto, out, clock = _protocol(command_timeout_s=0.0)
    proto.start()
    clock.now += 1e6
    proto.check_timeouts()
    assert proto.waiting == WAIT_COMMAND and not _of(out, Note)


def test_the_recorder_paces_the_lockstep_simulation():
    scn = {**SCN, "control": "passive"}
    proto, out, clock = _protocol(scn, controlled=False, recorder_lag_ticks=40)
    proto.start()
    assert proto.waiting == WAIT_RECORDER
    assert proto.runner.next_tick == 41 and proto.counters["waits for the recorder"] == 1
    proto.recorded(10)  # still more than half the lag behind: keep waiting
    assert proto.waiting == WAIT_RECORDER
    proto.recorded(25)
    assert proto.waiting == WAIT_RECORDER and proto.runner.next_tick == 66
    clock.now += 6.0  # no progress for longer than recorder_timeout_s: walk on, say so
    proto.check_timeouts()
    assert any("no progress" in n.text for n in _of(out, Note))
    assert proto.counters["recorder stalls"] == 1
    for _ in range(100000):  # ... in windows of the lag, one per check, until the run ends
        if proto.waiting == DONE:
            break
        assert proto.waiting == WAIT_RECORDER
        before = proto.runner.next_tick
        proto.check_timeouts()
        assert proto.runner.next_tick - before <= 41 or proto.waiting == DONE
    assert proto.waiting == DONE and isinstance(out[-1], Finished) and out[-1].code == 0
    assert proto.counters["recorder stalls"] == 1


def test_the_simulation_paces_on_a_stalled_recorder_again_once_it_makes_progress():
    scn = {**SCN, "control": "passive", "steps": 40}
    proto, out, clock = _protocol(scn, controlled=False, recorder_lag_ticks=40)
    proto.start()
    proto.recorded(20)
    clock.now += 6.0
    proto.check_timeouts()  # stalled at tick 20: walk on in windows
    for _ in range(5):
        proto.check_timeouts()
    assert proto.waiting == WAIT_RECORDER and proto.runner.next_tick > 200
    ahead = proto.runner.next_tick
    proto.recorded(21)  # progress: paced again, so it waits until the recorder catches up
    assert any("progress again" in n.text for n in _of(out, Note))
    assert proto.waiting == WAIT_RECORDER and proto.runner.next_tick == ahead
    for _ in range(3):  # slow progress, each report within recorder_timeout_s of the last
        clock.now += 4.0
        proto.recorded(proto.recorded_tick + 1)
        proto.check_timeouts()
        assert proto.waiting == WAIT_RECORDER and proto.runner.next_tick == ahead
    proto.recorded(ahead - 10)  # caught up: it walks the next window
    assert proto.runner.next_tick == ahead - 10 + 41
    assert proto.counters["recorder stalls"] == 1


def test_time_blocked_outside_the_protocol_counts_as_time_without_recorder_progress():
    """The node blocks in its publish (DDS acknowledgement waits, up to 3 s) while a stopped
    recorder is silent: recorder_timeout_s runs from the recorder's last progress, not from the
    moment the lag reached recorder_lag_ticks (CI: a recorder stopped for 8 s was never declared
    stalled, as 3 s of ack waits + 5 s of waiting outlasted the stop)."""
    scn = {**SCN, "control": "passive"}
    proto, out, clock = _protocol(scn, controlled=False, recorder_lag_ticks=40)
    blocked = []

    def emit(o):
        out.append(o)
        if isinstance(o, TickOut) and o.request.tick == 60 and not blocked:
            blocked.append(o.request.tick)
            clock.now += 3.0  # the shell waited for acknowledgements the recorder never sent

    proto.emit = emit
    proto.start()
    proto.recorded(30)  # progress at t = 0; then silence
    assert proto.waiting == WAIT_RECORDER and blocked == [60]
    clock.now += 2.5  # 5.5 s since the last progress, 2.5 s of them in the wait
    proto.check_timeouts()
    assert proto.counters["recorder stalls"] == 1
    assert any("no progress" in n.text for n in _of(out, Note))


def test_a_recorder_that_caught_up_during_a_pause_is_not_timed_from_its_last_report():
    """A recorder that has every tick reports no progress because there is nothing to record:
    after a 10 s pause of the controller its timeout counts from the first tick it lacks, not
    from its last report."""
    proto, out, clock = _protocol(recorder_lag_ticks=40)
    proto.start()
    proto.step_command(0, 0.0)

    def answer_until_the_recorder_wait():
        for _ in range(200):
            if proto.waiting != WAIT_TORQUE:
                break
            proto.torque_answer(out[-1].request.tick, 0, True, 0.0)
        assert proto.waiting == WAIT_RECORDER

    answer_until_the_recorder_wait()
    proto.recorded(proto.runner.next_tick - 1)  # at t = 0 it has every tick
    assert proto.waiting == WAIT_TORQUE
    clock.now += 0.5
    proto.recorded(_of(out, TickOut)[-1].request.tick)  # its timer reports the awaited tick
    clock.now += 9.5  # the controller is slow to answer; the recorder has nothing to do
    answer_until_the_recorder_wait()
    clock.now += 1.0  # the recorder has lacked ticks for 1 s, not 11 s
    proto.check_timeouts()
    assert proto.counters["recorder stalls"] == 0 and proto.waiting == WAIT_RECORDER
    clock.now += 4.5  # now 5.5 s without the progress it owes
    proto.check_timeouts()
    assert proto.counters["recorder stalls"] == 1


@pytest.mark.parametrize(
    ("impulse", "at_step", "step", "why"),
    [
        (math.nan, True, 3, "max_impulse"),
        (0.9, True, 3, "max_impulse"),
        (0.01, True, 0, "already passed"),
    ],
)
def test_unusable_disturbances_are_rejected(impulse, at_step, step, why):
    proto, _, _ = _protocol(max_impulse=0.5)
    proto.start()
    with pytest.raises(Rejected, match=why):
        proto.disturbance(impulse, at_step, step)
    assert proto.counters["disturbances applied"] == 0


def _walk_passively_answered(proto, out, until_step: int) -> None:
    """Answer every torque with 0 and every command with no push-off until ``until_step``."""
    while proto.waiting is not None and proto.waiting != DONE:
        if proto.last_mid_step >= until_step:
            return
        if proto.waiting == WAIT_COMMAND:
            proto.step_command(proto.last_mid_step, 0.0)
        else:
            req = _of(out, TickOut)[-1].request
            sim = proto.runner.sim
            proto.torque_answer(req.tick, sim.step, sim.phase is Phase.TO_STRIKE, 0.0)


def test_every_disturbance_request_gets_its_outcome():
    proto, out, _ = _protocol(max_impulse=0.5)
    proto.start()
    with pytest.raises(Rejected, match="max_impulse"):
        proto.disturbance(0.9, False, 0, request_id=7)
    refused = _of(out, DisturbanceOutcome)[-1]
    assert (refused.request_id, refused.status, refused.impulse) == (7, REFUSED, 0.9)
    assert "max_impulse" in refused.reason
    proto.disturbance(0.02, True, 2, request_id=8)
    assert _of(out, DisturbanceOutcome)[-1].status == SCHEDULED
    with pytest.raises(Rejected, match="after the run's last step"):
        proto.disturbance(0.01, True, 99, request_id=10)  # beyond the run's 6 steps
    beyond = _of(out, DisturbanceOutcome)[-1]
    assert (beyond.request_id, beyond.status, beyond.step) == (10, REFUSED, 99)
    _walk_passively_answered(proto, out, 1)
    t_now = proto.runner.sim.time
    step_now = proto.runner.sim.step
    proto.disturbance(-0.005, False, 0, request_id=9)
    now = _of(out, DisturbanceOutcome)[-1]
    assert (now.request_id, now.status, now.at_step) == (9, APPLIED, False)
    assert now.time == t_now and now.step == step_now == 1
    _walk_passively_answered(proto, out, 6)
    applied = [o for o in _of(out, DisturbanceOutcome) if o.request_id == 8]
    assert [o.status for o in applied] == [SCHEDULED, APPLIED]
    mid2 = next(m for m in _of(out, MidStanceOut) if m.report.event.step == 2)
    assert applied[1].time == mid2.report.event.time and applied[1].step == 2
    assert mid2.report.event.impulse_applied == 0.02
    assert proto.waiting == DONE


def test_a_push_still_scheduled_when_the_run_ends_is_dropped():
    scn = {**SCN, "control": "passive", "disturbances": [{"step": 1, "impulse": -0.09}]}
    proto, out, _ = _protocol(scn, controlled=False)
    proto.runner.sim.pending_step_impulses.clear()  # given as requests below instead
    proto.disturbance(-0.09, True, 1, request_id=1)  # throws the walker back at mid-stance 1
    proto.disturbance(0.01, True, 4, request_id=2)
    proto.start()
    assert _of(out, FallEvent) and proto.waiting == DONE
    dropped = [o for o in _of(out, DisturbanceOutcome) if o.request_id == 2]
    assert [o.status for o in dropped] == [SCHEDULED, DROPPED] and dropped[1].reason


def test_a_disturbance_at_a_step_is_applied_at_its_mid_stance():
    proto, out, _ = _protocol()
    proto.start()
    proto.disturbance(0.02, True, 1)
    proto.step_command(0, 0.0)
    while proto.waiting == WAIT_TORQUE:
        req = out[-1].request
        sim = proto.runner.sim
        proto.torque_answer(req.tick, sim.step, sim.phase is Phase.TO_STRIKE, 0.0)
    mids = _of(out, MidStanceOut)
    assert mids[-1].report.event.step == 1 and mids[-1].report.event.impulse_applied == 0.02


def _walk_to_mid_stance(proto, out, step):
    """Answer every torque and command (zero torque, no push-off) until mid-stance ``step``."""
    while proto.last_mid_step < step and proto.waiting != DONE:
        if proto.waiting == WAIT_COMMAND:
            proto.step_command(proto.last_mid_step, 0.0)
        else:
            req = out[-1].request
            sim = proto.runner.sim
            proto.torque_answer(req.tick, sim.step, sim.phase is Phase.TO_STRIKE, 0.0)
    return _of(out, MidStanceOut)[-1].report.event


def test_max_impulse_bounds_the_total_of_one_step_not_each_message():
    """Four pushes of 0.5 at one step summed to 2.0; now the budget of a step is max_impulse."""
    proto, out, _ = _protocol(max_impulse=0.5)
    proto.start()
    proto.disturbance(0.5, True, 2)
    for _ in range(3):
        with pytest.raises(Rejected, match=r"total \|impulse\| at step 2 1, over 0.5"):
            proto.disturbance(0.5, True, 2)
    proto.disturbance(-0.01, True, 3)  # another step has its own budget
    proto.disturbance(0.49, True, 3)
    with pytest.raises(Rejected, match="a bound per step"):
        proto.disturbance(-0.01, True, 3)  # magnitudes add up: a pull does not refund a push
    assert proto.counters["disturbances applied"] == 3
    assert _walk_to_mid_stance(proto, out, 2).impulse_applied == 0.5


def test_many_small_pushes_add_up_to_the_budget_exactly():
    proto, out, _ = _protocol(max_impulse=0.5)
    proto.start()
    for _ in range(500):
        proto.disturbance(0.001, True, 1)
    with pytest.raises(Rejected, match="a bound per step"):
        proto.disturbance(0.001, True, 1)
    event = _walk_to_mid_stance(proto, out, 1)
    assert event.impulse_applied == pytest.approx(0.5, abs=1e-12)


def test_a_push_now_counts_against_the_step_in_progress():
    proto, _, _ = _protocol(max_impulse=0.05)
    proto.start()  # at mid-stance 0, waiting for its command
    assert proto.runner.sim.step == 0
    proto.disturbance(0.03, False, 0)
    with pytest.raises(Rejected, match=r"at step 0 0\.06, over 0\.05"):
        proto.disturbance(0.03, False, 0)
    proto.disturbance(0.03, True, 1)  # the next step's budget is untouched


@pytest.mark.parametrize(
    ("step", "why"),
    [
        (2**32 - 1, r"after the run's last step \(6\)"),
        (7, "after the run's last step"),
    ],
)
def test_a_step_after_the_run_is_rejected(step, why):
    """A disturbance at step 2^32 - 1 used to be 'applied' (it never happened)."""
    proto, _, _ = _protocol()
    proto.start()
    with pytest.raises(Rejected, match=why):
        proto.disturbance(0.01, True, step)
    proto.disturbance(0.01, True, 6)  # the last mid-stance is still ahead
    assert proto.counters["disturbances applied"] == 1


def test_a_step_too_far_ahead_is_rejected():
    proto, _, _ = _protocol({**SCN, "steps": 500}, max_steps_ahead=100)
    proto.start()
    proto.disturbance(0.01, True, 100)
    with pytest.raises(Rejected, match=r"101 steps ahead .* at most 100 \(max_steps_ahead\)"):
        proto.disturbance(0.01, True, 101)


def test_the_protocols_exit_codes_are_the_packages():
    from walker_ros import exit_codes
    from walker_ros.core.sim.lockstep import EXIT_DONE

    assert (EXIT_DONE, EXIT_FELL) == (exit_codes.OK, exit_codes.FELL)


def test_a_fall_ends_the_run_or_resets_to_the_next_mid_stance():
    scn = {**SCN, "control": "passive", "disturbances": [{"step": 1, "impulse": -0.09}]}
    proto, out, _ = _protocol(scn, controlled=False)
    proto.start()
    assert _of(out, FallEvent) and out[-1] == Finished(EXIT_FELL, _of(out, Note)[0].text)
    proto, out, _ = _protocol(scn, controlled=False, on_fall="reset")
    proto.start()
    fall = _of(out, FallEvent)[0]
    assert fall.step == 1 and proto.counters["falls"] == 1
    steps = [m.report.event.step for m in _of(out, MidStanceOut)]
    # the pull at mid-stance 1 throws the walker back before that mid-stance is reported; it
    # starts again, upright in the gait of the slope, at mid-stance 2
    assert steps == [0, 2, 3, 4, 5, 6]
    assert out[-1] == Finished(0, "done")
    with pytest.raises(Rejected, match="ended"):
        proto.disturbance(0.01, False, 0)


def test_realtime_holds_the_latest_torque_and_counts_late_ticks_and_commands():
    proto, out, _ = _protocol(realtime=True)
    proto.start()
    assert proto.waiting is None  # realtime never waits
    proto.realtime_tick()  # tick 0 starts
    proto.realtime_tick()  # no torque came for it: late, zero held
    assert proto.late_ticks == 1
    tick = out[-1].request.tick
    proto.torque_answer(tick, 0, True, 0.2)
    proto.realtime_tick()
    assert proto.late_ticks == 1 and proto.tau == 0.2
    proto.step_command(5, 0.1)
    assert proto.late_commands == 1


def test_the_in_process_loop_fails_loudly_if_the_protocol_ignores_its_answer(monkeypatch):
    from walker_ros.core.control.swing_control import SwingController

    # a swing controller that never hears of the strike answers with a stale tag afterwards
    monkeypatch.setattr(SwingController, "on_strike", lambda self, time=None: None)
    with pytest.raises(RuntimeError, match="not taken"):
        run_scenario(parse_scenario(SCN))


# -- the push-off chosen at contact (push_off_at_contact) ------------------------------------------
def _walk_to_contact(proto, out):
    """Answer every torque request with zero torque (a passive swing) until a contact waits."""
    sim = proto.runner.sim
    while proto.waiting == WAIT_TORQUE:
        req = [o for o in out if isinstance(o, TickOut)][-1].request
        proto.torque_answer(req.tick, sim.step, sim.phase is Phase.TO_STRIKE, 0.0)
    return [o for o in out if isinstance(o, ContactReport)]


def test_lockstep_waits_at_the_contact_for_its_push_off_then_applies_the_impact_with_it():
    proto, out, _ = _protocol(push_off_at_contact=True)
    proto.start()
    proto.step_command(0, 0.0)
    contacts = _walk_to_contact(proto, out)
    assert proto.waiting == WAIT_PUSH_OFF and len(contacts) == 1
    c = contacts[0]
    sim = proto.runner.sim
    assert sim.phase is Phase.AT_CONTACT and c.event.step == 0 and sim.time == c.event.time
    assert c.phi_measured == c.event.before.phi  # no sensor noise here
    assert c.theta_dot_measured == c.event.before.theta_dot
    assert not _of(out, StrikeReport)  # the impact has not happened
    proto.push_off_answer(0, 0.07)
    strike = _of(out, StrikeReport)[-1]
    assert strike.event.push_off == 0.07 and strike.event.before == c.event.before
    assert strike.phi_measured == c.phi_measured  # measured once, at the contact
    assert proto.waiting == WAIT_TORQUE and sim.phase is Phase.TO_MID_STANCE


@pytest.mark.parametrize("push_off", [math.nan, -0.01, 0.7])
def test_unusable_push_off_answers_are_rejected(push_off):
    proto, out, _ = _protocol(push_off_at_contact=True, push_off_max=0.6)
    proto.start()
    proto.step_command(0, 0.0)
    _walk_to_contact(proto, out)
    with pytest.raises(Rejected, match="push-off"):
        proto.push_off_answer(0, push_off)
    assert proto.waiting == WAIT_PUSH_OFF


def test_a_push_off_answer_for_another_step_or_out_of_turn_is_old():
    proto, out, _ = _protocol(push_off_at_contact=True)
    proto.start()
    proto.push_off_answer(0, 0.1)  # no contact waits
    proto.step_command(0, 0.0)
    _walk_to_contact(proto, out)
    proto.push_off_answer(1, 0.1)
    assert proto.counters["old push-off answers"] == 2 and proto.waiting == WAIT_PUSH_OFF


def test_a_missing_push_off_answer_falls_back_to_the_mid_stance_commands():
    proto, out, clock = _protocol(push_off_at_contact=True, command_timeout_s=2.0)
    proto.start()
    proto.step_command(0, 0.002)  # small: the zero-torque swings of this test still land
    _walk_to_contact(proto, out)
    clock.now += 1.0
    proto.check_timeouts()
    assert proto.waiting == WAIT_PUSH_OFF  # not yet
    clock.now += 1.5
    proto.check_timeouts()
    assert proto.counters["push_off timeouts"] == 1 and "push_off" in proto.degraded
    assert _of(out, StrikeReport)[-1].event.push_off == 0.002
    assert any("fallback" in n.text for n in _of(out, Note))
    # the next contact's answer is taken and ends the fallback
    _walk_to_contact(proto, out)
    assert proto.waiting == WAIT_COMMAND
    proto.step_command(1, 0.0)
    _walk_to_contact(proto, out)
    proto.push_off_answer(1, 0.02)
    assert _of(out, StrikeReport)[-1].event.push_off == 0.02 and not proto.degraded


def test_realtime_takes_the_mid_stance_push_off_at_the_contact_and_counts_late_answers():
    proto, out, _ = _protocol(push_off_at_contact=True, realtime=True)
    proto.start()
    proto.realtime_tick()
    proto.step_command(0, 0.04)
    while not _of(out, StrikeReport):
        proto.realtime_tick()
    assert len(_of(out, ContactReport)) == 1 and proto.waiting is None
    assert _of(out, StrikeReport)[0].event.push_off == 0.04
    proto.push_off_answer(0, 0.1)
    assert proto.late_push_offs == 1


def test_pausing_at_the_contact_changes_nothing_but_the_push_off():
    # On unchanged ground the contact law keeps the command's push-off: the paused run is the
    # unpaused one, tick for tick, bit for bit.
    ticks = {}
    for timing in ("mid_stance", "contact"):
        seen: list = []
        scn = parse_scenario({**SCN, "steps": 8, "reference": "eq21", "push_off": timing,
                              "disturbances": [{"step": 2, "impulse": 0.02}]})  # fmt: skip
        run_scenario(scn, on_tick=lambda n, t, s, tau, seen=seen: seen.append((n, t, s, tau)))
        ticks[timing] = seen
    assert len(ticks["contact"]) > 1000 and ticks["contact"] == ticks["mid_stance"]


def test_a_controller_gets_longer_for_its_first_answer_then_command_timeout_s():
    """A graph started node by node may still be matching its topics when the walk starts: the
    first wait for each controller lasts up to first_answer_timeout_s, later ones
    command_timeout_s."""
    proto, out, clock = _protocol(command_timeout_s=2.0, first_answer_timeout_s=30.0)
    proto.start()
    assert proto.waiting == WAIT_COMMAND
    clock.now += 5.0
    proto.check_timeouts()
    assert proto.waiting == WAIT_COMMAND and not proto.degraded  # still waiting: first answer
    proto.step_command(0, 0.0)
    req = _of(out, TickOut)[-1].request
    clock.now += 29.0
    proto.check_timeouts()
    assert proto.waiting == WAIT_TORQUE and not proto.degraded
    sim = proto.runner.sim
    proto.torque_answer(req.tick, sim.step, sim.phase is Phase.TO_STRIKE, 0.0)
    assert proto.waiting == WAIT_TORQUE  # the next tick
    clock.now += 2.5  # the controller has answered before: command_timeout_s applies
    proto.check_timeouts()
    assert "torque" in proto.degraded


# -- realtime: a late tick takes the plan's torque -------------------------------------------------
def _realtime_step(late, hold_instead=False, steps=3, extra=None):
    """Walk realtime from mid-stance 0 to the strike of step 0 with the in-process swing
    controller (of the scenario's ``swing_planner``) answering each tick, except the ticks
    ``late(tick)`` says are late. With
    ``hold_instead`` those ticks are answered (on time) with the previous answer instead - the
    rule of holding the latest torque. Returns (|phi at strike - commanded|, the largest
    |phi - phi_des| over the swing, ticks late, the protocol, its outputs)."""
    from walker_ros.core.control.swing_control import SwingController, SwingControlParams

    scn = {**SCN, "steps": steps, "push_off": "mid_stance", **(extra or {})}
    parsed = parse_scenario(scn)
    rows = run_scenario(parsed).rows  # the lockstep run's command for step 0
    phi_cmd, push_off = rows[0].phi_command, rows[0].push_off_planned
    proto, out, _ = _protocol(scn, realtime=True)
    proto.start()
    mid = _of(out, MidStanceOut)[0].report
    inputs = (phi_cmd, mid.measured.theta_dot, 0.009)
    proto.step_command(0, push_off, inputs)
    swing = SwingController(SwingControlParams(planner=parsed.swing_planner))
    plan = swing.plan_step(0, *inputs, mid.event.time, mid.measured.phi, mid.measured.phi_dot)
    sim = proto.runner.sim
    previous, worst, n_late = 0.0, 0.0, 0
    for _ in range(5000):
        if _of(out, StrikeReport) or proto.waiting == DONE:
            break
        proto.realtime_tick()
        req = _of(out, TickOut)[-1].request
        if sim.phase is not Phase.TO_STRIKE or sim.step != 0:
            continue
        phi_des = plan.reference(req.time - mid.event.time, req.state.theta, req.state.theta_dot)[0]
        worst = max(worst, abs(req.state.phi - phi_des))
        tau = swing.torque(req.time, proto.runner.dt, req.measured)
        if late(req.tick):
            n_late += 1
            if not hold_instead:
                continue
            tau = previous
        proto.torque_answer(req.tick, 0, True, tau)
        previous = tau
    assert _of(out, StrikeReport), "no strike"
    strike = _of(out, StrikeReport)[0].event
    return abs(strike.before.phi - phi_cmd), worst, n_late, proto, out


PLANNERS = ("clearance", "cubic")  # swing_constraint.PLANNERS: each walker's late-tick rule


@pytest.mark.parametrize("planner", PLANNERS)
def test_a_late_tick_applies_the_feed_forward_of_the_plan_the_controller_holds(planner):
    from walker_ros.core.control.swing_control import feedforward_torque, make_plan

    extra = {"swing_planner": planner}
    _, _, n_late, proto, _ = _realtime_step(lambda tick: tick % 3 == 0, extra=extra)
    assert n_late > 20 and proto.late_ticks >= n_late
    phi_cmd = proto.rt_plan[2].phi_strike
    # a tick with no answer: the plan's feed-forward at this tick and the measured state
    proto2, out2, _ = _protocol({**SCN, "push_off": "mid_stance", **extra}, realtime=True)
    proto2.start()
    m0 = _of(out2, MidStanceOut)[0].report
    plan = make_plan(planner, 0, m0.measured.phi, m0.measured.phi_dot, phi_cmd,
                     m0.measured.theta_dot, 0.009)  # fmt: skip
    proto2.step_command(0, 0.0, (phi_cmd, m0.measured.theta_dot, 0.009))
    for _ in range(5):
        proto2.realtime_tick()
    req = _of(out2, TickOut)[-1].request
    proto2.realtime_tick()  # its answer never came
    expect = feedforward_torque(
        plan, req.time - m0.event.time, proto2.runner.dt, req.measured.theta,
        req.measured.theta_dot, 0.009,
    )  # fmt: skip
    assert proto2.tau == expect and expect != 0.0
    # no plan for the step (no command yet) or after its strike: zero, the passive swing
    proto3, _, _ = _protocol({**SCN, "push_off": "mid_stance", **extra}, realtime=True)
    proto3.start()
    proto3.realtime_tick()
    proto3.realtime_tick()
    assert proto3.tau == 0.0 and proto3.late_ticks == 1


@pytest.mark.parametrize("planner", PLANNERS)
def test_late_ticks_are_counted_per_step_in_the_next_mid_stance(planner):
    _, _, n_late, proto, out = _realtime_step(
        lambda tick: tick % 4 == 1, steps=3, extra={"swing_planner": planner}
    )
    while len(_of(out, MidStanceOut)) < 2:
        proto.realtime_tick()
    mids = _of(out, MidStanceOut)
    assert mids[0].late_ticks_last_step == 0
    # every tick of step 0 after the strike went unanswered too (the loop stopped answering)
    after = mids[1].late_ticks_last_step - n_late
    assert n_late > 0 and after >= 0 and proto.late_ticks == mids[1].late_ticks_last_step


def test_late_ticks_just_after_a_mid_stance_or_strike_are_counted_apart():
    """Where late ticks come from (make bench): those within LATE_AFTER_EVENT_TICKS after a
    mid-stance or a strike, when the step's handlers run, are counted apart."""
    from walker_ros.core.sim.lockstep import LATE_AFTER_EVENT_TICKS as W

    # late only mid-swing, far from mid-stance 0 and the strike: none is after an event
    _, _, n_late, proto, _ = _realtime_step(lambda tick: tick in (30, 50, 70))
    assert n_late == 3 and proto.late_ticks == 3 and proto.late_ticks_after_event == 0
    # the first ticks after mid-stance 0, then every tick after the strike goes unanswered
    _, _, n_late, proto, out = _realtime_step(lambda tick: 1 <= tick <= 3)
    assert n_late == 3 and proto.late_ticks_after_event == 3
    strike_tick = proto.event_tick
    for _ in range(3 * W):
        proto.realtime_tick()
    last = _of(out, TickOut)[-1].request.tick
    assert last - strike_tick > W  # the walk went on past the window, unanswered
    assert proto.late_ticks == n_late + (last - strike_tick)  # each tick since the strike
    assert proto.late_ticks_after_event == 3 + W + 1


PUSHED = {"disturbances": [{"step": 0, "impulse": 0.02}]}  # off the gait: the swing must work


@pytest.mark.parametrize("planner", PLANNERS)
@pytest.mark.parametrize("every", [2, 3, 5])
def test_a_late_tick_is_never_worse_than_holding_the_latest_torque(every, planner):
    extra = {**PUSHED, "swing_planner": planner}
    exact, worst_on_time, _, _, _ = _realtime_step(lambda tick: False, extra=extra)
    ff, worst_ff, n, _, _ = _realtime_step(lambda tick: tick % every == 0, extra=extra)
    held, worst_held, _, _, _ = _realtime_step(
        lambda tick: tick % every == 0, hold_instead=True, extra=extra
    )
    assert n > 10
    assert exact < 1e-9  # every answer on time: the strike aim hits the command
    # the swing stays on its plan: what the late ticks add to the tracking error of the answers
    # on time (the held torque per tick leaves one: ~1e-6 on the cubic, ~4e-6 on the clearance
    # constraint, whose phi_des'' moves with the stance state) is a small part of what holding adds
    added_ff, added_held = worst_ff - worst_on_time, worst_held - worst_on_time
    assert added_held > 5e-6 and added_ff < 0.1 * added_held, (worst_on_time, worst_ff, worst_held)
    assert ff <= held + 1e-12 and ff < 1e-9, (ff, held)  # and the strike aim is kept


@pytest.mark.parametrize("planner", PLANNERS)
def test_a_controller_that_never_answers_leaves_the_swing_on_its_plan_by_feed_forward(planner):
    extra = {**PUSHED, "swing_planner": planner}
    ff, worst_ff, n, _, _ = _realtime_step(lambda tick: True, extra=extra)
    held, worst_held, _, _, _ = _realtime_step(lambda tick: True, hold_instead=True, extra=extra)
    assert n > 50  # every tick late: the latest torque held is zero (the passive swing)
    assert ff < 1e-3 * held and worst_ff < 1e-3 * worst_held, (ff, held, worst_ff, worst_held)


class _SwingDiesAt(SimProtocol):
    """The in-process loop's protocol with a swing controller that stops answering at a tick:
    that tick's torque times out (the clock jumps past ``command_timeout_s``); the controller
    answers again from the next tick on (restarted at once)."""

    kill_tick: int | None = None
    notes: ClassVar[list[str]] = []

    def torque_answer(self, tick, step, swing_active, effort):
        if self.kill_tick is not None and tick >= self.kill_tick:
            type(self).kill_tick = None
            real = self.clock
            self.clock = lambda: real() + 1e6
            self.check_timeouts()
            self.clock = real
            return
        super().torque_answer(tick, step, swing_active, effort)


@pytest.mark.parametrize("planner", PLANNERS)
def test_a_swing_controller_lost_at_any_phase_of_a_step_leaves_the_step_on_its_plan(
    planner, monkeypatch
):
    """Killed at any tick of a step (every fourth from mid-stance to mid-stance), the rest of
    the step goes on the plan's feed-forward: no fall, and a kill before the strike still strikes
    at the commanded step angle (within 5e-4 rad: open loop from the kill on). (Passive instead,
    15 of 83 kill phases fell with the clearance swing, which lets go of a leg it holds high.)"""
    import walker_ros.core.sim.closed_loop as closed_loop

    scn = parse_scenario({**SCN, "steps": 4, "swing_planner": planner})
    cfg = LoopConfig()
    plain = run_scenario(scn, cfg).rows
    k_mid, k_next = round(plain[2].time / cfg.tick), round(plain[3].time / cfg.tick)
    k_strike = round(plain[2].strike_time / cfg.tick)
    monkeypatch.setattr(closed_loop, "SimProtocol", _SwingDiesAt)
    on_plan = 0
    for kill in range(k_mid, k_next, 4):
        _SwingDiesAt.kill_tick = kill
        res = run_scenario(scn, cfg)
        assert _SwingDiesAt.kill_tick is None, "the kill tick was never reached"
        assert not res.fell, (kill - k_mid, res.fall_reason)
        if kill < k_strike - 1:
            row = res.rows[2]
            assert abs(row.phi_strike - row.phi_command) < 5e-4, (kill - k_mid, row)
            on_plan += 1
    assert on_plan > 20
