"""The AVX2 cluster-pair pass (sph/cluster_pass.hpp) against the scalar pair pass.

The scalar pass is the one the verification tests (wave speed, plate, rings, bar, Sod...) check
against exact solutions; the cluster pass evaluates the same terms in another order, so on the
same state both must give the same rates to rounding, in 2D and 3D, with either kernel, with
and without artificial stress, on one body, on two bodies (interface rule, or the surface contact) and on two coupled
bodies, with heat conduction, in the two-pass form a Newtonian fluid needs, serial and on two
threads (its per-thread sums). Its pair forces must also cancel in the total momentum, as the
scalar pass's do."""
import numpy as np
import pytest

import sph_ext as sx
from sph_ext import _core
from sph_ext import materials as M

needs_avx2 = pytest.mark.skipif(not _core.cluster_pass_available(), reason="CPU without AVX2: the cluster pass is not used")

DX = 2e-6


def _sim(dim, n_side, *, cluster, art=0.0, bodies=1, coupled=False, kernel="wendland", seed=3, **opts):
    # coupled: False (the interface rule), True (glued) or "contact" (interbody_contact)
    sim = sx.Simulation(dim, kernel=kernel, av_alpha=1.0, av_beta=2.0, art_stress_eps=art, cluster_pass=cluster,
                        interbody_coupling=coupled is True, interbody_contact=coupled == "contact", **opts)
    m = sim.add_material(M.zirconia())
    x = sx.lattice([0.0] * dim, [n_side * DX] * dim, DX)
    rng = np.random.default_rng(seed)
    x = x[rng.permutation(len(x))]                      # unsorted input: the layout must sort it
    x += rng.uniform(-0.1, 0.1, x.shape) * DX
    v = rng.uniform(-30.0, 30.0, x.shape)               # approaching and receding pairs (AV on and off)
    if bodies == 1:
        sim.add_block(x, m, DX, velocity=v, h_over_dx=1.2)
    else:
        top = x[:, -1] > 0.5 * n_side * DX
        sim.add_block(x[~top], m, DX, velocity=v[~top], h_over_dx=1.2, body=0)
        sim.add_block(x[top], m, DX, velocity=v[top], h_over_dx=1.2, body=1)
    sim.build()
    return sim


def _rates(s, heat=False):
    r = {"a": np.array(s.acceleration), "drho": np.array(s.density_rate), "de": np.array(s.energy_rate),
         "eps_dot": np.array(s.eps_dot)}
    if heat:
        r["dT"] = np.array(s.temperature_rate)
    return r


def _assert_same(r1, r0, rtol):
    for k in r0:
        scale = np.max(np.abs(r0[k]))
        assert scale > 0, k
        err = np.max(np.abs(r1[k] - r0[k])) / scale
        assert err < rtol, f"{k}: cluster pass differs from the scalar pass by {err:.2e} of its scale"


CASES = [(2, 24), (3, 9)]


@needs_avx2
@pytest.mark.usefixtures("sph_serial")
@pytest.mark.parametrize("dim,n_side", CASES)
@pytest.mark.parametrize("kernel", ["wendland", "cubic"])
@pytest.mark.parametrize("art", [0.0, 0.3])
@pytest.mark.parametrize("bodies,coupled", [(1, False), (2, False), (2, True), (2, "contact")])
def test_cluster_pass_gives_the_scalar_rates(dim, n_side, kernel, art, bodies, coupled):
    out = []
    for cluster in (True, False):
        sim = _sim(dim, n_side, cluster=cluster, art=art, bodies=bodies, coupled=coupled, kernel=kernel)
        s = sim.solver
        s.run_steps(3)                      # stress, damage and a moved state, then one more evaluation
        s.compute_rates()
        out.append((s.pair_pass_used, _rates(s)))
    assert out[0][0].startswith("cluster (AVX") and out[1][0] == "scalar"
    _assert_same(out[0][1], out[1][1], 1e-11)


