"""Speed against accuracy: each run of a fidelity study against its reference run.

Shared by the fidelity studies (``ch6-fidelity``, ``ch7-fidelity``): the relative
change of named scalar results against the first (most faithful) run, and the
chart of wall time against that change from which a study's quick fidelity is
chosen; and, for the SPH studies, the expected cost of a run at a finer spacing or
with an absorbing layer, the grid-convergence tables, and the means of ensembles of
seeded runs at each spacing (a jittered lattice) with the resolution of their changes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

from tbc_analysis.post.stats import mean_sd

Quantity = Callable[[dict], float]


def resolution_cost(dx_ref_m: float, dx_m: float, dim: int = 2) -> float:
    """Expected cost of a run at spacing ``dx_m`` against one at ``dx_ref_m`` (``RunSpec.cost``):
    particles scale as dx^-dim and, with the time step ∝ dx, steps as dx^-1."""
    return (dx_ref_m / dx_m) ** (dim + 1)


def layer_cost(width_m: float, depth_m: float, layer_m: float) -> float:
    """Expected cost of a 2D block of width × depth with an absorbing layer of ``layer_m`` added at
    both sides and the bottom, against the block without it (``RunSpec.cost``): the area ratio."""
    return (width_m + 2.0 * layer_m) * (depth_m + layer_m) / (width_m * depth_m)


def relative_changes(outcomes, quantities: Mapping[str, Quantity]) -> list[dict]:
    """Per run: name, wall time (s), particle count and ``|q / q_ref - 1|`` per quantity.

    The reference is ``outcomes[0]``.  A quantity whose reference value is 0 gives
    NaN (a relative change is undefined there); the table then shows the values.
    """
    ref = outcomes[0].metrics
    rows = []
    for o in outcomes:
        m = o.metrics
        change = {}
        for name, q in quantities.items():
            r, v = q(ref), q(m)
            change[name] = abs(v / r - 1.0) if r != 0 else math.nan
        n, steps = m.get("n_particles"), m.get("steps")
        rows.append({"name": o.spec.name, "wall_s": m.get("engine_wall_s", o.wall_time_s),
                     "particles": n, "particle_steps": n * steps if n and steps else None,
                     "change": change})
    return rows


XLABELS = {"wall_s": "wall time of the run (s)", "particles": "particles",
           "particle_steps": "particles x time steps (cost without the machine's load)"}


def chart(page, rows: list[dict], slug: str, caption: str, x: str = "wall_s") -> None:
    """Cost (``x``: wall time, particle count or particle-steps) against the change in %, log x.

    One marker per quantity, one point per run; the reference's x is the dashed line.
    Wall times measured on a shared machine mix in the load of other jobs; particle-steps
    are the machine-independent cost of an explicit DEM or SPH run.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    markers = "oxs^vD+*"
    names = list(rows[0]["change"])
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for k, q in enumerate(names):
        pts = [(r[x], 100 * r["change"][q]) for r in rows[1:] if not math.isnan(r["change"][q])]
        if pts:
            ax.scatter(*zip(*pts), marker=markers[k % len(markers)], label=q)
    for r in rows[1:]:
        finite = [v for v in r["change"].values() if not math.isnan(v)]
        if finite:
            ax.annotate(r["name"], (r[x], 100 * finite[0]), xytext=(4, 4),
                        textcoords="offset points", fontsize=8)
    ax.axvline(rows[0][x], color="k", lw=0.8, ls="--", label=f"reference ({rows[0]['name']})")
    ax.set_xscale("log")
    ax.set_xlabel(XLABELS[x])
    ax.set_ylabel("change against the reference (%)")
    ax.legend(fontsize=7)
    page.figure(fig, slug, caption)
    plt.close(fig)


# ----------------------------------------------------------------------------- grid convergence
@dataclass(frozen=True)
class ConvergenceQuantity:
    """A scalar result of a run for a grid-convergence table: its metric key, a label, the
    factor from its SI unit to the displayed unit, and the displayed unit."""

    key: str
    label: str
    scale: float = 1.0
    unit: str = "-"


