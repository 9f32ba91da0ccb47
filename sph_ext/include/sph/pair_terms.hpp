// The SPH pair terms, written once for both pair passes (the equations are at the top of solver.hpp):
//   * the scalar pass (Solver::pair_pass): one pair at a time, R = double, masks are bool;
//   * the cluster row (cluster_row.inc): one particle against the 4 of a cluster, R = a GCC vector
//     of 4 doubles, masks are its comparison type.
// Each function is one law of the equations; the passes gather the fields, call these and add the
// results to both particles of the pair.  A new pair term goes here, once, and is then accumulated
// in both passes (tests/test_sph_cluster_pass.py compares the two passes to rounding).
//
// keep(m, x) is x where m holds and an exact 0 elsewhere, also where x is NaN (the cluster row masks
// the lanes outside the kernel support with it, so a NaN beyond the support stays out of the sums).
// Only generic operators are used here, no intrinsics: the functions are always inlined, into the
// scalar pass (x86-64-v2) and into the row (compiled for AVX2 + FMA or AVX-512VL) alike.
#pragma once
#include <algorithm>
#include <cmath>
#include <type_traits>
#include "kernels.hpp"

namespace sph::pair_terms {

SPH_INLINE double keep(bool m, double a) { return m ? a : 0.0; }
template <class R, class Mk> SPH_INLINE R keep(Mk m, R a) { return reinterpret_cast<R>(m & reinterpret_cast<Mk>(a)); }

// Kernel K in D dimensions at distance r with h_ij: W and (dW/dr)/r (grad_i W = x_ij (dW/dr)/r).
template <int D, class K, class R> SPH_INLINE void kernel(R r, R hij, R& w, R& dwr) {
    const R ih = 1.0 / hij;
    R fq, dfq;
    K::f_dfq(r * ih, fq, dfq);
    const R sk = K::sigma() * ipow<D>(ih);
    w = sk * fq;
    dwr = sk * ih * ih * dfq;
}

// Monaghan artificial viscosity.  For an approaching pair (appr: v_ij . x_ij < 0)
//   mu_ij = h_ij v_ij . x_ij / (r^2 + eta^2 h_ij^2),  Pi_ij = (-alpha c_ij mu_ij + beta mu_ij^2) / rho_ij,
// c_ij, rho_ij the means of the pair; both are 0 for a receding pair.
template <class R, class Mk>
SPH_INLINE void monaghan_av(Mk appr, R vx, R r2, R hij, R csi, R csj, R rhoi, R rhoj, double alpha, double beta,
                            double eta2, R& mu, R& Pi) {
    mu = keep(appr, hij * vx / (r2 + eta2 * hij * hij));
    const R cij = 0.5 * (csi + csj), rij = 0.5 * (rhoi + rhoj);
    Pi = keep(appr, (-alpha * cij * mu + beta * mu * mu) / rij);
}

// Balsara (1995) switch of the AV (opt-in, SolverParams::av_switch): the factor of particle i,
//   f_i = |div v|_i / (|div v|_i + |curl v|_i + eps c_i / h_i),
// from its velocity gradient L (D x D row-major, L_ab = dv_a/dx_b: the gradient of the stress rate,
// kernel-corrected where that is on); 2D takes the out-of-plane curl dv_y/dx - dv_x/dy, 1D has no
// curl (f = 1 but where |div v| falls below eps c / h).  f ~ 1 in compression (a shock), ~ 0 in
// shear or rotation, where the AV only damps the flow.  A particle without gradient or sound
// speed (0 / 0) keeps the full AV, f = 1.
template <int D> SPH_INLINE double balsara_factor(const double* L, double c, double h, double eps) {
    double div = 0.0;
    for (int a = 0; a < D; ++a) div += L[a * D + a];
    double curl = 0.0;
    if constexpr (D == 2) curl = std::fabs(L[2] - L[1]);
    if constexpr (D == 3) {
        const double wx = L[7] - L[5], wy = L[2] - L[6], wz = L[3] - L[1];
        curl = std::sqrt(wx * wx + wy * wy + wz * wz);
    }
    div = std::fabs(div);
    const double den = div + curl + eps * c / h;
    return den > 0.0 ? div / den : 1.0;
}
// The switched Pi_ij of a pair: Pi_ij (f_i + f_j) / 2, kept where m holds (exact zeros elsewhere,
// also where a factor beyond the support is NaN).
template <class R, class Mk> SPH_INLINE R balsara_pi(Mk m, R Pi, R fi, R fj) { return keep(m, Pi * (0.5 * (fi + fj))); }

// Artificial stress (Gray, Monaghan & Swift 2001): f_ij = W(r_ij, h_ij) / W(dp, h_ij), where
// W(dp, h) = wdp1 / h^D (wdp1 = W(dp, 1) h^D for the particle spacing dp); the term is f_ij^n (R_i + R_j).
template <int D, class R> SPH_INLINE R art_ratio(R w, R hij, double wdp1) { return w * ipow<D>(hij) / wdp1; }
template <class R> SPH_INLINE R ipow_n(R x, int n) {   // x^n for an integer n >= 0 known at run time
    R r = R{} + 1.0;
    for (int t = 0; t < n; ++t) r *= x;
    return r;
}

// The stress term of the momentum equation within one body, D x D row-major:
//   T = sigma_i/rho_i^2 + sigma_j/rho_j^2 (A = sigma / rho^2), plus f_ij^n (R_i + R_j) with ART.
template <int D, bool ART, class R>
SPH_INLINE void stress_term(const R* Ai, const R* Aj, const R* Ri, const R* Rj, R fn, R* T) {
    for (int k = 0; k < D * D; ++k) {
        T[k] = Ai[k] + Aj[k];
        if constexpr (ART) T[k] += (Ri[k] + Rj[k]) * fn;
    }
}
// Across a body interface only compression acts: T = -(P_i + P_j) I with this P of each particle.
SPH_INLINE double interface_pressure(double p, double rho) { return std::max(p, 0.0) / (rho * rho); }

// Contact between particles of different bodies (SolverParams::interbody_contact): a linear,
// frictionless penalty acting only where the particles' surfaces overlap,
//   F_i = k_ij (d_ij - r) x_ij / r  for r < d_ij,  d_ij = (s_i + s_j) / 2  (s = V^(1/D), the spacing),
//   k_ij = kappa 2 M_i M_j / (M_i + M_j) d_ij^(D-2),  M = rho c^2:
// the stiffness of the material between the two centres (two half spacings in series; per unit depth
// in 2D), so that a lattice pressed onto another deforms across the interface as within a body.
// Returns c with F_i = m_i m_j c x_ij, the form of the momentum terms (dv_i/dt += m_j c x_ij), and
// its work on the pair v_ij . F_i / (m_i m_j) = c v_ij . x_ij goes to w of momentum_energy: the
// contact's elastic energy is held in the internal energy of the pair, half each, and given back
// on separation.  0 where m does not hold or the surfaces do not overlap.
// The spacing s = V^(1/D) of a particle of volume V, the contact's size (both passes take it from here).
template <int D> SPH_INLINE double contact_spacing(double vol) { return std::pow(vol, 1.0 / D); }
template <int D, class R, class Mk>
SPH_INLINE R contact_coef(Mk m, R r, R si, R sj, R Mi, R Mj, R mi, R mj, double kappa) {
    const R d = 0.5 * (si + sj);
    R k = kappa * (2.0 * Mi * Mj / (Mi + Mj));
    if constexpr (D == 1) k = k / d; else k = k * ipow<D - 2>(d);
    const R c = k * (d - r) / (r * mi * mj);
    if constexpr (std::is_same_v<R, double>) return (m && r < d) ? c : 0.0;
    else return keep(m & (r < d), c);
}

// Momentum and energy of a pair from its stress term T and Pi_ij:
//   F = T grad - Pi grad          (dv_i/dt += m_j F, dv_j/dt -= m_i F),
//   returns w = v_ij . T grad - Pi v_ij . grad   (de_i/dt -= m_j w / 2, de_j/dt -= m_i w / 2),
// so that the energy rates are exactly the work of the momentum terms.  T grad is kept where m holds.
template <int D, class R, class Mk>
SPH_INLINE R momentum_energy(Mk m, const R* T, const R* g, const R* vij, R vg, R Pi, R* F) {
    R tg[D];
    for (int a = 0; a < D; ++a) {
        tg[a] = R{};
        for (int b = 0; b < D; ++b) tg[a] += T[a * D + b] * g[b];
        tg[a] = keep(m, tg[a]);
    }
    for (int a = 0; a < D; ++a) F[a] = tg[a] - g[a] * Pi;
    R vtg = R{};
    for (int a = 0; a < D; ++a) vtg += vij[a] * tg[a];
    return vtg - Pi * vg;
}

// Heat conduction (Cleary & Monaghan 1999): the pair's share of the Laplacian,
//   lap_ij = 4 k_i k_j / (k_i + k_j) (T_i - T_j) x_ij . grad / (r^2 + eta_T^2 h_ij^2)
// (c_p dT_i/dt += V_j lap_ij, c_p dT_j/dt -= V_i lap_ij, divided by rho c_p after the pass).
template <class R>
SPH_INLINE R conduction(R ki, R kj, R Tij, R dxg, R r2, R hij, double eta2) {
    const R kij = 4.0 * ki * kj / (ki + kj);
    return kij * Tij * dxg / (r2 + eta2 * hij * hij);
}

}  // namespace sph::pair_terms
