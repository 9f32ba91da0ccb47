// Cell-list neighbour search (linked cells by counting sort), OpenMP-parallel queries.
// Returns full (both directions) CSR neighbour lists within a cutoff, excluding self.
// Optional periodic box: minimum-image distances; requires cutoff <= L/2 in periodic axes.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>
#ifdef _OPENMP
#include <omp.h>
#endif
#include "linalg.hpp"

namespace sph {

template <int D> struct Box {
    Vec<D> lo, hi;
    bool periodic[D] = {};
    bool has_box = false;  // false: bounding box of the points, no periodicity
};

template <int D> class CellList {
  public:
    CellList() = default;

    // Bin n points (row-major n x D coordinates).
    void build(const double* x, std::size_t n, double cutoff, const Box<D>& box) {
        if (!(cutoff > 0.0) || !std::isfinite(cutoff)) throw std::invalid_argument("cell list: cutoff must be positive and finite");
        x_ = x; n_ = n; rc_ = cutoff; box_ = box;
        if (!box.has_box) {
            for (int d = 0; d < D; ++d) { lo_[d] = std::numeric_limits<double>::max(); hi_[d] = -lo_[d]; }
            for (std::size_t i = 0; i < n; ++i)
                for (int d = 0; d < D; ++d) { lo_[d] = std::min(lo_[d], x[i * D + d]); hi_[d] = std::max(hi_[d], x[i * D + d]); }
            if (n == 0) for (int d = 0; d < D; ++d) { lo_[d] = 0; hi_[d] = 1; }
            for (int d = 0; d < D; ++d) { box_.periodic[d] = false; }
        } else {
            lo_ = box.lo; hi_ = box.hi;
            for (int d = 0; d < D; ++d) {
                len_[d] = hi_[d] - lo_[d];
                if (!(len_[d] > 0)) throw std::invalid_argument("cell list: box must have hi > lo");
                if (box.periodic[d]) check_periodic_cutoff(cutoff, len_[d], d);
            }
        }
        std::size_t ncell_total = 1;
        for (int d = 0; d < D; ++d) {
            len_[d] = hi_[d] - lo_[d];
            long nc = static_cast<long>(std::floor(len_[d] / cutoff));
            nc = std::max(1L, std::min(nc, 1L << 20));
            // keep the total number of cells bounded (~ a few per particle)
            nc_[d] = nc;
            cell_w_[d] = len_[d] > 0 ? len_[d] / static_cast<double>(nc) : 1.0;
            ncell_total *= static_cast<std::size_t>(nc);
        }
        while (ncell_total > 8 * n + 64) {  // very sparse point sets: coarsen
            ncell_total = 1;
            for (int d = 0; d < D; ++d) {
                nc_[d] = std::max(1L, nc_[d] / 2);
                cell_w_[d] = len_[d] > 0 ? len_[d] / static_cast<double>(nc_[d]) : 1.0;
                ncell_total *= static_cast<std::size_t>(nc_[d]);
            }
        }
        cell_start_.assign(ncell_total + 1, 0);
        cell_of_.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            const std::size_t c = cell_index(cell_coords(x + i * D));
            cell_of_[i] = c;
            ++cell_start_[c + 1];
        }
        for (std::size_t c = 0; c < ncell_total; ++c) cell_start_[c + 1] += cell_start_[c];
        sorted_.resize(n);
        std::vector<std::size_t> fill(cell_start_.begin(), cell_start_.end() - 1);
        for (std::size_t i = 0; i < n; ++i) sorted_[fill[cell_of_[i]]++] = static_cast<std::int64_t>(i);
        xc_.resize(n * D);   // positions in cell order (contiguous candidate loads)
        for (std::size_t k = 0; k < n; ++k)
            for (int d = 0; d < D; ++d) xc_[k * D + d] = x[static_cast<std::size_t>(sorted_[k]) * D + d];
    }

    // The minimum image is unique only for a cutoff of at most half the period (also checked by the
    // cluster pass's list, sph/cluster_pass.hpp).
    static void check_periodic_cutoff(double cutoff, double period, int axis) {
        if (cutoff > 0.5 * period)
            throw std::invalid_argument("cell list: cutoff exceeds half the periodic box length in axis " + std::to_string(axis));
    }

    // Separation x_i - x_j with the minimum-image convention in periodic axes.
    Vec<D> separation(const double* xi, const double* xj) const {
        Vec<D> dx;
        for (int d = 0; d < D; ++d) {
            double s = xi[d] - xj[d];
            if (box_.periodic[d]) s -= len_[d] * std::round(s / len_[d]);
            dx[d] = s;
        }
        return dx;
    }