def convergence_record(case: str, q: ConvergenceQuantity, dx_m: Sequence[float], values: Sequence[float],
                       wall_s: Sequence[float], run_names: Sequence[str], production_dx_m: float,
                       goal: float) -> dict:
    """Grid convergence of one quantity of one case from plain lists (any order of dx, in m; values
    in the quantity's own SI unit; wall times in s).  Finest first: Roache's three-grid result of
    the three finest (:func:`tbc_analysis.post.grid_convergence`), that of the next coarser triple
    where there are four or more (does the order hold?), the least-squares fit over all (four or
    more), the reference the errors are taken against (the Richardson value where the three finest
    converge monotonically, else the finest value, said in ``reference``), per dx the relative
    error |f_i - f_ref| / |f_ref|, and the cheapest dx whose estimated error F_s |f_i - f_ref| / |f_i|
    is within ``goal`` (a fraction; None without a Richardson value).  ``display_scale`` /
    ``display_unit`` are for the table.  JSON-ready: None where a number does not exist, never NaN.
    """
    from tbc_analysis.post import grid_convergence, least_squares_convergence

    order = sorted(range(len(dx_m)), key=lambda i: dx_m[i])
    dx = [float(dx_m[i]) for i in order]
    f = [float(values[i]) for i in order]
    rec = dict(case=case, quantity=q.key, label=q.label, display_unit=q.unit, display_scale=q.scale, dx_m=dx,
               values=f, wall_s=[float(wall_s[i]) for i in order], run_names=[run_names[i] for i in order],
               production_dx_m=production_dx_m, goal=goal, three_grid=None, three_grid_coarser=None,
               least_squares=None)
    if len(f) >= 3:
        rec["three_grid"] = grid_convergence(dx[:3], f[:3]).as_dict()
        if len(f) >= 4:
            rec["three_grid_coarser"] = grid_convergence(dx[1:4], f[1:4]).as_dict()
            rec["least_squares"] = least_squares_convergence(dx, f).as_dict()
    g3 = rec["three_grid"]
    richardson = g3 is not None and g3["kind"] == "monotonic"
    ref = g3["f_extrapolated"] if richardson else f[0]
    rec["reference"] = "Richardson value of the three finest runs" if richardson else \
        f"finest run (dx {dx[0] * 1e6:g} µm): the three finest runs give no Richardson value" \
        + (f" ({g3['kind']})" if g3 else " (fewer than three runs)")
    rec["f_reference"] = ref
    rec["relative_error"] = [abs(v - ref) / abs(ref) if ref else None for v in f]
    rec["cheapest_dx_within_goal_m"] = None
    if richardson:
        fs = g3["safety_factor"]
        est = [fs * abs(v - ref) / abs(v) if v else None for v in f]
        ok = [d for d, e in zip(dx, est) if e is not None and e <= goal]
        rec["estimated_error"] = est
        rec["cheapest_dx_within_goal_m"] = max(ok) if ok else None
    return rec


def convergence_records(series: Mapping[str, Sequence], quantities: Sequence[ConvergenceQuantity],
                        production_dx_m: float, goal: float, dx_key: str = "dx_m") -> list[dict]:
    """:func:`convergence_record` of each quantity over each series of runs (the same case at
    several dx): ``series`` maps a case label to its outcomes (any order; each a successful run
    with ``metrics[dx_key]`` in m); the wall time of a run is its ``engine_wall_s``.  A quantity
    that a run's metrics lack (a run from before it was added) gets ``missing_in`` and no numbers.
    """
    out = []
    for case, runs in series.items():
        dx = [float(o.metrics[dx_key]) for o in runs]
        wall = [float(o.metrics.get("engine_wall_s", o.wall_time_s or 0.0)) for o in runs]
        names = [o.spec.name for o in runs]
        for q in quantities:
            missing = [o.spec.name for o in runs if o.metrics.get(q.key) is None]
            if missing:   # reported, not guessed
                rec = convergence_record(case, q, dx, [0.0] * len(runs), wall, names, production_dx_m, goal)
                n = len(runs)
                rec.update(values=[None] * n, missing_in=missing, three_grid=None, three_grid_coarser=None,
                           least_squares=None, reference=None, f_reference=None, relative_error=[None] * n,
                           cheapest_dx_within_goal_m=None)
                rec.pop("estimated_error", None)
                out.append(rec)
                continue
            out.append(convergence_record(case, q, dx, [o.metrics[q.key] for o in runs], wall, names,
                                          production_dx_m, goal))
    return out


