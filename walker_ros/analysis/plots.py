"""The figures of a run (``walker_analyze``), in the package style (``analysis/style.py``): each
readable on its own, mathematical labels with units, legends outside the data, PNG and PDF.
Disturbances are drawn from the data (the ``impulse`` column), slope changes from ``slope_true``."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import Normalize
from matplotlib.lines import Line2D

from walker_ros.analysis import style
from walker_ros.analysis.geometry import (
    foot_positions,
    stance_index,
    tick_poses,
)
from walker_ros.analysis.run_data import RunData
from walker_ros.core.control.dclf import LAMBDA, envelope_exact, envelope_paper
from walker_ros.core.dynamics.kinematics import swing_foot_height

#: V_k below this is round-off (|error| < 1e-8, the strike placement's precision): not drawn
V_FLOOR = 1e-16
#: more bars than this are drawn as one collection (one artist to draw, check and write, not
#: a patch per bar: 1,000 steps made 4,000 patches)
MAX_BAR_PATCHES = 300
#: a per-tick curve of more ticks than this is drawn as its band from least to largest value
#: per bin of ticks (every extreme kept; a bin is narrower than a pixel)
MAX_TICK_POINTS = 20_000


def bars(ax, x, height, width: float, color=None, edgecolor="none", lw: float = 0.0) -> None:
    """``ax.bar(x, height, width)`` from 0; many bars as one ``PolyCollection``."""
    x, h = np.asarray(x, dtype=float), np.asarray(height, dtype=float)
    if len(x) <= MAX_BAR_PATCHES:
        kw: dict = {"facecolor": "none"} if color is None else {"color": color}
        if edgecolor != "none":
            kw.update(edgecolor=edgecolor, lw=lw)
        ax.bar(x, h, width=width, **kw)
        return
    from matplotlib.collections import PolyCollection

    ok = np.isfinite(x) & np.isfinite(h)
    colors = np.asarray(color, dtype=object)[ok] if isinstance(color, list) else color
    x, h, w = x[ok], h[ok], 0.5 * width
    verts = np.stack(
        [np.c_[x - w, 0 * h], np.c_[x - w, h], np.c_[x + w, h], np.c_[x + w, 0 * h]], 1
    )
    face = "none" if color is None else (list(colors) if isinstance(color, list) else color)
    coll = PolyCollection(verts, facecolors=face, edgecolors=edgecolor, linewidths=lw)
    coll.sticky_edges.y.append(0.0)  # the axis starts at the bars' base, as ax.bar's does
    ax.add_collection(coll)
    ax.autoscale_view()


def tick_curve(ax, t: np.ndarray, y: np.ndarray, color, lw: float = 0.5) -> None:
    """``ax.step(t, y, where="post")`` of a per-tick signal held over each tick; more than
    MAX_TICK_POINTS ticks as the band between the least and largest value of each bin."""
    if len(t) <= MAX_TICK_POINTS:
        ax.step(t, y, where="post", lw=lw, color=color)
        return
    start = np.linspace(0, len(t), MAX_TICK_POINTS // 2 + 1).astype(int)[:-1]
    lo, hi = np.minimum.reduceat(y, start), np.maximum.reduceat(y, start)
    x = np.append(t[start], t[-1])
    lo, hi = np.append(lo, lo[-1]), np.append(hi, hi[-1])
    ax.fill_between(x, lo, hi, step="post", color=color, lw=lw, edgecolor=color)


def _col(run: RunData, name: str) -> np.ndarray:
    return np.array([getattr(r, name) for r in run.rows], dtype=float)


def disturbance_marks(run: RunData) -> list[tuple[float, bool]]:
    """(x in steps, applied at a mid-stance) of every applied disturbance: at mid-stance k at
    x = k, one applied during step k at k + the fraction of that step that had passed."""
    marks: list[tuple[float, bool]] = []
    times = {r.step: r.time for r in run.rows}
    for r in run.rows:
        if not r.impulse:
            continue
        if r.impulse_time == r.time or math.isnan(r.impulse_time):
            marks.append((float(r.step), True))
        nxt = times.get(r.step + 1)
        for d in run.disturbances:
            if d.status == "applied" and not d.at_step and d.step == r.step:
                frac = (d.time - r.time) / (nxt - r.time) if nxt is not None else 0.5
                marks.append((r.step + min(max(frac, 0.0), 1.0), False))
    return marks


def disturbance_steps(run: RunData) -> list[int]:
    """Steps at whose mid-stance, or during which, a push or pull was applied."""
    return sorted({int(x) for x, _ in disturbance_marks(run)})


def slope_change_steps(run: RunData) -> list[int]:
    """First steps on a new slope."""
    return [
        b.step for a, b in zip(run.rows, run.rows[1:], strict=False) if b.slope_true != a.slope_true
    ]


def _marks(ax, run: RunData, handles: list, labels: list) -> None:
    """Vertical marks: pushes at a mid-stance (dotted) and during a step (dashed, at the fraction
    of the step that had passed), slope changes (dashed grey), the fall (solid)."""
    marks = disturbance_marks(run)
    for kind, ls, text in ((True, ":", "push or pull at mid-stance"),
                           (False, "--", "push or pull during the step")):  # fmt: skip
        xs = [x for x, at_mid in marks if at_mid is kind]
        if xs:
            style.mark_steps(ax, xs, "disturbance", ls=ls, lw=1.0)
            if text not in labels:
                handles.append(Line2D([], [], color=style.C["disturbance"], ls=ls, lw=1.0))
                labels.append(text)
    c = slope_change_steps(run)
    if c:
        for k in c:
            ax.axvline(k - 0.5, color=style.C["transition"], ls="--", lw=0.8, zorder=0.5)
        if "slope change" not in labels:
            handles.append(Line2D([], [], color=style.C["transition"], ls="--", lw=0.8))
            labels.append("slope change")
    fell = [r for r in run.rows if r.fell]
    if fell:
        ax.axvline(fell[0].step, color="k", lw=1.2)
        if not any(lab.startswith("fell") for lab in labels):
            handles.append(Line2D([], [], color="k", lw=1.2))
            labels.append(f"fell ({fell[0].fall_reason})")


def first_disturbance(run: RunData) -> int:
    return next((r.step for r in run.rows if r.impulse), 0)


def velocity_figure(run: RunData, out: Path) -> Path:
    """theta'_k against its reference, and V_k with eq. 13's and eq. 14's envelopes."""
    k = _col(run, "step")
    td, ref, v = _col(run, "theta_dot_mid"), _col(run, "theta_dot_ref"), _col(run, "v_k")
    fig, (a, b) = style.figure("one", 1.2, 2, 1, sharex=True)
    a.plot(k, td, **style.series("dclf", lw=0.8, label=r"$\dot\theta_k$"))
    a.plot(k, ref, **style.series("reference", label=r"$\dot\theta_\mathrm{ideal}$"))
    a.set_ylabel(style.label("theta_dot_mid", "angvel", "mid-stance"))
    h, lab = a.get_legend_handles_labels()
    _marks(a, run, h, lab)
    _marks(b, run, h, lab)
    keep = v > V_FLOOR
    b.plot(k[keep], v[keep], **style.series("measured", label=r"$V_k$"))
    vals = list(v[keep])
    k0 = first_disturbance(run)
    v0 = next((r.v_k for r in run.rows if r.step == k0), math.nan)
    lam = run.lambda_
    if v0 > V_FLOOR and LAMBDA.problem(lam) is None and keep.any():
        last = int(k[keep][-1])
        kk = np.arange(k0, max(last, k0 + 1) + 1)
        # each step at the lambda its command was computed with (it may change while running)
        lam_k = {r.step: r.dclf_lambda for r in run.rows if not math.isnan(r.dclf_lambda)}
        changed = len(set(lam_k.values())) > 1
        if changed:
            e13l, e = [], v0
            for j in kk:
                e13l.append(e)
                e *= 1.0 - lam_k.get(int(j), lam)
            e13 = np.array(e13l)
        else:
            e13 = np.array([envelope_exact(v0, lam, int(j - k0)) for j in kk])
        e14 = np.array([envelope_paper(v0, lam, int(j - k0)) for j in kk])
        b.plot(kk, e13, color=style.C["eq13"], lw=0.8)
        b.plot(kk, e14, color=style.C["eq15"], lw=0.8, ls="--")
        h += [Line2D([], [], color=style.C["eq13"], lw=0.8),
              Line2D([], [], color=style.C["eq15"], lw=0.8, ls="--")]  # fmt: skip
        lab += [
            r"$V_0\,\Pi_j(1-\lambda_j)$ (eq. 13, $\lambda$ changed)"
            if changed
            else rf"$V_0(1-\lambda)^k$ (eq. 13), $\lambda = {lam:g}$",
            r"$V_0 e^{-\lambda k}$ (eq. 14)",
        ]
        vals += [*e13[e13 > V_FLOOR], *e14[e14 > V_FLOOR]]
    hb, lb = b.get_legend_handles_labels()
    if vals:
        style.log_limits(b, vals)
    else:
        b.text(0.5, 0.5, r"$V_k = 0$ throughout", transform=b.transAxes, ha="center")
    b.set_xlabel(style.label("k", "none", "step"))
    b.set_ylabel(style.label("V", "angvel2", "Lyapunov fn."))
    style.legend_above(fig, 3, h + hb, lab + lb, title=run.name.replace("_", " "))
    return style.save(fig, out / "velocity.png")


