// Solver<D>: weakly-compressible / solid SPH, one code path for 1D, 2D and 3D.
//
// Equations (i, j particles; x_ij = x_i - x_j, v_ij = v_i - v_j, grad = grad_i W(r_ij, h_ij),
// h_ij = (h_i + h_j)/2, V_j = m_j / rho_j, sigma = S - p I):
//   continuity     drho_i/dt = rho_i sum_j V_j v_ij . grad
//   velocity grad  L_i = sum_j V_j (v_j - v_i) (x) grad   [optionally times B_i = (sum_j V_j (x_j - x_i) (x) grad)^-1]
//   momentum       dv_i/dt = sum_j m_j (sigma_i/rho_i^2 + sigma_j/rho_j^2 + f_ij^n (R_i + R_j) - Pi_ij I) grad + g
//   energy         de_i/dt = -1/2 sum_j m_j v_ij . (sigma_i/rho_i^2 + sigma_j/rho_j^2 + f_ij^n (R_i + R_j) - Pi_ij I) grad
//                  (exactly the work of the momentum terms: total energy is conserved by the pair sums)
//   Monaghan AV    Pi_ij = (-alpha c_ij mu_ij + beta mu_ij^2) / rho_ij, mu_ij = h_ij v_ij.x_ij / (r^2 + eta^2 h_ij^2), v_ij.x_ij < 0
//                  optional Balsara (1995) switch (av_switch = Balsara): Pi_ij times (f_i + f_j)/2,
//                  f_i = |div v| / (|div v| + |curl v| + eps c_i/h_i) from this evaluation's L_i (pair_terms::balsara_factor)
//   artificial stress (Gray, Monaghan & Swift 2001): R_i = rotated diag(-eps sigma_a / rho_i^2 for sigma_a > 0),
//                  f_ij = W(r_ij) / W(dp), exponent n
//   Jaumann stress dS/dt = 2 G (eps_dot - tr/3 I) + W S - S W
//   heat (Cleary & Monaghan 1999)
//                  cp_i dT_i/dt = sum_j (m_j/(rho_i rho_j)) 4 k_i k_j/(k_i + k_j) (T_i - T_j) x_ij.grad / (r^2 + eta_T^2 h^2)
//                  + plastic heat chi sigma_y deps_p / rho + friction heat at tool contacts
//   XSPH           dx_i/dt = v_i + eps sum_j m_j / rho_ij (v_j - v_i) W_ij
// Integrator: kick-drift-kick (velocity Verlet) applied to v, rho, e, S and T with one rate
// evaluation per step (rates at the new positions use the predicted v* = v_half + dt/2 a);
// second order for position-dependent forces.
// Pair loops: half Verlet list (each pair once, terms added to both particles with the symmetry
// grad_j W_ji = -grad_i W_ij), per-thread accumulators summed after the pass (see pair_pass).
// Pairs of different bodies: by default only compressive pressure and artificial viscosity act
// between them (no tension or shear across a body interface, but at the kernel's reach, so the
// bodies meet across a gap of a fraction of h); set interbody_coupling to glue them, or
// interbody_contact to replace the interface rule by a frictionless penalty contact that acts
// only where the particles' surfaces overlap (pair_terms::contact_coef; no continuity, velocity
// gradient or AV across: two bodies touching, not one continuum).
//   contact        F_i = k_ij (d_ij - r) x_ij / r for r < d_ij, d_ij = (s_i + s_j)/2, s = V^(1/D),
//                  k_ij = kappa 2 M_i M_j / (M_i + M_j) d_ij^(D-2), M = rho c^2;
//                  its work goes into the internal energy of the pair, half each (energy conserved)
#pragma once
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>
#ifdef _OPENMP
#include <omp.h>
#endif
#include "cluster_pass.hpp"
#include "contact.hpp"
#include "kernels.hpp"
#include "linalg.hpp"
#include "material.hpp"
#include "neighbors.hpp"
#include "nonlocal.hpp"
#include "pair_terms.hpp"
#include "state.hpp"

