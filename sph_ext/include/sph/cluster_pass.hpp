// Cluster-pair form of the fused solid pair pass (issue #6).
//
// The scalar pass (Solver::pair_pass) walks the half Verlet list one pair at a time and loads the
// ~25 fields of each neighbour j from scattered places, so vector units find nothing contiguous to
// work on.  Here the particles are sorted into clusters of 4 spatial neighbours and every field is
// copied into sorted arrays each step (ClusterLayout::gather); a half list of cluster pairs
// (J >= I) replaces the particle pairs, and each particle i meets the 4 particles of a cluster J as
// one 4-lane vector: contiguous loads, the same pair terms on 4 lanes, contiguous stores of the j
// contributions.  Lanes outside the kernel support (and the padding of the last cluster) are
// masked to exact zeros.
//
// It evaluates exactly the terms of the fused scalar pass (continuity, velocity gradient, momentum
// with Monaghan AV and the optional artificial stress with an integer exponent, energy, AV
// dissipation, max mu; the body-interface rule), with the kernel's f_dfq shared through its
// template; only the order of the sums differs (agreement to rounding is tested in
// tests/test_sph_cluster_pass.py).  The solver uses it when the CPU has AVX2 (checked at run time;
// the library itself is compiled for x86-64-v2), params.cluster_pass is on and the evaluation needs
// nothing it lacks (periodic boxes, kernel correction, XSPH, heat, the two-pass mode of Newtonian
// fluids, a non-integer artificial-stress exponent); otherwise the scalar pass runs.
//
// Measured on the 27,000-particle JH-2 benchmark: benchmarks/sph_throughput.py (--no-cluster for
// the scalar pass) and benchmarks/cluster_pair.py (the design prototype).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>
#include "kernels.hpp"

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define SPH_HAVE_CLUSTER_PASS 1
#else
#define SPH_HAVE_CLUSTER_PASS 0
#endif

