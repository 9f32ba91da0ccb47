// Cell-list neighbour search for Python: CSR lists within a cutoff.
#include <pybind11/stl.h>
#include <optional>
#include <vector>
#include "common.hpp"
#include "exports.hpp"
#include "sph/neighbors.hpp"
#include "sph/nonlocal.hpp"

namespace sph_bind {
namespace {
template <int D>
py::tuple csr_impl(const darr& x, double cutoff, std::optional<std::vector<double>> lo,
                   std::optional<std::vector<double>> hi, std::optional<std::vector<bool>> periodic) {
    if (x.ndim() != 2 || x.shape(1) != D) throw std::invalid_argument("positions must have shape (n, dim)");
    sph::Box<D> box;
    if (lo || hi) {
        if (!lo || !hi || lo->size() != D || hi->size() != D) throw std::invalid_argument("box_lo and box_hi need dim entries each");
        box.has_box = true;
        for (int d = 0; d < D; ++d) { box.lo[d] = (*lo)[d]; box.hi[d] = (*hi)[d]; box.periodic[d] = periodic && (*periodic)[d]; }
    } else if (periodic) {
        for (bool p : *periodic) if (p) throw std::invalid_argument("periodic axes need box_lo and box_hi");
    }
    std::vector<std::int64_t> off; std::vector<std::int32_t> idx;
    {
        py::gil_scoped_release rel;
        sph::CellList<D> cl;
        cl.build(x.data(), static_cast<std::size_t>(x.shape(0)), cutoff, box);
        cl.csr(off, idx, true);
    }
    py::array_t<std::int64_t> o(static_cast<py::ssize_t>(off.size()));
    std::copy(off.begin(), off.end(), o.mutable_data());
    py::array_t<std::int32_t> j(static_cast<py::ssize_t>(idx.size()));
    std::copy(idx.begin(), idx.end(), j.mutable_data());
    return py::make_tuple(o, j);
}

template <int D> darr nonlocal_impl(const darr& x, const darr& vol, const darr& drive, double radius,
                                    const std::optional<darr>& damage) {
    const std::size_t n = static_cast<std::size_t>(x.shape(0));
    if (static_cast<std::size_t>(vol.size()) != n || static_cast<std::size_t>(drive.size()) != n)
        throw std::invalid_argument("nonlocal_average: vol and drive need one entry per particle");
    if (damage && static_cast<std::size_t>(damage->size()) != n)
        throw std::invalid_argument("nonlocal_average: damage needs one entry per particle");
    if (!(radius > 0.0) || !std::isfinite(radius)) throw std::invalid_argument("nonlocal_average: radius must be finite and > 0");
    std::vector<std::size_t> all(n);
    for (std::size_t i = 0; i < n; ++i) all[i] = i;
    darr out(static_cast<py::ssize_t>(n));
    std::fill(out.mutable_data(), out.mutable_data() + n, 0.0);
    for (const auto& [i, v] : sph::nonlocal_average<D>(x.data(), vol.data(), drive.data(), all, radius,
                                                               damage ? damage->data() : nullptr)) out.mutable_data()[i] = v;
    return out;
}
}  // namespace

void export_neighbors(py::module_& m) {
    m.def("neighbor_csr", [](const darr& x, double cutoff, std::optional<std::vector<double>> lo,
                             std::optional<std::vector<double>> hi, std::optional<std::vector<bool>> periodic) {
        if (x.ndim() != 2) throw std::invalid_argument("positions must have shape (n, dim)");
        const int dim = static_cast<int>(x.shape(1)); check_dim(dim);
        return dim == 1 ? csr_impl<1>(x, cutoff, lo, hi, periodic)
             : dim == 2 ? csr_impl<2>(x, cutoff, lo, hi, periodic) : csr_impl<3>(x, cutoff, lo, hi, periodic);
    }, py::arg("x"), py::arg("cutoff"), py::arg("box_lo") = py::none(), py::arg("box_hi") = py::none(),
       py::arg("periodic") = py::none(),
       "All j != i with |x_i - x_j| < cutoff as CSR (offsets[n+1], indices), rows sorted; "
       "periodic axes use minimum-image distances.");
    m.def("nonlocal_average", [](const darr& x, const darr& vol, const darr& drive, double radius,
                                 std::optional<darr> damage) {
        if (x.ndim() != 2) throw std::invalid_argument("positions must have shape (n, dim)");
        const int dim = static_cast<int>(x.shape(1)); check_dim(dim);
        return dim == 1 ? nonlocal_impl<1>(x, vol, drive, radius, damage)
             : dim == 2 ? nonlocal_impl<2>(x, vol, drive, radius, damage) : nonlocal_impl<3>(x, vol, drive, radius, damage);
    }, py::arg("x"), py::arg("vol"), py::arg("drive"), py::arg("radius"), py::arg("damage") = py::none(),
       "The solver's nonlocal damage average (sph/nonlocal.hpp) of the drivers over the radius [m]: "
       "sum_j w V_j drive_j / sum_j w V_j, w = (1 - r^2/R^2)^2; 0 where no driver > 0 lies within R, and "
       "(with damage given) where damage >= 1: a fully damaged particle takes no average (the solver caps D at 1).");
}
}  // namespace sph_bind