namespace sph {

class StabilityError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// Switch of the Monaghan AV: None (Pi_ij as it is) or Balsara (Pi_ij (f_i + f_j)/2, pair_terms::balsara_factor).
enum class AvSwitch { None = 0, Balsara = 1 };

struct SolverParams {
    KernelKind kernel = KernelKind::WendlandC2;
    double av_alpha = 1.0, av_beta = 2.0, av_eta2 = 0.01;
    AvSwitch av_switch = AvSwitch::None;   // Balsara: the AV needs L first, so the pair pass runs as two (kinematics, forces)
    double av_switch_eps = 1e-4;           // eps of the Balsara factor's floor eps c_i / h_i
    double heat_eta2 = 1e-6;       // regulariser of the heat Laplacian (only guards r -> 0)
    double xsph_eps = 0.0;
    double art_stress_eps = 0.0, art_stress_n = 4.0, art_stress_dp_over_h = 1.0 / 1.3;
    bool kernel_correction = false;
    bool mechanics = true;          // false: positions frozen, only heat conduction
    bool heat = false;              // heat conduction and heat sources
    bool adapt_h = false;           // h_i = const * (m_i / rho_i)^(1/D)
    bool interbody_coupling = false;
    bool interbody_contact = false;  // bodies meet by pair_terms::contact_coef instead of the interface rule
    double contact_stiffness = 1.0;  // kappa of that contact: its k_ij relative to the material's own (> 0)
    double cfl = 0.3, force_factor = 0.25, visc_factor = 0.125, heat_factor = 0.1;
    double dt_fixed = 0.0;          // > 0: fixed step, checked against the stable limit
    double dt_max = 1e300, dt_min = 0.0;
    double gravity[3] = {0.0, 0.0, 0.0};
    bool domain_check = false;
    double domain_lo[3] = {0, 0, 0}, domain_hi[3] = {0, 0, 0};
    bool periodic[3] = {false, false, false};
    double box_lo[3] = {0, 0, 0}, box_hi[3] = {0, 0, 0};
    double energy_tol = -1.0;       // > 0: stop when |energy balance drift| / scale exceeds it
    double energy_scale_min = 0.0;  // [J] floor of that scale (runs that start at rest)
    int check_every = 1;
    double neighbor_skin = 0.1;     // Verlet skin as a fraction of the kernel support radius
    bool cluster_pass = true;       // use the AVX2 cluster-pair pass where it applies (cluster_pass.hpp)
    int cluster_isa = 0;            // at most this instruction set for it: 0 the best the CPU has, 1 AVX2, 2 AVX-512VL
};

struct BodyEnergy {
    double kinetic = 0, internal = 0, contact_work = 0, gravity_work = 0, constraint_work = 0;
    double dissipation = 0, plastic_work = 0, friction_heat = 0;
    double damping_work = 0;   // work of the absorbing-layer forces -m zeta v (<= 0)
    double balance() const { return kinetic + internal - contact_work - gravity_work - constraint_work - damping_work; }
};

template <int D> class Solver {
  public:
    using V = Vec<D>;
    using M = Mat<D>;
    static constexpr std::size_t kParallelMin = 1000;  // below this many particles run serially

    SolverParams params;
    ParticleState<D> s;
    std::vector<Material> materials;
    std::vector<RigidBody<D>> rigid;
    double time = 0.0, dt = 0.0;
    long steps = 0;
    std::string dt_limiter = "none";
    std::string pair_pass_used = "none";   // "cluster (AVX2)", "cluster (AVX-512VL)" or "scalar": the pass of the last rate evaluation
    double energy_drift = 0.0;
    long rebuilds = 0;  // neighbour-list builds so far
    // wall-clock seconds spent per phase: pressure, neighbours, pass B, pass C, contact+powers, integrate
    std::array<double, 6> timers{};

    explicit Solver(std::size_t n) { s.resize(n); }

    int add_material(const Material& m) { materials.push_back(m); return static_cast<int>(materials.size()) - 1; }
    int add_rigid_body(const RigidBody<D>& b) { rigid.push_back(b); return static_cast<int>(rigid.size()) - 1; }
    int nbody() const { return nbody_; }
    // Pairs of different bodies meet by pair_terms::contact_coef (initialize() refuses it beside interbody_coupling).
    bool contact_on() const { return params.interbody_contact && nbody_ > 1; }

    // Bytes held by the particle state, the work arrays and the neighbour list.
    std::size_t memory_bytes() const {
        std::size_t b = 0;
        auto add = [&](const auto& v) { b += v.capacity() * sizeof(v[0]); };
        add(s.x); add(s.v); add(s.rho); add(s.mass); add(s.h); add(s.e); add(s.p); add(s.cs); add(s.S); add(s.eps_dot);
        add(s.eps_p); add(s.damage); add(s.damp); add(s.T); add(s.mat); add(s.body); add(s.fixed); add(s.T_fixed);
        add(a_); add(drho_); add(de_); add(dS_); add(dT_); add(xsph_); add(R_); add(Aover_); add(muv_); add(eav_); add(hfac_);
        add(vh_); add(rhoh_); add(eh_); add(Sh_); add(Th_); add(off_); add(nbr_); add(pw_); add(pdw_); add(bufc_); add(bufx_);
        add(xref_); add(href_); add(vol_); add(bal_); add(drive_); add(vol_nl_);
        add(cbuf_); add(cluster_.f); add(cluster_.perm); add(cluster_.slot); add(cluster_.coff); add(cluster_.cj);
        return b;
    }
    // Listed (Verlet) neighbour entries counted in both directions, i.e. the size of the full list;
    // 0 while the cluster pass runs (it lists cluster pairs: n_cluster_pairs).
    std::size_t n_pairs() const { return 2 * nbr_.size(); }
    // Listed cluster pairs (J >= I, 4 x 4 particle pairs each) of the cluster pass; 0 without it.
    std::size_t n_cluster_pairs() const { return cluster_list_ ? cluster_.cj.size() : 0; }

    void initialize() {
        const std::size_t n = s.n;
        if (materials.empty()) throw std::invalid_argument("solver: add at least one material before initialize()");
        if (params.interbody_contact && params.interbody_coupling)
            throw std::invalid_argument("solver: interbody_contact and interbody_coupling exclude each other (touching or glued bodies: pick one)");
        if (params.interbody_contact && !(params.contact_stiffness > 0.0 && std::isfinite(params.contact_stiffness)))
            throw std::invalid_argument("solver: contact_stiffness must be finite and > 0, got " + std::to_string(params.contact_stiffness));
        nbody_ = 1;
        for (std::size_t i = 0; i < n; ++i) {
            if (s.mat[i] < 0 || s.mat[i] >= static_cast<int>(materials.size()))
                throw std::invalid_argument("solver: particle " + std::to_string(i) + " has an unknown material index");
            if (!(s.mass[i] > 0) || !(s.rho[i] > 0) || !(s.h[i] > 0))
                throw std::invalid_argument("solver: particle " + std::to_string(i) + " needs positive mass, density and h");
            nbody_ = std::max(nbody_, s.body[i] + 1);
        }
        for (std::size_t k = 0; k < rigid.size(); ++k) {  // tools must not start inside the particles
            for (std::size_t i = 0; i < n; ++i) {
                V nn; const double phi = rigid[k].sdf(V::load(&s.x[i * D]), nn);
                const double pen = rigid[k].contact_distance - phi;
                if (pen > s.h[i]) {
                    std::ostringstream o;
                    o << "initial overlap: particle " << i << " (body " << s.body[i] << ") starts inside rigid body " << k
                      << " (penetration " << pen << " m > h = " << s.h[i]
                      << " m). Remedy: place the tool outside the particles (it would launch them), or remove those particles.";
                    throw StabilityError(o.str());
                }
            }
        }
        a_.assign(n * D, 0.0); drho_.assign(n, 0.0); de_.assign(n, 0.0); dS_.assign(n * D * D, 0.0);
        dT_.assign(n, 0.0); xsph_.assign(n * D, 0.0); R_.assign(n * D * D, 0.0); Aover_.assign(n * D * D, 0.0);
        muv_.assign(n, 0.0); eav_.assign(n, 0.0);
        hfac_.resize(n);
        for (std::size_t i = 0; i < n; ++i) hfac_[i] = s.h[i] / std::pow(s.mass[i] / s.rho[i], 1.0 / D);
        nonlocal_ = false;
        for (const Material& mt : materials) {
            const double R = mt.strength.damage_radius;
            if (R == 0.0) continue;
            if (!(R > 0.0 && std::isfinite(R)) || mt.strength.kind != StrengthKind::JH2)
                throw std::invalid_argument("solver: damage_radius = " + std::to_string(R) + " m: a nonlocal damage needs a "
                                            "finite radius > 0 on a JH-2 material (0: local damage)");
            for (int d = 0; d < D; ++d)
                if (params.periodic[d])
                    throw std::invalid_argument("solver: a nonlocal damage (damage_radius > 0) is not implemented with periodic axes");
            nonlocal_ = true;
        }
        drive_.assign(nonlocal_ ? n : 0, 0.0); vol_nl_.assign(nonlocal_ ? n : 0, 0.0);
        acc_.assign(nbody_, BodyEnergy{});
        force_rebuild_ = true;
        pw_new_.assign(nbody_ * kPW, 0.0);
        for (auto& b : rigid) { b.work = 0.0; b.friction_heat = 0.0; }
        compute_rates();
        pw_old_ = pw_new_;
        rigid_power_old_ = rigid_power_new_;
        rigid_fpower_old_.resize(rigid.size());
        for (std::size_t k = 0; k < rigid.size(); ++k) rigid_fpower_old_[k] = rigid[k].friction_power;
        energy0_ = total_balance();
        escale_ = 0.0;
        initialized_ = true;
    }

    // Stable time step and the criterion that sets it.
    double stable_dt(std::string* limiter = nullptr) const {
        const std::size_t n = s.n;
        double best[6] = {1e300, 1e300, 1e300, 1e300, 1e300, 1e300};
        const auto& P = params;
        double kappa = 1.0;   // the stiffest penalty relative to the material's own: its frequency scales the CFL speed
        for (const auto& b : rigid) kappa = std::max(kappa, b.stiffness);
        if (contact_on()) kappa = std::max(kappa, P.contact_stiffness);
        const double ck = 1.0 / std::sqrt(kappa);
        #pragma omp parallel if (s.n > kParallelMin)
        {
            double loc[6] = {1e300, 1e300, 1e300, 1e300, 1e300, 1e300};
            #pragma omp for nowait
            for (long long i = 0; i < static_cast<long long>(n); ++i) {
                const Material& mt = materials[s.mat[i]];
                const double h = s.h[i];
                double vmag = 0.0, amag = 0.0;
                for (int d = 0; d < D; ++d) { vmag += s.v[i * D + d] * s.v[i * D + d]; amag += a_[i * D + d] * a_[i * D + d]; }
                vmag = std::sqrt(vmag); amag = std::sqrt(amag);   // |v|, not sqrt(|v|)
                if (P.mechanics) {
                    const double csig = s.cs[i] * (1.0 / ck);
                    loc[0] = std::min(loc[0], P.cfl * h / (csig + vmag + 0.6 * P.av_beta * muv_[i] + 1e-300));
                    if (amag > 0) loc[1] = std::min(loc[1], P.force_factor * std::sqrt(h / amag));
                    if (mt.strength.kind == StrengthKind::Newtonian && mt.strength.mu > 0)
                        loc[2] = std::min(loc[2], P.visc_factor * s.rho[i] * h * h / mt.strength.mu);
                    // a -= zeta v in this kick-drift-kick has amplification roots of l^2 - (1 - 3k) l - k with
                    // k = zeta dt / 2: stable for zeta dt < 1 (a root reaches -1 there); zeta dt <= 0.5 keeps them <= 0.64
                    if (s.damp[i] > 0.0 && !s.fixed[i]) loc[4] = std::min(loc[4], 0.5 / s.damp[i]);
                }
                if (P.heat && mt.thermal.k > 0 && mt.thermal.cp > 0)
                    loc[3] = std::min(loc[3], P.heat_factor * s.rho[i] * mt.thermal.cp * h * h / mt.thermal.k);
            }
            #pragma omp critical
            for (int k = 0; k < 6; ++k) best[k] = std::min(best[k], loc[k]);
        }
        best[5] = P.dt_max;
        static const char* names[6] = {"CFL (sound speed + velocity + viscosity)", "force (sqrt(h/|a|))",
                                       "viscous diffusion", "heat diffusion", "absorbing-layer damping (zeta dt <= 0.5)", "dt_max"};
        int kb = 0;
        for (int k = 1; k < 6; ++k) if (best[k] < best[kb]) kb = k;
        if (limiter) *limiter = names[kb];
        return best[kb];
    }

    void step() {
        if (!initialized_) initialize();
        const std::size_t n = s.n;
        std::string lim;
        const double dt_lim = stable_dt(&lim);
        if (params.dt_fixed > 0.0) {
            if (params.dt_fixed > dt_lim * (1.0 + 1e-12)) {
                std::ostringstream o;
                o << "time step too large: dt = " << params.dt_fixed << " s exceeds the stable limit " << dt_lim
                  << " s set by the " << lim << " criterion at t = " << time
                  << " s. Remedy: reduce dt (or pass dt=None for the adaptive step), or lower the material stiffness/velocities.";
                throw StabilityError(o.str());
            }
            dt = params.dt_fixed; dt_limiter = "fixed";
        } else {
            dt = dt_lim; dt_limiter = lim;
        }
        if (!(dt > params.dt_min) || !std::isfinite(dt)) {
            std::ostringstream o;
            o << "time step collapsed: dt = " << dt << " s (minimum " << params.dt_min << " s) set by the " << lim
              << " criterion at t = " << time << " s. Remedy: look for particles with extreme velocity or acceleration "
                 "(penetrating contact, too stiff penalty), increase the resolution or lower the impact speed.";
            throw StabilityError(o.str());
        }
        const double h2 = 0.5 * dt;
        const auto t_int0 = std::chrono::steady_clock::now();
        vh_.resize(n * D); rhoh_.resize(n); eh_.resize(n); Sh_.resize(n * D * D); Th_.resize(n);
        // half kick + drift
        #pragma omp parallel for schedule(static) if (s.n > kParallelMin)
        for (long long i = 0; i < static_cast<long long>(n); ++i) {
            const bool fx = s.fixed[i] || !params.mechanics;
            for (int d = 0; d < D; ++d) {
                vh_[i * D + d] = fx ? s.v[i * D + d] : s.v[i * D + d] + h2 * a_[i * D + d];
                if (params.mechanics) s.x[i * D + d] += dt * (vh_[i * D + d] + (fx ? 0.0 : xsph_[i * D + d]));
            }
            rhoh_[i] = s.rho[i] + h2 * drho_[i];
            eh_[i] = s.e[i] + h2 * de_[i];
            for (int k = 0; k < D * D; ++k) Sh_[i * D * D + k] = s.S[i * D * D + k] + h2 * dS_[i * D * D + k];
            Th_[i] = s.T[i] + h2 * dT_[i];
            // prediction used by the rate evaluation
            for (int d = 0; d < D; ++d) s.v[i * D + d] = fx ? vh_[i * D + d] : vh_[i * D + d] + h2 * a_[i * D + d];
            s.rho[i] = rhoh_[i] + h2 * drho_[i];
            s.e[i] = eh_[i] + h2 * de_[i];
            for (int k = 0; k < D * D; ++k) s.S[i * D * D + k] = Sh_[i * D * D + k] + h2 * dS_[i * D * D + k];
            s.T[i] = Th_[i] + h2 * dT_[i];
        }
        wrap_periodic();
        for (auto& b : rigid) b.advance(dt);
        update_strength(false);
        pressure_current_ = true;   // p and c of the J2 / JH-2 particles are those of this state
        time += dt;
        const auto t_int1 = std::chrono::steady_clock::now();
        compute_rates();
        const auto t_int2 = std::chrono::steady_clock::now();
        // second half kick
        #pragma omp parallel for schedule(static) if (s.n > kParallelMin)
        for (long long i = 0; i < static_cast<long long>(n); ++i) {
            const bool fx = s.fixed[i] || !params.mechanics;
            for (int d = 0; d < D; ++d) s.v[i * D + d] = fx ? vh_[i * D + d] : vh_[i * D + d] + h2 * a_[i * D + d];
            s.rho[i] = rhoh_[i] + h2 * drho_[i];
            s.e[i] = eh_[i] + h2 * de_[i];
            for (int k = 0; k < D * D; ++k) s.S[i * D * D + k] = Sh_[i * D * D + k] + h2 * dS_[i * D * D + k];
            s.T[i] = Th_[i] + h2 * dT_[i];
        }
        update_strength(true);
        timers[5] += std::chrono::duration<double>(t_int1 - t_int0).count()
                   + std::chrono::duration<double>(std::chrono::steady_clock::now() - t_int2).count();
        // energy accumulators (trapezoid over the step)
        for (int b = 0; b < nbody_; ++b) {
            acc_[b].contact_work += h2 * (pw_old_[kPW * b + 0] + pw_new_[kPW * b + 0]);
            acc_[b].gravity_work += h2 * (pw_old_[kPW * b + 1] + pw_new_[kPW * b + 1]);
            acc_[b].constraint_work += h2 * (pw_old_[kPW * b + 2] + pw_new_[kPW * b + 2]);
            acc_[b].dissipation += h2 * (pw_old_[kPW * b + 3] + pw_new_[kPW * b + 3]);
            acc_[b].damping_work += h2 * (pw_old_[kPW * b + 4] + pw_new_[kPW * b + 4]);
        }
        for (std::size_t k = 0; k < rigid.size(); ++k) {
            rigid[k].work += h2 * (rigid_power_old_[k] + rigid_power_new_[k]);
            rigid[k].friction_heat += h2 * (rigid_fpower_old_[k] + rigid[k].friction_power);
        }
        pw_old_ = pw_new_;
        rigid_power_old_ = rigid_power_new_;
        rigid_fpower_old_.resize(rigid.size());
        for (std::size_t k = 0; k < rigid.size(); ++k) rigid_fpower_old_[k] = rigid[k].friction_power;
        ++steps;
        if (params.check_every > 0 && steps % params.check_every == 0) check_state();
    }

    void run_steps(long nsteps) { for (long k = 0; k < nsteps; ++k) step(); }

    std::vector<BodyEnergy> energies() const {
        std::vector<BodyEnergy> out = acc_;
        out.resize(nbody_);
        for (std::size_t i = 0; i < s.n; ++i) {
            auto& b = out[s.body[i]];
            double v2 = 0; for (int d = 0; d < D; ++d) v2 += s.v[i * D + d] * s.v[i * D + d];
            b.kinetic += 0.5 * s.mass[i] * v2;
            b.internal += s.mass[i] * s.e[i];
        }
        return out;
    }

    // Accessors for binding/diagnostics (read-only views of derivative arrays)
    const std::vector<double>& acceleration() const { return a_; }
    const std::vector<double>& density_rate() const { return drho_; }
    const std::vector<double>& energy_rate() const { return de_; }
    const std::vector<double>& temperature_rate() const { return dT_; }
    // Balsara factor f_i of the last rate evaluation (empty unless av_switch is Balsara).
    const std::vector<double>& av_factor() const { return bal_; }
    // The half Verlet list (row i: listed j > i, sorted).
    const std::vector<std::int64_t>& nbr_offsets() const { return off_; }
    const std::vector<std::int32_t>& nbr_indices() const { return nbr_; }
    // Full CSR lists (both directions, rows sorted by j) expanded from the half Verlet list;
    // empty before the first rate evaluation and while the cluster pass runs.
    void full_neighbor_csr(std::vector<std::int64_t>& off, std::vector<std::int32_t>& idx) const {
        off.clear(); idx.clear();
        if (off_.size() != s.n + 1) return;
        const std::size_t n = s.n;
        off.assign(n + 1, 0);
        for (std::size_t i = 0; i < n; ++i)
            for (std::int64_t q = off_[i]; q < off_[i + 1]; ++q) { ++off[i + 1]; ++off[static_cast<std::size_t>(nbr_[q]) + 1]; }
        for (std::size_t i = 0; i < n; ++i) off[i + 1] += off[i];
        idx.resize(static_cast<std::size_t>(off[n]));
        std::vector<std::int64_t> fill(off.begin(), off.end() - 1);
        for (std::size_t i = 0; i < n; ++i)   // rows i' < i have already put their entry i into row i
            for (std::int64_t q = off_[i]; q < off_[i + 1]; ++q) {
                const std::size_t j = static_cast<std::size_t>(nbr_[q]);
                idx[fill[i]++] = static_cast<std::int32_t>(j);
                idx[fill[j]++] = static_cast<std::int32_t>(i);
            }
    }

    // Evaluate all rates at the current state (public for tests of single evaluations).
    void compute_rates() {
        const std::size_t n = s.n;
        const auto& P = params;
        const Kernel<D> ker{P.kernel};
        // 1. smoothing length, pressure, signal speed, artificial stress
        double hmax = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            if (P.adapt_h) s.h[i] = hfac_[i] * std::pow(s.mass[i] / s.rho[i], 1.0 / D);
            hmax = std::max(hmax, s.h[i]);
        }
        auto tick = std::chrono::steady_clock::now();
        auto lap = [&](int k) { const auto t = std::chrono::steady_clock::now(); timers[k] += std::chrono::duration<double>(t - tick).count(); tick = t; };
        // one neighbour pass (fused) unless a Newtonian material needs this evaluation's strain rate first
        bool has_newtonian = false;
        for (const auto& m : materials) has_newtonian = has_newtonian || m.strength.kind == StrengthKind::Newtonian;
        // the Balsara switch needs this evaluation's velocity gradient before the forces, as a Newtonian material does
        const bool balsara = P.mechanics && P.av_switch == AvSwitch::Balsara;
        const bool fused = P.mechanics && !has_newtonian && !balsara;
        bal_.resize(balsara ? n : 0);
        ForceCtx fc;
        fc.art = P.art_stress_eps > 0.0;
        fc.wdp1 = ker.w(P.art_stress_dp_over_h, 1.0);  // W(dp/h, h = 1)
        fc.n_art = static_cast<int>(std::lround(P.art_stress_n));
        fc.n_int = std::fabs(P.art_stress_n - fc.n_art) < 1e-12 && fc.n_art >= 0 && fc.n_art <= 16;
        vol_.resize(n);
        #pragma omp parallel for schedule(static) if (s.n > kParallelMin)
        for (long long i = 0; i < static_cast<long long>(n); ++i) {
            if (!(pressure_current_ && strength_sets_pressure(materials[s.mat[i]].strength.kind)))
                update_pressure(static_cast<std::size_t>(i));
            if (fused) stress_terms(static_cast<std::size_t>(i));
            vol_[i] = s.mass[i] / s.rho[i];
        }
        pressure_current_ = false;
        lap(0);
        // 2. neighbours: half Verlet lists (each pair once, in the row of its smaller index)
        Box<D> box;
        bool anyper = false;
        for (int d = 0; d < D; ++d) anyper = anyper || P.periodic[d];
        if (anyper) {
            box.has_box = true;
            for (int d = 0; d < D; ++d) { box.lo[d] = P.box_lo[d]; box.hi[d] = P.box_hi[d]; box.periodic[d] = P.periodic[d]; }
        }
        // the cluster pass (cluster_pass.hpp) lists cluster pairs instead of the Verlet list
        const bool extra = P.kernel_correction || P.xsph_eps > 0.0 || P.heat;
        const bool clustered = P.mechanics && D >= 2 && !P.kernel_correction && !(P.xsph_eps > 0.0) && P.cluster_pass
                               && (!fc.art || fc.n_int) && cluster_pass_available();
        const bool kind_changed = clustered != cluster_list_;
        if (need_rebuild(box) || kind_changed) {
            const double sup = ker.support() * (1.0 + P.neighbor_skin);
            cluster_list_ = clustered;
            if (clustered) {
                bool per[D]; double blo[D], blen[D];
                for (int d = 0; d < D; ++d) {
                    per[d] = box.periodic[d]; blo[d] = box.lo[d]; blen[d] = box.hi[d] - box.lo[d];
                    if (per[d]) CellList<D>::check_periodic_cutoff(sup * hmax, blen[d], d);
                }
                cluster_.build(s.x.data(), s.h.data(), vol_.data(), n, sup, per, blo, blen);
                off_.assign(n + 1, 0); nbr_.clear(); maxrow_ = 0;   // no particle list: n_pairs() is 0
            } else {
                cl_.build(s.x.data(), n, sup * hmax, box);
                const double* hh = s.h.data();
                cl_.csr_half_if(off_, nbr_, [&](std::size_t i, std::size_t j, double r2) {
                    const double rc = 0.5 * sup * (hh[i] + hh[j]);
                    return r2 < rc * rc;
                });
                maxrow_ = 0;
                for (std::size_t i = 0; i < n; ++i) maxrow_ = std::max(maxrow_, static_cast<std::size_t>(off_[i + 1] - off_[i]));
            }
            xref_ = s.x; href_ = s.h;
            hmin_b_ = 1e300;
            for (std::size_t i = 0; i < n; ++i) hmin_b_ = std::min(hmin_b_, s.h[i]);
            ++rebuilds;
        }
        const std::size_t nnz = nbr_.size();
        if (!fused) { pw_.resize(nnz); pdw_.resize(nnz); }
        const int nt = num_threads();
        const std::size_t blocks = clustered ? 1 : static_cast<std::size_t>(nt);   // the cluster pass sums into block 0
        bufc_.resize(blocks * n * KC);
        bufx_.resize(extra ? blocks * n * KX : 0);
        lap(1);
        // 3. pass B: kernel values, continuity, velocity gradient, XSPH, heat (+ momentum and energy when fused)
        const bool cubic = P.kernel == KernelKind::CubicSpline;
        pair_pass_used = clustered ? cluster_isa_name(cluster_isa_used(P.cluster_isa)) : "scalar";
        if (clustered) {
            const int mode = fused ? kFused : kKin;
            if (cubic) cluster_pass<CubicSpline<D>>(fc, mode, P.heat); else cluster_pass<WendlandC2<D>>(fc, mode, P.heat);
        } else if (fused) {
            if (cubic) pair_pass<CubicSpline<D>, PassMode::Fused>(fc, extra); else pair_pass<WendlandC2<D>, PassMode::Fused>(fc, extra);
        } else {
            if (cubic) pair_pass<CubicSpline<D>, PassMode::Kin>(fc, extra); else pair_pass<WendlandC2<D>, PassMode::Kin>(fc, extra);
        }
        #pragma omp parallel for schedule(static) if (s.n > kParallelMin)
        for (long long ii = 0; ii < static_cast<long long>(n); ++ii) {
            const std::size_t i = static_cast<std::size_t>(ii);
            reduce_threads(i, extra);
            if (fused) finish_forces(i);
            finish_kinematics(i, fused, extra);
        }
        lap(2);
        // 4. pass C: momentum and energy
        const std::size_t tls = thread_stride(static_cast<std::size_t>(nbody_) * kPW);   // per-thread block of tl
        std::vector<double> tl(static_cast<std::size_t>(nt) * tls, 0.0);
        if (P.mechanics && !fused) {
            if (clustered) { if (cubic) cluster_pass<CubicSpline<D>>(fc, kFrc, false); else cluster_pass<WendlandC2<D>>(fc, kFrc, false); }
            else if (cubic) pair_pass<CubicSpline<D>, PassMode::Frc>(fc, false); else pair_pass<WendlandC2<D>, PassMode::Frc>(fc, false);
            #pragma omp parallel for schedule(static) if (s.n > kParallelMin)
            for (long long ii = 0; ii < static_cast<long long>(n); ++ii) {
                const std::size_t i = static_cast<std::size_t>(ii);
                reduce_threads(i, false);
                finish_forces(i);
            }
        } else if (!P.mechanics) {
            std::fill(a_.begin(), a_.end(), 0.0); std::fill(de_.begin(), de_.end(), 0.0);
            std::fill(eav_.begin(), eav_.end(), 0.0); std::fill(muv_.begin(), muv_.end(), 0.0);
        }
        lap(3);
        // 5. rigid-body contact (reaction force, torque, friction heat)
        rigid_power_new_.assign(rigid.size(), 0.0);
        for (std::size_t k = 0; k < rigid.size(); ++k) {
            auto& b = rigid[k];
            b.reset_forces();
            if (!P.mechanics) continue;
            double fx[D] = {}, tq[3] = {0, 0, 0}, fpow = 0.0, rpow = 0.0;
            const std::size_t cws = thread_stride(static_cast<std::size_t>(nbody_));
            std::vector<double> cw(static_cast<std::size_t>(nt) * cws, 0.0);
            #pragma omp parallel if (s.n > kParallelMin)
            {
                const int tid = thread_id();
                double lf[D] = {}, lt[3] = {0, 0, 0}, lp = 0.0, lr = 0.0;
                #pragma omp for schedule(static) nowait
                for (long long ii = 0; ii < static_cast<long long>(n); ++ii) {
                    const std::size_t i = static_cast<std::size_t>(ii);
                    if (s.fixed[i]) continue;
                    const V xi = V::load(&s.x[i * D]), vi = V::load(&s.v[i * D]);
                    V F;
                    const double dtc = dt > 0.0 ? dt : 0.1 * s.h[i] / std::max(s.cs[i], 1e-300);
                    const ContactResult cr = penalty_contact(b, xi, vi, s.mass[i], s.cs[i], s.h[i], dtc, F);
                    if (!cr.active) continue;
                    for (int d = 0; d < D; ++d) { a_[i * D + d] += F[d] / s.mass[i]; lf[d] -= F[d]; }
                    const V rr = xi - b.center;
                    if constexpr (D == 2) lt[2] -= rr[0] * F[1] - rr[1] * F[0];
                    if constexpr (D == 3) {
                        lt[0] -= rr[1] * F[2] - rr[2] * F[1];
                        lt[1] -= rr[2] * F[0] - rr[0] * F[2];
                        lt[2] -= rr[0] * F[1] - rr[1] * F[0];
                    }
                    const double q = cr.ft * cr.slip;
                    lp += q;
                    lr += dot(F, vi);
                    cw[static_cast<std::size_t>(tid) * cws + s.body[i]] += dot(F, vi);
                    const Material& mi = materials[s.mat[i]];
                    if (P.heat && mi.thermal.cp > 0 && !s.T_fixed[i]) dT_[i] += b.heat_fraction * q / (s.mass[i] * mi.thermal.cp);
                }
                #pragma omp critical
                {
                    for (int d = 0; d < D; ++d) fx[d] += lf[d];
                    for (int d = 0; d < 3; ++d) tq[d] += lt[d];
                    fpow += lp; rpow += lr;
                }
            }
            for (int d = 0; d < D; ++d) b.force[d] = fx[d];
            for (int d = 0; d < 3; ++d) b.torque[d] = tq[d];
            b.friction_power = fpow;
            rigid_power_new_[k] = rpow;
            for (int t = 0; t < nt; ++t)
                for (int bb = 0; bb < nbody_; ++bb) tl[static_cast<std::size_t>(t) * tls + bb * kPW + 0] += cw[static_cast<std::size_t>(t) * cws + bb];
        }
        // 6. powers per body; kinematic particles
        #pragma omp parallel if (s.n > kParallelMin)
        {
            const int tid = thread_id();
            #pragma omp for schedule(static)
            for (long long ii = 0; ii < static_cast<long long>(n); ++ii) {
                const std::size_t i = static_cast<std::size_t>(ii);
                double* t = &tl[static_cast<std::size_t>(tid) * tls + s.body[i] * kPW];
                double gv = 0.0, av = 0.0;
                for (int d = 0; d < D; ++d) { gv += P.gravity[d] * s.v[i * D + d]; av += a_[i * D + d] * s.v[i * D + d]; }
                if (s.fixed[i] || !P.mechanics) {
                    t[2] -= s.mass[i] * (av - gv);  // constraint power (gravity power counted separately)
                    for (int d = 0; d < D; ++d) a_[i * D + d] = 0.0;
                    xsph_zero(i);
                } else if (s.damp[i] > 0.0) {
                    // absorbing layer: a -= zeta v, its (negative) power booked per body
                    double v2 = 0.0;
                    for (int d = 0; d < D; ++d) { a_[i * D + d] -= s.damp[i] * s.v[i * D + d]; v2 += s.v[i * D + d] * s.v[i * D + d]; }
                    t[4] -= s.mass[i] * s.damp[i] * v2;
                }
                t[1] += s.mass[i] * gv;
                t[3] += s.mass[i] * eav_[i];
                if (s.T_fixed[i]) dT_[i] = 0.0;
            }
        }
        std::fill(pw_new_.begin(), pw_new_.end(), 0.0);
        for (int t = 0; t < nt; ++t)
            for (int k = 0; k < nbody_ * kPW; ++k) pw_new_[k] += tl[static_cast<std::size_t>(t) * tls + k];
        lap(4);
    }

