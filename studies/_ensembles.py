"""Ensembles of packings: a reduced model against its reference, judged by the scatter.

A chaotic result (chip formation in a bonded-particle cut) moves by tens of per cent
between two packings of the same material, so one run per model cannot tell a bias
from scatter.  Each model (``variant``) runs on several packings; per quantity this
module gives the mean, the sample standard deviation and the standard error, and the
acceptance rule of the cutting issue: a variant is accepted where its mean lies within
the reference's scatter (one sample standard deviation of the reference runs) or within
``tolerance`` (a fraction) of the reference mean, whichever is larger.
"""
from __future__ import annotations

import math
from typing import Callable, Mapping, Sequence

from tbc_analysis.post.stats import mean_sd

Quantity = Callable[[dict], float]


def compare_ensembles(groups: Mapping[str, Sequence[dict]], quantities: Mapping[str, Quantity],
                      reference: str, tolerance: float = 0.10,
                      archived: Mapping[str, Mapping[str, Sequence[float]]] | None = None
                      ) -> list[dict]:
    """Per variant (in the order of ``groups``): per quantity the mean, sd and n over its runs'
    metrics, the change of the mean against the reference's mean (a fraction), the allowed
    band max(sd_ref, tolerance |mean_ref|) and whether the mean lies in it.

    ``groups`` maps a variant name to the metrics of its runs (one dict per packing);
    a quantity that a run lacks or that is not finite is left out of that run's count.
    ``archived`` (variant -> quantity -> (mean, sd, n)), where given, holds ensembles measured
    earlier (:func:`archived_ensemble`), which stand for those variants' runs: their rows show
    them, the reference is judged by its archived values if it is among them, and their
    entries in ``groups`` may be empty.
    """
    if reference not in groups:
        raise KeyError(f"compare_ensembles: reference {reference!r} not among {list(groups)}")
    if not 0.0 <= tolerance < 1.0:
        raise ValueError(f"compare_ensembles: tolerance {tolerance!r} must lie in [0, 1)")
    archived = archived or {}

    def stats(variant, name, q):
        if variant in archived:
            return tuple(archived[variant].get(name, (math.nan, math.nan, 0)))
        vals = []
        for m in groups[variant]:
            try:
                vals.append(float(q(m)))
            except (KeyError, TypeError, ValueError):
                continue
        return mean_sd(vals)

    ref = {name: stats(reference, name, q) for name, q in quantities.items()}
    rows = []
    for variant, runs in groups.items():
        is_arch = variant in archived
        runs_n = (max((int(v[2]) for v in archived[variant].values()), default=0) if is_arch
                  else len(runs))
        row = {"variant": variant, "runs": runs_n, "quantities": {}, "archived": is_arch}
        for name, q in quantities.items():
            m, sd, n = stats(variant, name, q)
            n = int(n)
            rm, rsd, rn = ref[name]
            band = max(rsd, tolerance * abs(rm)) if rn else math.nan
            change = (m - rm) / abs(rm) if rn and rm != 0 and n else math.nan
            row["quantities"][name] = {
                "mean": m, "sd": sd, "n": n, "se": sd / math.sqrt(n) if n else math.nan,
                "change": change, "band": band,
                # a quantity the reference lacks judges nothing (None); one the variant lacks
                # refuses it
                "accepted": None if not rn else bool(n and abs(m - rm) <= band)}
        row["accepted"] = all(v["accepted"] for v in row["quantities"].values()
                              if v["accepted"] is not None)
        rows.append(row)
    return rows


