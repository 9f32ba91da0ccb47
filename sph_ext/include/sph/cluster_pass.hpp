// Cluster-pair form of the SPH pair pass (issue #6).
//
// The scalar pass (Solver::pair_pass) walks the half Verlet list one pair at a time and loads the
// ~25 fields of each neighbour j from scattered places, so vector units find nothing contiguous to
// work on.  Here the particles are sorted into clusters of 4 spatial neighbours and every field is
// copied into sorted arrays each step (Solver::cluster_pass); a half list of cluster pairs
// (J >= I) replaces the particle pairs, and each particle i meets the 4 particles of a cluster J as
// one 4-lane vector: contiguous loads, the same pair terms on 4 lanes, contiguous stores of the j
// contributions.  Lanes outside the kernel support (and the padding of the last cluster) are
// masked to exact zeros.
//
// It evaluates exactly the terms of the scalar pass (continuity, velocity gradient, momentum with
// Monaghan AV (with the optional Balsara switch) and the optional artificial stress with an integer exponent, energy, AV dissipation,
// max mu, heat conduction; the body-interface rule or the interbody contact), fused or as the kinematics and force passes
// of a Newtonian material, through the same functions (pair_terms.hpp, templated on the number
// type like the kernel's f_dfq); only the order of the sums differs (agreement to rounding is tested in tests/test_sph_cluster_pass.py).  The solver
// uses it in 2D and 3D when the CPU has AVX2 + FMA (checked at run time; the library itself is
// compiled for x86-64-v2), params.cluster_pass is on and the evaluation needs nothing it lacks
// (kernel correction, XSPH, a non-integer artificial-stress exponent, frozen mechanics);
// otherwise the scalar pass runs.  Periodic axes: minimum image per lane, as the scalar pass.
//
// Measured on the 27,000-particle JH-2 benchmark: benchmarks/sph_throughput.py (--passes measures
// it against the scalar pass) and benchmarks/cluster_pair.py (the design prototype).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>
#include "kernels.hpp"
#include "pair_terms.hpp"

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define SPH_HAVE_CLUSTER_PASS 1
#else
#define SPH_HAVE_CLUSTER_PASS 0
#endif

namespace sph {

// The instruction set the cluster pass runs with on this CPU: 0 none (not compiled, or no AVX2),
// 1 AVX2 (with FMA), 2 AVX-512VL (AVX-512F and VL: twice the vector registers for the same 4-lane code).
inline int cluster_isa() {
#if SPH_HAVE_CLUSTER_PASS
    static const int isa = [] {
        __builtin_cpu_init();
        if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) return 0;
        return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") ? 2 : 1;
    }();
    return isa;
#else
    return 0;
#endif
}
inline bool cluster_pass_available() { return cluster_isa() > 0; }
// The set used when at most `limit` is asked for (0: no limit).
inline int cluster_isa_used(int limit) { return limit > 0 ? std::min(limit, cluster_isa()) : cluster_isa(); }
inline const char* cluster_isa_name(int isa) { return isa == 2 ? "cluster (AVX-512VL)" : "cluster (AVX2)"; }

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
                         R = A + D * D,   // artificial stress R, D x D
                         T = R + D * D, KT = T + 1, CPF = T + 2,   // temperature, conductivity, 1 where c_p > 0
                         BAL = T + 3,   // Balsara factor of the AV switch (kFrc with av_switch Balsara)
                         SP = T + 4,    // spacing V^(1/D) of the interbody contact (ClusterPassParams::contact)
                         NF = T + 5;
    // output columns: the PairSlots<D> sums, then the heat sum (sum_j V_j lap_ij, as the scalar pass's kDT)
    static constexpr int kDT = PairSlots<D>::KC, KO = PairSlots<D>::KC + 1;
};

// What a row evaluates: every term (the fused pass), the kinematics only (continuity, velocity
// gradient, heat: the first of the two passes a Newtonian material needs) or the forces only.
enum ClusterMode : int { kFused = 0, kKin = 1, kFrc = 2 };