def steps_figure(run: RunData, out: Path) -> Path:
    """Step angle (commanded, at the strike), step length, slope estimate against the truth."""
    k = _col(run, "step")
    fig, (a, b, c) = style.figure("one", 1.4, 3, 1, sharex=True)
    a.plot(k, _col(run, "phi_command"), ls="none", marker="s", ms=4, mfc="none",
           color=style.C["dclf"], label=r"commanded $\phi_k^-$")  # fmt: skip
    a.plot(k, _col(run, "phi_strike"), ls="none", marker=".", color=style.C["estimate"],
           label="at the heel strike")  # fmt: skip
    a.set_ylabel(style.label("phi_strike", "angle", "step angle"))
    style.legend_above(fig, 2, title=run.name.replace("_", " "))
    b.plot(k, _col(run, "step_length"), **style.series("passive", lw=0.8))
    b.set_ylabel(style.label("sl", "length", "step length"))
    c.plot(k, _col(run, "slope_true"), **style.series("truth", label="true slope"))
    c.plot(
        k, _col(run, "slope_est"), **style.series("estimate", label="estimate at mid-stance $k$")
    )
    c.set_ylabel(style.label("gamma", "angle", "slope"))
    c.set_xlabel(style.label("k", "none", "step"))
    style.legend_above(c, 2)
    return style.save(fig, out / "steps.png")


