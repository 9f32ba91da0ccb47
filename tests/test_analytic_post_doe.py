"""main_effects against hand-computed means and an exactly additive response."""

import itertools

import numpy as np
import pytest

from tbc_analysis.post import main_effects

DEPTH = {20: 0.0, 30: 50.0, 40: 130.0}   # additive parts of a synthetic response
SPEED = {2.5: 0.0, 5.0: -20.0}
RAKE = {11.6: 35.0, 26.6: 0.0}


def _grid(interaction=0.0):
    runs = []
    for d, v, a in itertools.product(DEPTH, SPEED, RAKE):
        y = 400.0 + DEPTH[d] + SPEED[v] + RAKE[a] + interaction * (d - 30) * (v - 3.75)
        runs.append(dict(d=d, v=v, a=a, fx=y))
    return runs


def test_balanced_grid_gives_plain_level_means():
    rng = np.random.default_rng(4)
    runs = _grid()
    for r in runs:
        r["fx"] += rng.normal(0.0, 10.0)    # not additive: the model means must still be the plain means
    me = main_effects(runs, ["d", "v", "a"], "fx")
    for f in ("d", "v", "a"):
        for lv, m in zip(me.levels[f], me.means[f]):
            plain = np.mean([r["fx"] for r in runs if r[f] == lv])
            assert m == pytest.approx(plain, rel=1e-12)
    assert me.grand_mean == pytest.approx(np.mean([r["fx"] for r in runs]), rel=1e-12)
    assert 0.0 < me.r2_additive < 1.0


def test_additive_response_recovered_with_runs_missing():
    runs = _grid()
    del runs[7], runs[2], runs[0]          # three failed runs: unbalanced, plain means would be biased
    me = main_effects(runs, ["d", "v", "a"], "fx")
    base = 400.0 + np.mean(list(SPEED.values())) + np.mean(list(RAKE.values()))
    assert me.means["d"] == pytest.approx([base + DEPTH[d] for d in (20, 30, 40)], rel=1e-12)
    assert me.span("v") == pytest.approx(20.0, rel=1e-12)
    assert me.span("a") == pytest.approx(35.0, rel=1e-12)
    assert me.r2_additive == pytest.approx(1.0, abs=1e-12)
    plain = np.mean([r["fx"] for r in runs if r["d"] == 20])
    assert abs(plain - me.means["d"][0]) > 1.0     # the plain mean is off: the model form matters here


def test_interaction_lowers_r2():
    assert main_effects(_grid(interaction=40.0), ["d", "v", "a"], "fx").r2_additive < 0.9


def test_errors():
    runs = _grid()
    with pytest.raises(ValueError, match="single level"):
        main_effects([r for r in runs if r["v"] == 5.0], ["d", "v"], "fx")
    with pytest.raises(ValueError, match="cannot separate"):
        main_effects([dict(r, w=r["v"]) for r in runs], ["v", "w"], "fx")
    bad = [dict(r) for r in runs]
    bad[2]["fx"] = float("nan")
    with pytest.raises(ValueError, match=r"not finite in runs \[2\]"):
        main_effects(bad, ["d"], "fx")
    with pytest.raises(ValueError, match="lacks"):
        main_effects([{"d": 1}], ["d"], "fx")
