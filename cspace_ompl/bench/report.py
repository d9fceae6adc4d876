"""The comparison report: Markdown tables and PNG figures of a wrapped-vs-naive sweep.

:func:`write_report` writes, into one folder,

* ``report.md`` -- settings, the naive/wrapped ratios with their bootstrap
  intervals, a table per (planner, metric), a table per (scene, query, planner,
  metric), the figures and how every number was computed;
* ``length_boxplot.png`` and ``time_boxplot.png`` -- one panel per (scene,
  query), one box per planner and metric;
* ``torus_<scene>_<query>.png`` for every problem on the 2-torus: the square
  ``[0, 2π)²`` with the C-obstacles (the validity checker evaluated on a grid),
  a wrapped path drawn with
  :func:`~cspace_ompl.geometry2d.figures.plot_torus_path` (it leaves one edge
  and re-enters through the opposite one) and the naive path of the same run,
  densified so its long-way sweep is drawn.

Matplotlib is imported inside the functions (Agg backend, no pyplot).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._figure_text import fit_titles
from .._optional import require, requires
from .compare import summarize

__all__ = [
    "cspace_occupancy",
    "figure_boxplots",
    "figure_torus_paths",
    "fmt_ci",
    "fmt_num",
    "fmt_pct",
    "markdown_report",
    "torus_problem",
    "write_report",
]

#: Cells per side of the C-space grid of the torus figures.
GRID_RESOLUTION = 180

_METRIC_COLORS = {"wrapped": "#1f4e79", "naive": "#d35400"}


def fmt_num(x, digits: int = 3) -> str:
    """A table cell of a number: ``–`` for none or non-finite, yes/no, ints as they are,
    ``digits`` decimals below 100 and none above."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    return f"{x:.0f}" if abs(x) >= 100 else f"{x:.{digits}f}"


def fmt_pct(x) -> str:
    """A table cell of a share in [0, 1] as a whole percentage (``–`` for none)."""
    return "–" if x is None else f"{100 * x:.0f}%"


def fmt_ci(ci) -> str:
    """A table cell of a confidence interval ``(lo, hi)``: ``[0.91, 1.07]`` (``–`` for none)."""
    return "–" if not ci else f"[{ci[0]:.2f}, {ci[1]:.2f}]"


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text).strip("_")


def torus_problem(spec) -> bool:
    """Is the planning space the 2-torus (two angle columns), drawable as a square?"""
    return spec.n_coords == 2 and bool(np.all(spec.wrapped_mask))


def cspace_occupancy(checker, resolution: int = GRID_RESOLUTION) -> np.ndarray:
    """Collision grid of a 2-DoF problem from its validity checker.

    Returns
    -------
    ndarray of bool, shape (R, R)
        ``[i, j]`` is True when ``(2π i/R, 2π j/R)`` is invalid, the layout
        :func:`~cspace_ompl.geometry2d.figures.plot_cspace_grid` expects.
    """
    t = 2.0 * np.pi * np.arange(resolution) / resolution
    a, b = np.meshgrid(t, t, indexing="ij")
    q = np.stack([a.ravel(), b.ravel()], axis=1)
    valid = np.asarray(checker.is_valid_batch(checker.spec.wrap(q)), dtype=bool)
    return ~valid.reshape(resolution, resolution)


def _new_figure(**kwargs):
    import sys

    matplotlib = require("matplotlib", feature="drawing figures")
    if "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    from matplotlib.figure import Figure

    kwargs.setdefault("layout", "constrained")
    return Figure(**kwargs)


