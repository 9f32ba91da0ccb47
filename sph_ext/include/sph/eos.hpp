// Equations of state: one small evaluator per law, all driven by EOSParams.
//   pressure(rho, e) [Pa] with e the specific internal energy [J/kg],
//   sound_speed(rho, e) [m/s] = sqrt(dp/drho|_e + p/rho^2 dp/de).
//
//  Linear:       p = p0 + c0^2 (rho - rho0)
//  Tait:         p = p0 + B ((rho/rho0)^gamma - 1),  B = rho0 c0^2 / gamma   (Monaghan 1994)
//  MieGruneisen: LS-DYNA *EOS_GRUNEISEN, mu = rho/rho0 - 1, E = rho0 e (energy per reference volume)
//      mu > 0: p = rho0 C^2 mu [1 + (1 - g0/2) mu - a/2 mu^2]
//                  / [1 - (S1 - 1) mu - S2 mu^2/(mu + 1) - S3 mu^3/(mu + 1)^2]^2 + (g0 + a mu) E
//      mu < 0: p = rho0 C^2 mu + (g0 + a mu) E
//    The thermal term enters with a plus sign (a sign flip is a known bug in public codes).
//  Polynomial:   JH-2 form p = K1 mu + K2 mu^2 + K3 mu^3 (mu > 0), K1 mu (mu < 0)  (Johnson & Holmquist 1994)
//  IdealGas:     p = (gamma - 1) rho e
#pragma once
#include <algorithm>
#include <cmath>

namespace sph {

enum class EOSKind : int { Linear = 0, Tait = 1, MieGruneisen = 2, Polynomial = 3, IdealGas = 4 };

struct EOSParams {
    EOSKind kind = EOSKind::Linear;
    double rho0 = 1000.0;  // reference density
    double c0 = 1.0;       // reference sound speed (Linear, Tait)
    double p0 = 0.0;       // background pressure (Linear, Tait)
    double gamma = 7.0;    // Tait exponent, or ideal-gas ratio of specific heats
    double C = 0.0, S1 = 0.0, S2 = 0.0, S3 = 0.0, gamma0 = 0.0, a = 0.0;  // Mie-Grueneisen
    double K1 = 0.0, K2 = 0.0, K3 = 0.0;  // polynomial
};

// x^g: repeated squaring when g is a whole number in [1, 64] (e.g. the Tait gamma = 7: five
// multiplications instead of a pow), std::pow otherwise; equal to std::pow up to round-off.
inline double pow_whole(double x, double g) {
    if (g >= 1.0 && g <= 64.0 && g == std::floor(g)) {
        unsigned k = static_cast<unsigned>(g);
        double r = 1.0, b = x;
        while (true) { if (k & 1u) r *= b; k >>= 1; if (!k) break; b *= b; }
        return r;
    }
    return std::pow(x, g);
}

struct LinearEOS {
    static double pressure(const EOSParams& q, double rho, double) { return q.p0 + q.c0 * q.c0 * (rho - q.rho0); }
    static double c2(const EOSParams& q, double, double) { return q.c0 * q.c0; }
};

struct TaitEOS {
    static double pressure(const EOSParams& q, double rho, double) {
        const double B = q.rho0 * q.c0 * q.c0 / q.gamma;
        return q.p0 + B * (pow_whole(rho / q.rho0, q.gamma) - 1.0);
    }
    static double c2(const EOSParams& q, double rho, double) { return q.c0 * q.c0 * pow_whole(rho / q.rho0, q.gamma - 1.0); }
};

struct MieGruneisenEOS {
    // Hugoniot (cold) part and the Grueneisen coefficient (g0 + a mu)
    static double pressure(const EOSParams& q, double rho, double e) {
        const double mu = rho / q.rho0 - 1.0;
        const double E = q.rho0 * e;
        const double rc2 = q.rho0 * q.C * q.C;
        if (mu > 0.0) {
            const double num = rc2 * mu * (1.0 + (1.0 - 0.5 * q.gamma0) * mu - 0.5 * q.a * mu * mu);
            const double den = 1.0 - (q.S1 - 1.0) * mu - q.S2 * mu * mu / (mu + 1.0) - q.S3 * mu * mu * mu / ((mu + 1.0) * (mu + 1.0));
            return num / (den * den) + (q.gamma0 + q.a * mu) * E;
        }
        return rc2 * mu + (q.gamma0 + q.a * mu) * E;
    }
    static double c2(const EOSParams& q, double rho, double e) {
        const double d = 1e-6 * q.rho0;
        const double dpdrho = (pressure(q, rho + d, e) - pressure(q, rho - d, e)) / (2.0 * d);
        const double dpde = q.rho0 * (q.gamma0 + q.a * (rho / q.rho0 - 1.0));
        const double p = pressure(q, rho, e);
        // floor: never let the signal speed fall below a tenth of the bulk sound speed
        return std::max(dpdrho + p / (rho * rho) * dpde, 0.01 * q.C * q.C);
    }
};

struct PolynomialEOS {
    static double pressure(const EOSParams& q, double rho, double) {
        const double mu = rho / q.rho0 - 1.0;
        return mu > 0.0 ? q.K1 * mu + q.K2 * mu * mu + q.K3 * mu * mu * mu : q.K1 * mu;
    }
    static double c2(const EOSParams& q, double rho, double) {
        const double mu = rho / q.rho0 - 1.0;
        const double dp = mu > 0.0 ? q.K1 + 2.0 * q.K2 * mu + 3.0 * q.K3 * mu * mu : q.K1;
        return std::max(dp, 0.01 * q.K1) / q.rho0;
    }
};

struct IdealGasEOS {
    static double pressure(const EOSParams& q, double rho, double e) { return (q.gamma - 1.0) * rho * e; }
    static double c2(const EOSParams& q, double, double e) { return std::max(q.gamma * (q.gamma - 1.0) * e, 0.0); }
};

inline double eos_pressure(const EOSParams& q, double rho, double e) {
    switch (q.kind) {
        case EOSKind::Linear: return LinearEOS::pressure(q, rho, e);
        case EOSKind::Tait: return TaitEOS::pressure(q, rho, e);
        case EOSKind::MieGruneisen: return MieGruneisenEOS::pressure(q, rho, e);
        case EOSKind::Polynomial: return PolynomialEOS::pressure(q, rho, e);
        case EOSKind::IdealGas: return IdealGasEOS::pressure(q, rho, e);
    }
    return 0.0;
}

inline double eos_sound_speed(const EOSParams& q, double rho, double e) {
    double c2 = 0.0;
    switch (q.kind) {
        case EOSKind::Linear: c2 = LinearEOS::c2(q, rho, e); break;
        case EOSKind::Tait: c2 = TaitEOS::c2(q, rho, e); break;
        case EOSKind::MieGruneisen: c2 = MieGruneisenEOS::c2(q, rho, e); break;
        case EOSKind::Polynomial: c2 = PolynomialEOS::c2(q, rho, e); break;
        case EOSKind::IdealGas: c2 = IdealGasEOS::c2(q, rho, e); break;
    }
    return std::sqrt(std::max(c2, 0.0));
}

}  // namespace sph