    // Call f(j, dx, r2) for every j != i with |x_i - x_j| < cutoff.
    template <class F> void for_each_neighbor(std::size_t i, F&& f) const {
        const double* xi = x_ + i * D;
        const double rc2 = rc_ * rc_;
        for_each_stencil_cell(xi, [&](std::size_t c) {
            for (std::size_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
                const std::size_t j = static_cast<std::size_t>(sorted_[s]);
                if (j == i) continue;
                const Vec<D> dx = separation(xi, x_ + j * D);
                const double r2 = norm2(dx);
                if (r2 < rc2) f(j, dx, r2);
            }
        });
    }

  private:
    // Call f(c) for each cell index c of the 3^D stencil around the cell of point xi (each cell
    // once: an axis with at most 3 cells is walked whole; periodic axes wrap, open axes clip).
    template <class F> void for_each_stencil_cell(const double* xi, F&& f) const {
        const auto cc = cell_coords(xi);
        long lo[D], hi[D], k[D];
        for (int d = 0; d < D; ++d) {
            if (nc_[d] <= 3) { lo[d] = 0; hi[d] = nc_[d] - 1; }
            else if (box_.periodic[d]) { lo[d] = cc[d] - 1; hi[d] = cc[d] + 1; }
            else { lo[d] = std::max(0L, cc[d] - 1); hi[d] = std::min(nc_[d] - 1, cc[d] + 1); }
            k[d] = lo[d];
        }
        while (true) {
            std::size_t c = 0;
            for (int d = D - 1; d >= 0; --d) {
                long kk = k[d];
                if (kk < 0) kk += nc_[d]; else if (kk >= nc_[d]) kk -= nc_[d];
                c = c * static_cast<std::size_t>(nc_[d]) + static_cast<std::size_t>(kk);
            }
            f(c);
            int d = 0;
            while (d < D) { if (++k[d] <= hi[d]) break; k[d] = lo[d]; ++d; }
            if (d == D) break;
        }
    }

    // Append to buf[cnt...] every j > i within the cutoff with keep(i, j, r2) and return the new
    // count. The members of a cell are sorted by index, so those <= i are skipped by a binary search;
    // the candidate loop has no branch (each candidate is written, the count advances when kept).
    template <class Keep>
    std::size_t collect_above(std::size_t i, Keep& keep, std::vector<std::int32_t>& buf, std::size_t cnt) const {
        const double* xi = x_ + i * D;
        const double rc2 = rc_ * rc_;
        const std::int64_t ii = static_cast<std::int64_t>(i);
        for_each_stencil_cell(xi, [&](std::size_t c) {
            const std::size_t s1 = cell_start_[c + 1];
            const std::size_t s0 = static_cast<std::size_t>(
                std::upper_bound(sorted_.begin() + cell_start_[c], sorted_.begin() + s1, ii) - sorted_.begin());
            if (buf.size() < cnt + (s1 - s0)) buf.resize(2 * (cnt + (s1 - s0)) + 64);
            std::int32_t* out = buf.data();
            for (std::size_t s = s0; s < s1; ++s) {
                const std::size_t j = static_cast<std::size_t>(sorted_[s]);
                const double r2 = norm2(separation(xi, &xc_[s * D]));
                out[cnt] = static_cast<std::int32_t>(j);
                cnt += static_cast<std::size_t>((r2 < rc2) & keep(i, j, r2));
            }
        });
        return cnt;
    }

  public:
    // Full CSR neighbour lists (each pair appears in both rows); rows sorted by j with sort_rows.
    void csr(std::vector<std::int64_t>& offsets, std::vector<std::int32_t>& idx, bool sort_rows = false) const {
        csr_if(offsets, idx, [](auto, auto, double) { return true; });
        if (!sort_rows) return;
        const std::size_t n = n_;
        #pragma omp parallel for schedule(dynamic, 256) if (n > 1000)
        for (long long i = 0; i < static_cast<long long>(n); ++i)
            std::sort(idx.begin() + offsets[i], idx.begin() + offsets[i + 1]);
    }