  private:
    static int num_threads() {
#ifdef _OPENMP
        return omp_get_max_threads();
#else
        return 1;
#endif
    }
    static int num_team() {
#ifdef _OPENMP
        return omp_get_num_threads();
#else
        return 1;
#endif
    }
    static int thread_id() {
#ifdef _OPENMP
        return omp_get_thread_num();
#else
        return 0;
#endif
    }
    // Stride of per-thread blocks of k doubles, padded so that two threads never write to one
    // cache line (64 bytes): the per-particle += into adjacent blocks was false sharing.
    static std::size_t thread_stride(std::size_t k) { return (k + 7) / 8 * 8 + 8; }
    void xsph_zero(std::size_t i) { for (int d = 0; d < D; ++d) xsph_[i * D + d] = 0.0; }

    // sigma_i / rho_i^2 and the artificial stress R_i of one particle (Gray, Monaghan & Swift 2001).
    void stress_terms(std::size_t i) {
        const auto& P = params;
        M S = M::load(&s.S[i * D * D]);
        M sig = S; for (int d = 0; d < D; ++d) sig(d, d) -= s.p[i];
        const double ir2 = 1.0 / (s.rho[i] * s.rho[i]);
        (sig * ir2).store(&Aover_[i * D * D]);
        M R;
        if (P.art_stress_eps > 0.0) {
            double lam[D]; M Q;
            sym_eigen(sig, lam, Q);
            for (int a = 0; a < D; ++a) {
                if (lam[a] > 0.0) {
                    const double ra = -P.art_stress_eps * lam[a] * ir2;
                    for (int r1 = 0; r1 < D; ++r1) for (int r2 = 0; r2 < D; ++r2) R(r1, r2) += ra * Q(r1, a) * Q(r2, a);
                }
            }
        }
        R.store(&R_[i * D * D]);
    }