@dataclass(frozen=True)
class _EnsembleSpec:
    name: str
    config: object


@dataclass(frozen=True)
class EnsembleMean:
    """The mean of the runs of one resolution that differ only in a seed (an outcome-like record:
    ``spec.name``, ``spec.config`` of the first run, ``metrics`` = the mean of every numeric metric,
    with ``<key>_sd`` its sample standard deviation, ``<key>_se`` its standard error and
    ``ensemble_n`` the number of runs; ``wall_time_s`` the members' mean wall time where they
    have one), so that :func:`convergence_records` takes the means."""

    spec: _EnsembleSpec
    metrics: dict
    members: tuple
    wall_time_s: float | None = None


def ensemble_means(runs: Sequence, dx_key: str = "dx_m") -> list[EnsembleMean]:
    """Group ``runs`` (outcomes with ``metrics[dx_key]``) by dx and average each group's numeric
    metrics; a metric missing or None in any member is left out of that group's mean."""
    groups: dict[float, list] = {}
    for o in runs:
        groups.setdefault(round(float(o.metrics[dx_key]), 15), []).append(o)
    out = []
    for dx in sorted(groups, reverse=True):
        g = groups[dx]
        m = {}
        for k in g[0].metrics:
            vals = [o.metrics.get(k) for o in g]
            if any(not isinstance(v, (int, float)) or isinstance(v, bool) for v in vals):
                continue
            mean, sd, n = mean_sd(vals, drop_nonfinite=False)
            m[k] = mean
            m[f"{k}_sd"], m[f"{k}_se"] = sd, sd / math.sqrt(n)
        m["ensemble_n"] = len(g)
        base = g[0].spec.name.rsplit("-s", 1)[0]
        walls = [o.wall_time_s for o in g if getattr(o, "wall_time_s", None) is not None]
        out.append(EnsembleMean(_EnsembleSpec(f"{base} (mean of {len(g)})", g[0].spec.config), m, tuple(g),
                                sum(walls) / len(walls) if walls else None))
    return out


def ensemble_table(page, series: Mapping[str, Sequence[EnsembleMean]], quantities: Sequence[ConvergenceQuantity],
                   caption: str, csv_name: str) -> dict:
    """Per case and quantity, per dx: mean +- sd (n runs), and per refinement the change of the mean
    over its combined standard error, z = (f_fine - f_coarse) / sqrt(SE_fine^2 + SE_coarse^2): a
    |z| below 2 is a change the ensemble does not resolve.  Returns the same as JSON-ready dicts."""
    rows, out = [], {}
    for case, means in series.items():
        means = sorted(means, key=lambda e: -e.metrics["dx_m"])
        for q in quantities:
            if any(q.key not in e.metrics for e in means):
                continue
            pts = [dict(dx_m=e.metrics["dx_m"], n=e.metrics["ensemble_n"], mean=e.metrics[q.key],
                        sd=e.metrics[f"{q.key}_sd"], se=e.metrics[f"{q.key}_se"]) for e in means]
            for a, b in zip(pts, pts[1:]):
                se = math.hypot(a["se"], b["se"])
                b["z_vs_coarser"] = (b["mean"] - a["mean"]) / se if se > 0 else None
            out.setdefault(case, {})[q.key] = pts
            rows.append([case, f"{q.label} ({q.unit})"]
                        + [f"{p['mean'] * q.scale:.4g} ± {p['sd'] * q.scale:.2g} ({p['n']})" for p in pts]
                        + ["; ".join("—" if p.get("z_vs_coarser") is None else f"{p['z_vs_coarser']:+.1f}"
                                     for p in pts[1:])])
    dxs = sorted({p["dx_m"] for c in out.values() for q in c.values() for p in q}, reverse=True)
    page.table(caption, ["case", "quantity"] + [f"dx {d * 1e6:g} µm: mean ± sd (n)" for d in dxs]
               + ["z of each refinement (change / combined SE)"], rows, csv_name=csv_name)
    return out


