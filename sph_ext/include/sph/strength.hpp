// Deviatoric strength models: one evaluator per law, driven by StrengthParams.
// The stress deviator S (D x D, 3D-traceless sense) is updated by the Jaumann rate
//   dS/dt = 2 G (eps_dot - tr(eps_dot)/3 I) + W S - S W,  W = (L - L^T)/2
// and then returned to the yield surface by the model's radial return.
// In 1D/2D the missing diagonal components follow from tr S = 0 (uniaxial / plane strain).
//
//  None       fluid, S = 0
//  Elastic    no yield
//  J2         von Mises, sigma_y = Y0 + H eps_p (linear isotropic hardening), radial return
//  JH2        Johnson & Holmquist (1994): sigma* = sigma_i* - D (sigma_i* - sigma_f*),
//             sigma_i* = A (P* + T*)^N (1 + C ln eps_rate*), sigma_f* = min(B P*^M (1 + C ln eps_rate*), SFMAX),
//             normalised by sigma_HEL = 1.5 (HEL - P_HEL) and P_HEL; damage D += d_eps_p / eps_f,
//             eps_f = max(D1 (P* + T*)^D2, EFMIN), D never decreases; tensile pressure limit -T (1 - D);
//             damage_radius > 0: the increments are averaged over that radius (nonlocal, sph/nonlocal.hpp).
//  Newtonian  viscous fluid, S = 2 mu (eps_dot - tr/3 I)  (set from the strain rate, no rate equation)
#pragma once
#include <algorithm>
#include <cmath>
#include "linalg.hpp"

namespace sph {

enum class StrengthKind : int { None = 0, Elastic = 1, J2 = 2, JH2 = 3, Newtonian = 4 };

struct StrengthParams {
    StrengthKind kind = StrengthKind::None;
    double G = 0.0;          // shear modulus [Pa]
    double Y0 = 0.0;         // J2 initial yield stress [Pa]
    double H = 0.0;          // J2 linear hardening modulus [Pa]
    double mu = 0.0;         // Newtonian dynamic viscosity [Pa s]
    // JH-2
    double A = 0.0, B = 0.0, C = 0.0, M = 1.0, N = 1.0;
    double HEL = 1.0, P_HEL = 1.0, T = 0.0, D1 = 0.0, D2 = 1.0;
    double eps0 = 1.0;       // reference strain rate [1/s]
    double SFMAX = 1e300;    // cap on the normalised fractured strength
    double EFMIN = 1e-8;     // floor on the plastic strain to fracture
    double damage_radius = 0.0;  // JH-2: > 0 averages the damage increments over this radius [m] (sph/nonlocal.hpp); 0: local
    double sigma_hel() const { return 1.5 * (HEL - P_HEL); }
};

// J2 = S:S/2 including the out-of-plane diagonal components implied by tr S = 0.
template <int D> inline double j2_invariant(const Mat<D>& S) {
    double s = ddot(S, S);
    if constexpr (D < 3) { const double t = S.trace(); s += t * t / (3.0 - D); }
    return 0.5 * s;
}
template <int D> inline double von_mises(const Mat<D>& S) { return std::sqrt(3.0 * j2_invariant(S)); }

// Equivalent strain rate sqrt(2/3 e':e') of the deviator of the (3D-sense) strain rate.
template <int D> inline double equivalent_strain_rate(const Mat<D>& ed) {
    Mat<D> dev = ed;
    const double tr = ed.trace() / 3.0;
    for (int d = 0; d < D; ++d) dev(d, d) -= tr;
    double s = ddot(dev, dev);
    if constexpr (D < 3) s += (3.0 - D) * tr * tr;  // missing diagonal entries are -tr/3 each
    return std::sqrt(2.0 / 3.0 * s);
}

// JH-2 equivalent strength [Pa] at pressure p, damage Dm, equivalent strain rate.
inline double jh2_strength(const StrengthParams& q, double p, double Dm, double eps_rate) {
    const double Ps = p / q.P_HEL, Ts = q.T / q.P_HEL;
    const double rate = q.C != 0.0 ? 1.0 + q.C * std::log(std::max(eps_rate / q.eps0, 1.0)) : 1.0;
    const double si = (Ps + Ts > 0.0) ? q.A * std::pow(Ps + Ts, q.N) * rate : 0.0;
    if (Dm == 0.0) return std::max(si, 0.0) * q.sigma_hel();   // intact: the fractured strength drops out exactly
    const double sf = (Ps > 0.0) ? std::min(q.B * std::pow(Ps, q.M) * rate, q.SFMAX) : 0.0;
    const double s = si - Dm * (si - sf);
    return std::max(s, 0.0) * q.sigma_hel();
}

inline double jh2_fracture_strain(const StrengthParams& q, double p) {
    const double x = (p + q.T) / q.P_HEL;
    return std::max(x > 0.0 ? q.D1 * (q.D2 == 1.0 ? x : std::pow(x, q.D2)) : 0.0, q.EFMIN);
}

// Result of a return mapping.
struct ReturnResult {
    double deps_p = 0.0;  // plastic strain increment
    double dD = 0.0;      // damage increment (capped at 1 - D)
    double drive = 0.0;   // the damage law's local driver d eps_p / eps_f, uncapped (what a nonlocal damage averages)
    double wp = 0.0;      // plastic work per unit volume [J/m^3]
};

// Radial return of S onto a von Mises surface of radius sigma_y (perfect plasticity step).
template <int D> inline ReturnResult radial_return(Mat<D>& S, double sigma_y, double G, double H) {
    ReturnResult r;
    const double seq = von_mises(S);
    if (seq > sigma_y && seq > 0.0) {
        const double dep = (seq - sigma_y) / (3.0 * G + H);
        const double snew = sigma_y + H * dep;
        S *= snew / seq;
        r.deps_p = dep;
        r.wp = 0.5 * (sigma_y + snew) * dep;
    }
    return r;
}

// Apply the strength model of one particle to its trial deviator S.
// p: pressure, Dm: damage (in), eps_p: plastic strain (in), eps_rate: equivalent strain rate.
template <int D>
inline ReturnResult apply_strength(const StrengthParams& q, Mat<D>& S, double p, double eps_p, double Dm, double eps_rate) {
    ReturnResult r;
    switch (q.kind) {
        case StrengthKind::None: S = Mat<D>{}; break;
        case StrengthKind::Elastic: case StrengthKind::Newtonian: break;
        case StrengthKind::J2: r = radial_return(S, q.Y0 + q.H * eps_p, q.G, q.H); break;
        case StrengthKind::JH2: {
            const double sy = jh2_strength(q, p, Dm, eps_rate);
            r = radial_return(S, sy, q.G, 0.0);
            if (r.deps_p > 0.0) {
                r.drive = r.deps_p / jh2_fracture_strain(q, p);
                r.dD = std::min(r.drive, 1.0 - Dm);
            }
            break;
        }
    }
    return r;
}

// Lowest pressure (tension) the material sustains; JH-2: -T (1 - D).
inline double tensile_limit(const StrengthParams& q, double Dm, double pmin_material) {
    if (q.kind == StrengthKind::JH2) return std::max(-q.T * (1.0 - Dm), pmin_material);
    return pmin_material;
}

}  // namespace sph