@requires("matplotlib", feature="drawing figures")
def figure_boxplots(
    rows: Sequence[Mapping],
    field: str,
    *,
    ylabel: str,
    title: str,
    solved_only: bool,
    log_scale: bool = False,
):
    """Box plots of one row field: a panel per (scene, query), a box per planner × metric.

    Parameters
    ----------
    rows : sequence of row dicts
    field : str
        ``"length"`` or ``"time_s"``.
    solved_only : bool
        Use solved runs only (for lengths); otherwise every run that ran.
    log_scale : bool
        Logarithmic y axis.
    """
    from matplotlib.patches import Patch

    problems = list(dict.fromkeys((r["scene"], r["query"]) for r in rows))
    planners = list(dict.fromkeys(r["planner"] for r in rows))
    metrics = [m for m in ("wrapped", "naive") if any(r["metric"] == m for r in rows)]
    ncols = min(3, max(1, len(problems)))
    nrows = max(1, math.ceil(len(problems) / ncols))
    fig = _new_figure(figsize=(4.6 * ncols, 3.6 * nrows + 0.6))
    axes = np.atleast_1d(fig.subplots(nrows, ncols, squeeze=False)).ravel()
    width = 0.8 / max(1, len(metrics))
    for ax, (scene, query) in zip(axes, problems):
        for p, planner in enumerate(planners):
            for m, metric in enumerate(metrics):
                vals = [
                    r[field]
                    for r in rows
                    if (r["scene"], r["query"], r["planner"], r["metric"])
                    == (scene, query, planner, metric)
                    and r.get("error") is None
                    and (r["solved"] or not solved_only)
                    and r[field] is not None
                ]
                x = p + (m - (len(metrics) - 1) / 2) * width
                if vals:
                    box = ax.boxplot(
                        [vals],
                        positions=[x],
                        widths=width * 0.85,
                        patch_artist=True,
                        manage_ticks=False,
                        medianprops={"color": "k"},
                        flierprops={"markersize": 3},
                    )
                    for patch in box["boxes"]:
                        patch.set_facecolor(_METRIC_COLORS.get(metric, "0.6"))
                        patch.set_alpha(0.75)
                    # the runs themselves, so a box of identical values stays visible
                    ax.plot(
                        x + np.linspace(-0.25, 0.25, len(vals)) * width,
                        vals,
                        "o",
                        markersize=2.5,
                        color="k",
                        alpha=0.5,
                        zorder=3,
                    )
                else:
                    ax.annotate(
                        "none\nsolved",
                        (x, 0.02),
                        xycoords=("data", "axes fraction"),
                        ha="center",
                        fontsize="x-small",
                        color=_METRIC_COLORS.get(metric, "0.3"),
                    )
        ax.set_xticks(range(len(planners)), planners)
        ax.set_xlim(-0.6, len(planners) - 0.4)
        ax.set_title(f"{scene} / {query}", fontsize="medium")
        ax.set_xlabel("planner")
        ax.set_ylabel(ylabel)
        if log_scale:
            ax.set_yscale("log")
        ax.grid(axis="y", alpha=0.3)
    for ax in axes[len(problems) :]:
        ax.set_visible(False)
    handles = [
        Patch(facecolor=_METRIC_COLORS.get(m, "0.6"), alpha=0.75, label=f"{m} metric")
        for m in metrics
    ]
    axes[0].legend(handles=handles, loc="best", fontsize="small")
    fig.suptitle(title)
    fit_titles(fig)
    return fig


def figure_torus_paths(
    occupancy: np.ndarray,
    columns: Sequence[str],
    wrapped_path,
    naive_path,
    *,
    title: str,
    wrapped_label: str,
    naive_label: str,
):
    """The torus square with C-obstacles, a wrapped path and the naive path of a run.

    The wrapped path is drawn by
    :func:`~cspace_ompl.geometry2d.figures.plot_torus_path` (a segment that
    leaves an edge re-enters through the opposite one); the naive path is
    densified along its own interpolation, :math:`\\tilde q_k + t(\\tilde q_{k+1}
    - \\tilde q_k)` in :math:`[0, 2\\pi)^2`, so its long way round is drawn.
    """
    from ..geometry2d.figures import figure_planned_path

    fig = figure_planned_path(
        occupancy,
        wrapped_path,
        naive_path,
        wrapped_label=wrapped_label,
        naive_label=naive_label,
        title=title,
    )
    fig.set_size_inches(10.0, 6.0)
    ax = fig.axes[0]
    ax.set_xlabel(f"{columns[0]} (rad)")
    ax.set_ylabel(f"{columns[1]} (rad)")
    fit_titles(fig)
    return fig