    struct ForceCtx { double wdp1 = 0.0; int n_art = 4; bool n_int = true; bool art = false; };

    // Per-thread pair accumulators, one block of n particles per thread (no atomics, no shared
    // writes): core = acceleration, de/dt, AV dissipation, drho sum, max mu, velocity gradient L;
    // extra (kernel correction, XSPH, heat) = B matrix, XSPH sum, heat sum.
    static constexpr int kA = PairSlots<D>::kA, kDE = PairSlots<D>::kDE, kEAV = PairSlots<D>::kEAV, kDRHO = PairSlots<D>::kDRHO,
                         kMU = PairSlots<D>::kMU, kL = PairSlots<D>::kL, KC = PairSlots<D>::KC;
    static constexpr int kB = 0, kXS = D * D, kDT = D * D + D, KX = D * D + D + 1;
    // Fused: kinematics and forces in one pass; Kin: kinematics only, storing W and (dW/dr)/r of
    // each listed pair; Frc: momentum and energy only, from the stored kernel values.
    enum class PassMode { Fused, Kin, Frc };

    // One pass over the half neighbour list: each pair (i < j) is evaluated once and its
    // contributions go to both particles (the pair terms are symmetric or antisymmetric in i, j:
    // see the equations at the top; grad_j W_ji = -grad_i W_ij).  Kernel K is fixed at compile time.
    template <class K, PassMode MODE> void pair_pass(const ForceCtx& fc, bool extra) {
        constexpr bool KIN = MODE != PassMode::Frc, FRC = MODE != PassMode::Kin;
        const std::size_t n = s.n;
        const auto& P = params;
        const double sup2 = K::support * K::support;
        const bool per = cl_.any_periodic(), mech = P.mechanics, coupled = P.interbody_coupling;
        const bool contact = contact_on();   // pairs of different bodies meet by contact_coef
        const bool xsph = P.xsph_eps > 0.0, kc = P.kernel_correction, heat = P.heat;
        const double* X = s.x.data(); const double* Vv = s.v.data(); const double* H = s.h.data();
        const double* VOL = vol_.data(); const double* MS = s.mass.data(); const double* RHO = s.rho.data();
        const double* CS = s.cs.data(); const double* AO = Aover_.data(); const double* RR = R_.data();
        const std::int32_t* BODY = s.body.data();
        const bool bal = FRC && !bal_.empty();   // Balsara factors of this evaluation (set by finish_kinematics)
        const double* BAL = bal_.data();
        const std::int64_t* OFF = off_.data(); const std::int32_t* NB = nbr_.data();
        #pragma omp parallel if (n > kParallelMin)
        {
            const int tid = thread_id();
            #pragma omp single
            team_ = num_team();
            double* C = bufc_.data() + static_cast<std::size_t>(tid) * n * KC;
            double* XB = extra ? bufx_.data() + static_cast<std::size_t>(tid) * n * KX : nullptr;
            std::fill(C, C + n * KC, 0.0);
            if (XB) std::fill(XB, XB + n * KX, 0.0);
            // row scratch: separations, h_ij, r^2, W, (dW/dr)/r and the in-support entries
            std::vector<double> scr(static_cast<std::size_t>(D + 4) * maxrow_ + 1);
            std::vector<std::int32_t> sel(maxrow_ + 1);
            #pragma omp for schedule(static)
            for (long long ii = 0; ii < static_cast<long long>(n); ++ii) {
                const std::size_t i = static_cast<std::size_t>(ii);
                const V xi = V::load(X + i * D), vi = V::load(Vv + i * D);
                const double hi = H[i], voli = VOL[i], mi = MS[i], rhoi = RHO[i], csi = CS[i];
                const std::int32_t bi = BODY[i];
                const double spi = contact ? pair_terms::contact_spacing<D>(voli) : 0.0, Mi = rhoi * csi * csi;
                M Ai, Ri;
                if constexpr (FRC) { Ai = M::load(AO + i * D * D); if (fc.art) Ri = M::load(RR + i * D * D); }
                const Material& mti = materials[s.mat[i]];
                const double ki = mti.thermal.k, cpi = mti.thermal.cp;
                V acc, xs; M L, B;
                double de = 0.0, eav = 0.0, mumax = 0.0, drho = 0.0, dT = 0.0;
                const std::int64_t q0 = OFF[i];
                const int m = static_cast<int>(OFF[i + 1] - q0);
                double* sdx = scr.data();            // D x m, component-major
                double* shh = sdx + D * m;
                double* sr2 = shh + m;
                double* sw = sr2 + m;
                double* sdw = sw + m;
                // (a) separations of the row (gather) with a branch-free compaction: only the listed
                // pairs inside the kernel support (r < 2 h_ij; the rest are Verlet-skin pairs with W = 0)
                // are kept, at scratch positions 0..ns-1, sel[t] = their place in the row
                int ns = 0;
                for (int k = 0; k < m; ++k) {
                    const std::size_t j = static_cast<std::size_t>(NB[q0 + k]);
                    const V dx = per ? cl_.separation(X + i * D, X + j * D) : xi - V::load(X + j * D);
                    const double r2 = norm2(dx), hij = 0.5 * (hi + H[j]);
                    for (int d = 0; d < D; ++d) sdx[d * m + ns] = dx[d];
                    sr2[ns] = r2;
                    shh[ns] = hij;
                    sel[ns] = k;
                    ns += static_cast<int>(r2 < sup2 * hij * hij);
                }
                // (b) kernel values of the kept pairs (no branches: vectorisable)
                if constexpr (MODE == PassMode::Frc) {
                    for (int t = 0; t < ns; ++t) { sw[t] = pw_[q0 + sel[t]]; sdw[t] = pdw_[q0 + sel[t]]; }
                } else {
                    #pragma omp simd
                    for (int t = 0; t < ns; ++t) pair_terms::kernel<D, K>(std::sqrt(sr2[t]), shh[t], sw[t], sdw[t]);
                    if constexpr (MODE == PassMode::Kin)
                        for (int t = 0; t < ns; ++t) { pw_[q0 + sel[t]] = sw[t]; pdw_[q0 + sel[t]] = sdw[t]; }
                }
                // (c) pair terms
                for (int t = 0; t < ns; ++t) {
                    const std::size_t j = static_cast<std::size_t>(NB[q0 + sel[t]]);
                    V dx; for (int d = 0; d < D; ++d) dx[d] = sdx[d * m + t];
                    const double r2 = sr2[t], hij = shh[t], wv = sw[t], dwr = sdw[t];
                    const V g = dx * dwr;
                    const V vij = vi - V::load(Vv + j * D);
                    const double vg = dot(vij, g);
                    const bool same = coupled || bi == BODY[j];
                    const bool across = contact && !same;   // two bodies touching: contact_coef only
                    double* Cj = C + j * KC;
                    if constexpr (KIN) {
                        double* Xj = XB ? XB + j * KX : nullptr;
                        if (mech) {
                            const double Vj = VOL[j];
                            if (!across) { drho += Vj * vg; Cj[kDRHO] += voli * vg; }
                            if (same) {
                                const M o = outer(vij, g);
                                L -= o * Vj;
                                for (int a = 0; a < D; ++a) for (int b = 0; b < D; ++b) Cj[kL + a * D + b] -= o(a, b) * voli;
                                if (kc) {
                                    const M ob = outer(dx, g);
                                    B -= ob * Vj;
                                    for (int a = 0; a < D; ++a) for (int b = 0; b < D; ++b) Xj[kB + a * D + b] -= ob(a, b) * voli;
                                }
                            }
                            if (xsph) {
                                const double rij = 0.5 * (rhoi + RHO[j]);
                                xs -= vij * (MS[j] / rij * wv);
                                const V xj = vij * (mi / rij * wv);
                                for (int d = 0; d < D; ++d) Xj[kXS + d] += xj[d];
                            }
                        }
                        if (heat && ki > 0) {
                            const Material& mtj = materials[s.mat[j]];
                            const double kj = mtj.thermal.k;
                            if (kj > 0 && (cpi > 0 || mtj.thermal.cp > 0)) {
                                const double lap = pair_terms::conduction(ki, kj, s.T[i] - s.T[j], dot(dx, g), r2, hij, P.heat_eta2);
                                if (cpi > 0) dT += VOL[j] * lap;
                                if (mtj.thermal.cp > 0) Xj[kDT] -= voli * lap;
                            }
                        }
                    }
                    if constexpr (FRC) {
                        // Monaghan AV for approaching pairs (vx < 0), evaluated without a branch
                        const double vx = dot(vij, dx);
                        double mu, Pi;
                        pair_terms::monaghan_av(vx < 0.0 && !across, vx, r2, hij, csi, CS[j], rhoi, RHO[j], P.av_alpha, P.av_beta,
                                                P.av_eta2, mu, Pi);
                        mumax = std::max(mumax, -mu);
                        Cj[kMU] = std::max(Cj[kMU], -mu);
                        if (bal) Pi = pair_terms::balsara_pi(true, Pi, BAL[i], BAL[j]);
                        M T;
                        if (same) {
                            const M Aj = M::load(AO + j * D * D);
                            if (fc.art) {
                                const double ratio = pair_terms::art_ratio<D>(wv, hij, fc.wdp1);
                                const double f = fc.n_int ? pair_terms::ipow_n(ratio, fc.n_art) : std::pow(ratio, P.art_stress_n);
                                const M Rj = M::load(RR + j * D * D);
                                pair_terms::stress_term<D, true>(&Ai.c[0][0], &Aj.c[0][0], &Ri.c[0][0], &Rj.c[0][0], f, &T.c[0][0]);
                            } else {
                                pair_terms::stress_term<D, false, double>(&Ai.c[0][0], &Aj.c[0][0], nullptr, nullptr, 0.0, &T.c[0][0]);
                            }
                        } else if (!across) {  // across a body interface: compression only
                            const double pp = pair_terms::interface_pressure(s.p[i], rhoi) + pair_terms::interface_pressure(s.p[j], RHO[j]);
                            for (int d = 0; d < D; ++d) T(d, d) = -pp;
                        }
                        V F;
                        double w = pair_terms::momentum_energy<D>(true, &T.c[0][0], g.c, vij.c, vg, Pi, F.c);
                        const double mj = MS[j];
                        if (across) {
                            const double c = pair_terms::contact_coef<D>(true, std::sqrt(r2), spi, pair_terms::contact_spacing<D>(VOL[j]), Mi,
                                                                         RHO[j] * CS[j] * CS[j], mi, mj, P.contact_stiffness);
                            F += dx * c;
                            w += c * vx;
                        }
                        acc += F * mj;
                        for (int d = 0; d < D; ++d) Cj[kA + d] -= F[d] * mi;
                        de -= 0.5 * mj * w; Cj[kDE] -= 0.5 * mi * w;
                        eav += 0.5 * mj * Pi * vg; Cj[kEAV] += 0.5 * mi * Pi * vg;
                    }
                }
                double* Ci = C + i * KC;
                if constexpr (FRC) {
                    for (int d = 0; d < D; ++d) Ci[kA + d] += acc[d];
                    Ci[kDE] += de; Ci[kEAV] += eav; Ci[kMU] = std::max(Ci[kMU], mumax);
                }
                if constexpr (KIN) {
                    Ci[kDRHO] += drho;
                    for (int a = 0; a < D; ++a) for (int b = 0; b < D; ++b) Ci[kL + a * D + b] += L(a, b);
                    if (XB) {
                        double* Xi = XB + i * KX;
                        for (int a = 0; a < D; ++a) for (int b = 0; b < D; ++b) Xi[kB + a * D + b] += B(a, b);
                        for (int d = 0; d < D; ++d) Xi[kXS + d] += xs[d];
                        Xi[kDT] += dT;
                    }
                }
            }
        }
    }

