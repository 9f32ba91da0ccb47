"""Main effects of a factorial design matrix, from the additive (no-interaction) model.

A study matrix such as SPEC §6's (depth × speed × edge radius × rake) asks "what does each
factor do?".  The answer here is the estimated marginal mean of the response at each level
of each factor: fit

    y = b0 + sum over factors f of e_f[level of f] + residual

by least squares (one indicator column per level after the first), then average the fitted
model over every combination of the other factors' levels with equal weights.  For a
complete, balanced full factorial this equals the plain mean of the runs at that level; the
model form also gives the right answer when runs are missing (a failed run leaves the
matrix unbalanced, and plain means would then mix in the other factors' effects).

``r2_additive`` is the share of the response's variance that the additive model explains:
near 1, the factors act independently; well below 1, they interact and the main effects
alone do not describe the matrix.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

__all__ = ["MainEffects", "main_effects"]


@dataclass(frozen=True)
class MainEffects:
    levels: dict[str, list[Any]]             # factor -> its levels, sorted
    means: dict[str, list[float]]            # factor -> estimated marginal mean at each level
    grand_mean: float                        # the additive model averaged over the full grid
    r2_additive: float                       # variance share explained by the additive model
    n_runs: int

    def span(self, factor: str) -> float:
        """Largest minus smallest marginal mean of ``factor`` (the size of its effect)."""
        m = self.means[factor]
        return float(max(m) - min(m))


def main_effects(runs: Sequence[Mapping[str, Any]], factors: Sequence[str], response: str) -> MainEffects:
    """Main effects of ``factors`` on ``response`` over ``runs`` (one mapping per run).

    Raises ValueError when a response is not finite, when a factor has fewer than two
    levels, or when the runs cannot separate the factors (the additive model is then
    not identifiable: too few runs, or two factors that always change together).
    """
    factors = list(factors)
    if not factors:
        raise ValueError("main_effects needs at least one factor")
    if len(set(factors)) != len(factors):
        raise ValueError(f"factors must be distinct; got {factors}")
    for i, r in enumerate(runs):
        missing = [k for k in (*factors, response) if k not in r]
        if missing:
            raise ValueError(f"run {i} lacks {missing}")
    y = np.array([float(r[response]) for r in runs])
    if y.size == 0:
        raise ValueError("main_effects needs at least one run")
    if not np.all(np.isfinite(y)):
        bad = [i for i in range(y.size) if not np.isfinite(y[i])]
        raise ValueError(f"{response} is not finite in runs {bad}; leave failed runs out")
    levels = {f: sorted({r[f] for r in runs}) for f in factors}
    one_level = [f for f, lv in levels.items() if len(lv) < 2]
    if one_level:
        raise ValueError(f"factors {one_level} have a single level in these runs; a main effect needs two or more")
    cols = [np.ones(y.size)]
    for f in factors:
        for lv in levels[f][1:]:
            cols.append(np.array([1.0 if r[f] == lv else 0.0 for r in runs]))
    X = np.column_stack(cols)
    if np.linalg.matrix_rank(X) < X.shape[1]:
        raise ValueError(f"the {y.size} runs cannot separate the factors {factors} (additive model of "
                         f"{X.shape[1]} terms is rank deficient); add runs that vary them independently")
    beta, *_ = np.linalg.lstsq(X, y, rcond=None)
    effect: dict[str, np.ndarray] = {}
    k = 1
    for f in factors:
        n = len(levels[f])
        effect[f] = np.concatenate([[0.0], beta[k:k + n - 1]])
        k += n - 1
    offset = {f: float(np.mean(e)) for f, e in effect.items()}
    grand = float(beta[0] + sum(offset.values()))
    means = {f: [grand - offset[f] + float(e) for e in effect[f]] for f in factors}
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    ss_res = float(np.sum((y - X @ beta) ** 2))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else 1.0
    return MainEffects(levels=levels, means=means, grand_mean=grand, r2_additive=r2, n_runs=int(y.size))