def _num(x, scale=1.0):
    return "—" if x is None else x * scale


def convergence_table(page, records: list[dict], caption: str, csv_name: str) -> None:
    """One row per case and quantity: the value at each dx (displayed unit), the observed order p,
    the Richardson value and the GCI of the finest run (three finest runs), the asymptotic ratio,
    the order of the next coarser triple, the least-squares order / limit / uncertainty, the kind."""
    dxs = sorted({d for r in records for d in r["dx_m"]})
    rows = []
    for r in records:
        s = r["display_scale"]
        by_dx = dict(zip(r["dx_m"], r["values"]))
        g, gc, ls = r["three_grid"] or {}, r["three_grid_coarser"] or {}, r["least_squares"] or {}
        rows.append([r["case"], f"{r['label']} ({r['display_unit']})"] + [_num(by_dx.get(d), s) for d in dxs]
                    + [_num(g.get("p")), _num(g.get("f_extrapolated"), s), _num(g.get("gci_fine"), 100.0),
                       _num(g.get("asymptotic_ratio")), _num(gc.get("p")), _num(ls.get("p")),
                       _num(ls.get("f_extrapolated"), s), _num(ls.get("uncertainty"), s),
                       _num(r["cheapest_dx_within_goal_m"], 1e6),
                       f"missing in {', '.join(r['missing_in'])} (rerun them)" if r.get("missing_in")
                       else g.get("kind", "fewer than 3 runs")])
    header = (["case", "quantity"] + [f"dx {d * 1e6:g} µm" for d in dxs]
              + ["p (3 finest)", "Richardson value", "GCI finest (%)", "GCI_23/(r^p GCI_12)", "p (next 3)",
                 "p (least squares)", "limit (least squares)", "U finest (least squares)",
                 "cheapest dx within goal (µm)", "kind (3 finest)"])
    page.table(caption, header, rows, csv_name=csv_name)


def convergence_chart(page, records: list[dict], slug: str, caption: str) -> None:
    """Relative error against the reference (Richardson value, else the finest run) against the
    run's wall time, one point per resolution, one panel per quantity and one line per case;
    the production resolution is the large open marker."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = list(dict.fromkeys(r["label"] for r in records))
    ncol = min(len(labels), 2)
    nrow = -(-len(labels) // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(6.0 * ncol, 4.2 * nrow), squeeze=False)
    for ax in axes.flat[len(labels):]:
        ax.set_visible(False)
    for ax, lab in zip(axes.flat, labels):
        for r in (r for r in records if r["label"] == lab):
            richardson = bool(r["reference"]) and r["reference"].startswith("Richardson")
            pts = [(w, 100 * e, d) for k, (w, e, d) in enumerate(zip(r["wall_s"], r["relative_error"], r["dx_m"]))
                   if e is not None and (richardson or k > 0)]   # against the finest run: not the finest itself
            if not pts:
                continue
            ref = "" if richardson else " (vs finest)"
            line, = ax.plot([p[0] for p in pts], [max(p[1], 1e-3) for p in pts], "o-", label=f"{r['case']}{ref}")
            for w, e, d in pts:
                ax.annotate(f"{d * 1e6:g}", (w, max(e, 1e-3)), xytext=(3, 3), textcoords="offset points", fontsize=7)
                if math.isclose(d, r["production_dx_m"]):
                    ax.plot([w], [max(e, 1e-3)], "o", ms=13, mfc="none", color=line.get_color())
        ax.axhline(100 * records[0]["goal"], color="k", lw=0.8, ls="--", label=f"goal {100 * records[0]['goal']:g} %")
        ax.set_xscale("log"); ax.set_yscale("log")
        ax.set_xlabel("wall time of the run (s, 1 thread)"); ax.set_ylabel("error against the reference (%)")
        ax.set_title(lab, fontsize=9); ax.legend(fontsize=7)
    fig.tight_layout()
    page.figure(fig, slug, caption)
    plt.close(fig)