    // A pass in cluster-pair form (cluster_pass.hpp; mode kFused, kKin or kFrc): sorted copies of
    // the fields (kFrc: only the stress terms, which finish_kinematics has just set; the rest of the
    // state is that of the kKin pass), the rows of the cluster-pair list shared among the threads,
    // each thread's sums (in sorted order) then added into thread 0's blocks of bufc_ (and of bufx_
    // for heat) in particle order, so that finish_* read them as after the scalar pass.
    template <class K> void cluster_pass(const ForceCtx& fc, int mode, bool heat) {
#if SPH_HAVE_CLUSTER_PASS
      if constexpr (D >= 2) {   // 1D always takes the scalar pass (compute_rates)
        const std::size_t n = s.n;
        const auto& P = params;
        auto& cl = cluster_;
        using C = ClusterCols<D>;
        const std::size_t n4 = cl.n4;
        const bool art = fc.art && mode != kKin, frc = mode != kKin;
        const bool bal = frc && !bal_.empty();   // Balsara factors (finish_kinematics of the kKin pass)
        const bool contact = contact_on();
        #pragma omp parallel for schedule(static) if (n > kParallelMin)
        for (long long ss = 0; ss < static_cast<long long>(n); ++ss) {
            const std::size_t sl = static_cast<std::size_t>(ss), i = static_cast<std::size_t>(cl.perm[sl]);
            if (mode != kFrc) {
                for (int d = 0; d < D; ++d) { cl.col(C::X + d)[sl] = s.x[i * D + d]; cl.col(C::V + d)[sl] = s.v[i * D + d]; }
                cl.col(C::H)[sl] = s.h[i]; cl.col(C::VOL)[sl] = vol_[i]; cl.col(C::MS)[sl] = s.mass[i];
                cl.col(C::RHO)[sl] = s.rho[i]; cl.col(C::CS)[sl] = s.cs[i]; cl.col(C::BODY)[sl] = s.body[i];
                cl.col(C::PP)[sl] = pair_terms::interface_pressure(s.p[i], s.rho[i]);
                if (contact) cl.col(C::SP)[sl] = pair_terms::contact_spacing<D>(vol_[i]);
                if (heat) {
                    const auto& th = materials[s.mat[i]].thermal;
                    cl.col(C::T)[sl] = s.T[i]; cl.col(C::KT)[sl] = th.k; cl.col(C::CPF)[sl] = th.cp > 0.0 ? 1.0 : 0.0;
                }
            }
            if (frc) {
                for (int k = 0; k < D * D; ++k) {
                    cl.col(C::A + k)[sl] = Aover_[i * D * D + k];
                    if (art) cl.col(C::R + k)[sl] = R_[i * D * D + k];
                }
                if (bal) cl.col(C::BAL)[sl] = bal_[i];
            }
        }
        cl.pad(s.h[0]);
        ClusterPassParams cp;
        cp.sup2 = K::support * K::support; cp.alpha = P.av_alpha; cp.beta = P.av_beta; cp.eta2 = P.av_eta2;
        cp.heat_eta2 = P.heat_eta2; cp.wdp1 = fc.wdp1; cp.n_art = fc.n_art; cp.balsara = bal;
        cp.contact = contact; cp.contact_kappa = P.contact_stiffness;
        for (int d = 0; d < D; ++d)
            if (P.periodic[d]) {
                cp.any_per = cp.per[d] = true;
                cp.L[d] = P.box_hi[d] - P.box_lo[d]; cp.inv_L[d] = 1.0 / cp.L[d];
            }
        const bool multi = nbody_ > 1 && !P.interbody_coupling;
        const auto row = cluster_row_for<D, K>(cluster_isa_used(P.cluster_isa), mode, art, multi, heat);
        const std::size_t blk = static_cast<std::size_t>(C::KO) * n4;
        cbuf_.resize(static_cast<std::size_t>(num_threads()) * blk);
        int team = 1;
        #pragma omp parallel if (n > kParallelMin)
        {
            #pragma omp single
            team = num_team();
            double* out = cbuf_.data() + static_cast<std::size_t>(thread_id()) * blk;
            std::fill(out, out + blk, 0.0);
            #pragma omp for schedule(static)
            for (long long I = 0; I < static_cast<long long>(cl.nc); ++I) row(cl, cp, static_cast<std::size_t>(I), out);
        }
        const int nk = heat ? C::KO : KC;
        #pragma omp parallel for schedule(static) if (n > kParallelMin)
        for (long long ii = 0; ii < static_cast<long long>(n); ++ii) {
            const std::size_t i = static_cast<std::size_t>(ii), sl = static_cast<std::size_t>(cl.slot[i]);
            double* C0 = bufc_.data() + i * KC;
            for (int k = 0; k < nk; ++k) {
                double v = cbuf_[static_cast<std::size_t>(k) * n4 + sl];
                for (int t = 1; t < team; ++t) {
                    const double u = cbuf_[static_cast<std::size_t>(t) * blk + static_cast<std::size_t>(k) * n4 + sl];
                    v = k == kMU ? std::max(v, u) : v + u;
                }
                if (k < KC) C0[k] = v;
                else {   // heat: the kDT slot of the extra block (kernel correction and XSPH are off here)
                    double* X0 = bufx_.data() + i * KX;
                    for (int q = 0; q < KX; ++q) X0[q] = 0.0;
                    X0[kDT] = v;
                }
            }
        }
        team_ = 1;   // the sums are in thread 0's blocks already
      }
#else
        (void)fc; (void)mode; (void)heat;
        throw std::logic_error("cluster pass not compiled");
#endif
    }

