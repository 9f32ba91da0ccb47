// Body of the cluster-pass row function, included by cluster_pass.hpp once per instruction set
// with SPH_ROW_NAME (the function's name) and SPH_ROW_TARGET (its GCC target) defined; no include
// guard on purpose.  Inside namespace sph, with the simd helpers of cluster_pass.hpp; the pair
// terms themselves are those of pair_terms.hpp, on 4 lanes.
// Row I of the cluster-pair list: every particle of cluster I against the clusters J of its row.
// out: the thread's accumulators, ClusterCols<D>::KO columns of n4 in sorted order (added to).
// MODE: kFused (all terms), kKin (continuity, velocity gradient, heat), kFrc (momentum, energy,
// AV); ART: artificial stress on; MULTI: more than one body and no interbody coupling (then cp.contact
// picks the contact or the interface rule); HEAT: the
// Cleary-Monaghan conduction sum.
template <int D, class K, int MODE, bool ART, bool MULTI, bool HEAT>
__attribute__((target(SPH_ROW_TARGET))) void SPH_ROW_NAME(const ClusterLayout<D>& cl, const ClusterPassParams& cp, std::size_t I,
                                                 double* out) {
    using namespace simd;
    constexpr bool KIN = MODE != kFrc, FRC = MODE != kKin;
    using C = ClusterCols<D>;
    using S = PairSlots<D>;
    const std::size_t n4 = cl.n4;
    const double* F = cl.f.data();
    auto col = [&](int k) { return F + static_cast<std::size_t>(k) * n4; };
    auto oc = [&](int k) { return out + static_cast<std::size_t>(k) * n4; };
    const v4d zero = splat(0.0), sup2 = splat(cp.sup2);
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
        const double kis = HEAT ? col(C::KT)[si] : 0.0;
        const bool heat_i = HEAT && kis > 0.0, cp_i = HEAT && col(C::CPF)[si] > 0.0;
        const v4d ki = splat(kis), Ti = splat(HEAT ? col(C::T)[si] : 0.0), cpi = splat(cp_i ? 1.0 : 0.0);
        const v4d fbi = splat(FRC && cp.balsara ? col(C::BAL)[si] : 1.0);   // Balsara factor of i
        const bool contact = MULTI && cp.contact;
        const v4d spi = splat(contact ? col(C::SP)[si] : 0.0), Mi = rhoi * csi * csi;   // the contact's spacing, rho c^2
        v4d acc[D], L[D * D], de = zero, eav = zero, drho = zero, mumax = zero, dT = zero;
        for (int d = 0; d < D; ++d) acc[d] = zero;
        for (int k = 0; k < D * D; ++k) L[k] = zero;
        for (std::int64_t q = cl.coff[I]; q < cl.coff[I + 1]; ++q) {
            const std::size_t sj = 4 * static_cast<std::size_t>(cl.cj[q]);
            v4d dx[D];
            v4d r2 = zero;
            for (int d = 0; d < D; ++d) {
                dx[d] = xi[d] - load(col(C::X + d) + sj);
                if (cp.any_per && cp.per[d]) dx[d] -= cp.L[d] * vround(dx[d] * cp.inv_L[d]);   // minimum image
                r2 += dx[d] * dx[d];
            }
            const v4d hij = 0.5 * (hi + load(col(C::H) + sj));
            v4i msk = r2 < sup2 * hij * hij;
            if (sj == 4 * I) msk &= lane > iiv;   // own cluster: each pair once
            if (sj + 4 > cl.n) msk &= lane < splat(static_cast<double>(cl.n - sj));   // the padding of the last cluster
            if (!any(msk)) continue;
            v4d wv, dwr;
            pair_terms::kernel<D, K>(vsqrt(r2), hij, wv, dwr);
            dwr = keep(msk, dwr);   // zero outside the support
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
            v4i same = msk | ~msk;   // all lanes
            if constexpr (MULTI) same = bi == load(col(C::BODY) + sj);
            // lanes with continuity and AV (contact: one body only); the volumes are masked, not the
            // products, so that the sums keep their fused multiply-adds (the bits of the interface rule)
            const v4i dk = contact ? same : (msk | ~msk);
            if constexpr (KIN) {
                const v4d Vjd = contact ? keep(same, Vj) : Vj, Vid = contact ? keep(same, Vi) : Vi;
                drho += Vjd * vg;
                store(oc(S::kDRHO) + sj, load(oc(S::kDRHO) + sj) + Vid * vg);
                const v4d Vjs = keep(same, Vj), Vis = keep(same, Vi);
                for (int a = 0; a < D; ++a)
                    for (int b = 0; b < D; ++b) {
                        const v4d o = vij[a] * g[b];
                        L[a * D + b] -= o * Vjs;
                        double* p = oc(S::kL + a * D + b) + sj;
                        store(p, load(p) - o * Vis);
                    }
            }
            if constexpr (HEAT) {   // conduction across bodies too, as in the scalar pass
                if (heat_i) {
                    const v4d kj = load(col(C::KT) + sj), cpj = load(col(C::CPF) + sj);
                    const v4i valid = msk & (kj > zero) & ((cpi > zero) | (cpj > zero));
                    v4d dxg = zero;
                    for (int d = 0; d < D; ++d) dxg += dx[d] * g[d];
                    const v4d lap = keep(valid, pair_terms::conduction(ki, kj, Ti - load(col(C::T) + sj), dxg, r2, hij, cp.heat_eta2));
                    if (cp_i) dT += Vj * lap;
                    store(oc(C::kDT) + sj, load(oc(C::kDT) + sj) - Vi * keep(cpj > zero, lap));
                }
            }
            if constexpr (FRC) {
                // Monaghan AV for approaching pairs (vx < 0)
                v4d mu, Pi;
                pair_terms::monaghan_av(msk & (vx < zero) & dk, vx, r2, hij, csi, load(col(C::CS) + sj), rhoi, load(col(C::RHO) + sj),
                                        cp.alpha, cp.beta, cp.eta2, mu, Pi);
                mumax = vmax(mumax, -mu);
                store(oc(S::kMU) + sj, vmax(load(oc(S::kMU) + sj), -mu));
                if (cp.balsara) Pi = pair_terms::balsara_pi(msk, Pi, fbi, load(col(C::BAL) + sj));
                // stress term within a body (+ artificial stress)
                v4d Aj[D * D], Rj[D * D], T[D * D], fn = zero;
                for (int k = 0; k < D * D; ++k) { Aj[k] = load(col(C::A + k) + sj); if constexpr (ART) Rj[k] = load(col(C::R + k) + sj); }
                if constexpr (ART) fn = pair_terms::ipow_n(pair_terms::art_ratio<D>(wv, hij, cp.wdp1), cp.n_art);
                pair_terms::stress_term<D, ART>(Ai, Aj, Ri, Rj, fn, T);
                if constexpr (MULTI) {
                    if (contact) {   // two bodies touching: no stress term across
                        for (int k = 0; k < D * D; ++k) T[k] = keep(same, T[k]);
                    } else if (!all(same | ~msk)) {   // across a body interface: compression only
                        const v4d pp = -(ppi + load(col(C::PP) + sj));
                        for (int a = 0; a < D; ++a)
                            for (int b = 0; b < D; ++b) T[a * D + b] = keep(same, T[a * D + b]) + (a == b ? keep(~same, pp) : zero);
                    }
                }
                v4d F[D];
                v4d w = pair_terms::momentum_energy<D>(msk, T, g, vij, vg, Pi, F);
                if (contact && !all(same | ~msk)) {   // the contact of the lanes across (pair_terms::contact_coef)
                    const v4d rhoj = load(col(C::RHO) + sj), csj = load(col(C::CS) + sj);
                    const v4d c = pair_terms::contact_coef<D>(msk & ~same, vsqrt(r2), spi, load(col(C::SP) + sj), Mi,
                                                              rhoj * csj * csj, mi, mj, cp.contact_kappa);
                    for (int a = 0; a < D; ++a) F[a] += c * dx[a];
                    w += c * vx;
                }
                for (int a = 0; a < D; ++a) {
                    acc[a] += F[a] * mj;
                    double* p = oc(S::kA + a) + sj;
                    store(p, load(p) - F[a] * mi);
                }
                de -= 0.5 * mj * w;
                store(oc(S::kDE) + sj, load(oc(S::kDE) + sj) - 0.5 * mi * w);
                eav += 0.5 * mj * Pi * vg;
                store(oc(S::kEAV) + sj, load(oc(S::kEAV) + sj) + 0.5 * mi * Pi * vg);
            }
        }
        if constexpr (FRC) {
            for (int d = 0; d < D; ++d) oc(S::kA + d)[si] += hsum(acc[d]);
            oc(S::kDE)[si] += hsum(de);
            oc(S::kEAV)[si] += hsum(eav);
            oc(S::kMU)[si] = std::max(oc(S::kMU)[si], hmax(mumax));
        }
        if constexpr (KIN) {
            oc(S::kDRHO)[si] += hsum(drho);
            for (int k = 0; k < D * D; ++k) oc(S::kL + k)[si] += hsum(L[k]);
        }
        if constexpr (HEAT) oc(C::kDT)[si] += hsum(dT);
    }
}
#undef SPH_ROW_NAME
#undef SPH_ROW_TARGET
