"""walker_bag: look at and recover walker bags (rosbag2 directories with one MCAP file).

walker_bag info BAG               topics, types and counts; every CRC checked; what is damaged or
                                  cut short and what it held; metadata.yaml's counts checked; each
                                  node's per-step topics against the mid-stances (a step missing)
walker_bag repair BAG [--out DIR] write what the bag still holds (every chunk whose CRC checks)
                                  into a new bag, BAG.repaired (or DIR), and report what was kept
                                  and lost per topic; the original is never changed

Exit status: 0 the bag is whole (info) / nothing was lost (repair); 5 it is damaged, cut short,
disagrees with its metadata.yaml, lacks a node's output for a step or holds gap records - ticks
the recorder never received - (info) / the recovered bag was written but messages were lost
(repair); 6 a recorder is still writing it; 2 not a bag, or the output exists; 1 a crash.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from walker_ros import exit_codes
from walker_ros.cli.common import NO_SPACE, ArgumentParser, crash


def _when(span, t0: int | None) -> str:
    if span.first_ns is None or t0 is None:
        return ""
    a, b = (span.first_ns - t0) * 1e-9, (span.last_ns - t0) * 1e-9
    return f", log time {a:+.3f} s to {b:+.3f} s"


def _coverage_problems(res, per_step: list) -> list[str]:
    """``coverage.coverage_problems`` of the per-step messages read (their ``step`` fields)."""
    from walker_ros.bag import coverage
    from walker_ros.bag.reader import Decoders

    dec = Decoders(res)
    steps: dict[str, set[int]] = {}
    fell: set[int] = set()
    undecodable: dict[str, int] = {}
    for ch, data in per_step:
        try:
            step = int(dec.decode(ch, data).step)
        except Exception:  # not this type's bytes, or no schema: does not cover any step
            undecodable[ch.topic] = undecodable.get(ch.topic, 0) + 1
            continue
        (fell if ch.topic == coverage.FALL else steps.setdefault(ch.topic, set())).add(step)
    problems = [f"{n} message(s) on {t} cannot be decoded" for t, n in sorted(undecodable.items())]
    return problems + coverage.coverage_problems(steps, coverage.nodes_in(res.metadata), fell)


def info(bag: Path) -> int:
    from walker_ros.bag import coverage
    from walker_ros.bag.lock import lock_state
    from walker_ros.bag.metadata import claimed_counts, count_problems, read_metadata
    from walker_ros.bag.reader import ScanResult, scan

    state = lock_state(bag)
    res = ScanResult()
    per_step = [(ch, msg.data) for ch, msg in scan(bag, res, coverage.TOPICS)]
    if not res.is_mcap:
        print(f"walker_bag: {bag}: {res.problem}", file=sys.stderr)
        return exit_codes.BAD_INPUT
    problems = list(res.problems)
    bag_dir = bag if bag.is_dir() else None
    kept = res.kept_by_topic()
    if bag_dir is not None:
        try:
            meta = read_metadata(bag_dir)
        except ValueError as exc:
            problems.append(str(exc))
            meta = None
        if meta is not None:
            problems.extend(
                count_problems(claimed_counts(meta), {t: s.count for t, s in kept.items()})
            )
    if not state.held:
        problems.extend(_coverage_problems(res, per_step))
    from walker_ros.bag.gaps import gaps_in

    recording_gaps = gaps_in(res.metadata)  # ticks the recorder never received
    lost = res.lost_by_topic()
    types = {c.topic: res.schemas[c.schema_id].name if c.schema_id in res.schemas else "?"
             for c in res.channels.values()}  # fmt: skip
    if state.held:
        verdict = f"BEING RECORDED: {state.describe()}; these are the counts on disk now"
    elif problems or recording_gaps:
        verdict = "DAMAGED" if res.damaged else "INCOMPLETE"
    else:
        verdict = "complete, every CRC checks"
    print(f"{bag}: {res.message_count} messages, {len(types)} topics, {verdict}")
    t0 = min(
        (s.first_ns for s in [*kept.values(), *lost.values()] if s.first_ns is not None),
        default=None,
    )
    for topic in sorted(set(types) | set(lost)):
        k = kept.get(topic)
        line = f"  {topic:32s} {types.get(topic, '?'):40s} {k.count if k else 0:>9d}"
        if topic in lost:
            line += f"   LOST {lost[topic].count}{_when(lost[topic], t0)}"
        print(line)
    if state.held:
        return exit_codes.BAG_IN_USE
    for p in problems:
        print(f"  problem: {p}")
    for g in recording_gaps:
        print(f"  lost while recording: {g.describe()}")
    for n in res.notes:
        print(f"  note: {n}")
    if problems:
        print(f"run: walker_bag repair {bag}   (writes a new bag; {bag} is not changed)")
    if problems or recording_gaps:
        return exit_codes.DATA_DAMAGED
    return exit_codes.OK


def repair_cmd(bag: Path, out: Path | None) -> int:
    from walker_ros.bag.repair import RepairRefused, repair

    try:
        rep = repair(bag, out)
    except RepairRefused as exc:
        print(f"walker_bag: {exc}", file=sys.stderr)
        return exc.code
    t0 = rep.first_ns
    for p in rep.problems:
        print(f"walker_bag: the original: {p}")
    for n in rep.notes:
        print(f"walker_bag: note: {n}")
    for topic in sorted(set(rep.kept) | set(rep.lost)):
        k, lost = rep.kept.get(topic), rep.lost.get(topic)
        line = (
            f"walker_bag:   {topic:32s} kept {k.count if k else 0:>9d}{_when(k, t0) if k else ''}"
        )
        if lost is not None:
            line += f"; LOST {lost.count}{_when(lost, t0)}"
        print(line)
    print(
        f"walker_bag: wrote {rep.out_dir} ({rep.messages} messages, "
        f"{rep.lost_messages} lost); {rep.source} was not changed"
    )
    return rep.exit_code


def build_parser() -> ArgumentParser:
    """The command line of walker_bag (also read by walker_docs)."""
    p = ArgumentParser(
        prog="walker_bag", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = p.add_subparsers(dest="cmd", required=True)
    sub.add_parser("info", help="topics, counts, what is damaged").add_argument("bag")
    rp = sub.add_parser("repair", help="recover the bag into a new one")
    rp.add_argument("bag")
    rp.add_argument("--out", help="the new bag directory (default: BAG.repaired)")
    return p


def main(argv: list[str] | None = None) -> int:
    p = build_parser()
    args = p.parse_args(argv)
    bag = Path(args.bag)
    try:
        if not bag.exists():
            print(f"walker_bag: {bag}: no such file or directory", file=sys.stderr)
            return exit_codes.BAD_INPUT
        if args.cmd == "info":
            return info(bag)
        return repair_cmd(bag, Path(args.out) if args.out else None)
    except BrokenPipeError:  # `walker_bag info BAG | head`: the reader has gone, quietly
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit
        return exit_codes.OK
    except (FileNotFoundError, ValueError) as exc:  # no .mcap in it, or several
        print(f"walker_bag: {exc}", file=sys.stderr)
        return exit_codes.BAD_INPUT
    except OSError as exc:
        print(f"walker_bag: {exc.filename or bag}: {exc.strerror or exc}", file=sys.stderr)
        return exit_codes.DISK_FULL if exc.errno in NO_SPACE else exit_codes.BAD_INPUT
    except Exception as exc:
        return crash("walker_bag", exc)


if __name__ == "__main__":
    sys.exit(main())
