"""Speed against accuracy: each run of a fidelity study against its reference run.

Shared by the fidelity studies (``ch6-fidelity``, ``ch7-fidelity``): the relative
change of named scalar results against the first (most faithful) run, and the
chart of wall time against that change from which a study's quick fidelity is
chosen; and, for the SPH studies, the expected cost of a run at a finer spacing or
with an absorbing layer.
"""
from __future__ import annotations

import math
from typing import Callable, Mapping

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