namespace sph {

// Whether this CPU can run the cluster pass (AVX2); false where the pass is not compiled.
inline bool cluster_pass_available() {
#if SPH_HAVE_CLUSTER_PASS
    static const bool ok = [] { __builtin_cpu_init(); return __builtin_cpu_supports("avx2") != 0; }();
    return ok;
#else
    return false;
#endif
}

// Slots of the per-particle pair accumulators, shared by the scalar and the cluster pass:
// acceleration, de/dt, AV dissipation, drho sum, max mu, velocity gradient L.
template <int D> struct PairSlots {
    static constexpr int kA = 0, kDE = D, kEAV = D + 1, kDRHO = D + 2, kMU = D + 3, kL = D + 4, KC = D + 4 + D * D;
};

// Columns of the sorted field copies (each n4 long).
template <int D> struct ClusterCols {
    static constexpr int X = 0, V = D, H = 2 * D, VOL = H + 1, MS = H + 2, RHO = H + 3, CS = H + 4, BODY = H + 5,
                         PP = H + 6,   // max(p, 0) / rho^2 (the interface rule)
                         A = H + 7,    // sigma / rho^2, D x D row-major
                         R = A + D * D, NF = R + D * D;   // artificial stress R, D x D
};

template <int D> struct ClusterLayout {
    static constexpr int kL = 4;   // lanes = particles per cluster
    std::size_t n = 0, n4 = 0, nc = 0;
    std::vector<std::int32_t> perm;   // sorted slot -> particle (-1: padding)
    std::vector<std::int32_t> slot;   // particle -> sorted slot
    std::vector<std::int64_t> coff;   // cluster-pair rows: J in cj[coff[I] .. coff[I+1]), J >= I, I first
    std::vector<std::int32_t> cj;
    std::vector<double> f;            // sorted field copies, ClusterCols<D>::NF columns of n4

    // Sort the particles into clusters and list the cluster pairs that hold a pair of the half
    // Verlet list (off, nb): every pair that can enter the kernel support before the list's next
    // rebuild is then in a listed cluster pair.  Clusters are runs of 4 in the order of a grid of
    // 2 x 2 x 1 (3D), 2 x 2 (2D) or 4 (1D) mean particle spacings, the spacing from the volumes.
    void build(const double* x, const double* vol, std::size_t np, const std::int64_t* off, const std::int32_t* nb) {
        n = np; n4 = (n + kL - 1) / kL * kL; nc = n4 / kL;
        double a = 0.0;
        for (std::size_t i = 0; i < n; ++i) a += std::pow(vol[i], 1.0 / D);
        a = n ? a / static_cast<double>(n) : 1.0;
        double lo[D], w[D];
        std::uint64_t ncell[D];
        for (int d = 0; d < D; ++d) {
            lo[d] = 1e300; double hi = -1e300;
            for (std::size_t i = 0; i < n; ++i) { lo[d] = std::min(lo[d], x[i * D + d]); hi = std::max(hi, x[i * D + d]); }
            w[d] = (D == 1 ? 4.0 : (D == 3 && d == 2 ? 1.0 : 2.0)) * a;
            ncell[d] = static_cast<std::uint64_t>(std::max(0.0, (hi - lo[d]) / w[d])) + 1;
        }
        std::vector<std::pair<std::uint64_t, std::int32_t>> key(n);
        for (std::size_t i = 0; i < n; ++i) {
            std::uint64_t k = 0;
            for (int d = 0; d < D; ++d) {
                const std::uint64_t c = std::min(ncell[d] - 1, static_cast<std::uint64_t>(std::max(0.0, (x[i * D + d] - lo[d]) / w[d])));
                k = k * ncell[d] + c;
            }
            key[i] = {k, static_cast<std::int32_t>(i)};
        }
        std::sort(key.begin(), key.end());
        perm.assign(n4, -1); slot.resize(n);
        for (std::size_t s = 0; s < n; ++s) { perm[s] = key[s].second; slot[key[s].second] = static_cast<std::int32_t>(s); }
        // cluster pairs, bucketed by the smaller cluster index, duplicates removed with a stamp
        std::vector<std::int64_t> cnt(nc + 1, 0);
        for (std::size_t i = 0; i < n; ++i) {
            const std::int32_t ci = slot[i] / kL;
            for (std::int64_t q = off[i]; q < off[i + 1]; ++q) {
                const std::int32_t cjj = slot[nb[q]] / kL;
                if (cjj != ci) ++cnt[static_cast<std::size_t>(std::min(ci, cjj)) + 1];
            }
        }
        for (std::size_t I = 0; I < nc; ++I) cnt[I + 1] += cnt[I];
        std::vector<std::int32_t> tmp(static_cast<std::size_t>(cnt[nc]));
        std::vector<std::int64_t> fill(cnt.begin(), cnt.end() - 1);
        for (std::size_t i = 0; i < n; ++i) {
            const std::int32_t ci = slot[i] / kL;
            for (std::int64_t q = off[i]; q < off[i + 1]; ++q) {
                const std::int32_t cjj = slot[nb[q]] / kL;
                if (cjj != ci) tmp[fill[std::min(ci, cjj)]++] = std::max(ci, cjj);
            }
        }
        std::vector<std::int32_t> stamp(nc, -1);
        coff.assign(nc + 1, 0); cj.clear(); cj.reserve(nc * 16);
        for (std::size_t I = 0; I < nc; ++I) {
            const std::int32_t iI = static_cast<std::int32_t>(I);
            cj.push_back(iI);
            const std::size_t row = cj.size();
            for (std::int64_t q = cnt[I]; q < cnt[I + 1]; ++q)
                if (stamp[tmp[q]] != iI) { stamp[tmp[q]] = iI; cj.push_back(tmp[q]); }
            std::sort(cj.begin() + static_cast<std::ptrdiff_t>(row), cj.end());
            coff[I + 1] = static_cast<std::int64_t>(cj.size());
        }
        f.assign(static_cast<std::size_t>(ClusterCols<D>::NF) * n4, 0.0);
    }
    double* col(int k) { return f.data() + static_cast<std::size_t>(k) * n4; }
    const double* col(int k) const { return f.data() + static_cast<std::size_t>(k) * n4; }
    // Fill the padding slots of the last cluster: far away, massless, out of every support.
    void pad(double h) {
        for (std::size_t s = n; s < n4; ++s) {
            for (int k = 0; k < ClusterCols<D>::NF; ++k) col(k)[s] = 0.0;
            for (int d = 0; d < D; ++d) col(ClusterCols<D>::X + d)[s] = 1e9 * (1.0 + static_cast<double>(s - n));
            col(ClusterCols<D>::H)[s] = h; col(ClusterCols<D>::RHO)[s] = 1.0; col(ClusterCols<D>::BODY)[s] = -1.0;
        }
    }
};

struct ClusterPassParams {
    double sup2 = 4.0, alpha = 1.0, beta = 2.0, eta2 = 0.01;
    double wdp1 = 0.0;   // W(dp/h, h = 1) of the artificial stress
    int n_art = 4;
    bool coupled = false;
};

#if SPH_HAVE_CLUSTER_PASS
namespace simd {
typedef double v4d __attribute__((vector_size(32)));
using v4i = decltype(v4d{} < v4d{});   // the lane mask type of a comparison
#define SPH_AVX2 __attribute__((target("avx2"), always_inline)) inline
SPH_AVX2 v4d load(const double* p) { v4d r; __builtin_memcpy(&r, p, sizeof r); return r; }
SPH_AVX2 void store(double* p, v4d r) { __builtin_memcpy(p, &r, sizeof r); }
SPH_AVX2 v4d splat(double s) { return v4d{s, s, s, s}; }
SPH_AVX2 v4d keep(v4i m, v4d a) { return reinterpret_cast<v4d>(m & reinterpret_cast<v4i>(a)); }
SPH_AVX2 bool any(v4i m) { return __builtin_ia32_movmskpd256(reinterpret_cast<v4d>(m)) != 0; }
SPH_AVX2 bool all(v4i m) { return __builtin_ia32_movmskpd256(reinterpret_cast<v4d>(m)) == 15; }
SPH_AVX2 v4d vsqrt(v4d a) { return __builtin_ia32_sqrtpd256(a); }
SPH_AVX2 v4d vmax(v4d a, v4d b) { return __builtin_ia32_maxpd256(a, b); }
SPH_AVX2 double hsum(v4d a) { return (a[0] + a[1]) + (a[2] + a[3]); }
SPH_AVX2 double hmax(v4d a) { return std::max(std::max(a[0], a[1]), std::max(a[2], a[3])); }
#undef SPH_AVX2
}  // namespace simd

// Row I of the cluster-pair list: every particle of cluster I against the clusters J of its row.
// out: the thread's accumulators, PairSlots<D>::KC columns of n4 in sorted order (added to).
// ART: artificial stress on; MULTI: the system has more than one body and no interbody coupling.
template <int D, class K, bool ART, bool MULTI>
__attribute__((target("avx2"))) void cluster_row(const ClusterLayout<D>& cl, const ClusterPassParams& cp, std::size_t I,
                                                 double* out) {
    using namespace simd;
    using C = ClusterCols<D>;
    using S = PairSlots<D>;
    const std::size_t n4 = cl.n4;
    const double* F = cl.f.data();
    auto col = [&](int k) { return F + static_cast<std::size_t>(k) * n4; };
    auto oc = [&](int k) { return out + static_cast<std::size_t>(k) * n4; };
    const v4d zero = splat(0.0), sig = splat(K::sigma()), sup2 = splat(cp.sup2);
    const v4d lane = {0.0, 1.0, 2.0, 3.0};
    for (int ii = 0; ii < 4; ++ii) {
        const std::size_t si = 4 * I + ii;
        if (cl.perm[si] < 0) continue;
        v4d xi[D], vi[D], Ai[D * D], Ri[D * D];
        for (int d = 0; d < D; ++d) { xi[d] = splat(col(C::X + d)[si]); vi[d] = splat(col(C::V + d)[si]); }
        for (int k = 0; k < D * D; ++k) { Ai[k] = splat(col(C::A + k)[si]); if constexpr (ART) Ri[k] = splat(col(C::R + k)[si]); }
        const v4d hi = splat(col(C::H)[si]), Vi = splat(col(C::VOL)[si]), mi = splat(col(C::MS)[si]);
        const v4d rhoi = splat(col(C::RHO)[si]), csi = splat(col(C::CS)[si]), bi = splat(col(C::BODY)[si]), ppi = splat(col(C::PP)[si]);
        const v4d iiv = splat(static_cast<double>(ii));
        v4d acc[D], L[D * D], de = zero, eav = zero, drho = zero, mumax = zero;
        for (int d = 0; d < D; ++d) acc[d] = zero;
        for (int k = 0; k < D * D; ++k) L[k] = zero;
        for (std::int64_t q = cl.coff[I]; q < cl.coff[I + 1]; ++q) {
            const std::size_t sj = 4 * static_cast<std::size_t>(cl.cj[q]);
            v4d dx[D];
            v4d r2 = zero;
            for (int d = 0; d < D; ++d) { dx[d] = xi[d] - load(col(C::X + d) + sj); r2 += dx[d] * dx[d]; }
            const v4d hij = 0.5 * (hi + load(col(C::H) + sj));
            v4i msk = r2 < sup2 * hij * hij;
            if (sj == 4 * I) msk &= lane > iiv;   // own cluster: each pair once
            if (!any(msk)) continue;
            const v4d ih = 1.0 / hij, r = vsqrt(r2);
            v4d fq, dfq;
            K::f_dfq(r * ih, fq, dfq);
            const v4d sk = sig * ipow<D>(ih);
            const v4d wv = sk * fq;
            const v4d dwr = keep(msk, sk * ih * ih * dfq);   // (dW/dr)/r, zero outside the support
            // masked lanes carry exact zeros, also where a neighbour outside the support holds a NaN
            // (the scalar pass never looks at such a pair: the first bad particle stays the one named)
            v4d g[D], vij[D];
            v4d vg = zero, vx = zero;
            for (int d = 0; d < D; ++d) {
                g[d] = dx[d] * dwr;
                vij[d] = keep(msk, vi[d] - load(col(C::V + d) + sj));
                vg += vij[d] * g[d];
                vx += vij[d] * dx[d];
            }
            const v4d Vj = keep(msk, load(col(C::VOL) + sj)), mj = keep(msk, load(col(C::MS) + sj));
            drho += Vj * vg;
            store(oc(S::kDRHO) + sj, load(oc(S::kDRHO) + sj) + Vi * vg);
            v4i same = msk | ~msk;   // all lanes
            if constexpr (MULTI) same = bi == load(col(C::BODY) + sj);
            const v4d Vjs = keep(same, Vj), Vis = keep(same, Vi);
            for (int a = 0; a < D; ++a)
                for (int b = 0; b < D; ++b) {
                    const v4d o = vij[a] * g[b];
                    L[a * D + b] -= o * Vjs;
                    double* p = oc(S::kL + a * D + b) + sj;
                    store(p, load(p) - o * Vis);
                }
            // Monaghan AV for approaching pairs (vx < 0)
            const v4i appr = msk & (vx < zero);
            const v4d mu = keep(appr, hij * vx / (r2 + cp.eta2 * hij * hij));
            const v4d cij = 0.5 * (csi + load(col(C::CS) + sj)), rij = 0.5 * (rhoi + load(col(C::RHO) + sj));
            const v4d Pi = keep(appr, (-cp.alpha * cij * mu + cp.beta * mu * mu) / rij);
            mumax = vmax(mumax, -mu);
            store(oc(S::kMU) + sj, vmax(load(oc(S::kMU) + sj), -mu));
            // stress term T = sigma_i/rho_i^2 + sigma_j/rho_j^2 (+ artificial stress) within a body
            v4d T[D * D];
            for (int k = 0; k < D * D; ++k) T[k] = Ai[k] + load(col(C::A + k) + sj);
            if constexpr (ART) {
                const v4d ratio = wv * ipow<D>(hij) / cp.wdp1;   // W(r, h_ij) / W(dp, h_ij)
                v4d fa = splat(1.0);
                for (int t = 0; t < cp.n_art; ++t) fa *= ratio;
                for (int k = 0; k < D * D; ++k) T[k] += (Ri[k] + load(col(C::R + k) + sj)) * fa;
            }
            if constexpr (MULTI) {
                if (!all(same | ~msk)) {   // across a body interface: compression only
                    const v4d pp = -(ppi + load(col(C::PP) + sj));
                    for (int a = 0; a < D; ++a)
                        for (int b = 0; b < D; ++b) T[a * D + b] = keep(same, T[a * D + b]) + (a == b ? keep(~same, pp) : zero);
                }
            }
            v4d w = -Pi * vg;
            for (int a = 0; a < D; ++a) {
                v4d tg = zero;
                for (int b = 0; b < D; ++b) tg += T[a * D + b] * g[b];
                tg = keep(msk, tg);
                const v4d Fa = tg - g[a] * Pi;
                acc[a] += Fa * mj;
                double* p = oc(S::kA + a) + sj;
                store(p, load(p) - Fa * mi);
                w += vij[a] * tg;
            }
            de -= 0.5 * mj * w;
            store(oc(S::kDE) + sj, load(oc(S::kDE) + sj) - 0.5 * mi * w);
            eav += 0.5 * mj * Pi * vg;
            store(oc(S::kEAV) + sj, load(oc(S::kEAV) + sj) + 0.5 * mi * Pi * vg);
        }
        for (int d = 0; d < D; ++d) oc(S::kA + d)[si] += hsum(acc[d]);
        oc(S::kDE)[si] += hsum(de);
        oc(S::kEAV)[si] += hsum(eav);
        oc(S::kDRHO)[si] += hsum(drho);
        oc(S::kMU)[si] = std::max(oc(S::kMU)[si], hmax(mumax));
        for (int k = 0; k < D * D; ++k) oc(S::kL + k)[si] += hsum(L[k]);
    }
}
#endif

}  // namespace sph