    // Sum the per-thread accumulators of particle i into thread 0's block (max for mu).
    void reduce_threads(std::size_t i, bool extra) {
        const std::size_t n = s.n;
        double* C0 = bufc_.data() + i * KC;
        for (int t = 1; t < team_; ++t) {
            const double* Ct = bufc_.data() + (static_cast<std::size_t>(t) * n + i) * KC;
            for (int k = 0; k < KC; ++k) C0[k] = k == kMU ? std::max(C0[k], Ct[k]) : C0[k] + Ct[k];
        }
        if (!extra) return;
        double* X0 = bufx_.data() + i * KX;
        for (int t = 1; t < team_; ++t) {
            const double* Xt = bufx_.data() + (static_cast<std::size_t>(t) * n + i) * KX;
            for (int k = 0; k < KX; ++k) X0[k] += Xt[k];
        }
    }

    // Acceleration, energy rate, AV dissipation and max mu of particle i from the pair sums.
    void finish_forces(std::size_t i) {
        const double* C = bufc_.data() + i * KC;
        for (int d = 0; d < D; ++d) a_[i * D + d] = C[kA + d] + params.gravity[d];
        de_[i] = C[kDE]; eav_[i] = C[kEAV]; muv_[i] = C[kMU];
    }

    // Density and temperature rates, XSPH, strain rate and Jaumann stress rate of particle i.
    void finish_kinematics(std::size_t i, bool fused, bool extra) {
        const auto& P = params;
        const Material& mi = materials[s.mat[i]];
        const double* C = bufc_.data() + i * KC;
        const double* X = extra ? bufx_.data() + i * KX : nullptr;
        const bool heat_i = P.heat && mi.thermal.k > 0 && mi.thermal.cp > 0;
        drho_[i] = P.mechanics ? s.rho[i] * C[kDRHO] : 0.0;
        dT_[i] = heat_i ? X[kDT] / (s.rho[i] * mi.thermal.cp) : 0.0;
        M L = M::load(C + kL);
        if (P.kernel_correction && P.mechanics) {
            M Binv;
            if (inverse(M::load(X + kB), Binv)) L = matmul(L, Binv);
        }
        if (!bal_.empty()) bal_[i] = pair_terms::balsara_factor<D>(&L.c[0][0], s.cs[i], s.h[i], P.av_switch_eps);
        for (int d = 0; d < D; ++d) xsph_[i * D + d] = X ? X[kXS + d] * P.xsph_eps : 0.0;
        M ed = (L + L.transpose()) * 0.5;
        M W = (L - L.transpose()) * 0.5;
        ed.store(&s.eps_dot[i * D * D]);
        M S = M::load(&s.S[i * D * D]);
        M dS;
        const auto sk = mi.strength.kind;
        if (sk == StrengthKind::Newtonian) {
            M dev = ed; const double tr = ed.trace() / 3.0;
            for (int d = 0; d < D; ++d) dev(d, d) -= tr;
            S = dev * (2.0 * mi.strength.mu);
            S.store(&s.S[i * D * D]);
        } else if (sk == StrengthKind::Elastic || sk == StrengthKind::J2 || sk == StrengthKind::JH2) {
            M dev = ed; const double tr = ed.trace() / 3.0;
            for (int d = 0; d < D; ++d) dev(d, d) -= tr;
            dS = dev * (2.0 * mi.strength.G) + matmul(W, S) - matmul(S, W);
        }
        if (!P.mechanics) dS = M{};
        dS.store(&dS_[i * D * D]);
        if (!fused) stress_terms(i);
    }