def _torus_figures(
    outdir: Path, rows: Sequence[Mapping], paths: Mapping, scenes: Mapping[str, Any]
) -> list[tuple[str, Path]]:
    """One torus figure per 2-torus (scene, query).

    The run shown is the first one (first planner, lowest run index) whose path
    was kept under both metrics, else the first kept wrapped run.
    """
    from ..geometry2d.figures import save_figure

    written = []
    by_key = {(r["scene"], r["query"], r["planner"], r["metric"], r["run"]): r for r in rows}
    problems = list(dict.fromkeys((r["scene"], r["query"]) for r in rows))
    for scene_name, query in problems:
        scene = scenes.get(scene_name)
        if scene is None or not torus_problem(scene.spec):
            continue
        planners = list(dict.fromkeys(r["planner"] for r in rows))
        runs = sorted(
            {(k[2], k[4]) for k in paths if k[:2] == (scene_name, query)},
            key=lambda pr: (planners.index(pr[0]) if pr[0] in planners else 99, pr[1]),
        )

        def kept(planner, metric, run, scene_name=scene_name, query=query):
            return paths.get((scene_name, query, planner, metric, run))

        both = [pr for pr in runs if kept(pr[0], "wrapped", pr[1]) is not None]
        paired = [pr for pr in both if kept(pr[0], "naive", pr[1]) is not None]
        if not both:
            continue
        planner, run = (paired or both)[0]
        w, n = kept(planner, "wrapped", run), kept(planner, "naive", run)
        rw = by_key[(scene_name, query, planner, "wrapped", run)]
        rn = by_key.get((scene_name, query, planner, "naive", run))
        naive_text = (
            f"naive twin, [0, 2π) reals (length {rn['length']:.2f})"
            if n is not None and rn is not None
            else "naive twin: not solved"
        )
        fig = figure_torus_paths(
            cspace_occupancy(scene.checker),
            scene.spec.columns,
            np.asarray(w),
            None if n is None else np.asarray(n),
            title=f"{scene_name} / {query}\n{planner}, run {run}, one seed for both metrics"
            + ("" if n is not None else "; the naive twin found no path in time"),
            wrapped_label=f"wrapped, torus (length {rw['length']:.2f})",
            naive_label=naive_text,
        )
        name = f"torus_{_slug(scene_name)}_{_slug(query)}.png"
        written.append((f"{scene_name} / {query}", save_figure(fig, outdir / name)))
    return written


