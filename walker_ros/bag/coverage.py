"""Per-step coverage of a walker bag: does it hold each node's output for every step it should?

Every mid-stance k (``/walker/mid_stance``, 0 .. the last) is answered by the nodes of the run:
the sim's terrain and the supervisor's reference for k, and, for the step that follows k (every
mid-stance but the last, and none after a fall), its heel strike, the slope estimate after it and,
in a controlled run, the step command. A bag that lacks one of them for a step is not complete
(for instance the supervisor ready only after the sim started walking: its reference missing for
the first steps). A topic whose node is in the run (its parameters are in the bag) is checked even
when it holds no message at all; the DCLF's topics (none in a passive run) and the contact topics
(only with push-off at contact) only when they hold some.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

MID_STANCE = "/walker/mid_stance"
FALL = "/walker/fall"
NAMESPACE = "/walker"


@dataclass(frozen=True)
class PerStep:
    node: str  # the node that publishes it (in NAMESPACE)
    each_mid_stance: bool  # True: one for every mid-stance; False: for the step after it
    always: bool  # published in every run the node is in (else checked only when present)


#: the per-step topics of a run and who publishes them
PER_STEP: dict[str, PerStep] = {
    MID_STANCE: PerStep("sim", True, True),
    "/walker/terrain": PerStep("sim", True, True),
    "/walker/foot_strike": PerStep("sim", False, True),
    "/walker/contact": PerStep("sim", False, False),
    "/walker/gait_reference": PerStep("gait_supervisor", True, True),
    "/walker/slope_estimate": PerStep("slope_estimator", False, True),
    "/walker/step_command": PerStep("dclf_controller", False, False),
    "/walker/push_off": PerStep("dclf_controller", False, False),
}
TOPICS = frozenset([*PER_STEP, FALL])


def ranges(steps: Iterable[int]) -> str:
    """``0-16, 20, 31-33`` for the sorted steps."""
    out: list[str] = []
    s = sorted(steps)
    i = 0
    while i < len(s):
        j = i
        while j + 1 < len(s) and s[j + 1] == s[j] + 1:
            j += 1
        out.append(f"{s[i]}" if i == j else f"{s[i]}-{s[j]}")
        i = j + 1
    return ", ".join(out)


def coverage_problems(
    steps_by_topic: dict[str, set[int]], nodes: Iterable[str], fell_at: Iterable[int] = ()
) -> list[str]:
    """One line per per-step topic that lacks steps it should have. ``steps_by_topic``: the
    ``step`` fields held per topic (topics with no message may be left out); ``nodes``: the
    nodes of the run (names in NAMESPACE, e.g. from the bag's ``parameters:`` records);
    ``fell_at``: the steps a ``/walker/fall`` ended."""
    mids = steps_by_topic.get(MID_STANCE, set())
    if not mids:
        return []  # not a walker run (or nothing walked): nothing to hold the others against
    last = max(mids)
    fell = set(fell_at)
    in_run = set(nodes)
    problems = []
    for topic, spec in PER_STEP.items():
        held = steps_by_topic.get(topic, set())
        if not held and not (spec.always and spec.node in in_run):
            continue
        want = set(range(last + 1)) if spec.each_mid_stance else set(range(last)) - fell
        missing = want - held
        if missing:
            what = "mid-stances" if spec.each_mid_stance else "steps"
            problems.append(
                f"{topic} ({NAMESPACE}/{spec.node}) lacks {len(missing)} of the {len(want)} "
                f"{what} it should have: {ranges(missing)}"
            )
    return problems


def nodes_in(metadata: dict) -> set[str]:
    """The nodes whose parameters the recorder put in the bag (``parameters:/walker/<node>``)."""
    prefix = f"parameters:{NAMESPACE}/"
    return {name[len(prefix) :] for name in metadata if name.startswith(prefix)}
