// SPH smoothing kernels.  Convention: support radius 2h for every kernel,
// q = r/h, W(r, h) = sigma_D / h^D * f(q), dW/dr = sigma_D / h^(D+1) * f'(q).
//
//  * CubicSpline  (Monaghan & Lattanzio 1985, Monaghan 1992):
//      f = 1 - 1.5 q^2 + 0.75 q^3      0 <= q < 1
//          0.25 (2 - q)^3              1 <= q < 2
//      sigma_1 = 2/3, sigma_2 = 10/(7 pi), sigma_3 = 1/pi.
//  * WendlandC2   (Wendland 1995; Dehnen & Aly 2012), support 2h:
//      D = 2, 3: f = (1 - q/2)^4 (2 q + 1), sigma_2 = 7/(4 pi), sigma_3 = 21/(16 pi)
//      D = 1:    f = (1 - q/2)^3 (1.5 q + 1), sigma_1 = 5/8.
//
// Each kernel is a small evaluator with value, radial derivative and gradient; f_dfq gives f(q) and
// f'(q)/q for the pair loops (grad_i W = sigma_D / h^(D+2) f'(q)/q x_ij: no division by r); it is
// templated on the number type: double in the scalar pair pass, a GCC vector of 4 doubles in the
// cluster-pair pass (cluster_pass.hpp), the same expressions either way.
#pragma once
#include <cmath>
#include "linalg.hpp"

#if defined(__GNUC__)
#define SPH_INLINE inline __attribute__((always_inline))
#else
#define SPH_INLINE inline
#endif

namespace sph {

constexpr double kPi = 3.14159265358979323846;

template <int P, class T> SPH_INLINE T ipow(T x) {   // x^P by repeated multiplication (no loop: vectorisable)
    if constexpr (P <= 0) return T{} + 1.0;
    else return ipow<P - 1>(x) * x;
}

enum class KernelKind : int { CubicSpline = 0, WendlandC2 = 1 };

template <int D> struct CubicSpline {
    static constexpr double support = 2.0;  // in units of h
    static constexpr double sigma() {
        return D == 1 ? 2.0 / 3.0 : (D == 2 ? 10.0 / (7.0 * kPi) : 1.0 / kPi);
    }
    static double f(double q) {
        if (q < 1.0) return 1.0 - 1.5 * q * q + 0.75 * q * q * q;
        if (q < 2.0) { const double t = 2.0 - q; return 0.25 * t * t * t; }
        return 0.0;
    }
    static double df(double q) {
        if (q < 1.0) return -3.0 * q + 2.25 * q * q;
        if (q < 2.0) { const double t = 2.0 - q; return -0.75 * t * t; }
        return 0.0;
    }
    static double w(double r, double h) { return sigma() / ipow<D>(h) * f(r / h); }
    static double dwdr(double r, double h) { return sigma() / ipow<D + 1>(h) * df(r / h); }
    // f and f'(q)/q together for q < 2 (the caller has checked the support); f'(q)/q -> -3 at q = 0.
    template <class T> static SPH_INLINE void f_dfq(T q, T& fv, T& dfq) {   // both branches, then a select
        const T one = T{} + 1.0, t = 2.0 - q;
        const auto inner = q < one;
        const T qq = inner ? one : q;
        const T fin = 1.0 - 1.5 * q * q + 0.75 * q * q * q, fout = 0.25 * t * t * t;
        const T din = -3.0 + 2.25 * q, dout = -0.75 * t * t / qq;
        fv = inner ? fin : fout;
        dfq = inner ? din : dout;
    }
};

template <int D> struct WendlandC2 {
    static constexpr double support = 2.0;
    static constexpr double sigma() {
        return D == 1 ? 5.0 / 8.0 : (D == 2 ? 7.0 / (4.0 * kPi) : 21.0 / (16.0 * kPi));
    }
    static double f(double q) {
        if (q >= 2.0) return 0.0;
        const double t = 1.0 - 0.5 * q;
        if constexpr (D == 1) return t * t * t * (1.5 * q + 1.0);
        else return t * t * t * t * (2.0 * q + 1.0);
    }
    static double df(double q) {
        if (q >= 2.0) return 0.0;
        const double t = 1.0 - 0.5 * q;
        if constexpr (D == 1) return -3.0 * q * t * t;          // d/dq[(1-q/2)^3 (1.5q+1)]
        else return -5.0 * q * t * t * t;                      // d/dq[(1-q/2)^4 (2q+1)]
    }
    static double w(double r, double h) { return sigma() / ipow<D>(h) * f(r / h); }
    static double dwdr(double r, double h) { return sigma() / ipow<D + 1>(h) * df(r / h); }
    // f and f'(q)/q together for q < 2 (the caller has checked the support); no division.
    template <class T> static SPH_INLINE void f_dfq(T q, T& fv, T& dfq) {
        const T t = 1.0 - 0.5 * q;
        if constexpr (D == 1) { fv = t * t * t * (1.5 * q + 1.0); dfq = -3.0 * t * t; }
        else { const T t3 = t * t * t; fv = t3 * t * (2.0 * q + 1.0); dfq = -5.0 * t3; }
    }
};

// Runtime-selected kernel (one switch per call; the solver hoists it out of loops).
template <int D> struct Kernel {
    KernelKind kind = KernelKind::WendlandC2;
    double support() const { return 2.0; }
    double w(double r, double h) const {
        return kind == KernelKind::CubicSpline ? CubicSpline<D>::w(r, h) : WendlandC2<D>::w(r, h);
    }
    double dwdr(double r, double h) const {
        return kind == KernelKind::CubicSpline ? CubicSpline<D>::dwdr(r, h) : WendlandC2<D>::dwdr(r, h);
    }
    // Value and radial derivative together (one division by h).
    void w_dwdr(double r, double h, double& w, double& dw) const {
        const double ih = 1.0 / h, q = r * ih;
        if (kind == KernelKind::CubicSpline) {
            const double s = CubicSpline<D>::sigma() * ipow<D>(ih);
            w = s * CubicSpline<D>::f(q); dw = s * ih * CubicSpline<D>::df(q);
        } else {
            const double s = WendlandC2<D>::sigma() * ipow<D>(ih);
            w = s * WendlandC2<D>::f(q); dw = s * ih * WendlandC2<D>::df(q);
        }
    }
    // Gradient with respect to x_i of W(|x_i - x_j|, h), dx = x_i - x_j.
    Vec<D> grad(const Vec<D>& dx, double h) const {
        const double r = norm(dx);
        if (r <= 1e-300) return Vec<D>{};
        return dx * (dwdr(r, h) / r);
    }
};

}  // namespace sph