def ensemble_chart(page, rows: list[dict], walls: Mapping[str, float], slug: str, caption: str,
                   reference: str, clip_pct: float = 100.0) -> None:
    """Mean wall time of a variant's runs against the change of its mean (%), with error bars
    of one standard deviation of the variant's runs relative to the reference mean, one marker
    per quantity (spread a little along the time axis so that they do not hide each other),
    filled where the mean lies in that quantity's acceptance band, hollow where it does not.

    The change axis ends at ``clip_pct`` (one quantity several times off would otherwise squash
    the others to a line): a change beyond it is drawn at the axis' edge as an arrowhead with its
    value written beside it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(rows[0]["quantities"])
    ref = next(r for r in rows if r["variant"] == reference)
    fig, ax = plt.subplots(figsize=(9.0, 4.3))
    off_axis: dict[str, int] = {}   # variant -> how many of its values lie off the axis so far
    for k, q in enumerate(names):
        rq = ref["quantities"][q]
        spread = 1.04 ** (k - (len(names) - 1) / 2)
        for r in rows:
            v = r["quantities"][q]
            if not v["n"] or not math.isfinite(v["change"]):
                continue
            err = 100 * v["sd"] / abs(rq["mean"]) if rq["mean"] else 0.0
            col = plt.cm.tab20(k % 20)
            x, y = walls[r["variant"]] * spread, 100 * v["change"]
            mfc = col if v["accepted"] else "none"
            if abs(y) > clip_pct:   # off the axis: an arrowhead at its edge, the value beside it
                edge = math.copysign(0.97 * clip_pct, y)
                ax.plot([x], [edge], "^" if y > 0 else "v", color=col, mfc=mfc, ms=8,
                        label=q if r is rows[0] else None)
                k_off = off_axis[r["variant"]] = off_axis.get(r["variant"], 0) + 1
                ax.annotate(f"{y:+.0f} %", (x, edge), textcoords="offset points", fontsize=6,
                            xytext=(5, -8 * k_off if y > 0 else 8 * k_off), color=col)
                continue
            ax.errorbar([x], [y], yerr=[err], fmt="osD^v<>p"[k % 8], color=col, capsize=3,
                        mfc=mfc, label=q if r is rows[0] else None)
    for i, r in enumerate(sorted(rows, key=lambda r: walls[r["variant"]])):
        ax.annotate(r["variant"] + ("" if r["variant"] == reference else
                                    (": accepted" if r["accepted"] else ": refused")),
                    (walls[r["variant"]], 1.0), xycoords=("data", "axes fraction"),
                    xytext=(0, 4 + 10 * (i % 2)), textcoords="offset points", fontsize=8,
                    ha="center")   # neighbours alternate in height so that their names do not overlap
    ax.set_ylim(-clip_pct, clip_pct)
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xscale("log")
    ax.set_xlabel("mean wall time of a run (s)")
    ax.set_ylabel(f"change of the mean against '{reference}' (%)")
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5),
              title="hollow: outside its band", title_fontsize=7)
    fig.tight_layout()
    page.figure(fig, slug, caption)
    plt.close(fig)


def chip_histogram(ax, groups: Mapping[str, Sequence[dict]]) -> None:
    """Chip size distributions on ``ax``, one step line per group (name -> the metrics of its
    runs, each with ``chips.sizes_particles``), pooled over the group's runs and shown per
    run, on log-spaced bins of particle counts.  Where every run gives the width of its cut
    (``width_m``), the counts are per mm of that width, so that cuts of different widths
    compare."""
    import numpy as np

    per_mm = all("width_m" in m for runs in groups.values() for m in runs)
    for k, (name, runs) in enumerate(groups.items()):
        sizes = [np.asarray(m["chips"]["sizes_particles"], float) for m in runs]
        weights = [np.full(s.size, 1.0 / len(runs) / (1e3 * m["width_m"] if per_mm else 1.0))
                   for s, m in zip(sizes, runs)]
        if sum(s.size for s in sizes):
            pooled = np.concatenate(sizes)
            ax.hist(pooled, bins=np.logspace(0, np.log10(max(pooled.max(), 2)) + 0.1, 15),
                    histtype="step", color=f"C{k}", label=f"{name} ({len(runs)} runs)",
                    weights=np.concatenate(weights))
    ax.set_xscale("log")
    ax.set_xlabel("chip size (particles)")
    ax.set_ylabel("chips per run and mm of cut width" if per_mm else "chips per run")
    ax.legend(fontsize=7)


def archived_ensemble(path, fidelity: str, run_ids: Sequence[str]) -> dict | None:
    """The archived ensemble of ``fidelity`` whose runs are exactly ``run_ids`` (the run folders'
    names, ``<run>-<hash of configuration, seed and inputs>``, so a changed configuration or
    calibrated material matches none), from the JSON file ``path``; None where there is none.

    An ensemble that costs hours (the full cutting model) is measured once and kept in the
    repository, since run folders are not: ``{"ensembles": [{"fidelity", "run_ids",
    "quantities": {name: [mean, sd, n]}, "engine_wall_s", "failure_modes", "measured", "cpu",
    "source"}]}``."""
    import json
    from pathlib import Path

    p = Path(path)
    if not p.exists():
        return None
    for e in json.loads(p.read_text())["ensembles"]:
        if e["fidelity"] == fidelity and sorted(e["run_ids"]) == sorted(run_ids):
            return e
    return None


def ensemble_record(fidelity: str, run_ids: Sequence[str], runs: Sequence[dict],
                    quantities: Mapping[str, Quantity], **about) -> dict:
    """An ensemble of finished runs as :func:`archived_ensemble` reads it: per quantity the
    mean, sample sd and n at full precision; ``about`` adds the provenance (date, CPU, ...)."""
    rows = compare_ensembles({fidelity: runs}, quantities, fidelity)
    return dict({"fidelity": fidelity, "run_ids": sorted(run_ids),
                 "quantities": {k: [v["mean"], v["sd"], v["n"]]
                                for k, v in rows[0]["quantities"].items()}}, **about)