@needs_avx2
@pytest.mark.usefixtures("sph_serial")
@pytest.mark.parametrize("dim,n_side", CASES)
def test_cluster_pass_conserves_momentum(dim, n_side):
    sim = _sim(dim, n_side, cluster=True, art=0.3)
    s = sim.solver
    s.run_steps(2)
    s.compute_rates()
    ma = np.array(s.mass)[:, None] * np.array(s.acceleration)
    assert s.pair_pass_used.startswith("cluster (AVX")
    assert np.max(np.abs(ma.sum(axis=0))) < 1e-12 * np.abs(ma).sum(axis=0).max()


@needs_avx2
def test_cluster_pass_on_two_threads():
    """2,744 particles (above the serial threshold): the rows are shared by two threads and the
    per-thread sums reduced; same rates as the scalar pass on one thread."""
    out = []
    for cluster, threads in ((True, 2), (False, 1)):
        with sx.num_threads(threads):
            sim = _sim(3, 14, cluster=cluster, art=0.3, bodies=2)
            s = sim.solver
            s.run_steps(2)
            s.compute_rates()
            out.append(_rates(s))
    _assert_same(out[0], out[1], 1e-11)


@needs_avx2
@pytest.mark.usefixtures("sph_serial")
def test_cluster_pass_run_follows_the_scalar_run():
    """40 steps with list rebuilds (a tiny Verlet skin: the layout is rebuilt and re-sorted every few
    steps): the two passes' trajectories stay together to rounding growth."""
    res = []
    for cluster in (True, False):
        sim = _sim(2, 24, cluster=cluster, art=0.3, bodies=2, neighbor_skin=1e-5)
        s = sim.solver
        s.run_steps(40)
        res.append((np.array(s.x), np.array(s.v), float(sum(np.sum(v) for k, v in s.energies().items()
                                                             if k in ("kinetic", "internal"))), s.rebuilds))
    assert res[0][3] == res[1][3] >= 5
    np.testing.assert_allclose(res[0][0], res[1][0], rtol=0, atol=1e-9 * DX)
    np.testing.assert_allclose(res[0][1], res[1][1], rtol=0, atol=1e-8 * np.abs(res[1][1]).max())
    assert abs(res[0][2] - res[1][2]) < 1e-10 * abs(res[1][2])


@pytest.mark.usefixtures("sph_serial")
@pytest.mark.parametrize("dim,opts", [(2, dict(xsph_eps=0.5)), (2, dict(kernel_correction=True)),
                                      (2, dict(cluster_pass=False)), (2, dict(art_stress_n=3.5, art=0.3)),
                                      (2, dict(mechanics=False, heat=True)), (1, {})])
def test_scalar_pass_where_the_cluster_pass_does_not_apply(dim, opts):
    opts = dict(opts)
    art = opts.pop("art", 0.0)
    cluster = opts.pop("cluster_pass", True)
    sim = _sim(dim, 10, cluster=cluster, art=art, **opts)
    sim.solver.compute_rates()
    assert sim.solver.pair_pass_used == "scalar"


def _sim_materials(dim, n_side, mats, *, cluster, heat=False, seed=5, **opts):
    """Two bodies side by side (lower: mats[0], upper: mats[1]), random velocities, and with heat a
    random temperature field."""
    sim = sx.Simulation(dim, av_alpha=1.0, av_beta=2.0, cluster_pass=cluster, heat=heat, **opts)
    ids = [sim.add_material(m) for m in mats]
    x = sx.lattice([0.0] * dim, [n_side * DX] * dim, DX)
    rng = np.random.default_rng(seed)
    x += rng.uniform(-0.1, 0.1, x.shape) * DX
    v = rng.uniform(-30.0, 30.0, x.shape)
    top = x[:, -1] > 0.5 * n_side * DX
    for b, sel in enumerate((~top, top)):
        sim.add_block(x[sel], ids[b], DX, velocity=v[sel], h_over_dx=1.2, body=b)
    s = sim.build()
    if heat:
        s.T[:] = 293.15 + 400.0 * rng.random(s.n)
    return sim


