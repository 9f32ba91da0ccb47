// Material parameter structs and vectorised evaluators (for the NumPy twins in the tests).
#include <pybind11/stl.h>
#include "common.hpp"
#include "exports.hpp"
#include "sph/material.hpp"

namespace sph_bind {
namespace {
using namespace sph;

template <int D>
py::tuple strength_impl(const StrengthParams& q, const darr& S, const darr& p, const darr& eps_p, const darr& dmg,
                        const darr& rate) {
    const py::ssize_t n = S.shape(0);
    darr So({n, static_cast<py::ssize_t>(D), static_cast<py::ssize_t>(D)});
    darr dep(n), dD(n), wp(n);
    const double* ps = S.data(); double* po = So.mutable_data();
    for (py::ssize_t i = 0; i < n; ++i) {
        Mat<D> m = Mat<D>::load(ps + i * D * D);
        const ReturnResult r = apply_strength(q, m, p.data()[i], eps_p.data()[i], dmg.data()[i], rate.data()[i]);
        m.store(po + i * D * D);
        dep.mutable_data()[i] = r.deps_p; dD.mutable_data()[i] = r.dD; wp.mutable_data()[i] = r.wp;
    }
    return py::make_tuple(So, dep, dD, wp);
}
template <int D> darr vm_impl(const darr& S) {
    const py::ssize_t n = S.shape(0);
    darr out(n);
    for (py::ssize_t i = 0; i < n; ++i) out.mutable_data()[i] = von_mises(Mat<D>::load(S.data() + i * D * D));
    return out;
}
void check_same(const darr& a, const darr& b, const char* what) {
    if (a.size() != b.size()) throw std::invalid_argument(std::string(what) + ": arrays must have the same size");
}
}  // namespace

void export_materials(py::module_& m) {
    py::enum_<EOSKind>(m, "EOSKind")
        .value("linear", EOSKind::Linear).value("tait", EOSKind::Tait).value("mie_gruneisen", EOSKind::MieGruneisen)
        .value("polynomial", EOSKind::Polynomial).value("ideal_gas", EOSKind::IdealGas);
    py::enum_<StrengthKind>(m, "StrengthKind")
        .value("none", StrengthKind::None).value("elastic", StrengthKind::Elastic).value("j2", StrengthKind::J2)
        .value("jh2", StrengthKind::JH2).value("newtonian", StrengthKind::Newtonian);

    py::class_<EOSParams>(m, "EOSParams", "Equation-of-state parameters (see sph/eos.hpp for the formulas)")
        .def(py::init<>())
        .def_readwrite("kind", &EOSParams::kind).def_readwrite("rho0", &EOSParams::rho0)
        .def_readwrite("c0", &EOSParams::c0).def_readwrite("p0", &EOSParams::p0).def_readwrite("gamma", &EOSParams::gamma)
        .def_readwrite("C", &EOSParams::C).def_readwrite("S1", &EOSParams::S1).def_readwrite("S2", &EOSParams::S2)
        .def_readwrite("S3", &EOSParams::S3).def_readwrite("gamma0", &EOSParams::gamma0).def_readwrite("a", &EOSParams::a)
        .def_readwrite("K1", &EOSParams::K1).def_readwrite("K2", &EOSParams::K2).def_readwrite("K3", &EOSParams::K3);
    py::class_<StrengthParams>(m, "StrengthParams", "Strength-model parameters (see sph/strength.hpp)")
        .def(py::init<>())
        .def_readwrite("kind", &StrengthParams::kind).def_readwrite("G", &StrengthParams::G)
        .def_readwrite("Y0", &StrengthParams::Y0).def_readwrite("H", &StrengthParams::H).def_readwrite("mu", &StrengthParams::mu)
        .def_readwrite("A", &StrengthParams::A).def_readwrite("B", &StrengthParams::B).def_readwrite("C", &StrengthParams::C)
        .def_readwrite("M", &StrengthParams::M).def_readwrite("N", &StrengthParams::N)
        .def_readwrite("HEL", &StrengthParams::HEL).def_readwrite("P_HEL", &StrengthParams::P_HEL)
        .def_readwrite("T", &StrengthParams::T).def_readwrite("D1", &StrengthParams::D1).def_readwrite("D2", &StrengthParams::D2)
        .def_readwrite("eps0", &StrengthParams::eps0).def_readwrite("SFMAX", &StrengthParams::SFMAX)
        .def_readwrite("EFMIN", &StrengthParams::EFMIN)
        .def_readwrite("damage_radius", &StrengthParams::damage_radius)
        .def_property_readonly("sigma_hel", &StrengthParams::sigma_hel);
    py::class_<ThermalParams>(m, "ThermalParams")
        .def(py::init<>())
        .def_readwrite("k", &ThermalParams::k).def_readwrite("cp", &ThermalParams::cp)
        .def_readwrite("plastic_heat", &ThermalParams::plastic_heat);
    py::class_<Material>(m, "Material")
        .def(py::init<>())
        .def_readwrite("eos", &Material::eos).def_readwrite("strength", &Material::strength)
        .def_readwrite("thermal", &Material::thermal).def_readwrite("p_min", &Material::p_min)
        .def("signal_speed", &Material::signal_speed, py::arg("rho"), py::arg("e"));

    m.def("eos_pressure", [](const EOSParams& q, const darr& rho, const darr& e) {
        check_same(rho, e, "eos_pressure");
        darr out(rho.request().shape);
        for (py::ssize_t i = 0; i < rho.size(); ++i) out.mutable_data()[i] = eos_pressure(q, rho.data()[i], e.data()[i]);
        return out;
    }, py::arg("params"), py::arg("rho"), py::arg("e"), "Pressure p(rho, e) [Pa]; e specific internal energy [J/kg].");
    m.def("eos_sound_speed", [](const EOSParams& q, const darr& rho, const darr& e) {
        check_same(rho, e, "eos_sound_speed");
        darr out(rho.request().shape);
        for (py::ssize_t i = 0; i < rho.size(); ++i) out.mutable_data()[i] = eos_sound_speed(q, rho.data()[i], e.data()[i]);
        return out;
    }, py::arg("params"), py::arg("rho"), py::arg("e"));
    m.def("jh2_strength", [](const StrengthParams& q, const darr& p, const darr& dmg, const darr& rate) {
        check_same(p, dmg, "jh2_strength"); check_same(p, rate, "jh2_strength");
        darr out(p.request().shape);
        for (py::ssize_t i = 0; i < p.size(); ++i) out.mutable_data()[i] = jh2_strength(q, p.data()[i], dmg.data()[i], rate.data()[i]);
        return out;
    }, py::arg("params"), py::arg("p"), py::arg("damage"), py::arg("strain_rate"), "JH-2 equivalent strength [Pa].");
    m.def("jh2_fracture_strain", [](const StrengthParams& q, const darr& p) {
        darr out(p.request().shape);
        for (py::ssize_t i = 0; i < p.size(); ++i) out.mutable_data()[i] = jh2_fracture_strain(q, p.data()[i]);
        return out;
    }, py::arg("params"), py::arg("p"));
    m.def("apply_strength", [](const StrengthParams& q, const darr& S, const darr& p, const darr& eps_p, const darr& dmg, const darr& rate) {
        if (S.ndim() != 3 || S.shape(1) != S.shape(2)) throw std::invalid_argument("S must have shape (n, d, d)");
        check_same(p, eps_p, "apply_strength"); check_same(p, dmg, "apply_strength"); check_same(p, rate, "apply_strength");
        if (p.size() != S.shape(0)) throw std::invalid_argument("apply_strength: p must have n entries");
        const int d = static_cast<int>(S.shape(1)); check_dim(d);
        return d == 1 ? strength_impl<1>(q, S, p, eps_p, dmg, rate) : d == 2 ? strength_impl<2>(q, S, p, eps_p, dmg, rate)
                                                                             : strength_impl<3>(q, S, p, eps_p, dmg, rate);
    }, py::arg("params"), py::arg("S"), py::arg("p"), py::arg("eps_p"), py::arg("damage"), py::arg("strain_rate"),
       "Return mapping of trial deviators S (n, d, d): returns (S_new, d_eps_p, d_damage, plastic work per volume).");
    m.def("von_mises", [](const darr& S) {
        if (S.ndim() != 3 || S.shape(1) != S.shape(2)) throw std::invalid_argument("S must have shape (n, d, d)");
        const int d = static_cast<int>(S.shape(1)); check_dim(d);
        return d == 1 ? vm_impl<1>(S) : d == 2 ? vm_impl<2>(S) : vm_impl<3>(S);
    }, py::arg("S"), "sqrt(3 J2) of deviators (n, d, d), out-of-plane parts from tr S = 0.");
}
}  // namespace sph_bind