def markdown_report(payload: Mapping, figures: Sequence[tuple[str, str]] = ()) -> str:
    """The Markdown text of a sweep: settings, ratios, tables, figures, method.

    Parameters
    ----------
    payload : mapping
        ``{rows, summary, ratios, partial, settings}`` as ``compare --json`` prints.
    figures : sequence of (caption, relative path)
    """
    rows = payload["rows"]
    s = payload["settings"]
    lines = ["# Wrapped against naive C-space topology", ""]
    if payload.get("partial"):
        lines += [
            f"> **Partial sweep**: stopped after {len(rows)} of {s.get('tasks')} runs.",
            "",
        ]
    lines += [
        "## Settings",
        "",
        f"- scenes: {', '.join(f'`{p}`' for p in s['scenes'])}",
        f"- planners: {', '.join(s['planners'])}; metrics: {', '.join(s['metrics'])}",
        f"- {s['runs']} runs per (scene, query, planner, metric), {s['time_s']:g} s per run "
        f"(planning plus simplification), simplification "
        f"{'on' if s['simplify'] else 'off'}",
        f"- sweep seed {s['seed']}; executor: {s['executor']}",
        f"- rows: {len(rows)} of {s['tasks']} "
        f"(= problems × planners × metrics × runs); ompl {s.get('ompl_version', '?')}",
        "",
        "## Naive / wrapped ratios",
        "",
        "Ratio of medians, naive over wrapped, over paired runs; 95% stratified bootstrap "
        f"interval ({s['bootstrap']['resamples']} resamples). A length ratio above 1 means "
        "the naive planner's paths are longer.",
        "",
        "| planner | length ratio | 95% CI | pairs | time ratio | 95% CI | pairs "
        "| execution ratio | 95% CI | pairs |",
        "|---|---:|---|---:|---:|---|---:|---:|---|---:|",
    ]
    for r in payload["ratios"]:
        lines.append(
            f"| {r['planner']} | {fmt_num(r['length_ratio'], 2)} "
            f"| {fmt_ci(r['length_ratio_ci'])} | {r['length_pairs']} "
            f"| {fmt_num(r['time_ratio'], 2)} | {fmt_ci(r['time_ratio_ci'])} "
            f"| {r['time_pairs']} | {fmt_num(r.get('duration_ratio'), 2)} "
            f"| {fmt_ci(r.get('duration_ratio_ci'))} | {r.get('duration_pairs', 0)} |"
        )
    lines += [
        "",
        "## Per planner and metric (all problems pooled)",
        "",
        "| planner | metric | runs | success | median length | length IQR | median time (s) "
        "| p95 time (s) | median execution (s) | untimed | long way "
        "| median validity checks | median motion checks |",
        "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in payload["summary"]:
        lines.append(
            f"| {r['planner']} | {r['metric']} | {r['runs']} | {fmt_pct(r['success_rate'])} "
            f"| {fmt_num(r['length_median'])} | {fmt_num(r['length_iqr'])} "
            f"| {fmt_num(r['time_median_s'])} | {fmt_num(r['time_p95_s'])} "
            f"| {fmt_num(r.get('duration_median_s'))} | {r.get('untimed', 0)} "
            f"| {fmt_pct(r['long_way_share'])} | {fmt_num(r['validity_checks_median'], 0)} "
            f"| {fmt_num(r['motion_checks_median'], 0)} |"
        )
    lines += [
        "",
        "## Per problem",
        "",
        "| scene / query | planner | metric | success | median length | median time (s) "
        "| median execution (s) | long way |",
        "|---|---|---|---:|---:|---:|---:|---:|",
    ]
    for r in summarize(rows, by=("scene", "query", "planner", "metric")):
        lines.append(
            f"| {r['scene']} / {r['query']} | {r['planner']} | {r['metric']} "
            f"| {fmt_pct(r['success_rate'])} | {fmt_num(r['length_median'])} "
            f"| {fmt_num(r['time_median_s'])} | {fmt_num(r['duration_median_s'])} "
            f"| {fmt_pct(r['long_way_share'])} |"
        )
    untimed = [r for r in rows if r.get("duration_error")]
    if untimed:
        lines += [
            "",
            f"{len(untimed)} solved run(s) were not timed (no execution time), e.g. "
            f"{untimed[0]['scene']} {untimed[0]['metric']}: `{untimed[0]['duration_error']}`",
        ]
    errors = [r for r in rows if r.get("error") and not r.get("internal")]
    if errors:
        lines += ["", f"{len(errors)} run(s) stopped with an error, e.g.: `{errors[0]['error']}`"]
    internal = [r for r in rows if r.get("internal")]
    if internal:
        lines += [
            "",
            f"**{len(internal)} run(s) hit an internal error** (a bug; their rows are kept "
            f"and counted as unsolved), e.g.: `{internal[0]['error']}`",
        ]
    if figures:
        lines += ["", "## Figures", ""]
        for caption, rel in figures:
            lines += [f"![{caption}]({rel})", "", f"*{caption}*", ""]
    lines += [
        "",
        "## How the numbers are computed",
        "",
        "- **Runs and seeds.** One run is one (scene, query, planner, metric, run index). "
        "Its seed is the first 4 bytes of SHA-256(`seed|scene|query|planner|run`); the metric "
        "is not part of it, so the wrapped run and its naive twin share a seed (paired runs), "
        "and a deterministic planner gives the same row on any executor.",
        "- **Solved** means an exact solution within the time limit; approximate solutions "
        "count as failures. Success rate = solved / runs.",
        "- **Length** is the true (wrapped-metric) length of the motion the path traces: a "
        "naive path is measured along the long way its interpolation sweeps. Statistics of "
        "lengths use solved runs only; IQR = q75 − q25.",
        "- **Time** is the total wall time of a run (setup, planning, simplification); an "
        "unsolved run counts its full time.",
        "- **Execution time** is the duration of the solved path timed by TOPP-RA "
        "(`PlanResult.trajectory`: blended, re-checked against the scene) under the URDF's "
        "velocity limits and the scene's `planner.trajectory`, else 1 rad/s (m/s) and "
        "2 rad/s² (m/s²). A naive plan is timed along the long way it sweeps. **Naive SE(3) "
        "runs are not timed**: their roll-pitch-yaw interpolation is no rigid motion, so no "
        "honest body-velocity limit applies to it; such a row has no execution time and a "
        "`duration_error`, and its pair is left out of the execution ratio, which uses pairs "
        "timed under both metrics.",
        "- **Long way**: the path, densified with its own metric's interpolation and "
        "unwrapped, turns some angle column by more than π net (end minus start). Shares are "
        "over solved runs. SE(3) rotations have no angle column and never count.",
        "- **Ratios**: median over naive runs / median over wrapped runs, per planner; the "
        "length ratio over pairs solved under both metrics, the time ratio over all pairs. "
        "The interval resamples pairs with replacement within each (scene, query) (a "
        "stratified percentile bootstrap, seeded NumPy generator) and takes the 2.5% and "
        "97.5% quantiles of the resampled ratios.",
        "",
    ]
    return "\n".join(lines)


def write_report(
    outdir: str | Path,
    payload: Mapping,
    *,
    scenes: Mapping[str, Any] | None = None,
    paths: Mapping | None = None,
) -> list[Path]:
    """Write ``report.md`` and the figures of a sweep into ``outdir``.

    Parameters
    ----------
    outdir : path
        An existing, writable folder.
    payload : mapping
        ``{rows, summary, ratios, partial, settings}``.
    scenes : mapping of scene name to Scene, optional
        Needed for the torus figures (the validity checker draws the C-obstacles).
    paths : mapping, optional
        ``(scene, query, planner, metric, run) -> (N, d) waypoints`` of the runs
        that kept their path.

    Returns
    -------
    list of Path
        The files written.
    """
    from ..geometry2d.figures import save_figure

    out = Path(outdir)
    rows = payload["rows"]
    written: list[Path] = []
    figures: list[tuple[str, str]] = []
    if rows:
        fig = figure_boxplots(
            rows,
            "length",
            ylabel="path length (true metric)",
            title="Path length of solved runs, per planner and metric",
            solved_only=True,
        )
        written.append(save_figure(fig, out / "length_boxplot.png"))
        figures.append(("Path length (true metric) of solved runs", "length_boxplot.png"))
        fig = figure_boxplots(
            rows,
            "time_s",
            ylabel="total time per run (s, log scale)",
            title="Time per run (planning + simplification), per planner and metric",
            solved_only=False,
            log_scale=True,
        )
        written.append(save_figure(fig, out / "time_boxplot.png"))
        figures.append(("Total time per run, all runs", "time_boxplot.png"))
        for caption, path in _torus_figures(out, rows, paths or {}, scenes or {}):
            written.append(path)
            figures.append((f"{caption}: the torus as a square, wrapped and naive", path.name))
    report = out / "report.md"
    report.write_text(markdown_report(payload, figures))
    written.append(report)
    return written