template <int D> struct ClusterLayout {
    static constexpr int kL = 4;   // lanes = particles per cluster
    std::size_t n = 0, n4 = 0, nc = 0;
    std::vector<std::int32_t> perm;   // sorted slot -> particle (-1: padding)
    std::vector<std::int32_t> slot;   // particle -> sorted slot
    std::vector<std::int64_t> coff;   // cluster-pair rows: J in cj[coff[I] .. coff[I+1]), J >= I, I first
    std::vector<std::int32_t> cj;
    std::vector<double> f;            // sorted field copies, ClusterCols<D>::NF columns of n4

    // Sort the particles into clusters and list the cluster pairs (J >= I) whose bounding boxes
    // come closer than rc_factor * max(h of either cluster): with rc_factor = support x (1 + skin),
    // every pair that the Verlet criterion of the solver lets enter the kernel support before the
    // next build is in a listed cluster pair (a pair is never closer than its clusters' boxes).
    // Clusters are runs of 4 in a serpentine order of a grid of 2 x 2 x 1 (3D), 2 x 2 (2D) or 4 (1D)
    // mean particle spacings (the spacing from the volumes), so that consecutive grid cells touch.
    // The pairs are found on a grid of cluster centres whose cells are rc + e wide, e a typical
    // cluster extent; the few clusters wider than e (a run that bridges a gap between bodies) are
    // tested against every cluster.
    // Periodic axes (per[d], box [box_lo, box_lo + box_len)): the grid tiles the period, its stencil
    // wraps, and box gaps are taken between nearest images (the caller has checked that the cutoff
    // is at most half the period, so that one image is nearest).
    void build(const double* x, const double* h, const double* vol, std::size_t np, double rc_factor,
               const bool* per = nullptr, const double* box_lo = nullptr, const double* box_len = nullptr) {
        bool pd[D]; double plo[D], pL[D];
        for (int d = 0; d < D; ++d) { pd[d] = per && per[d]; plo[d] = pd[d] ? box_lo[d] : 0.0; pL[d] = pd[d] ? box_len[d] : 0.0; }
        n = np; n4 = (n + kL - 1) / kL * kL; nc = n4 / kL;
        f.resize(static_cast<std::size_t>(ClusterCols<D>::NF) * n4);
        coff.assign(nc + 1, 0); cj.clear();
        if (nc == 0) { perm.clear(); slot.clear(); return; }
        sort_particles(x, vol);
        // boxes, their extents and the largest h of each cluster
        blo_.resize(nc * D); bhi_.resize(nc * D); bh_.resize(nc); ext_.resize(nc);
        double hmax = 0.0;
        for (std::size_t I = 0; I < nc; ++I) {
            double e = 0.0, hm = 0.0;
            for (int d = 0; d < D; ++d) {
                double lo = 1e300, hi = -1e300;
                for (int l = 0; l < kL; ++l) {
                    const std::int32_t i = perm[kL * I + l];
                    if (i < 0) continue;
                    lo = std::min(lo, x[static_cast<std::size_t>(i) * D + d]); hi = std::max(hi, x[static_cast<std::size_t>(i) * D + d]);
                }
                blo_[I * D + d] = lo; bhi_[I * D + d] = hi; e = std::max(e, hi - lo);
            }
            for (int l = 0; l < kL; ++l) if (perm[kL * I + l] >= 0) hm = std::max(hm, h[perm[kL * I + l]]);
            bh_[I] = hm; ext_[I] = e; hmax = std::max(hmax, hm);
        }
        std::vector<double> es(ext_);
        const std::size_t q = es.size() * 9 / 10;
        std::nth_element(es.begin(), es.begin() + static_cast<std::ptrdiff_t>(q), es.end());
        const double elim = 1.5 * es[q] + 1e-300;
        const double W = rc_factor * hmax + elim;
        // grid of the centres of the ordinary clusters (counting sort: ascending I within a cell)
        double glo[D], glen[D], gw[D]; long gn[D];
        for (int d = 0; d < D; ++d) {
            if (pd[d]) {   // cells tile the period
                glo[d] = plo[d]; glen[d] = pL[d];
                gn[d] = std::max(1L, std::min(static_cast<long>(glen[d] / W), 1L << 20));
                continue;
            }
            double lo = 1e300, hi = -1e300;
            for (std::size_t I = 0; I < nc; ++I) { const double c = 0.5 * (blo_[I * D + d] + bhi_[I * D + d]); lo = std::min(lo, c); hi = std::max(hi, c); }
            glo[d] = lo; glen[d] = hi - lo;
            gn[d] = std::max(1L, std::min(static_cast<long>(glen[d] / W) + 1, 1L << 20));
        }
        std::size_t ncell = 1;
        for (int d = 0; d < D; ++d) ncell *= static_cast<std::size_t>(gn[d]);
        while (ncell > 4 * nc + 64) {   // sparse sets of clusters: coarsen
            ncell = 1;
            for (int d = 0; d < D; ++d) { gn[d] = std::max(1L, gn[d] / 2); ncell *= static_cast<std::size_t>(gn[d]); }
        }
        for (int d = 0; d < D; ++d)
            gw[d] = pd[d] ? glen[d] / static_cast<double>(gn[d]) : std::max(W, glen[d] / static_cast<double>(gn[d]) * (1.0 + 1e-12));
        std::vector<std::size_t> cstart(ncell + 1, 0);
        std::vector<std::int32_t> giants;
        std::vector<std::size_t> cof(nc, ncell);
        for (std::size_t I = 0; I < nc; ++I) {
            if (ext_[I] > elim) { giants.push_back(static_cast<std::int32_t>(I)); continue; }
            std::size_t c = 0;
            for (int d = 0; d < D; ++d) {
                const double ctr = 0.5 * (blo_[I * D + d] + bhi_[I * D + d]);
                const long k = std::min(gn[d] - 1, std::max(0L, static_cast<long>((ctr - glo[d]) / gw[d])));
                c = c * static_cast<std::size_t>(gn[d]) + static_cast<std::size_t>(k);
            }
            cof[I] = c; ++cstart[c + 1];
        }
        for (std::size_t c = 0; c < ncell; ++c) cstart[c + 1] += cstart[c];
        std::vector<std::int32_t> corder(cstart[ncell]);
        {
            std::vector<std::size_t> fill(cstart.begin(), cstart.end() - 1);
            for (std::size_t I = 0; I < nc; ++I) if (cof[I] < ncell) corder[fill[cof[I]]++] = static_cast<std::int32_t>(I);
        }
        auto close = [&](std::size_t I, std::size_t J) {
            double d2 = 0.0;
            for (int d = 0; d < D; ++d) {
                double gap;
                if (pd[d]) {   // between the nearest images of the two boxes
                    double c = 0.5 * (blo_[J * D + d] + bhi_[J * D + d] - blo_[I * D + d] - bhi_[I * D + d]);
                    c -= pL[d] * std::round(c / pL[d]);
                    gap = std::max(0.0, std::fabs(c) - 0.5 * (bhi_[I * D + d] - blo_[I * D + d] + bhi_[J * D + d] - blo_[J * D + d]));
                } else {
                    gap = std::max(0.0, std::max(blo_[J * D + d] - bhi_[I * D + d], blo_[I * D + d] - bhi_[J * D + d]));
                }
                d2 += gap * gap;
            }
            const double rc = rc_factor * std::max(bh_[I], bh_[J]);
            return d2 < rc * rc;
        };
        // rows, one per cluster: itself first, then the listed J > I in ascending order; an ordinary
        // cluster searches the 3^D cells around its own, a giant the cells its extent can reach
        // (its pairs with ordinary J < G are then added to row J), giant pairs are tested directly
        std::vector<std::int64_t> cnt(nc + 1, 0);
        auto& rows = rows_;
        rows.resize(nc);
        std::vector<std::vector<std::pair<std::int32_t, std::int32_t>>> back(giants.size());   // (J, G), J < G
        auto search = [&](std::size_t I, long reach, std::vector<std::int32_t>& row, std::vector<std::pair<std::int32_t, std::int32_t>>* below) {
            long lo[D], hi[D], k[D], ci[D];
            for (int d = 0; d < D; ++d) {
                const double ctr = 0.5 * (blo_[I * D + d] + bhi_[I * D + d]);
                ci[d] = std::min(gn[d] - 1, std::max(0L, static_cast<long>((ctr - glo[d]) / gw[d])));
                if (pd[d] && 2 * reach + 1 < gn[d]) { lo[d] = ci[d] - reach; hi[d] = ci[d] + reach; }   // wraps below
                else if (pd[d]) { lo[d] = 0; hi[d] = gn[d] - 1; }   // the stencil covers the period: each cell once
                else { lo[d] = std::max(0L, ci[d] - reach); hi[d] = std::min(gn[d] - 1, ci[d] + reach); }
                k[d] = lo[d];
            }
            while (true) {
                std::size_t c = 0;
                for (int d = 0; d < D; ++d) c = c * static_cast<std::size_t>(gn[d]) + static_cast<std::size_t>((k[d] % gn[d] + gn[d]) % gn[d]);
                const auto b = corder.begin() + static_cast<std::ptrdiff_t>(cstart[c]), e = corder.begin() + static_cast<std::ptrdiff_t>(cstart[c + 1]);
                for (auto it = below ? b : std::upper_bound(b, e, static_cast<std::int32_t>(I)); it != e; ++it) {
                    if (!close(I, static_cast<std::size_t>(*it))) continue;
                    if (static_cast<std::size_t>(*it) > I) row.push_back(*it);
                    else if (below) below->push_back({*it, static_cast<std::int32_t>(I)});
                }
                int d = D - 1;
                while (d >= 0) { if (++k[d] <= hi[d]) break; k[d] = lo[d]; --d; }
                if (d < 0) break;
            }
        };
        #pragma omp parallel for schedule(dynamic, 64) if (nc > 256)
        for (long long II = 0; II < static_cast<long long>(nc); ++II) {
            const std::size_t I = static_cast<std::size_t>(II);
            std::vector<std::int32_t>& row = rows[I];
            row.clear();
            if (ext_[I] <= elim) search(I, 1, row, nullptr);   // the giants search below
        }
        #pragma omp parallel for schedule(dynamic, 1) if (giants.size() > 8)
        for (long long gg = 0; gg < static_cast<long long>(giants.size()); ++gg) {
            const std::size_t G = static_cast<std::size_t>(giants[gg]);
            long reach = 1;
            for (int d = 0; d < D; ++d) reach = std::max(reach, static_cast<long>(std::ceil((rc_factor * hmax + 0.5 * (ext_[G] + elim)) / gw[d])));
            search(G, reach, rows[G], &back[gg]);
            for (const auto g2 : giants) if (static_cast<std::size_t>(g2) > G && close(G, static_cast<std::size_t>(g2))) rows[G].push_back(g2);
        }
        for (const auto& bl : back) for (const auto& jg : bl) rows[jg.first].push_back(jg.second);
        #pragma omp parallel for schedule(static) if (nc > 256)
        for (long long II = 0; II < static_cast<long long>(nc); ++II) {
            auto& row = rows[static_cast<std::size_t>(II)];
            std::sort(row.begin(), row.end());
            cnt[II + 1] = static_cast<std::int64_t>(row.size()) + 1;
        }
        for (std::size_t I = 0; I < nc; ++I) cnt[I + 1] += cnt[I];
        coff = cnt;
        cj.resize(static_cast<std::size_t>(coff[nc]));
        #pragma omp parallel for schedule(static) if (nc > 256)
        for (long long II = 0; II < static_cast<long long>(nc); ++II) {
            const std::size_t I = static_cast<std::size_t>(II);
            std::int32_t* o = cj.data() + coff[I];
            *o++ = static_cast<std::int32_t>(I);
            std::copy(rows[I].begin(), rows[I].end(), o);
        }
    }

  private:
    std::vector<double> blo_, bhi_, bh_, ext_;
    std::vector<std::vector<std::int32_t>> rows_;
    // perm / slot: runs of 4 in the serpentine order of the fine grid
    void sort_particles(const double* x, const double* vol) {
        double vm = 0.0;
        for (std::size_t i = 0; i < n; ++i) vm += vol[i];
        const double a = n ? std::pow(vm / static_cast<double>(n), 1.0 / D) : 1.0;
        double lo[D], w[D];
        std::uint64_t nf[D];
        for (int d = 0; d < D; ++d) {
            lo[d] = 1e300; double hi = -1e300;
            for (std::size_t i = 0; i < n; ++i) { lo[d] = std::min(lo[d], x[i * D + d]); hi = std::max(hi, x[i * D + d]); }
            w[d] = (D == 1 ? 4.0 : (D == 3 && d == 2 ? 1.0 : 2.0)) * a;
            nf[d] = static_cast<std::uint64_t>(std::min(std::max(0.0, (hi - lo[d]) / w[d]), 1e6)) + 1;
        }
        std::vector<std::pair<std::uint64_t, std::int32_t>> key(n);
        for (std::size_t i = 0; i < n; ++i) {
            std::uint64_t k = 0;
            for (int d = 0; d < D; ++d) {
                std::uint64_t c = std::min(nf[d] - 1, static_cast<std::uint64_t>(std::max(0.0, (x[i * D + d] - lo[d]) / w[d])));
                if (k & 1) c = nf[d] - 1 - c;   // serpentine: odd rows run backwards
                k = k * nf[d] + c;
            }
            key[i] = {k, static_cast<std::int32_t>(i)};
        }
        std::sort(key.begin(), key.end());
        perm.assign(n4, -1); slot.resize(n);
        for (std::size_t s = 0; s < n; ++s) { perm[s] = key[s].second; slot[key[s].second] = static_cast<std::int32_t>(s); }
    }

  public:
    double* col(int k) { return f.data() + static_cast<std::size_t>(k) * n4; }
    const double* col(int k) const { return f.data() + static_cast<std::size_t>(k) * n4; }
    // Fill the padding slots of the last cluster with finite values (positive h and rho: no division
    // by zero); the row masks these lanes by index.
    void pad(double h) {
        for (std::size_t s = n; s < n4; ++s) {
            for (int k = 0; k < ClusterCols<D>::NF; ++k) col(k)[s] = 0.0;
            for (int d = 0; d < D; ++d) col(ClusterCols<D>::X + d)[s] = 1e9 * (1.0 + static_cast<double>(s - n));
            col(ClusterCols<D>::H)[s] = h; col(ClusterCols<D>::RHO)[s] = 1.0; col(ClusterCols<D>::BODY)[s] = -1.0;
            col(ClusterCols<D>::SP)[s] = 1.0;
        }
    }
};