@needs_avx2
@pytest.mark.usefixtures("sph_serial")
@pytest.mark.parametrize("dim,n_side", CASES)
@pytest.mark.parametrize("case", ["heat", "heat_one_conductor", "newtonian", "newtonian_heat", "balsara_contact"])
def test_cluster_pass_heat_and_two_pass_modes(dim, n_side, case):
    """Heat conduction (fused), a body without conductivity beside a conductor (the k_j = 0 lanes),
    and the kinematics + force passes of a Newtonian fluid on a JH-2 solid (the jet's case), with and
    without heat, and the two passes of Balsara's switch on two solids in surface contact (alumina on
    zirconia: contact_coef with unequal moduli): the same rates as the scalar pass."""
    insulator = M.material(M.linear_eos(3000.0, 5000.0), M.elastic(3e10))
    water = M.water()
    water.thermal.k, water.thermal.cp = 0.6, 4180.0
    mats = {"heat": (M.zirconia(), M.zirconia()), "heat_one_conductor": (M.zirconia(), insulator),
            "newtonian": (M.zirconia(), M.water()), "newtonian_heat": (M.zirconia(), water),
            "balsara_contact": (M.zirconia(), M.alumina())}[case]
    heat = "heat" in case
    opts = dict(av_switch="balsara", interbody_contact=True) if case == "balsara_contact" else {}
    out = []
    for cluster in (True, False):
        sim = _sim_materials(dim, n_side, mats, cluster=cluster, heat=heat, **opts)
        s = sim.solver
        s.run_steps(2)
        s.compute_rates()
        out.append((s.pair_pass_used, _rates(s, heat)))
    assert out[0][0].startswith("cluster (AVX") and out[1][0] == "scalar"
    _assert_same(out[0][1], out[1][1], 1e-11)


@needs_avx2
@pytest.mark.usefixtures("sph_serial")
def test_cluster_pass_keeps_a_nan_inside_its_support():
    """A NaN velocity reaches only the density rates of the particles within that particle's support,
    in both passes (masked lanes are exact zeros), so the stability check names the same particle."""
    bad = []
    for cluster in (True, False):
        sim = _sim(2, 24, cluster=cluster)
        s = sim.solver
        s.compute_rates()
        s.v[100] = np.nan
        s.compute_rates()
        bad.append(~np.isfinite(np.array(s.density_rate)))
    r = np.linalg.norm(np.array(s.x) - np.array(s.x)[100], axis=1)
    np.testing.assert_array_equal(bad[0], bad[1])
    assert bad[0][100] and 0 < bad[0].sum() < len(r) and r[bad[0]].max() < 2.0 * 1.2 * DX * 1.1


@needs_avx2
@pytest.mark.usefixtures("sph_serial")
@pytest.mark.parametrize("dim", [2, 3])
def test_cluster_pass_on_scattered_particles_of_two_sizes(dim):
    """Uniformly random positions (no lattice: irregular clusters, some wider than the rest) in two
    blocks of different spacing and h, a gap of 0.7 dx between them (runs of the sort bridge it),
    both in one body: the cluster-pair list must still hold every pair in support."""
    out = []
    for cluster in (True, False):
        sim = sx.Simulation(dim, av_alpha=1.0, av_beta=2.0, cluster_pass=cluster)
        m = sim.add_material(M.zirconia())
        rng = np.random.default_rng(7)
        n1, n2 = (900, 200) if dim == 2 else (1500, 200)
        L = 12 * DX
        x1 = rng.uniform(0, L, (n1, dim))
        x2 = rng.uniform(0, L, (n2, dim))
        x2[:, -1] += L + 0.7 * DX
        for x, dxb in ((x1, L / n1 ** (1 / dim)), (x2, L / n2 ** (1 / dim))):
            sim.add_block(x, m, dxb, velocity=rng.uniform(-20, 20, x.shape), h_over_dx=1.3)
        sim.build()
        s = sim.solver
        s.compute_rates()
        out.append((s.pair_pass_used, s.n_pairs, s.n_cluster_pairs, _rates(s)))
    assert out[0][0].startswith("cluster") and out[0][1] == 0 and out[0][2] > 0
    assert out[1][0] == "scalar" and out[1][1] > 0 and out[1][2] == 0
    _assert_same(out[0][3], out[1][3], 1e-11)


