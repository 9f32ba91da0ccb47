// Nonlocal damage of integral type (Pijaudier-Cabot & Bazant 1987): the damage increment a
// particle takes in a step is the volume-weighted average of the local increments (the damage
// law's driver, JH-2: d eps_p / eps_f) of the particles of its material within a radius R,
//   dD_i = sum_j w(r_ij) V_j dD_j^loc / sum_j w(r_ij) V_j,   w(r) = (1 - r^2/R^2)^2 for r < R,
// the truncated quartic ("bell") weight of Bazant & Jirasek (2002), self included (w(0) = 1).
// The sum of weights is over the particles present, so a free surface does not dilute the
// average. R is a material length [m]: once dx << R the damage zone's width is R's, not dx's.
#pragma once
#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>
#include "linalg.hpp"
#include "neighbors.hpp"

namespace sph {

inline double nonlocal_weight(double r2, double R2) {
    const double q = 1.0 - r2 / R2;
    return q > 0.0 ? q * q : 0.0;
}

// Nonlocal average of the drivers of one group of particles (one material).
// x: row-major n x D positions, vol: volumes, drive: local increments (>= 0) of all particles;
// members: the particles of the group that can take part (at least every one within 2R of a source,
// so that each target, within R of a source, has all its neighbours);
// damage: the particles' damage, or nullptr; where given, a member with damage >= 1 is no target
// (the damage is capped at 1, so its average would change nothing; its driver still counts for the
// others): the chip of a cut and the comminuted layer under an impact, most of the zone, are skipped.
// returns (i, averaged increment) for each member within R of a member with drive > 0 (and damage < 1).
template <int D>
std::vector<std::pair<std::size_t, double>> nonlocal_average(const double* x, const double* vol, const double* drive,
                                                             const std::vector<std::size_t>& members, double R,
                                                             const double* damage = nullptr) {
    std::vector<std::pair<std::size_t, double>> out;
    const std::size_t nm = members.size();
    if (nm == 0) return out;
    std::vector<double> xm(nm * D);
    for (std::size_t k = 0; k < nm; ++k)
        for (int d = 0; d < D; ++d) xm[k * D + d] = x[members[k] * D + d];
    CellList<D> cl;
    cl.build(xm.data(), nm, R, Box<D>{});
    std::vector<char> target(nm, 0);
    auto takes = [&](std::size_t k) { return damage == nullptr || damage[members[k]] < 1.0; };
    for (std::size_t k = 0; k < nm; ++k) {
        if (!(drive[members[k]] > 0.0)) continue;
        if (takes(k)) target[k] = 1;
        cl.for_each_neighbor(k, [&](std::size_t j, const Vec<D>&, double) { if (takes(j)) target[j] = 1; });
    }
    std::vector<std::size_t> tk;
    for (std::size_t k = 0; k < nm; ++k) if (target[k]) tk.push_back(k);
    out.resize(tk.size());
    const double R2 = R * R;
    #pragma omp parallel for schedule(dynamic, 64) if (tk.size() > 1000)
    for (long long t = 0; t < static_cast<long long>(tk.size()); ++t) {
        const std::size_t k = tk[static_cast<std::size_t>(t)], i = members[k];
        double num = vol[i] * drive[i], den = vol[i];
        cl.for_each_neighbor(k, [&](std::size_t j, const Vec<D>&, double r2) {
            const std::size_t pj = members[j];
            const double w = nonlocal_weight(r2, R2) * vol[pj];
            num += w * drive[pj];
            den += w;
        });
        out[static_cast<std::size_t>(t)] = {i, num / den};
    }
    return out;
}

}  // namespace sph