    void update_pressure(std::size_t i) {
        const Material& mt = materials[s.mat[i]];
        double p = eos_pressure(mt.eos, s.rho[i], s.e[i]);
        p = std::max(p, tensile_limit(mt.strength, s.damage[i], mt.p_min));
        s.p[i] = p;
        s.cs[i] = mt.signal_speed(s.rho[i], s.e[i]);
        if (mt.strength.kind == StrengthKind::None)
            for (int k = 0; k < D * D; ++k) s.S[i * D * D + k] = 0.0;
    }

    // The strength kinds whose return mapping (update_strength) evaluates p and c first.
    static bool strength_sets_pressure(StrengthKind k) { return k == StrengthKind::J2 || k == StrengthKind::JH2; }

    // Return mapping of every particle; commit=true also records plastic strain, damage and heat.
    void update_strength(bool commit) {
        const std::size_t n = s.n;
        const int nt = num_threads();
        const std::size_t wps = thread_stride(static_cast<std::size_t>(nbody_));
        std::vector<double> wp(static_cast<std::size_t>(nt) * wps, 0.0);
        #pragma omp parallel if (s.n > kParallelMin)
        {
            const int tid = thread_id();
            #pragma omp for schedule(static)
            for (long long ii = 0; ii < static_cast<long long>(n); ++ii) {
                const std::size_t i = static_cast<std::size_t>(ii);
                const Material& mt = materials[s.mat[i]];
                const auto sk = mt.strength.kind;
                if (sk == StrengthKind::Elastic || sk == StrengthKind::Newtonian) continue;
                if (sk == StrengthKind::None) { for (int k = 0; k < D * D; ++k) s.S[i * D * D + k] = 0.0; continue; }
                update_pressure(i);
                M S = M::load(&s.S[i * D * D]);
                const double rate = equivalent_strain_rate(M::load(&s.eps_dot[i * D * D]));
                const ReturnResult r = apply_strength(mt.strength, S, s.p[i], s.eps_p[i], s.damage[i], rate);
                S.store(&s.S[i * D * D]);
                if (commit && nonlocal_) drive_[i] = r.drive;
                if (commit && r.deps_p > 0.0) {
                    s.eps_p[i] += r.deps_p;
                    if (!(mt.strength.damage_radius > 0.0)) {
                        s.damage[i] = std::min(1.0, s.damage[i] + r.dD);   // damage never heals
                        s.p[i] = std::max(s.p[i], tensile_limit(mt.strength, s.damage[i], mt.p_min));
                    }
                    const double wmass = r.wp / s.rho[i];              // plastic work per unit mass
                    wp[static_cast<std::size_t>(tid) * wps + s.body[i]] += s.mass[i] * wmass;
                    if (params.heat && mt.thermal.cp > 0 && !s.T_fixed[i])
                        s.T[i] += mt.thermal.plastic_heat * wmass / mt.thermal.cp;
                }
            }
        }
        if (commit)
            for (int t = 0; t < nt; ++t)
                for (int b = 0; b < nbody_; ++b) acc_[b].plastic_work += wp[static_cast<std::size_t>(t) * wps + b];
        if (commit && nonlocal_) nonlocal_damage();
    }