struct ClusterPassParams {
    double sup2 = 4.0, alpha = 1.0, beta = 2.0, eta2 = 0.01, heat_eta2 = 1e-6;
    double wdp1 = 0.0;   // W(dp/h, h = 1) of the artificial stress
    bool any_per = false, per[3] = {false, false, false};   // periodic axes (minimum image per lane)
    double L[3] = {0, 0, 0}, inv_L[3] = {0, 0, 0};         // their periods and inverses
    int n_art = 4;
    bool balsara = false;   // Pi_ij times (f_i + f_j)/2 from the BAL column (pair_terms::balsara_pi)
    bool contact = false;   // MULTI rows: bodies meet by pair_terms::contact_coef (SP column), not the interface rule
    double contact_kappa = 1.0;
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
SPH_AVX2 v4d vround(v4d a) { return __builtin_ia32_roundpd256(a, 0x08); }   // to nearest, no exceptions
SPH_AVX2 double hsum(v4d a) { return (a[0] + a[1]) + (a[2] + a[3]); }
SPH_AVX2 double hmax(v4d a) { return std::max(std::max(a[0], a[1]), std::max(a[2], a[3])); }
#undef SPH_AVX2
}  // namespace simd

// The row function, written once in cluster_row.inc and compiled twice: for AVX2 + FMA (16 vector
// registers) and for AVX-512VL (the same 4-lane vectors, 32 registers: fewer spills of the 16
// accumulators). GCC contracts a * b + c into FMA in both (its C++ default), the same way: both
// give the same bits (tested), which differ from the scalar pass's (no FMA at x86-64-v2) only at
// round-off.
#define SPH_ROW_NAME cluster_row_avx2
#define SPH_ROW_TARGET "avx2,fma"
#include "cluster_row.inc"
#define SPH_ROW_NAME cluster_row_avx512
#define SPH_ROW_TARGET "avx2,avx512f,avx512vl"
#include "cluster_row.inc"

