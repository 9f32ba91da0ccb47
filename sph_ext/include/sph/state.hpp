// Particle state: structure of arrays, sized once; Python sees these buffers without copying.
#pragma once
#include <cstdint>
#include <vector>

namespace sph {

template <int D> struct ParticleState {
    std::size_t n = 0;
    std::vector<double> x, v;          // n*D  position [m], velocity [m/s]
    std::vector<double> rho, mass, h;  // n    density [kg/m^3], mass [kg], smoothing length [m]
    std::vector<double> e, p, cs;      // n    specific internal energy [J/kg], pressure [Pa], signal speed [m/s]
    std::vector<double> S, eps_dot;    // n*D*D deviatoric stress [Pa], strain rate [1/s]
    std::vector<double> eps_p, damage; // n    equivalent plastic strain, damage in [0, 1]
    std::vector<double> T;             // n    temperature [K]
    std::vector<double> damp;          // n    absorbing-layer damping rate zeta [1/s] (a -= zeta v; 0: none)
    std::vector<std::int32_t> mat, body;   // material index, body index
    std::vector<std::int8_t> fixed;        // 1: kinematic (velocity prescribed, not integrated)
    std::vector<std::int8_t> T_fixed;      // 1: temperature prescribed (Dirichlet)

    void resize(std::size_t n_) {
        n = n_;
        x.assign(n * D, 0.0); v.assign(n * D, 0.0);
        rho.assign(n, 0.0); mass.assign(n, 0.0); h.assign(n, 0.0);
        e.assign(n, 0.0); p.assign(n, 0.0); cs.assign(n, 0.0);
        S.assign(n * D * D, 0.0); eps_dot.assign(n * D * D, 0.0);
        eps_p.assign(n, 0.0); damage.assign(n, 0.0); T.assign(n, 0.0); damp.assign(n, 0.0);
        mat.assign(n, 0); body.assign(n, 0); fixed.assign(n, 0); T_fixed.assign(n, 0);
    }
};

}  // namespace sph