    // The damage of the materials with damage_radius > 0: each takes the nonlocal average of the
    // drivers of this step (sph/nonlocal.hpp) over the particles of its material near a source.
    void nonlocal_damage() {
        for (std::size_t m = 0; m < materials.size(); ++m) {
            const Material& mt = materials[m];
            const double R = mt.strength.damage_radius;
            if (!(R > 0.0)) continue;
            V lo, hi;
            for (int d = 0; d < D; ++d) { lo[d] = std::numeric_limits<double>::max(); hi[d] = -lo[d]; }
            bool any = false;
            for (std::size_t i = 0; i < s.n; ++i) {
                if (s.mat[i] != static_cast<int>(m) || !(drive_[i] > 0.0)) continue;
                any = true;
                for (int d = 0; d < D; ++d) { lo[d] = std::min(lo[d], s.x[i * D + d]); hi[d] = std::max(hi[d], s.x[i * D + d]); }
            }
            if (!any) continue;
            std::vector<std::size_t> members;   // every particle within R of a target (a target: within R of a source)
            for (std::size_t i = 0; i < s.n; ++i) {
                if (s.mat[i] != static_cast<int>(m)) continue;
                bool in = true;
                for (int d = 0; d < D; ++d) in = in && s.x[i * D + d] > lo[d] - 2.0 * R && s.x[i * D + d] < hi[d] + 2.0 * R;
                if (in) members.push_back(i);
            }
            for (std::size_t i : members) vol_nl_[i] = s.mass[i] / s.rho[i];
            for (const auto& [i, dD] : nonlocal_average<D>(s.x.data(), vol_nl_.data(), drive_.data(), members, R,
                                                                   s.damage.data())) {
                s.damage[i] = std::min(1.0, s.damage[i] + dD);   // damage never heals
                s.p[i] = std::max(s.p[i], tensile_limit(mt.strength, s.damage[i], mt.p_min));
            }
        }
    }

    void wrap_periodic() {
        for (int d = 0; d < D; ++d) {
            if (!params.periodic[d]) continue;
            const double lo = params.box_lo[d], L = params.box_hi[d] - params.box_lo[d];
            for (std::size_t i = 0; i < s.n; ++i) {
                double& xx = s.x[i * D + d];
                xx = lo + (xx - lo) - L * std::floor((xx - lo) / L);
            }
        }
    }

    double total_balance() const {
        double t = 0.0;
        for (const auto& b : energies()) t += b.balance();
        return t;
    }

    void check_state() {
        const std::size_t n = s.n;
        long long bad = -1;
        #pragma omp parallel for schedule(static) reduction(max : bad) if (s.n > kParallelMin)
        for (long long i = 0; i < static_cast<long long>(n); ++i) {
            bool ok = std::isfinite(s.rho[i]) && std::isfinite(s.e[i]) && s.rho[i] > 0.0;
            for (int d = 0; d < D && ok; ++d) ok = std::isfinite(s.x[i * D + d]) && std::isfinite(s.v[i * D + d]);
            for (int k = 0; k < D * D && ok; ++k) ok = std::isfinite(s.S[i * D * D + k]);
            ok = ok && std::isfinite(s.T[i]);
            if (!ok) bad = std::max(bad, i);
        }
        if (bad >= 0) {
            const std::size_t i = static_cast<std::size_t>(bad);
            std::string field = "position/velocity";
            if (!std::isfinite(s.rho[i]) || !(s.rho[i] > 0)) field = "density (non-positive or NaN)";
            else if (!std::isfinite(s.e[i])) field = "internal energy";
            else if (!std::isfinite(s.T[i])) field = "temperature";
            else { for (int k = 0; k < D * D; ++k) if (!std::isfinite(s.S[i * D * D + k])) field = "deviatoric stress"; }
            std::ostringstream o;
            o << "NaN/invalid state: " << field << " of particle " << i << " (body " << s.body[i] << ") at step " << steps
              << ", t = " << time << " s. Remedy: reduce the CFL factor or the fixed dt, raise the artificial viscosity, "
                 "check material parameters (EOS denominators, shear modulus) and the initial particle spacing.";
            throw StabilityError(o.str());
        }
        if (params.domain_check) {
            long long out = -1;
            #pragma omp parallel for schedule(static) reduction(max : out) if (s.n > kParallelMin)
            for (long long i = 0; i < static_cast<long long>(n); ++i)
                for (int d = 0; d < D; ++d)
                    if (s.x[i * D + d] < params.domain_lo[d] || s.x[i * D + d] > params.domain_hi[d]) out = std::max(out, i);
            if (out >= 0) {
                std::ostringstream o;
                o << "particle left the domain: particle " << out << " (body " << s.body[out] << ") at x = (";
                for (int d = 0; d < D; ++d) o << (d ? ", " : "") << s.x[out * D + d];
                o << ") at step " << steps << ", t = " << time
                  << " s. Remedy: enlarge the domain, check boundary conditions and contact stiffness, or reduce dt.";
                throw StabilityError(o.str());
            }
        }
        if (params.energy_tol > 0.0) {
            double scale = 0.0, bal = 0.0;
            for (const auto& b : energies()) {
                scale += std::fabs(b.kinetic) + std::fabs(b.internal) + std::fabs(b.contact_work) + std::fabs(b.gravity_work) + std::fabs(b.constraint_work)
                       + std::fabs(b.damping_work);
                bal += b.balance();
            }
            escale_ = std::max(std::max(escale_, scale), params.energy_scale_min);
            energy_drift = std::fabs(bal - energy0_) / std::max(escale_, 1e-300);
            if (energy_drift > params.energy_tol) {
                std::ostringstream o;
                o << "energy drift " << energy_drift << " exceeds the bound " << params.energy_tol << " at step " << steps
                  << ", t = " << time << " s (balance kinetic + internal - work of contact, gravity and constraints). "
                     "Remedy: reduce the CFL factor or dt, soften the contact penalty, or raise the resolution.";
                throw StabilityError(o.str());
            }
        }
    }

    bool initialized_ = false;
    bool nonlocal_ = false;              // a material averages its damage (damage_radius > 0)
    std::vector<double> drive_, vol_nl_;  // this step's local damage drivers, volumes (nonlocal damage only)
    bool pressure_current_ = false;   // set between update_strength(false) and the next compute_rates
    int nbody_ = 1;
    std::vector<double> a_, drho_, de_, dS_, dT_, xsph_, R_, Aover_, muv_, eav_, hfac_;
    std::vector<double> vh_, rhoh_, eh_, Sh_, Th_;
    CellList<D> cl_;
    std::vector<std::int64_t> off_;
    std::vector<std::int32_t> nbr_;
    std::vector<double> pw_, pdw_;              // per listed pair (non-fused passes): W, (dW/dr)/r
    std::vector<double> bufc_, bufx_;           // per-thread pair accumulators (see KC, KX)
    int team_ = 1;                              // threads of the last pair pass
    ClusterLayout<D> cluster_;                  // cluster-pair list of the cluster pass
    bool cluster_list_ = false;                 // the last list build made cluster_ (not off_ / nbr_)
    std::vector<double> cbuf_;                  // per-thread sums of the cluster pass, sorted order
    std::size_t maxrow_ = 0;                    // longest row of the half list
    std::vector<double> vol_;                    // per particle m / rho
    std::vector<double> bal_;                    // per particle Balsara factor (av_switch Balsara; else empty)
    std::vector<double> xref_, href_;            // positions and h at the last list build
    double hmin_b_ = 0.0;
    bool force_rebuild_ = true;

    // Verlet-list criterion: rebuild when the largest displacement plus the largest growth
    // of h since the last build could bring an unlisted pair inside the kernel support.
    bool need_rebuild(const Box<D>& box) {
        if (force_rebuild_ || xref_.size() != s.x.size() || params.neighbor_skin <= 0.0) { force_rebuild_ = false; return true; }
        const std::size_t n = s.n;
        double dmax = 0.0, dh = 0.0;
        #pragma omp parallel for schedule(static) reduction(max : dmax, dh) if (s.n > kParallelMin)
        for (long long i = 0; i < static_cast<long long>(n); ++i) {
            double d2 = 0.0;
            for (int d = 0; d < D; ++d) {
                double u = s.x[i * D + d] - xref_[i * D + d];
                if (box.periodic[d]) { const double L = box.hi[d] - box.lo[d]; u -= L * std::round(u / L); }
                d2 += u * u;
            }
            dmax = std::max(dmax, d2);
            dh = std::max(dh, s.h[i] - href_[i]);
        }
        const double sup = Kernel<D>{params.kernel}.support();
        return std::sqrt(dmax) + sup * dh > params.neighbor_skin * sup * hmin_b_ * 0.5;
    }
    static constexpr int kPW = 5;   // powers per body: contact, gravity, constraint, AV dissipation, absorbing layer
    std::vector<BodyEnergy> acc_;
    std::vector<double> pw_new_, pw_old_;
    std::vector<double> rigid_power_new_, rigid_power_old_, rigid_fpower_old_;
    double energy0_ = 0.0, escale_ = 0.0;
};

}  // namespace sph