    // CSR lists restricted by a pair predicate keep(i, j, r2) (e.g. r < 2 h_ij for variable h).
    template <class Keep>
    void csr_if(std::vector<std::int64_t>& offsets, std::vector<std::int32_t>& idx, Keep&& keep) const {
        const std::size_t n = n_;
        offsets.assign(n + 1, 0);
        #pragma omp parallel for schedule(dynamic, 256) if (n > 1000)
        for (long long i = 0; i < static_cast<long long>(n); ++i) {
            std::int64_t cnt = 0;
            for_each_neighbor(static_cast<std::size_t>(i), [&](std::size_t j, const Vec<D>&, double r2) { if (keep(i, j, r2)) ++cnt; });
            offsets[i + 1] = cnt;
        }
        for (std::size_t i = 0; i < n; ++i) offsets[i + 1] += offsets[i];
        idx.resize(static_cast<std::size_t>(offsets[n]));
        #pragma omp parallel for schedule(dynamic, 256) if (n > 1000)
        for (long long i = 0; i < static_cast<long long>(n); ++i) {
            std::int64_t p = offsets[i];
            for_each_neighbor(static_cast<std::size_t>(i), [&](std::size_t j, const Vec<D>&, double r2) {
                if (keep(i, j, r2)) idx[p++] = static_cast<std::int32_t>(j); });
        }
    }

    // Half CSR lists (positions as of build()): row i holds each j > i with keep(i, j, r2), rows sorted by j (each unordered
    // pair appears once, in the row of its smaller index). One search pass: every thread collects
    // the rows of its static block of particles in its own buffer, then copies them into idx.
    template <class Keep>
    void csr_half_if(std::vector<std::int64_t>& offsets, std::vector<std::int32_t>& idx, Keep&& keep) const {
        const std::size_t n = n_;
        offsets.assign(n + 1, 0);
#ifdef _OPENMP
        const int nt = n > 1000 ? omp_get_max_threads() : 1;
#else
        const int nt = 1;
#endif
        if (static_cast<int>(tmp_.size()) < nt) tmp_.resize(nt);
        #pragma omp parallel num_threads(nt) if (nt > 1)
        {
#ifdef _OPENMP
            const int tid = omp_get_thread_num(), nth = omp_get_num_threads();
#else
            const int tid = 0, nth = 1;
#endif
            const std::size_t i0 = n * tid / nth, i1 = n * (tid + 1) / nth;
            std::vector<std::int32_t>& loc = tmp_[tid];
            std::size_t cnt = 0;
            for (std::size_t i = i0; i < i1; ++i) {
                const std::size_t start = cnt;
                cnt = collect_above(i, keep, loc, cnt);
                std::sort(loc.begin() + start, loc.begin() + cnt);
                offsets[i + 1] = static_cast<std::int64_t>(cnt - start);
            }
            #pragma omp barrier
            #pragma omp single
            {
                for (std::size_t i = 0; i < n; ++i) offsets[i + 1] += offsets[i];
                idx.resize(static_cast<std::size_t>(offsets[n]));
            }
            std::copy(loc.begin(), loc.begin() + cnt, idx.begin() + offsets[i0]);
        }
    }

    std::size_t size() const { return n_; }
    double cutoff() const { return rc_; }
    bool any_periodic() const { for (int d = 0; d < D; ++d) if (box_.periodic[d]) return true; return false; }

  private:
    struct Coords { long c[D]; long& operator[](int d) { return c[d]; } const long& operator[](int d) const { return c[d]; } };
    Coords cell_coords(const double* xi) const {
        Coords cc;
        for (int d = 0; d < D; ++d) {
            double s = xi[d] - lo_[d];
            if (box_.periodic[d]) s -= len_[d] * std::floor(s / len_[d]);
            long k = static_cast<long>(std::floor(s / cell_w_[d]));
            cc[d] = std::min(std::max(k, 0L), nc_[d] - 1);  // points outside a box go to edge cells
        }
        return cc;
    }
    std::size_t cell_index(const Coords& cc) const {
        std::size_t c = 0;
        for (int d = D - 1; d >= 0; --d) c = c * static_cast<std::size_t>(nc_[d]) + static_cast<std::size_t>(cc[d]);
        return c;
    }

    const double* x_ = nullptr;
    std::size_t n_ = 0;
    double rc_ = 1.0;
    Box<D> box_;
    Vec<D> lo_, hi_, len_, cell_w_;
    long nc_[D] = {};
    std::vector<std::size_t> cell_start_, cell_of_;
    std::vector<std::int64_t> sorted_;
    std::vector<double> xc_;   // positions in cell order
    mutable std::vector<std::vector<std::int32_t>> tmp_;  // per-thread rows of csr_half_if
};

}  // namespace sph