@pytest.mark.skipif(_core.cluster_isa() < 2, reason="CPU without AVX-512VL")
@pytest.mark.usefixtures("sph_serial")
def test_avx2_and_avx512_rows_give_the_same_bits():
    """The AVX-512VL build of the row is the same 4-lane code with more registers: the same bits
    as the AVX2 + FMA build (both contract a * b + c the same way)."""
    out = []
    for isa in (1, 2):
        sim = _sim(3, 9, cluster=True, art=0.3, bodies=2, cluster_isa=isa)
        s = sim.solver
        s.run_steps(3)
        out.append((s.pair_pass_used, _rates(s)))
    assert out[0][0] == "cluster (AVX2)" and out[1][0] == "cluster (AVX-512VL)"
    for k in out[0][1]:
        np.testing.assert_array_equal(out[0][1][k], out[1][1][k])


@needs_avx2
@pytest.mark.usefixtures("sph_serial")
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("n", [1, 2, 3, 5, 9])
def test_cluster_pass_on_tiny_and_scattered_systems(dim, n):
    """A padded last cluster (n not a multiple of 4), a single particle, and particles 1 m apart
    from a close pair (a sparse grid of clusters): the same rates as the scalar pass."""
    out = []
    rng = np.random.default_rng(n)
    x = rng.uniform(0, 3 * DX, (n, dim))
    if n >= 5:
        x[-1] += 1.0           # far away: no neighbour
    for cluster in (True, False):
        sim = sx.Simulation(dim, av_alpha=1.0, av_beta=2.0, cluster_pass=cluster)
        m = sim.add_material(M.zirconia())
        sim.add_block(x, m, DX, velocity=rng.uniform(-10, 10, x.shape) if cluster else out[0][2], h_over_dx=1.2)
        sim.build()
        s = sim.solver
        s.compute_rates()
        out.append((s.pair_pass_used, _rates(s), np.array(s.v)))
    assert out[0][0].startswith("cluster") and out[1][0] == "scalar"
    for k in out[1][1]:
        scale = np.max(np.abs(out[1][1][k]))
        np.testing.assert_allclose(out[0][1][k], out[1][1][k], rtol=0, atol=1e-11 * scale + 1e-300)


@needs_avx2
@pytest.mark.usefixtures("sph_serial")
@pytest.mark.parametrize("dim,periodic,n_side", [(2, [True, False], 24), (2, [True, True], 20), (3, [False, True, False], 10),
                                                 (3, [True, True, True], 10), (3, [False, True, False], 6)])
def test_cluster_pass_with_periodic_axes(dim, periodic, n_side):
    """Periodic axes (minimum image per lane, a grid that tiles the period; the last case has a
    period of 6 dx, one grid cell across, as the 3D cutting slab): the scalar pass's rates."""
    L = n_side * DX
    out = []
    for cluster in (True, False):
        sim = sx.Simulation(dim, av_alpha=1.0, av_beta=2.0, art_stress_eps=0.3, cluster_pass=cluster,
                            periodic=periodic, box_lo=[0.0] * dim, box_hi=[L] * dim)
        m = sim.add_material(M.zirconia())
        rng = np.random.default_rng(11)
        x = sx.lattice([0.0] * dim, [L] * dim, DX) + rng.uniform(-0.1, 0.1, (n_side ** dim, dim)) * DX
        x = np.mod(x, L)
        sim.add_block(x, m, DX, velocity=rng.uniform(-30, 30, x.shape), h_over_dx=1.2)
        sim.build()
        s = sim.solver
        s.run_steps(3)
        s.compute_rates()
        out.append((s.pair_pass_used, _rates(s)))
    assert out[0][0].startswith("cluster") and out[1][0] == "scalar"
    _assert_same(out[0][1], out[1][1], 1e-11)
