// Solver<D> and RigidBody<D> for Python; particle arrays are exposed as zero-copy NumPy views.
#include <pybind11/stl.h>
#include <string>
#include <vector>
#include "common.hpp"
#include "exports.hpp"
#include "sph/solver.hpp"

namespace sph_bind {
namespace {
using namespace sph;

template <class T> py::array view(std::vector<T>& v, std::vector<py::ssize_t> shape, py::handle base) {
    std::vector<py::ssize_t> strides(shape.size());
    py::ssize_t st = sizeof(T);
    for (int k = static_cast<int>(shape.size()) - 1; k >= 0; --k) { strides[k] = st; st *= shape[k]; }
    return py::array_t<T>(shape, strides, v.data(), base);
}
template <int D> std::vector<double> v2l(const Vec<D>& v) { return std::vector<double>(v.c, v.c + D); }
template <int D> Vec<D> l2v(const std::vector<double>& l, const char* what) {
    if (static_cast<int>(l.size()) != D) throw std::invalid_argument(std::string(what) + " needs dim entries");
    Vec<D> v; for (int d = 0; d < D; ++d) v[d] = l[d]; return v;
}
std::vector<double> a3(const double* a) { return {a[0], a[1], a[2]}; }
const char* av_switch_name(AvSwitch k) { return k == AvSwitch::Balsara ? "balsara" : "none"; }
AvSwitch parse_av_switch(const std::string& s) {
    if (s == "none") return AvSwitch::None;
    if (s == "balsara") return AvSwitch::Balsara;
    throw std::invalid_argument("unknown av_switch '" + s + "' (use 'none' for the plain Monaghan AV or 'balsara')");
}
void set3(double* a, const std::vector<double>& l) {
    if (l.size() > 3) throw std::invalid_argument("at most 3 entries");
    for (std::size_t k = 0; k < 3; ++k) a[k] = k < l.size() ? l[k] : 0.0;
}

template <int D> void export_dim(py::module_& m) {
    using S = Solver<D>;
    using RB = RigidBody<D>;
    const std::string sfx = std::to_string(D) + "D";
    const py::ssize_t Dd = D;

    py::class_<RB>(m, ("RigidBody" + sfx).c_str(), "Rigid body: exact signed-distance shape, prescribed translation")
        .def(py::init<>())
        .def_readwrite("kind", &RB::kind)
        .def_property("center", [](const RB& b) { return v2l<D>(b.center); }, [](RB& b, const std::vector<double>& l) { b.center = l2v<D>(l, "center"); })
        .def_property("normal", [](const RB& b) { return v2l<D>(b.normal); }, [](RB& b, const std::vector<double>& l) {
            Vec<D> n = l2v<D>(l, "normal"); const double r = norm(n);
            if (!(r > 0)) throw std::invalid_argument("normal must be non-zero");
            b.normal = n * (1.0 / r); })
        .def_property("half", [](const RB& b) { return v2l<D>(b.half); }, [](RB& b, const std::vector<double>& l) { b.half = l2v<D>(l, "half"); })
        .def_property("velocity", [](const RB& b) { return v2l<D>(b.velocity); }, [](RB& b, const std::vector<double>& l) { b.velocity = l2v<D>(l, "velocity"); })
        .def_property("omega", [](const RB& b) { return std::vector<double>(b.omega, b.omega + 3); },
                      [](RB& b, const std::vector<double>& l) { set3(b.omega, l); },
                      "prescribed angular velocity [rad/s] about center (3 components; 2D uses z)")
        .def_property("rotation", [](const RB& b) {
            darr a({static_cast<py::ssize_t>(D), static_cast<py::ssize_t>(D)}); b.rot.store(a.mutable_data()); return a; },
            [](RB& b, const darr& a) {
                if (a.size() != D * D) throw std::invalid_argument("rotation must be dim x dim");
                b.rot = Mat<D>::load(a.data()); }, "orientation matrix (world = R body)")
        .def("point_velocity", [](const RB& b, const std::vector<double>& x) { return v2l<D>(b.point_velocity(l2v<D>(x, "x"))); })
        .def_readwrite("radius", &RB::radius)
        .def_readwrite("stiffness", &RB::stiffness).def_readwrite("damping", &RB::damping)
        .def_readwrite("friction", &RB::friction).def_readwrite("contact_distance", &RB::contact_distance)
        .def_readwrite("heat_fraction", &RB::heat_fraction)
        .def("set_faces", [](RB& b, const std::vector<std::vector<double>>& normals, const std::vector<double>& d) {
            if (normals.size() != d.size()) throw std::invalid_argument("one offset per face normal");
            b.face_n.clear(); b.face_d = d;
            for (const auto& l : normals) { Vec<D> n = l2v<D>(l, "face normal"); b.face_n.push_back(n * (1.0 / norm(n))); }
        }, py::arg("normals"), py::arg("offsets"), "Polytope faces: inside where n_k . (x - center) <= d_k for all k.")
        .def("set_mesh", [](RB& b, const darr& verts, const py::array_t<int, py::array::c_style | py::array::forcecast>& faces) {
            if (verts.ndim() != 2 || verts.shape(1) != D) throw std::invalid_argument("vertices must have shape (nv, dim)");
            if (faces.ndim() != 2 || faces.shape(1) != D) throw std::invalid_argument("faces must have shape (nf, dim)");
            if constexpr (D == 1) { throw std::invalid_argument("meshes need dim 2 or 3"); }
            else {
                std::vector<Vec<D>> v(verts.shape(0));
                for (py::ssize_t i = 0; i < verts.shape(0); ++i) v[i] = Vec<D>::load(verts.data() + i * D);
                std::vector<std::array<int, D>> f(faces.shape(0));
                for (py::ssize_t i = 0; i < faces.shape(0); ++i) for (int k = 0; k < D; ++k) f[i][k] = faces.data()[i * D + k];
                b.set_mesh(v, f);
            }
        }, py::arg("vertices"), py::arg("faces"),
           "Closed outward-oriented triangle mesh (3D) or counter-clockwise polyline (2D); vertices relative to center.")
        .def("sdf", [](const RB& b, const darr& x) {
            if (x.ndim() != 2 || x.shape(1) != D) throw std::invalid_argument("x must have shape (n, dim)");
            darr phi(x.shape(0)); darr nrm({x.shape(0), static_cast<py::ssize_t>(D)});
            for (py::ssize_t i = 0; i < x.shape(0); ++i) {
                Vec<D> n; phi.mutable_data()[i] = b.sdf(Vec<D>::load(x.data() + i * D), n); n.store(nrm.mutable_data() + i * D);
            }
            return py::make_tuple(phi, nrm);
        }, py::arg("x"), "Signed distance and outward normal at points x (n, dim).")
        .def("contact_force", [](const RB& b, const darr& x, const darr& v, const darr& m, const darr& c, const darr& h, double dt) {
            if (x.ndim() != 2 || x.shape(1) != D || v.ndim() != 2 || v.shape(1) != D || v.shape(0) != x.shape(0))
                throw std::invalid_argument("x and v must have shape (n, dim)");
            const py::ssize_t n = x.shape(0);
            if (m.size() != n || c.size() != n || h.size() != n) throw std::invalid_argument("m, c, h need n entries");
            darr F({n, static_cast<py::ssize_t>(D)}), fn(n), ft(n), slip(n);
            for (py::ssize_t i = 0; i < n; ++i) {
                Vec<D> f;
                const ContactResult r = penalty_contact(b, Vec<D>::load(x.data() + i * D), Vec<D>::load(v.data() + i * D),
                                                        m.data()[i], c.data()[i], h.data()[i], dt, f);
                f.store(F.mutable_data() + i * D);
                fn.mutable_data()[i] = r.fn; ft.mutable_data()[i] = r.ft; slip.mutable_data()[i] = r.slip;
            }
            return py::make_tuple(F, fn, ft, slip);
        }, py::arg("x"), py::arg("v"), py::arg("m"), py::arg("c"), py::arg("h"), py::arg("dt"),
           "Penalty contact evaluator: force on particles (n, dim), normal and friction force magnitudes, slip speed.")
        .def_property_readonly("force", [](const RB& b) { return v2l<D>(b.force); }, "reaction force on the body [N] (latest evaluation)")
        .def_property_readonly("torque", [](const RB& b) { return std::vector<double>(b.torque, b.torque + 3); },
                               "reaction torque about center [N m] (3 components; 2D: z only)")
        .def_readonly("friction_power", &RB::friction_power)
        .def_readonly("work", &RB::work, "time integral of contact force . particle velocity [J]")
        .def_readonly("friction_heat", &RB::friction_heat);

    py::class_<S>(m, ("Solver" + sfx).c_str(), "SPH solver (see sph/solver.hpp for the equations)")
        .def(py::init<std::size_t>(), py::arg("n"))
        .def_property_readonly("n", [](const S& s) { return s.s.n; })
        .def_property_readonly("dim", [](const S&) { return D; })
        .def_readwrite("params", &S::params)
        .def("add_material", &S::add_material, py::arg("material"))
        .def("add_rigid_body", &S::add_rigid_body, py::arg("body"))
        .def("rigid_body", [](S& s, int k) -> RB& {
            if (k < 0 || k >= static_cast<int>(s.rigid.size())) throw py::index_error("no such rigid body");
            return s.rigid[k]; }, py::return_value_policy::reference_internal, py::arg("index"))
        .def_property_readonly("n_rigid", [](const S& s) { return s.rigid.size(); })
        .def("material", [](S& s, int k) -> Material& {
            if (k < 0 || k >= static_cast<int>(s.materials.size())) throw py::index_error("no such material");
            return s.materials[k]; }, py::return_value_policy::reference_internal)
        .def("initialize", [](S& s) { py::gil_scoped_release r; s.initialize(); })
        .def("compute_rates", [](S& s) { py::gil_scoped_release r; s.compute_rates(); })
        .def("step", [](S& s) { py::gil_scoped_release r; s.step(); })
        .def("run_steps", [](S& s, long k) { py::gil_scoped_release r; s.run_steps(k); }, py::arg("nsteps"))
        .def("run_until", [](S& s, double t_end, long max_steps) {
            long k = 0;
            {
                py::gil_scoped_release r;
                while (s.time < t_end && k < max_steps) { s.step(); ++k; }
            }
            return k;
        }, py::arg("t_end"), py::arg("max_steps") = 1000000000L, "Step until time >= t_end; returns the number of steps.")
        .def("stable_dt", [](const S& s) { std::string l; double d = s.stable_dt(&l); return py::make_tuple(d, l); })
        .def_readwrite("time", &S::time)
        .def_readonly("dt", &S::dt)
        .def_readonly("steps", &S::steps)
        .def_readonly("dt_limiter", &S::dt_limiter)
        .def_readonly("pair_pass_used", &S::pair_pass_used, "'cluster (AVX2)' or 'scalar': the pair pass of the last rate evaluation")
        .def_readonly("energy_drift", &S::energy_drift)
        .def_readonly("rebuilds", &S::rebuilds, "number of neighbour-list builds")
        .def_property_readonly("timers", [](const S& s) {
            py::dict d; const char* k[6] = {"pressure", "neighbours", "pass_density_gradient", "pass_forces", "contact_powers", "integrate"};
            for (int i = 0; i < 6; ++i) d[k[i]] = s.timers[i];
            return d; }, "accumulated wall-clock seconds per phase of the rate evaluation")
        .def_property_readonly("nbody", &S::nbody)
        .def("memory_bytes", &S::memory_bytes, "bytes of particle state, work arrays and neighbour list")
        .def_property_readonly("n_pairs", &S::n_pairs, "listed neighbour entries (full-list count); 0 while the cluster pass runs")
        .def_property_readonly("n_cluster_pairs", &S::n_cluster_pairs, "listed cluster pairs of the cluster pass (0 without it)")
        .def("energies", [](const S& s) {
            const auto e = s.energies();
            const py::ssize_t nb = static_cast<py::ssize_t>(e.size());
            const char* names[9] = {"kinetic", "internal", "contact_work", "gravity_work", "constraint_work",
                                    "dissipation", "plastic_work", "friction_heat", "damping_work"};
            py::dict d;
            for (int k = 0; k < 9; ++k) {
                darr a(nb);
                for (py::ssize_t b = 0; b < nb; ++b) {
                    const BodyEnergy& be = e[b];
                    const double vals[9] = {be.kinetic, be.internal, be.contact_work, be.gravity_work, be.constraint_work,
                                            be.dissipation, be.plastic_work, be.friction_heat, be.damping_work};
                    a.mutable_data()[b] = vals[k];
                }
                d[names[k]] = a;
            }
            return d;
        }, "Per-body energies [J]: kinetic, internal, time integrals of contact/gravity/constraint work, "
           "artificial-viscosity dissipation, plastic work, friction heat, work of the absorbing layer (<= 0).")
        .def("neighbor_csr", [](const S& s) {
            std::vector<std::int64_t> o; std::vector<std::int32_t> j;
            s.full_neighbor_csr(o, j);
            py::array_t<std::int64_t> oo(static_cast<py::ssize_t>(o.size())); std::copy(o.begin(), o.end(), oo.mutable_data());
            py::array_t<std::int32_t> jj(static_cast<py::ssize_t>(j.size())); std::copy(j.begin(), j.end(), jj.mutable_data());
            return py::make_tuple(oo, jj);
        })
        .def_property_readonly("acceleration", [](const S& s) {
            darr a({static_cast<py::ssize_t>(s.s.n), static_cast<py::ssize_t>(D)});
            std::copy(s.acceleration().begin(), s.acceleration().end(), a.mutable_data()); return a; })
        .def_property_readonly("density_rate", [](const S& s) {
            darr a(static_cast<py::ssize_t>(s.s.n)); std::copy(s.density_rate().begin(), s.density_rate().end(), a.mutable_data()); return a; })
        .def_property_readonly("energy_rate", [](const S& s) {
            darr a(static_cast<py::ssize_t>(s.s.n)); std::copy(s.energy_rate().begin(), s.energy_rate().end(), a.mutable_data()); return a; })
        .def_property_readonly("temperature_rate", [](const S& s) {
            darr a(static_cast<py::ssize_t>(s.s.n)); std::copy(s.temperature_rate().begin(), s.temperature_rate().end(), a.mutable_data()); return a; })
        .def_property_readonly("av_factor", [](const S& s) {
            darr a(static_cast<py::ssize_t>(s.av_factor().size())); std::copy(s.av_factor().begin(), s.av_factor().end(), a.mutable_data()); return a; },
            "Balsara factor f_i of the last rate evaluation, (n,) (the AV of pair ij is scaled by (f_i + f_j)/2); "
            "empty unless params.av_switch is 'balsara'")
        // zero-copy views of the particle state
        .def_property_readonly("x", [Dd](py::object self) { auto& s = self.cast<S&>(); return view(s.s.x, {static_cast<py::ssize_t>(s.s.n), Dd}, self); })
        .def_property_readonly("v", [Dd](py::object self) { auto& s = self.cast<S&>(); return view(s.s.v, {static_cast<py::ssize_t>(s.s.n), Dd}, self); })
        .def_property_readonly("rho", [](py::object self) { auto& s = self.cast<S&>(); return view(s.s.rho, {static_cast<py::ssize_t>(s.s.n)}, self); })
        .def_property_readonly("mass", [](py::object self) { auto& s = self.cast<S&>(); return view(s.s.mass, {static_cast<py::ssize_t>(s.s.n)}, self); })
        .def_property_readonly("h", [](py::object self) { auto& s = self.cast<S&>(); return view(s.s.h, {static_cast<py::ssize_t>(s.s.n)}, self); })
        .def_property_readonly("e", [](py::object self) { auto& s = self.cast<S&>(); return view(s.s.e, {static_cast<py::ssize_t>(s.s.n)}, self); })
        .def_property_readonly("p", [](py::object self) { auto& s = self.cast<S&>(); return view(s.s.p, {static_cast<py::ssize_t>(s.s.n)}, self); })
        .def_property_readonly("cs", [](py::object self) { auto& s = self.cast<S&>(); return view(s.s.cs, {static_cast<py::ssize_t>(s.s.n)}, self); })
        .def_property_readonly("S", [Dd](py::object self) { auto& s = self.cast<S&>(); return view(s.s.S, {static_cast<py::ssize_t>(s.s.n), Dd, Dd}, self); })
        .def_property_readonly("eps_dot", [Dd](py::object self) { auto& s = self.cast<S&>(); return view(s.s.eps_dot, {static_cast<py::ssize_t>(s.s.n), Dd, Dd}, self); })
        .def_property_readonly("eps_p", [](py::object self) { auto& s = self.cast<S&>(); return view(s.s.eps_p, {static_cast<py::ssize_t>(s.s.n)}, self); })
        .def_property_readonly("damage", [](py::object self) { auto& s = self.cast<S&>(); return view(s.s.damage, {static_cast<py::ssize_t>(s.s.n)}, self); })
        .def_property_readonly("T", [](py::object self) { auto& s = self.cast<S&>(); return view(s.s.T, {static_cast<py::ssize_t>(s.s.n)}, self); })
        .def_property_readonly("damp", [](py::object self) { auto& s = self.cast<S&>(); return view(s.s.damp, {static_cast<py::ssize_t>(s.s.n)}, self); })
        .def_property_readonly("mat", [](py::object self) { auto& s = self.cast<S&>(); return view(s.s.mat, {static_cast<py::ssize_t>(s.s.n)}, self); })
        .def_property_readonly("body", [](py::object self) { auto& s = self.cast<S&>(); return view(s.s.body, {static_cast<py::ssize_t>(s.s.n)}, self); })
        .def_property_readonly("fixed", [](py::object self) { auto& s = self.cast<S&>(); return view(s.s.fixed, {static_cast<py::ssize_t>(s.s.n)}, self); })
        .def_property_readonly("T_fixed", [](py::object self) { auto& s = self.cast<S&>(); return view(s.s.T_fixed, {static_cast<py::ssize_t>(s.s.n)}, self); });
}
}  // namespace

void export_solver(py::module_& m) {
    py::register_exception<sph::StabilityError>(m, "StabilityError", PyExc_RuntimeError);
    m.def("cluster_isa", &cluster_isa, "instruction set of the cluster pass on this CPU: 0 none, 1 AVX2, 2 AVX-512VL");
    m.def("cluster_pass_available", &cluster_pass_available,
          "whether this build and CPU can run the AVX2 cluster-pair pass (sph/cluster_pass.hpp)");
    m.def("set_num_threads", [](int k) {
#ifdef _OPENMP
        omp_set_num_threads(std::max(1, k));
#endif
    }, py::arg("n"), "Number of OpenMP threads used by the solver and the neighbour search.");
    m.def("get_num_threads", []() {
#ifdef _OPENMP
        return omp_get_max_threads();
#else
        return 1;
#endif
    });
    py::enum_<ShapeKind>(m, "ShapeKind")
        .value("plane", ShapeKind::Plane).value("sphere", ShapeKind::Sphere)
        .value("box", ShapeKind::Box).value("polytope", ShapeKind::Polytope).value("mesh", ShapeKind::Mesh);
    py::enum_<KernelKind>(m, "KernelKind").value("cubic", KernelKind::CubicSpline).value("wendland", KernelKind::WendlandC2);
    py::class_<SolverParams>(m, "SolverParams", "Numerical options of the solver (see sph/solver.hpp)")
        .def(py::init<>())
        .def_readwrite("kernel", &SolverParams::kernel)
        .def_readwrite("av_alpha", &SolverParams::av_alpha).def_readwrite("av_beta", &SolverParams::av_beta)
        .def_property("av_switch", [](const SolverParams& p) { return std::string(av_switch_name(p.av_switch)); },
                      [](SolverParams& p, const std::string& v) { p.av_switch = parse_av_switch(v); },
                      "switch of the Monaghan AV: 'none' (default) or 'balsara' (Pi_ij times (f_i + f_j)/2, "
                      "f = |div v| / (|div v| + |curl v| + av_switch_eps c/h), Balsara 1995)")
        .def_readwrite("av_switch_eps", &SolverParams::av_switch_eps, "eps of the Balsara factor (default 1e-4)")
        .def_readwrite("av_eta2", &SolverParams::av_eta2).def_readwrite("heat_eta2", &SolverParams::heat_eta2).def_readwrite("xsph_eps", &SolverParams::xsph_eps)
        .def_readwrite("art_stress_eps", &SolverParams::art_stress_eps).def_readwrite("art_stress_n", &SolverParams::art_stress_n)
        .def_readwrite("art_stress_dp_over_h", &SolverParams::art_stress_dp_over_h)
        .def_readwrite("kernel_correction", &SolverParams::kernel_correction)
        .def_readwrite("mechanics", &SolverParams::mechanics).def_readwrite("heat", &SolverParams::heat)
        .def_readwrite("adapt_h", &SolverParams::adapt_h).def_readwrite("interbody_coupling", &SolverParams::interbody_coupling)
        .def_readwrite("interbody_contact", &SolverParams::interbody_contact,
                       "bodies meet by a frictionless penalty where the particles' surfaces overlap (r < (s_i + s_j)/2, "
                       "s = V^(1/D)) instead of pressure and AV at the kernel's reach (solver.hpp, pair_terms::contact_coef)")
        .def_readwrite("contact_stiffness", &SolverParams::contact_stiffness,
                       "kappa of interbody_contact: k_ij = kappa 2 M_i M_j/(M_i + M_j) d^(D-2), M = rho c^2 (> 0)")
        .def_readwrite("cfl", &SolverParams::cfl).def_readwrite("force_factor", &SolverParams::force_factor)
        .def_readwrite("visc_factor", &SolverParams::visc_factor).def_readwrite("heat_factor", &SolverParams::heat_factor)
        .def_readwrite("dt_fixed", &SolverParams::dt_fixed).def_readwrite("dt_max", &SolverParams::dt_max)
        .def_readwrite("dt_min", &SolverParams::dt_min)
        .def_property("gravity", [](const SolverParams& p) { return a3(p.gravity); }, [](SolverParams& p, const std::vector<double>& l) { set3(p.gravity, l); })
        .def_readwrite("domain_check", &SolverParams::domain_check)
        .def_property("domain_lo", [](const SolverParams& p) { return a3(p.domain_lo); }, [](SolverParams& p, const std::vector<double>& l) { set3(p.domain_lo, l); })
        .def_property("domain_hi", [](const SolverParams& p) { return a3(p.domain_hi); }, [](SolverParams& p, const std::vector<double>& l) { set3(p.domain_hi, l); })
        .def_property("box_lo", [](const SolverParams& p) { return a3(p.box_lo); }, [](SolverParams& p, const std::vector<double>& l) { set3(p.box_lo, l); })
        .def_property("box_hi", [](const SolverParams& p) { return a3(p.box_hi); }, [](SolverParams& p, const std::vector<double>& l) { set3(p.box_hi, l); })
        .def_property("periodic", [](const SolverParams& p) { return std::vector<bool>(p.periodic, p.periodic + 3); },
                      [](SolverParams& p, const std::vector<bool>& l) {
                          if (l.size() > 3) throw std::invalid_argument("at most 3 entries");
                          for (std::size_t k = 0; k < 3; ++k) p.periodic[k] = k < l.size() && l[k]; })
        .def_readwrite("neighbor_skin", &SolverParams::neighbor_skin)
        .def_readwrite("cluster_pass", &SolverParams::cluster_pass,
                       "use the AVX2 cluster-pair form of the fused pair pass where it applies (sph/cluster_pass.hpp)")
        .def_readwrite("cluster_isa", &SolverParams::cluster_isa,
                       "at most this instruction set for the cluster pass: 0 the best the CPU has, 1 AVX2, 2 AVX-512VL")
        .def_readwrite("energy_tol", &SolverParams::energy_tol)
        .def_readwrite("energy_scale_min", &SolverParams::energy_scale_min).def_readwrite("check_every", &SolverParams::check_every);
    export_dim<1>(m);
    export_dim<2>(m);
    export_dim<3>(m);
}
}  // namespace sph_bind