def clearance_curves(ax, run: RunData):
    """Swing-foot height over each swing (mid-stance -> strike), coloured by step; red where the
    foot is ahead of the stance foot but below the ground. Returns (dipping steps, mappable)."""
    dips = 0
    n = max(1, len(run.rows) - 1)
    norm = Normalize(0, n)
    cmap = plt.get_cmap(style.SEQUENTIAL_CMAP)
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("fraction of the swing, mid-stance to heel strike [–]")
    if run.ticks is None or not len(run.ticks):
        ax.text(0.5, 0.5, "no per-tick data in this run", ha="center", transform=ax.transAxes)
        return 0, plt.cm.ScalarMappable(norm, cmap)
    t = run.ticks
    idx = stance_index(run)
    h = swing_foot_height(t.theta, t.phi)
    mids = {r.step: r.time for r in run.rows}
    every = max(1, len(run.rows) // 200)  # at most ~200 curves drawn; all steps checked
    for r in run.rows:
        if math.isnan(r.strike_time):
            continue
        i0, i1 = np.searchsorted(t.time, [mids[r.step], r.strike_time], side="left")
        sl = slice(i0, i1 + 1)
        if i1 + 1 <= i0:
            continue
        keep = idx[sl] == r.step
        tt, hh, pp = t.time[sl][keep], h[sl][keep], t.phi[sl][keep]
        if not len(tt):
            continue
        s = (tt - mids[r.step]) / (r.strike_time - mids[r.step])
        low = (pp < 0) & (hh < -1e-9) & (s > 0.05) & (s < 0.95)
        draw = r.step % every == 0
        if draw:
            ax.plot(s, hh, color=cmap(norm(r.step)), lw=0.7)
        if np.any(low):
            dips += 1
            if draw:
                ax.plot(s[low], hh[low], ls="none", marker=".", ms=3, color=style.C["dip"])
    return dips, plt.cm.ScalarMappable(norm, cmap)


def clearance_figure(run: RunData, out: Path) -> Path:
    fig, (a, b) = style.figure("one", 1.25, 2, 1)
    dips, mappable = clearance_curves(a, run)
    fig.colorbar(mappable, ax=a, label=style.label("k", "none", "step"), pad=0.01)
    a.set_ylabel(style.label("h", "length", "swing foot"))
    a.set_title(f"{run.name.replace('_', ' ')}: {dips} steps dip below the ground", fontsize=8)
    k = _col(run, "step")
    c = np.nan_to_num(_col(run, "min_foot_clearance"))
    bars(b, k, c, 0.7, color=[style.C["dip"] if x < 0 else style.C["dclf"] for x in c])
    b.axhline(0, color="k", lw=0.6)
    b.set_xlabel(style.label("k", "none", "step"))
    b.set_ylabel(r"least $h_\mathrm{foot}$ [$l$]")
    handles = [Line2D([], [], color=style.C["dip"], marker=".", ls="none"),
               matplotlib.patches.Patch(color=style.C["dclf"])]  # fmt: skip
    style.legend_above(b, 1, handles, ["foot ahead and below the ground",
                                       "least clearance of the step (middle 90 %)"])  # fmt: skip
    return style.save(fig, out / "clearance.png")


def energy_figure(run: RunData, out: Path, foot_mass_ratio: float = 0.01) -> tuple[Path, list]:
    """Actuator work per step and the hip torque per control tick (held over the tick, in
    m g l, the unit of eq. 4)."""
    k = _col(run, "step")
    fig, (a, b) = style.figure("one", 1.2, 2, 1)
    push = _col(run, "push_off_work")
    hip = foot_mass_ratio * _col(run, "hip_work_positive")
    hip_abs = foot_mass_ratio * _col(run, "hip_work")
    handles, labels = [], []
    if np.any(push > 0):
        bars(a, k - 0.2, push, 0.4, color=style.C["push_off"])
        handles.append(matplotlib.patches.Patch(color=style.C["push_off"]))
        labels.append(r"push-off $P_k^2/2$")
    bars(a, k + 0.2, hip_abs, 0.4, edgecolor=style.C["hip"], lw=0.6)
    # a bag run does not carry the hip work's split: the legend names only what is drawn
    if np.any(np.isfinite(hip)):
        bars(a, k + 0.2, hip, 0.4, color=style.C["hip"])
        handles.append(matplotlib.patches.Patch(color=style.C["hip"]))
        labels.append(rf"hip work, positive $\times\, m/M = {foot_mass_ratio:g}$")
    handles.append(matplotlib.patches.Patch(facecolor="none", edgecolor=style.C["hip"]))
    labels.append(r"hip work, absolute $\times\, m/M$")
    a.set_xlabel(style.label("k", "none", "step"))
    a.set_ylabel(style.label("W", "work", "work per step"))
    style.legend_above(fig, 2, handles, labels, title=run.name.replace("_", " "))
    if run.ticks is not None and len(run.ticks):
        tick_curve(b, run.ticks.time, run.ticks.tau, style.C["dclf"])
    else:
        b.text(0.5, 0.5, "no per-tick data in this run", ha="center", transform=b.transAxes)
    b.set_xlabel(style.label("t", "time", "time"))
    b.set_ylabel(style.label("tau", "torque", "hip torque"))
    return style.save(fig, out / "energy.png"), cost_by_segment(run, foot_mass_ratio)


def cost_by_segment(run: RunData, foot_mass_ratio: float = 0.01) -> list[dict]:
    """Cost of transport per stretch of constant slope: with the positive hip work (the
    literature's CoT, ``cot_positive`` = ``cost_of_transport``) and with the absolute
    (``cot_abs``)."""
    segs: list[dict] = []
    for r in run.rows:
        if math.isnan(r.step_length):
            continue
        if not segs or segs[-1]["slope"] != r.slope_true:
            segs.append(
                {
                    "slope": r.slope_true,
                    "first_step": r.step,
                    "steps": 0,
                    "distance": 0.0,
                    "push_off_work": 0.0,
                    "hip_work": 0.0,  # absolute
                    "hip_work_positive": 0.0,
                }
            )
        s = segs[-1]
        s["steps"] += 1
        s["distance"] += r.step_length
        s["push_off_work"] += r.push_off_work
        s["hip_work"] += r.hip_work
        s["hip_work_positive"] += r.hip_work_positive
    for s in segs:
        d = s["distance"]
        w_pos = s["push_off_work"] + foot_mass_ratio * s["hip_work_positive"]
        w_abs = s["push_off_work"] + foot_mass_ratio * s["hip_work"]
        s["cot_positive"] = w_pos / d if d > 0 else math.nan
        s["cot_abs"] = w_abs / d if d > 0 else math.nan
        s["cost_of_transport"] = s["cot_positive"]
    return segs


def walk_legend() -> tuple[list, list]:
    return (
        [Line2D([], [], color=style.C["stance"], lw=1.4),
         Line2D([], [], color=style.C["swing"], lw=1.4),
         Line2D([], [], color=style.C["ground"], lw=1.0),
         Line2D([], [], color="k", marker="^", ls="none", ms=3)],
        ["stance leg", "swing leg", "ground", "footholds"],
    )  # fmt: skip


def walk_window(ax, run: RunData, k0: int, k1: int, title: str = "", poses_per_step: int = 4):
    """The stick figure from mid-stance ``k0`` to mid-stance ``k1`` at equal aspect (x and z in
    leg lengths): a few poses per step, later ones darker, over the ground through the feet."""
    feet = foot_positions(run)
    ax.plot([p.x for p in feet], [p.z for p in feet], color=style.C["ground"], lw=1.0)
    ax.plot([p.x for p in feet], [p.z for p in feet], ls="none", marker="^", ms=3, color="k")
    xs, zs = [], []
    if run.ticks is not None and len(run.ticks):
        t = run.ticks
        mids = {r.step: r.time for r in run.rows}
        k1 = min(k1, max(mids))
        sel = np.nonzero((t.time >= mids.get(k0, 0.0)) & (t.time <= mids.get(k1, t.time[-1])))[0]
        if len(sel):
            n = max(2, poses_per_step * max(1, k1 - k0) + 1)
            pick = sel[np.linspace(0, len(sel) - 1, n).astype(int)]
            for j, p in enumerate(tick_poses(run, at=pick)):
                alpha = 0.3 + 0.7 * j / max(1, len(pick) - 1)
                ax.plot([p.stance_foot.x, p.hip.x], [p.stance_foot.z, p.hip.z],
                        color=style.C["stance"], lw=1.2, alpha=alpha)  # fmt: skip
                ax.plot([p.hip.x, p.swing_foot.x], [p.hip.z, p.swing_foot.z],
                        color=style.C["swing"], lw=1.2, alpha=alpha)  # fmt: skip
                ax.plot([p.hip.x], [p.hip.z], ls="none", marker="o", ms=2.5, color="k",
                        alpha=alpha)  # fmt: skip
                xs += [p.stance_foot.x, p.hip.x, p.swing_foot.x]
                zs += [p.stance_foot.z, p.hip.z, p.swing_foot.z]
    if xs:
        cx = 0.5 * (min(xs) + max(xs))
        half = 0.5 * max(max(xs) - min(xs), 1.2) + 0.15
        ax.set_xlim(cx - half, cx + half)
        ax.set_ylim(min(zs) - 0.12, max(zs) + 0.12)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel(style.label("x", "length", "forward"))
    if title:
        ax.set_title(title, fontsize=8)
    ax.grid(False)


def same_window_size(axes, extra_height_in: float | None = 1.0) -> None:
    """Give equal-aspect stick-figure panels in one row the same x and z spans (the largest, each
    kept on its own centre), so that every panel is drawn the same size, and fit the figure's
    height to them (no empty band above or below; ``extra_height_in`` for labels and legend;
    None keeps the figure's height)."""
    axes = list(axes)
    xs = [ax.get_xlim() for ax in axes]
    zs = [ax.get_ylim() for ax in axes]
    wx = max(b - a for a, b in xs)
    wz = max(b - a for a, b in zs)
    for ax, (x0, x1), (z0, z1) in zip(axes, xs, zs, strict=True):
        cx, cz = 0.5 * (x0 + x1), 0.5 * (z0 + z1)
        ax.set_xlim(cx - wx / 2, cx + wx / 2)
        ax.set_ylim(cz - wz / 2, cz + wz / 2)
    if extra_height_in is None:
        return
    fig = axes[0].figure
    panel_w = 0.88 * fig.get_figwidth() / len(axes) - 0.3
    fig.set_figheight(panel_w * wz / wx + extra_height_in)


def walk_windows(run: RunData) -> list[tuple[int, int, str]]:
    """A few readable windows: the start, after the first push, after the slope changes."""
    last = run.rows[-1].step if run.rows else 0
    wins = [(0, min(2, last), "start")]
    d = disturbance_steps(run)
    if d and d[0] + 3 <= last:
        wins.append((d[0] + 1, min(d[0] + 3, last), f"after the push at $k = {d[0]}$"))
    for c in slope_change_steps(run)[:2]:
        if c + 1 <= last:
            wins.append((c - 1, min(c + 1, last), f"slope change at $k = {c}$"))
    return wins[:4]


def walk_figure(run: RunData, out: Path) -> Path:
    """The walk at equal aspect in a few windows (not one strip of every step)."""
    wins = walk_windows(run)
    fig, axes = style.figure("two", 0.36, 1, len(wins), squeeze=False)
    axes = list(axes[0])
    for ax, (k0, k1, title) in zip(axes, wins, strict=True):
        walk_window(ax, run, k0, k1, f"{title}, $k = {k0}$-${k1}$")
    same_window_size(axes, None)
    axes[0].set_ylabel(style.label("z", "length", "height"))
    style.legend_above(fig, 4, *walk_legend())
    return style.save(fig, out / "walk.png")


def walk_animation(run: RunData, out: Path, max_frames: int = 150, progress=None) -> Path | None:
    """Animated GIF of the walk (a window that follows the walker)."""
    if run.ticks is None or not len(run.ticks):
        return None
    from matplotlib.animation import FuncAnimation, PillowWriter

    every = max(1, len(run.ticks) // max_frames)
    poses = tick_poses(run, every)
    feet = foot_positions(run)
    style.apply()
    fig, ax = plt.subplots(figsize=(6, 3), layout="constrained")
    ax.plot([p.x for p in feet], [p.z for p in feet], "-", color="0.4")
    (stance,) = ax.plot([], [], color=style.C["stance"], lw=2)
    (swing,) = ax.plot([], [], color=style.C["swing"], lw=2)
    (hip,) = ax.plot([], [], "o", color="k")
    ax.set_aspect("equal")
    ax.set_xlabel(style.label("x", "length", "forward"))
    ax.set_ylabel(style.label("z", "length", "height"))
    title = ax.set_title(run.name)

    def frame(i: int):
        p = poses[i]
        stance.set_data([p.stance_foot.x, p.hip.x], [p.stance_foot.z, p.hip.z])
        swing.set_data([p.hip.x, p.swing_foot.x], [p.hip.z, p.swing_foot.z])
        hip.set_data([p.hip.x], [p.hip.z])
        ax.set_xlim(p.hip.x - 1.5, p.hip.x + 1.5)
        ax.set_ylim(p.hip.z - 1.3, p.hip.z + 0.4)
        title.set_text(f"{run.name}: frame {i + 1}/{len(poses)}")
        if progress is not None and i % 25 == 0:
            progress(f"animation frame {i + 1}/{len(poses)}")
        return stance, swing, hip, title

    anim = FuncAnimation(fig, frame, frames=len(poses), blit=False)
    path = out / "walk.gif"
    anim.save(path, writer=PillowWriter(fps=15), dpi=70)
    plt.close(fig)
    return path
