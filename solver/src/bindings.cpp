// nanobind binding of the Cosserat rod core. A deliberately small layer: configuration
// fields, the Rod object and its state arrays. Validation, units and orchestration live in
// Python (uqdrill/simulation/_simulate.py). Arrays are passed in preallocated by Python:
//   x, v: (n + 1, 3) node positions [m] and velocities [m/s]
//   q:    (n + 1, 4) link unit quaternions (w, x, y, z), body -> lab; link 0 is the top drive,
//         link e + 1 is element e (the bit is fixed to the last element)
//   w:    (n + 1, 3) link spatial angular velocities [rad/s]
//   imperfection: (n + 1, 2) lateral offsets [m]
//   output buffer: (n_times, n_channels), filled by advance()
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "rod.hpp"

namespace nb = nanobind;
using namespace uqdrill;

using Arr = nb::ndarray<double, nb::c_contig, nb::device::cpu>;
using IArr = nb::ndarray<int32_t, nb::c_contig, nb::device::cpu>;

#ifndef UQDRILL_BUILD_INFO
#define UQDRILL_BUILD_INFO "unknown"
#endif

namespace {
void require_size(const Arr& a, size_t n, const char* what) {
    if (a.size() != n)
        throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(n) +
                                    " values, got " + std::to_string(a.size()));
}
}  // namespace

NB_MODULE(_core, m) {
    m.doc() = "Compiled Cosserat rod core of uqdrill (numerics only).";
    m.def("build_info", []() {
        return std::string("uqdrill core, C++17, ") + UQDRILL_BUILD_INFO + ", built " + __DATE__;
    });
    m.def("scalar_channel_names", []() {
        return std::vector<std::string>{"bit_speed",  "top_speed",         "bit_angle",
                                        "top_angle",  "top_torque",        "tob",
                                        "bit_force",  "rop",               "bit_z",
                                        "top_z",      "wall_contact_force", "max_radial_offset",
                                        "kinetic_energy", "potential_energy", "external_work",
                                        "dissipated_energy"};
    });

    auto cfg = nb::class_<RodConfig>(m, "RodConfig");
    cfg.def(nb::init<>());
#define F(name) cfg.def_rw(#name, &RodConfig::name)
    F(n_elements); F(length); F(density); F(area); F(second_moment); F(youngs_modulus);
    F(shear_modulus); F(gravity); F(top_mass); F(top_inertia); F(kp); F(ki); F(omega_target);
    F(top_axial_fixed); F(bit_mass); F(bit_inertia); F(rock_stiffness); F(bit_pinned);
    F(clearance); F(wall_stiffness); F(wall_friction); F(friction_regularisation); F(r_ext);
    F(a1); F(a2); F(a3); F(a4); F(a5); F(epsilon); F(wob); F(force_from_contact);
    F(damping_translational); F(damping_rotational); F(integrator); F(rho_inf); F(rtol);
    F(atol_position); F(atol_rotation); F(dt_initial); F(dt_min); F(dt_max); F(dt_explicit);
    F(max_newton_iterations); F(newton_tol);
#undef F

    nb::class_<Rod>(m, "Rod")
        .def("__init__",
             [](Rod* r, const RodConfig& c) {
                 if (c.n_elements < 2)
                     throw std::invalid_argument("RodConfig.n_elements must be >= 2");
                 new (r) Rod(c);
             })
        .def("init_static",
             [](Rod& r, Arr imp) {
                 require_size(imp, static_cast<size_t>(2 * (r.n_elements() + 1)), "imperfection");
                 r.init_static(imp.data());
             })
        .def("set_output",
             [](Rod& r, Arr times, IArr nodes, Arr weights, Arr out) {
                 if (times.size() < 1) throw std::invalid_argument("the output grid is empty");
                 if (nodes.size() != weights.size())
                     throw std::invalid_argument("monitor nodes and weights differ in length");
                 for (size_t k = 0; k < nodes.size(); ++k)
                     if (nodes.data()[k] < 0 || nodes.data()[k] > r.n_elements())
                         throw std::invalid_argument("monitor node index out of range");
                 const size_t nc = N_SCALAR_CHANNELS + 2 * nodes.size();
                 require_size(out, times.size() * nc, "output buffer");
                 r.set_output(times.data(), static_cast<int>(times.size()), nodes.data(),
                              weights.data(), static_cast<int>(nodes.size()), out.data());
             })
        .def("advance", &Rod::advance, nb::call_guard<nb::gil_scoped_release>())
        .def("get_state",
             [](const Rod& r, Arr x, Arr v, Arr q, Arr w) {
                 const size_t nn = r.n_elements() + 1;
                 require_size(x, 3 * nn, "x"); require_size(v, 3 * nn, "v");
                 require_size(q, 4 * nn, "q"); require_size(w, 3 * nn, "w");
                 r.get_state(x.data(), v.data(), q.data(), w.data());
             })
        .def("set_state",
             [](Rod& r, Arr x, Arr v, Arr q, Arr w) {
                 const size_t nn = r.n_elements() + 1;
                 require_size(x, 3 * nn, "x"); require_size(v, 3 * nn, "v");
                 require_size(q, 4 * nn, "q"); require_size(w, 3 * nn, "w");
                 r.set_state(x.data(), v.data(), q.data(), w.data());
             })
        .def("channels_now", [](const Rod& r, Arr out) {
            require_size(out, static_cast<size_t>(r.n_channels()), "channels");
            r.channels_now(out.data());
        })
        .def_prop_ro("n_elements", &Rod::n_elements)
        .def_prop_rw("rock_depth", &Rod::rock_depth, &Rod::set_rock_depth)
        .def_prop_ro("hook_load", &Rod::hook_load)
        .def_prop_ro("time", &Rod::time)
        .def_prop_ro("dt", &Rod::dt)
        .def_prop_ro("n_channels", &Rod::n_channels)
        .def_prop_ro("n_outputs_written", &Rod::n_outputs_written)
        .def_prop_ro("failure_index", &Rod::failure_index)
        .def_prop_ro("failure_time", &Rod::failure_time)
        .def_prop_ro("max_penetration", &Rod::max_penetration)
        .def_prop_ro("counters", [](const Rod& r) {
            const Counters& c = r.counters();
            nb::dict d;
            d["steps"] = c.steps;
            d["rejected"] = c.rejected;
            d["newton_iterations"] = c.newton_iterations;
            d["jacobians"] = c.jacobians;
            d["residuals"] = c.residuals;
            return d;
        });

    m.attr("STATUS_RUNNING") = static_cast<int>(STATUS_RUNNING);
    m.attr("STATUS_OK") = static_cast<int>(STATUS_OK);
    m.attr("STATUS_NONFINITE") = static_cast<int>(STATUS_NONFINITE);
    m.attr("STATUS_STEP_TOO_SMALL") = static_cast<int>(STATUS_STEP_TOO_SMALL);
    m.attr("STATUS_DIVERGED") = static_cast<int>(STATUS_DIVERGED);
}
