"""Joining per-step inputs that arrive on different topics in any order.

Topics are not ordered with respect to each other, so a node that needs, for mid-stance k, the
slope estimate after strike k - 1 and the reference for step k must wait until all of them are
there. ``StepJoin`` keeps the values of each input by step and hands over step k, in increasing
order and once, as soon as its inputs are complete. A step still incomplete when a later one is
complete is dropped (its inputs were lost, e.g. before a restart); in lockstep this never happens.
An input with offset -1 at step 0 (before the first strike) is ``None`` unless a value for step -1
(e.g. the estimator's prior) was given.

Only plausible steps get in (``StepWindow``): every input is placed at the step it serves,
k = its step - its offset, and k must lie within ``ahead`` steps after and ``behind`` steps before
the current step - the latest step of the ``clock`` input (the simulator's own events, by default
the primary; until the first arrives, after a start or a restart, any step in [-1, MAX_STEP]
is taken, at most ``keep`` per input). Anything else raises ``OutOfWindow``
(the node rejects and counts it) and is never stored: a flood of far-off steps cannot push the
real ones out, and a step no outgoing message can carry (beyond int32) never reaches the
controllers. Steps that fall behind the window are forgotten, so memory is bounded by the window.
"""

from __future__ import annotations

from typing import Any

#: the largest step any walker message can carry (HipTorque and SlopeEstimate: int32)
MAX_STEP = 2**31 - 1


class OutOfWindow(ValueError):
    """A step that is not plausible now (too far ahead or behind the current one)."""


class StepWindow:
    """The plausible steps: the current one +- a few. Until a step has been seen (a fresh start,
    or a restart in the middle of a run) any step in [-1, MAX_STEP] is plausible and the first
    seen becomes the current one."""

    def __init__(self, ahead: int = 4, behind: int = 8) -> None:
        if ahead < 1 or behind < 0:
            raise ValueError(f"a window needs ahead >= 1 and behind >= 0, not {ahead}, {behind}")
        self.ahead = ahead
        self.behind = behind
        self.current: int | None = None

    def problem(self, step: int) -> str | None:
        """Why ``step`` is not plausible now, or None."""
        if not -1 <= step <= MAX_STEP:
            return f"step {step} is outside [-1, {MAX_STEP}]"
        c = self.current
        if c is None:
            return None
        if step > c + self.ahead:
            return f"step {step} is more than {self.ahead} ahead of the current step {c}"
        if step < c - self.behind:
            return f"step {step} is more than {self.behind} behind the current step {c}"
        return None

    def check(self, step: int) -> None:
        why = self.problem(step)
        if why is not None:
            raise OutOfWindow(why)

    def reset(self) -> None:
        """Forget the current step, as after a restart: the next step seen becomes it (a node
        whose owner's messages were refused for a while - a stranger on the topic - takes up the
        run where it is now, not where it was)."""
        self.current = None

    def advance(self, step: int) -> None:
        """``step`` (checked) was seen: it is the current step if it is the latest."""
        if self.current is None or step > self.current:
            self.current = step


class StepJoin:
    def __init__(
        self,
        primary: str,
        needs: dict[str, int],
        optional_before_start: tuple[str, ...] = (),
        keep: int = 32,
        clock: str | None = None,
        ahead: int = 4,
        behind: int = 8,
    ) -> None:
        self.primary = primary
        self.needs = dict(needs)  # input name -> step offset relative to the primary's step
        self.offsets = {primary: 0, **self.needs}
        self.optional = set(optional_before_start)
        self.keep = keep
        self.clock = primary if clock is None else clock  # whose steps move the window
        if self.clock not in self.offsets:
            raise ValueError(f"clock {self.clock!r} is not an input of this join")
        self.window = StepWindow(ahead, behind)
        self.values: dict[str, dict[int, Any]] = {primary: {}, **{k: {} for k in needs}}
        self.last_done = -(10**9)

    def problem(self, name: str, step: int) -> str | None:
        """Why input ``name`` at ``step`` would be refused by ``put``, or None."""
        if not -1 <= step <= MAX_STEP:
            return f"step {step} is outside [-1, {MAX_STEP}]"
        return self.window.problem(step - self.offsets[name])

    def put(self, name: str, step: int, value: Any) -> list[tuple[int, dict[str, Any]]]:
        """Store one input; return the steps that became complete, oldest first. Raises
        ``OutOfWindow`` (and stores nothing) for a step that is not plausible now."""
        why = self.problem(name, step)
        if why is not None:
            raise OutOfWindow(why)
        k = step - self.offsets[name]
        if name == self.clock:
            self.window.advance(k)
        box = self.values[name]
        box[step] = value
        self._forget()
        if len(box) > self.keep:  # only before the window is set (a window holds fewer)
            for s in sorted(box)[: len(box) - self.keep]:
                del box[s]
        ready = []
        for k in sorted(self.values[self.primary]):
            if k <= self.last_done:
                continue
            inputs = self._inputs(k)
            if inputs is None:
                continue  # still waiting; skipped for good if a later step completes first
            ready.append((k, inputs))
            self.last_done = k
        return ready

    def _forget(self) -> None:
        """Drop the values for steps behind the window (they can no longer be used)."""
        c = self.window.current
        if c is None:
            return
        oldest = c - self.window.behind
        for name, box in self.values.items():
            off = self.offsets[name]
            for s in [s for s in box if s - off < oldest]:
                del box[s]

    def _inputs(self, k: int) -> dict[str, Any] | None:
        out = {self.primary: self.values[self.primary][k]}
        for name, off in self.needs.items():
            s = k + off
            v = self.values[name].get(s)
            if v is None:
                if name in self.optional and s < 0:
                    out[name] = None
                    continue
                return None
            out[name] = v
        return out