// The row function for instruction set isa (cluster_isa_used; nullptr for 0) and the flags; the
// flags a mode does not use are dropped (no artificial stress in kKin, no heat in kFrc).
template <int D> using ClusterRow = void (*)(const ClusterLayout<D>&, const ClusterPassParams&, std::size_t, double*);
template <int D, class K, int MODE, bool ART, bool MULTI, bool HEAT> ClusterRow<D> cluster_row_for(int isa) {
    constexpr bool art = ART && MODE != kKin, heat = HEAT && MODE != kFrc;
    return isa == 2 ? &cluster_row_avx512<D, K, MODE, art, MULTI, heat>
                    : isa == 1 ? &cluster_row_avx2<D, K, MODE, art, MULTI, heat> : nullptr;
}
template <int D, class K, int MODE> ClusterRow<D> cluster_row_for(int isa, bool art, bool multi, bool heat) {
    if (art) return multi ? (heat ? cluster_row_for<D, K, MODE, true, true, true>(isa) : cluster_row_for<D, K, MODE, true, true, false>(isa))
                          : (heat ? cluster_row_for<D, K, MODE, true, false, true>(isa) : cluster_row_for<D, K, MODE, true, false, false>(isa));
    return multi ? (heat ? cluster_row_for<D, K, MODE, false, true, true>(isa) : cluster_row_for<D, K, MODE, false, true, false>(isa))
                 : (heat ? cluster_row_for<D, K, MODE, false, false, true>(isa) : cluster_row_for<D, K, MODE, false, false, false>(isa));
}
template <int D, class K> ClusterRow<D> cluster_row_for(int isa, int mode, bool art, bool multi, bool heat) {
    if (mode == kKin) return cluster_row_for<D, K, kKin>(isa, false, multi, heat);
    if (mode == kFrc) return cluster_row_for<D, K, kFrc>(isa, art, multi, false);
    return cluster_row_for<D, K, kFused>(isa, art, multi, heat);
}
#endif

}  // namespace sph
