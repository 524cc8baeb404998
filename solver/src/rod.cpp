// Cosserat drill-string model: configuration checks, the string's lumped properties, the
// static initial state, outputs and state access. The loads are in loads.cpp, the time
// integration in integrator.cpp, the linear algebra in block_tridiagonal.cpp; see rod.hpp for
// the discretisation and solver/README.md for the method.
#include "rod.hpp"
#include "simd.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace uqdrill {

namespace {

std::string show(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}
std::string show(int v) { return std::to_string(v); }

}  // namespace

void check_config(const RodConfig& c) {
    // 1. every field set (the Python mapping sets all of them; there are no C++ defaults)
    const auto is_unset = [](auto v) {
        if constexpr (std::is_same_v<decltype(v), double>) return std::isnan(v);
        else return v == unset_value<int>();
    };
#define UQDRILL_CHECK_SET(type, name)                                                        \
    if (is_unset(c.name))                                                                    \
        throw std::invalid_argument("RodConfig." #name " is NaN or not set: every field "   \
                                    "must be set to a number (uqdrill.simulation.RodModel "   \
                                    "maps all of them from the parameters)");
    UQDRILL_ROD_CONFIG_FIELDS(UQDRILL_CHECK_SET)
#undef UQDRILL_CHECK_SET
    // 2. what the numerics need to be meaningful and to terminate
    auto fail = [](const char* name, auto value, const std::string& rule) {
        throw std::invalid_argument(std::string("RodConfig.") + name + " = " + show(value) +
                                    " " + rule);
    };
    auto positive = [&](const char* name, double v, const char* hint) {
        if (!(v > 0.0 && std::isfinite(v))) fail(name, v, std::string("must be finite and > 0; ") + hint);
    };
    if (c.n_elements < 2) fail("n_elements", c.n_elements, "must be >= 2 (set string.n_elements)");
    if (c.n_elements > 50000000)  // 36 (n + 1) must stay an int index
        fail("n_elements", c.n_elements, "must be <= 50000000 (set string.n_elements)");
    positive("top_inertia", c.top_inertia, "set top_drive.rotary_inertia");
    positive("rock_stiffness", c.rock_stiffness, "set bit.rock_stiffness");
    for (const auto& [name, v] : {std::pair<const char*, int>{"integrator", c.integrator},
                                  {"top_axial_fixed", c.top_axial_fixed},
                                  {"bit_pinned", c.bit_pinned},
                                  {"force_from_contact", c.force_from_contact}})
        if (v != 0 && v != 1) fail(name, v, "must be 0 or 1");
    if (!(c.rho_inf >= 0.0 && c.rho_inf <= 1.0))
        fail("rho_inf", c.rho_inf, "must satisfy 0 <= rho_inf <= 1 (set numerics.rho_inf)");
    if (!(c.rho_inf_lateral >= 0.0 && c.rho_inf_lateral <= 1.0))
        fail("rho_inf_lateral", c.rho_inf_lateral,
             "must satisfy 0 <= rho_inf_lateral <= 1 (set numerics.rho_inf_lateral)");
    positive("rtol", c.rtol, "set numerics.rtol");
    positive("atol_position", c.atol_position, "set numerics.atol_position");
    positive("atol_rotation", c.atol_rotation, "set numerics.atol_rotation");
    positive("newton_tol", c.newton_tol, "set numerics.newton_tol");
    if (c.newton_matrix != 0 && c.newton_matrix != 1)
        fail("newton_matrix", c.newton_matrix, "must be 0 (analytic) or 1 (finite differences)");
    if (c.max_newton_iterations < 1)
        fail("max_newton_iterations", c.max_newton_iterations,
             "must be >= 1 (set numerics.max_newton_iterations)");
    positive("dt_min", c.dt_min, "set numerics.dt_min, e.g. 1e-7 s");
    positive("dt_initial", c.dt_initial, "set numerics.dt_initial, e.g. 1e-3 s");
    positive("dt_max", c.dt_max, "set numerics.dt_max, e.g. 1e-2 s");
    if (!(c.dt_min <= c.dt_initial && c.dt_initial <= c.dt_max))
        throw std::invalid_argument(
            "RodConfig steps dt_min = " + show(c.dt_min) + ", dt_initial = " +
            show(c.dt_initial) + ", dt_max = " + show(c.dt_max) +
            " must satisfy 0 < dt_min <= dt_initial <= dt_max (set numerics.dt_min, "
            "numerics.dt_initial and numerics.dt_max)");
    positive("dt_explicit", c.dt_explicit, "set numerics.explicit_dt, e.g. 1e-5 s");
    if (!std::isfinite(c.top_axial_speed))
        fail("top_axial_speed", c.top_axial_speed, "must be finite (set top_drive.axial_speed)");
    if (!(c.top_servo_stiffness >= 0.0 && std::isfinite(c.top_servo_stiffness)))
        fail("top_servo_stiffness", c.top_servo_stiffness, "must be finite and >= 0");
    if (c.top_servo_stiffness > 0.0 && c.top_axial_fixed)
        fail("top_servo_stiffness", c.top_servo_stiffness,
             "must be 0 when top_axial_fixed = 1 (the height servo moves the top drive)");
}

void check_layout(const RodConfig& c, const StringLayout& s) {
    const size_t n = static_cast<size_t>(c.n_elements);
    auto size = [](const char* name, size_t got, size_t want) {
        if (got != want)
            throw std::invalid_argument(std::string("StringLayout.") + name + " has " +
                                        std::to_string(got) + " entries, expected " +
                                        std::to_string(want));
    };
    auto entries = [&](const char* name, const std::vector<double>& v, size_t want,
                       bool zero_ok, const char* hint) {
        size(name, v.size(), want);
        for (size_t k = 0; k < v.size(); ++k)
            if (!std::isfinite(v[k]) || !(zero_ok ? v[k] >= 0.0 : v[k] > 0.0))
                throw std::invalid_argument(std::string("StringLayout.") + name + "[" +
                                            std::to_string(k) + "] = " + show(v[k]) +
                                            (zero_ok ? " must be finite and >= 0; "
                                                     : " must be finite and > 0; ") + hint);
    };
    entries("element_length", s.element_length, n, false, "set the string's sections");
    entries("area", s.area, n, false, "set the sections' radii");
    entries("second_moment", s.second_moment, n, false, "set the sections' radii");
    entries("density", s.density, n, false, "set the sections' density");
    entries("youngs_modulus", s.youngs_modulus, n, false, "set the sections' youngs_modulus");
    entries("shear_modulus", s.shear_modulus, n, false, "set the sections' shear_modulus");
    entries("node_clearance", s.node_clearance, n + 1, false,
            "set borehole.clearance larger (a section is wider than the hole)");
    entries("node_radius", s.node_radius, n + 1, true, "set the sections' r_ext");
    const size_t m = s.stabiliser_node.size();
    entries("stabiliser_clearance", s.stabiliser_clearance, m, false,
            "set the stabilisers' clearance");
    entries("stabiliser_stiffness", s.stabiliser_stiffness, m, false,
            "set the stabilisers' stiffness");
    entries("stabiliser_radius", s.stabiliser_radius, m, true, "set the stabilisers' clearance");
    for (size_t k = 0; k < m; ++k)
        if (s.stabiliser_node[k] < 0 || s.stabiliser_node[k] > c.n_elements)
            throw std::invalid_argument("StringLayout.stabiliser_node[" + std::to_string(k) +
                                        "] = " + std::to_string(s.stabiliser_node[k]) +
                                        " out of range 0.." + std::to_string(c.n_elements));
    const std::vector<double>& cl = s.centreline;
    if (cl.empty()) return;
    if (cl.size() % 10 != 0 || cl.size() < 20)
        throw std::invalid_argument("StringLayout.centreline has " + std::to_string(cl.size()) +
                                    " values, expected 10 per sample and at least 2 samples");
    for (size_t j = 0; j < cl.size(); ++j)
        if (!std::isfinite(cl[j]))
            throw std::invalid_argument("StringLayout.centreline sample " +
                                        std::to_string(j / 10) + " is not finite");
    for (size_t j = 0; j < cl.size() / 10; ++j) {
        const double* r = &cl[10 * j];
        if (j > 0 && !(r[0] > r[-10]))
            throw std::invalid_argument("StringLayout.centreline MD must increase: sample " +
                                        std::to_string(j) + " has MD " + show(r[0]) +
                                        " after " + show(r[-10]));
        const double tn = std::sqrt(r[4] * r[4] + r[5] * r[5] + r[6] * r[6]);
        if (!(std::fabs(tn - 1.0) < 1e-9))
            throw std::invalid_argument("StringLayout.centreline tangent of sample " +
                                        std::to_string(j) + " has length " + show(tn) +
                                        ", expected a unit vector");
    }
}

double Rod::memory_bytes(double n_elements, double n_times, double n_monitor) {
    // per node/link/block (n + 1 of each): 109 doubles of state, work arrays and sections
    // (see the constructor), 2 of its joint's stiffness per length, 9 of its contact's
    // tangent, 6 of its contact's geometry, 5 of its foot on the centreline and its radial
    // offset (and its int arc index), the Newton matrix with its factors and the two
    // tangent matrices (BlockTridiagonal), 6 fixed-dof flags and 2 contact flags; per output
    // row: the row and its time (the few stabilisers and the list of fixed dofs are left out)
    const double per_node =
        (131.0 + BlockTridiagonal::kDoublesPerBlock +
         2.0 * BlockTridiagonal::kDoublesPerBlockMatrixOnly) * sizeof(double) + 12.0;
    const double per_row = (N_SCALAR_CHANNELS + 2.0 * n_monitor + 1.0) * sizeof(double);
    return (n_elements + 1.0) * per_node + n_times * per_row;
}

Rod::Rod(const RodConfig& cfg, const StringLayout& layout) : c_(cfg) {
    check_config(c_);
    check_layout(c_, layout);
    n_ = c_.n_elements;
    nl_ = n_ + 1;
    nb_ = n_ + 1;
    ndof_ = 6 * nb_;
    const StringLayout& s = layout;
    elem_len_ = s.element_length;
    shear_stiff_.resize(n_);
    axial_stiff_.resize(n_);
    std::vector<double> ei(n_), gip(n_);
    for (int e = 0; e < n_; ++e) {
        shear_stiff_[e] = s.shear_modulus[e] * s.area[e];
        axial_stiff_[e] = s.youngs_modulus[e] * s.area[e];
        ei[e] = s.youngs_modulus[e] * s.second_moment[e];
        gip[e] = s.shear_modulus[e] * 2.0 * s.second_moment[e];
    }
    node_clearance_ = s.node_clearance;
    node_open_r2_.resize(node_clearance_.size());
    node_diverged_r2_.resize(node_clearance_.size());
    for (size_t i = 0; i < node_clearance_.size(); ++i) {
        node_open_r2_[i] = node_clearance_[i] * node_clearance_[i] * (1.0 - 1e-9);
        node_diverged_r2_[i] = 100.0 * node_clearance_[i] * node_clearance_[i];
    }
    node_radius_ = s.node_radius;
    stab_node_ = s.stabiliser_node;
    stab_clearance_ = s.stabiliser_clearance;
    stab_stiffness_ = s.stabiliser_stiffness;
    stab_radius_ = s.stabiliser_radius;
    // the centreline (the vertical hole along z when none is given)
    std::vector<double> cl = s.centreline;
    if (cl.empty()) {
        double total = 0.0;
        for (double l : elem_len_) total += l;
        cl = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
              2.0 * total, 0.0, 0.0, 2.0 * total, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0};
    }
    const size_t ms = cl.size() / 10;
    cl_md_.resize(ms);
    cl_pos_.resize(3 * ms);
    cl_t_.resize(3 * ms);
    for (size_t j = 0; j < ms; ++j) {
        cl_md_[j] = cl[10 * j];
        const V3 t = v3(&cl[10 * j + 4]);
        const double tn = norm(t);
        put(&cl_pos_[3 * j], v3(&cl[10 * j + 1]));
        put(&cl_t_[3 * j], V3{t.x / tn, t.y / tn, t.z / tn});
    }
    cl_beta_.resize(ms - 1);
    cl_sinc_.resize(ms - 1);
    for (size_t k = 0; k + 1 < ms; ++k) {
        const V3 a = v3(&cl_t_[3 * k]), b = v3(&cl_t_[3 * k + 3]);
        const double beta = std::atan2(norm(cross(a, b)), dot(a, b));
        // an arc whose tangents differ by round-off only is the straight line along t_k
        cl_beta_[k] = beta < 1e-12 ? 0.0 : beta;
        cl_sinc_[k] = beta > 0.0 ? std::sin(beta) / beta : 1.0;
    }
    // one straight arc along z through the axis x = y = 0: the vertical hole, whose closest
    // point is the node's depth (centreline_offset takes a short cut that gives the same bits)
    vertical_axis_ = ms == 2 && cl_beta_[0] == 0.0 && cl_pos_[0] == 0.0 && cl_pos_[1] == 0.0 &&
                     cl_t_[0] == 0.0 && cl_t_[1] == 0.0 && cl_t_[2] == 1.0;
    seg_.assign(n_ + 1, 0);
    foot_.assign(n_ + 1, 0.0);
    radial_.assign(3 * (n_ + 1), 0.0);
    radial_sq_.assign(n_ + 1, 0.0);
    {
        double total = 0.0;
        for (double l : elem_len_) total += l;
        V3 c, kv;
        centreline_at(total, &c, &t_bit_, &kv);
        // the minimal rotation taking z onto the axis at the bit (identity for z itself)
        const V3 ez{0.0, 0.0, 1.0};
        const V3 ax = cross(ez, t_bit_);
        const double w = 1.0 + dot(ez, t_bit_);
        const double nq = std::sqrt(w * w + dot(ax, ax));
        q_bit_ref_[0] = w / nq;
        q_bit_ref_[1] = ax.x / nq;
        q_bit_ref_[2] = ax.y / nq;
        q_bit_ref_[3] = ax.z / nq;
        pin_spring_ = c_.bit_pinned && !(t_bit_.x == 0.0 && t_bit_.y == 0.0);
    }
    // Chung-Hulbert parameters from the spectral radius at infinite frequency, per component
    for (int k = 0; k < 6; ++k) {
        const double r = (k == 2 || k == 5) ? c_.rho_inf : c_.rho_inf_lateral;
        am_[k] = (2.0 * r - 1.0) / (r + 1.0);
        af_[k] = r / (r + 1.0);
        gamma_[k] = 0.5 + af_[k] - am_[k];
        beta_[k] = 0.25 * (gamma_[k] + 0.5) * (gamma_[k] + 0.5);
    }

    const int nn = n_ + 1;  // nodes
    node_mass_.assign(nn, 0.0);
    node_len_.assign(nn, 0.0);
    // each node carries half of each adjacent element (consistent across a section joint)
    for (int e = 0; e < n_; ++e) {
        const double half = 0.5 * elem_len_[e];
        const double half_mass = s.density[e] * s.area[e] * half;
        node_len_[e] += half;
        node_len_[e + 1] += half;
        node_mass_[e] += half_mass;
        node_mass_[e + 1] += half_mass;
    }
    node_mass_[0] += c_.top_mass;
    node_mass_[n_] += c_.bit_mass;
    servo_damping_ = 2.0 * std::sqrt(c_.top_servo_stiffness * node_mass_[0]);
    // Joints k = 0..n-1 between links k and k+1. The top drive sits at s = 0, half an element
    // above the first element's centre (joint 0 spans half of element 0). The bit is rigidly
    // fixed to the last element, whose centre is half an element above s = L; the last joint
    // also spans that half element, so the joints add up to the string length and the
    // end-to-end torsional and bending compliance is that of the continuum: a joint's
    // stiffness is that of its pieces of elements in series, l / sum(l_piece / EI_piece)
    // (exactly the element's EI when the pieces are of one section).
    joint_len_.assign(n_, 0.0);
    bend_stiff_.assign(n_, 0.0);
    twist_stiff_.assign(n_, 0.0);
    bend_per_len_.assign(n_, 0.0);
    twist_per_len_.assign(n_, 0.0);
    for (int k = 0; k < n_; ++k) {
        // pieces: half of element k - 1 (none for k = 0), half (last joint: all) of element k
        const int first = k > 0 ? k - 1 : k;
        const double lo = k > 0 ? 0.5 * elem_len_[k - 1] : 0.0;
        const double hi = k == n_ - 1 ? elem_len_[k] : 0.5 * elem_len_[k];
        joint_len_[k] = k == 0 ? 0.5 * elem_len_[0] : 0.5 * (elem_len_[k - 1] + elem_len_[k]);
        if (k == n_ - 1) joint_len_[k] += 0.5 * elem_len_[k];
        const auto in_series = [&](const std::vector<double>& v) {
            return v[first] == v[k] ? v[k] : joint_len_[k] / (lo / v[first] + hi / v[k]);
        };
        bend_stiff_[k] = in_series(ei);
        twist_stiff_[k] = in_series(gip);
        bend_per_len_[k] = bend_stiff_[k] / joint_len_[k];
        twist_per_len_[k] = twist_stiff_[k] / joint_len_[k];
    }
    // values the loops would otherwise compute per element or joint at every call (the same
    // expressions, so the same bits)
    inv_elem_len_.resize(n_);
    half_inv_joint_len_.resize(n_);
    stretch_lo2_.resize(n_);
    stretch_hi2_.resize(n_);
    for (int e = 0; e < n_; ++e) {
        inv_elem_len_[e] = 1.0 / elem_len_[e];
        half_inv_joint_len_[e] = 0.5 / joint_len_[e];
        const double hi = 1.1 * elem_len_[e], lo = 0.9 * elem_len_[e];
        stretch_hi2_[e] = hi * hi;
        stretch_lo2_[e] = lo * lo;
    }
    link_inertia_.assign(3 * nl_, 0.0);
    link_inertia_[0] = link_inertia_[1] = c_.top_inertia;  // tilt is constrained anyway
    link_inertia_[2] = c_.top_inertia;
    for (int e = 0; e < n_; ++e) {
        double* j = &link_inertia_[3 * (e + 1)];
        j[0] = j[1] = s.density[e] * s.second_moment[e] * elem_len_[e];
        j[2] = s.density[e] * 2.0 * s.second_moment[e] * elem_len_[e];
    }
    link_inertia_[3 * n_ + 2] += c_.bit_inertia;  // bit/BHA spins with the last element

    fixed_.assign(ndof_, 0);
    fixed_[0] = fixed_[1] = 1;              // top drive laterally fixed
    if (c_.top_axial_fixed) fixed_[2] = 1;  // fixed height
    fixed_[3] = fixed_[4] = 1;              // top drive spins about z only
    if (c_.bit_pinned && !pin_spring_) fixed_[6 * n_ + 0] = fixed_[6 * n_ + 1] = 1;
    update_fixed_dofs();

    for (auto* v : {&x_, &xt_}) v->assign(3 * nn, 0.0);
    for (auto* v : {&q_, &qt_}) v->assign(4 * nl_, 0.0);
    for (auto* v : {&vel_, &acc_, &pacc_, &velt_, &acct_, &pacct_, &d_, &dpert_, &r_, &rpert_,
                    &f_, &delta_})
        v->assign(ndof_, 0.0);
    rot_.assign(9 * nl_, 0.0);
    contact_.assign(static_cast<size_t>(n_) + 2 + stab_node_.size(), 0);
    newton_contact_ = contact_;
    contact_tangent_.assign(9 * contact_.size(), 0.0);
    contact_geom_.assign(6 * contact_.size(), 0.0);
    newton_.resize(nb_);
    stiffness_.resize(nb_, false);
    damping_.resize(nb_, false);
    dt_ = c_.integrator == 0 ? c_.dt_initial : c_.dt_explicit;
    for (int j = 0; j < nl_; ++j) q_[4 * j] = 1.0;
}

void Rod::init_static(const double* imp) {
    // element tensions of the discrete hanging string with the bit on bottom at the WOB
    double below = 0.0;  // weight of the nodes below element e
    std::vector<double> tension(n_);
    for (int e = n_ - 1; e >= 0; --e) {
        below += node_mass_[e + 1] * c_.gravity;
        tension[e] = below - c_.wob;
    }
    double z = 0.0;
    std::fill(x_.begin(), x_.end(), 0.0);
    for (int e = 0; e < n_; ++e) {
        z += elem_len_[e] * (1.0 + tension[e] / axial_stiff_[e]);
        x_[3 * (e + 1) + 2] = z;
    }
    z_rock_ = z - c_.wob / c_.rock_stiffness;
    hook_load_ = (below + node_mass_[0] * c_.gravity) - c_.wob;
    servo_z0_ = 0.0;
    if (imp != nullptr) {
        for (int i = 0; i <= n_; ++i) {
            if (!fixed_[6 * i + 0]) x_[3 * i + 0] += imp[2 * i + 0];
            if (!fixed_[6 * i + 1]) x_[3 * i + 1] += imp[2 * i + 1];
        }
    }
    // frames: the top drive stays vertical; each element gets the minimal rotation taking e_z
    // onto its tangent
    q_[0] = 1.0; q_[1] = q_[2] = q_[3] = 0.0;
    for (int e = 0; e < n_; ++e) {
        double* q = &q_[4 * (e + 1)];
        V3 t = v3(&x_[3 * (e + 1)]) - v3(&x_[3 * e]);
        t = (1.0 / norm(t)) * t;
        const V3 ez{0.0, 0.0, 1.0};
        const V3 ax = cross(ez, t);
        const double w = 1.0 + dot(ez, t);
        const double nrm = std::sqrt(w * w + dot(ax, ax));
        q[0] = w / nrm; q[1] = ax.x / nrm; q[2] = ax.y / nrm; q[3] = ax.z / nrm;
    }
    std::fill(vel_.begin(), vel_.end(), 0.0);
    t_ = 0.0;
    phi_top_ = 0.0;
    bit_angle_ = bit_twist(&q_[4 * n_]);
    ext_work_ = dissipated_ = 0.0;
    reset_feet();
    consistent_acceleration();
}

void Rod::init_state(const double* x, const double* q, double hook_load) {
    std::copy(x, x + 3 * (n_ + 1), x_.begin());
    std::copy(q, q + 4 * nl_, q_.begin());
    normalise_quaternions();
    std::fill(vel_.begin(), vel_.end(), 0.0);
    z_rock_ = dot(v3(&x_[3 * n_]), t_bit_) - c_.wob / c_.rock_stiffness;
    hook_load_ = hook_load;
    servo_z0_ = x_[2];
    t_ = 0.0;
    phi_top_ = 0.0;
    bit_angle_ = bit_twist(&q_[4 * n_]);
    ext_work_ = dissipated_ = 0.0;
    max_penetration_ = 0.0;
    reset_feet();
    consistent_acceleration();
}

void Rod::update_fixed_dofs() {
    fixed_dofs_.clear();
    for (int i = 0; i < ndof_; ++i)
        if (fixed_[i]) fixed_dofs_.push_back(i);
    free_mask_.assign(ndof_, ~0ULL);
    for (int i : fixed_dofs_) free_mask_[i] = 0;
}

double Rod::bit_twist(const double* q) const {
    // q_rel = q conj(q_ref); its twist about t_bit (for t_bit = z: twist_angle(q) exactly)
    const double* r = q_bit_ref_;
    const double w = q[0] * r[0] + q[1] * r[1] + q[2] * r[2] + q[3] * r[3];
    const V3 qv{q[1], q[2], q[3]}, rv{r[1], r[2], r[3]};
    const V3 v = r[0] * qv - q[0] * rv - cross(qv, rv);
    return 2.0 * std::atan2(dot(v, t_bit_), w);
}

// ---- the centreline: circular arcs between samples, closest points ----

namespace {
double sinc(double x) {
    return std::fabs(x) < 1e-4 ? 1.0 - x * x / 6.0 : std::sin(x) / x;
}
}  // namespace

// Point, unit tangent and curvature vector of arc k at MD s: the arc leaving sample k along
// t_k and arriving at sample k + 1 along t_{k+1} (WellPath.position's formula); a straight
// arc (equal tangents) exactly as a line.
void Rod::arc_eval(int k, double s, V3* c, V3* t, V3* kv) const {
    const V3 pk = v3(&cl_pos_[3 * k]), ta = v3(&cl_t_[3 * k]);
    const double b = cl_beta_[k];
    if (b == 0.0) {
        *c = pk + (s - cl_md_[k]) * ta;
        *t = ta;
        *kv = V3{0.0, 0.0, 0.0};
        return;
    }
    const V3 tb = v3(&cl_t_[3 * k + 3]);
    const double len = cl_md_[k + 1] - cl_md_[k];
    const double u = (s - cl_md_[k]) / len;
    const double den = cl_sinc_[k];
    const double A = len * u * (1.0 - 0.5 * u) * sinc(b * (1.0 - 0.5 * u)) * sinc(0.5 * b * u);
    const double hb = sinc(0.5 * b * u);
    const double B = len * 0.5 * u * u * hb * hb;
    *c = pk + (A / den) * ta + (B / den) * tb;
    const V3 tt = ((1.0 - u) * sinc(b * (1.0 - u)) / den) * ta + (u * sinc(b * u) / den) * tb;
    const double tn = norm(tt);
    *t = V3{tt.x / tn, tt.y / tn, tt.z / tn};
    const double dl = len * den;
    *kv = (-std::cos(b * (1.0 - u)) / dl) * ta + (std::cos(b * u) / dl) * tb;
}

void Rod::centreline_at(double s, V3* c, V3* t, V3* kv) const {
    const int na = static_cast<int>(cl_md_.size()) - 1;
    int k = static_cast<int>(std::upper_bound(cl_md_.begin(), cl_md_.end(), s) - cl_md_.begin()) - 1;
    k = std::clamp(k, 0, na - 1);
    arc_eval(k, std::clamp(s, cl_md_[k], cl_md_[k + 1]), c, t, kv);
}

// Foot of node i: from the arc of its last foot, walk to the arc where
// g(s) = (x - c(s)) . t(s) changes sign (0 or 1 moves per step, the nodes move far less than
// a sample), then Newton on g with g' = -1 + (x - c) . dt/ds from the arc's start (3-4 steps
// on an arc shorter than sqrt(0.08 clearance / kappa)). The offset
// returned is x - c(s*) with its component along t(s*) removed (zero up to the Newton
// residual; exactly zero on a straight arc), so a vertical hole gives (x, y, 0) exactly.
V3 Rod::centreline_offset(int i, const V3& x, V3* tangent, double* md) const {
    ++cp_calls_;
    if (vertical_axis_) {
        // the general path below on this arc: s* = clamp(md_0 + x.z - z_0), c = (0, 0, z(s*)),
        // t = e_z, and the offset (x.x - 0, x.y - 0, d.z - d.z) = (x.x, x.y, 0) bit for bit
        *tangent = V3{0.0, 0.0, 1.0};
        const double s = std::clamp(cl_md_[0] + (x.z - cl_pos_[2]), cl_md_[0], cl_md_[1]);
        foot_[i] = s;
        if (md) *md = s;
        return V3{x.x, x.y, 0.0};
    }
    const int na = static_cast<int>(cl_md_.size()) - 1;
    int k = seg_[i];
    while (k < na - 1 && dot(x - v3(&cl_pos_[3 * (k + 1)]), v3(&cl_t_[3 * (k + 1)])) > 0.0) {
        ++k;
        ++cp_moves_;
    }
    while (k > 0 && dot(x - v3(&cl_pos_[3 * k]), v3(&cl_t_[3 * k])) < 0.0) {
        --k;
        ++cp_moves_;
    }
    const double lo = cl_md_[k], hi = cl_md_[k + 1];
    V3 c, t, kv;
    double s;
    if (cl_beta_[k] == 0.0) {
        const V3 ta = v3(&cl_t_[3 * k]);
        s = std::clamp(lo + dot(x - v3(&cl_pos_[3 * k]), ta), lo, hi);
        arc_eval(k, s, &c, &t, &kv);
    } else {
        // from the arc's start, not the last foot: the foot is then a function of x alone
        // (the offset x - c(s*) loses digits to cancellation, so a history-dependent s* would
        // make the contact force of a node that did not move change in its last digits)
        s = lo;
        for (int it = 0; it < 6; ++it) {
            arc_eval(k, s, &c, &t, &kv);
            const V3 dd = x - c;
            const double slope = -1.0 + dot(dd, kv);
            const double sn = std::clamp(s - dot(dd, t) / slope, lo, hi);
            const double step = sn - s;
            s = sn;
            if (std::fabs(step) < 1e-13 * (1.0 + std::fabs(s))) break;
        }
        arc_eval(k, s, &c, &t, &kv);
    }
    seg_[i] = k;
    foot_[i] = s;
    const V3 dd = x - c;
    *tangent = t;
    if (md) *md = s;
    return dd - dot(dd, t) * t;
}

void Rod::reset_feet() const {
    for (int i = 0; i <= n_; ++i) {
        seg_[i] = i > 0 ? seg_[i - 1] : 0;
        foot_[i] = cl_md_[seg_[i]];
        V3 t;
        centreline_offset(i, v3(&x_[3 * i]), &t);
    }
}

// Diagnostics of the current state (recorded channels, powers) and its frames in rot_; the
// elastic loads are not needed for them and are left out.
void Rod::record_diagnostics() {
    frames(q_.data());
    LoadPowers p;
    non_elastic_loads(x_.data(), vel_.data(), t_, phi_top_, rpert_.data(), true, false, &p);
}

void Rod::channels_now(double* ch) const {
    ch[CH_BIT_SPEED] = dot(v3(&vel_[6 * n_ + 3]), t_bit_);
    ch[CH_TOP_SPEED] = vel_[5];
    ch[CH_BIT_ANGLE] = bit_angle_;
    ch[CH_TOP_ANGLE] = phi_top_;
    ch[CH_TOP_TORQUE] = rec_top_torque_;
    ch[CH_TOB] = rec_tob_;
    ch[CH_BIT_FORCE] = rec_bit_force_;
    ch[CH_ROP] = rec_rop_;
    ch[CH_BIT_Z] = x_[3 * n_ + 2];
    ch[CH_TOP_Z] = x_[2];
    ch[CH_WALL_FORCE] = rec_wall_force_;
    // radial offsets |d| = hypot(hypot(d.x, d.y), d.z), evaluated (it is slow) only where the
    // result can depend on it: near the largest |d|^2 and near a clearance (1e-9 relative is
    // far beyond the rounding of |d|^2, so the values are those of hypot at every node)
    auto radius = [](const double* d) { return std::hypot(std::hypot(d[0], d[1]), d[2]); };
    auto may_exceed = [](double r2, double c) { return r2 > c * c * (1.0 - 1e-9); };
    std::vector<double>& rad = radial_;
    double r2max = 0.0;
    for (int i = 0; i <= n_; ++i) {
        V3 t;
        const V3 d = centreline_offset(i, v3(&x_[3 * i]), &t);
        put(&rad[3 * i], d);
        radial_sq_[i] = dot(d, d);
        r2max = std::max(r2max, radial_sq_[i]);
    }
    double rmax = 0.0;
    for (int i = 0; i <= n_; ++i)
        if (radial_sq_[i] >= r2max * (1.0 - 1e-9)) rmax = std::max(rmax, radius(&rad[3 * i]));
    ch[CH_MAX_RADIAL] = rmax;
    // energies
    double ke = 0.0, pe = 0.0;
    for (int i = 0; i <= n_; ++i) {
        const V3 v = v3(&vel_[6 * i]);
        ke += 0.5 * node_mass_[i] * dot(v, v);
        pe -= node_mass_[i] * c_.gravity * x_[3 * i + 2];
        if (!(radial_sq_[i] > node_open_r2_[i])) continue;  // may_exceed(r2, c_i)
        const double rr = radius(&rad[3 * i]);
        if (rr > node_clearance_[i]) {
            const double pen = rr - node_clearance_[i];
            pe += 0.5 * c_.wall_stiffness * node_len_[i] * pen * pen;
        }
    }
    for (size_t k = 0; k < stab_node_.size(); ++k) {
        const int i = stab_node_[k];
        if (!may_exceed(radial_sq_[i], stab_clearance_[k])) continue;
        const double rr = radius(&rad[3 * i]);
        if (rr > stab_clearance_[k]) {
            const double pen = rr - stab_clearance_[k];
            pe += 0.5 * stab_stiffness_[k] * pen * pen;
        }
    }
    // the links' kinetic and the elements' strain energy: the terms two at a time (the same
    // operations, simd.hpp), summed one by one in the order of the plain loops
    int j = 0;
    for (; j + 1 < nl_; j += 2) {
        const M3x2 R = load_m3x2(&rot_[9 * j], 9);
        const double* jj = &link_inertia_[3 * j];
        const v2d j0{jj[0], jj[3]}, j1{jj[1], jj[4]}, j2{jj[2], jj[5]};
        const V3x2 w = load_v3x2(&vel_[6 * j + 3], 6);
        V3x2 b = mul_t(R, w);
        b = {j0 * b.x, j1 * b.y, j2 * b.z};
        const V3x2 iw = mul(R, b);
        const v2d term = splat2(0.5) * (w.x * iw.x + w.y * iw.y + w.z * iw.z);
        ke += term[0];
        ke += term[1];
    }
    for (; j < nl_; ++j) {
        const V3 w = v3(&vel_[6 * j + 3]);
        ke += 0.5 * dot(w, inertia_apply(&rot_[9 * j], &link_inertia_[3 * j], w));
    }
    int e = 0;
    for (; e + 1 < n_; e += 2) {
        const V3x2 dx = load_v3x2(&x_[3 * (e + 1)], 3) - load_v3x2(&x_[3 * e], 3);
        const M3x2 R = load_m3x2(&rot_[9 * (e + 1)], 9);
        V3x2 sig = load2(&inv_elem_len_[e]) * mul_t(R, dx);
        sig.z = sig.z - splat2(1.0);
        const v2d h = load2(&elem_len_[e]), ga = load2(&shear_stiff_[e]),
                  ea = load2(&axial_stiff_[e]);
        const v2d term =
            splat2(0.5) * h * (ga * (sig.x * sig.x + sig.y * sig.y) + ea * sig.z * sig.z);
        pe += term[0];
        pe += term[1];
    }
    for (; e < n_; ++e) {
        const V3 dx = v3(&x_[3 * (e + 1)]) - v3(&x_[3 * e]);
        const double h = elem_len_[e];
        V3 sig = inv_elem_len_[e] * mul_t(&rot_[9 * (e + 1)], dx);
        sig.z -= 1.0;
        pe += 0.5 * h *
              (shear_stiff_[e] * (sig.x * sig.x + sig.y * sig.y) + axial_stiff_[e] * sig.z * sig.z);
    }
    // the joints' curvatures four at a time where the series hold (quat_rel_log's bits)
    for (int k = 0; k < n_;) {
        V3 th[4];
        int m = 1;
        if (k + 3 < n_ && rel_log_lanes<v2dx2>(&q_[4 * k], th)) m = 4;
        else th[0] = quat_rel_log(&q_[4 * k], &q_[4 * (k + 1)]);
        for (int l = 0; l < m; ++l, ++k)
            pe += half_inv_joint_len_[k] * (bend_stiff_[k] * (th[l].x * th[l].x + th[l].y * th[l].y) +
                                            twist_stiff_[k] * th[l].z * th[l].z);
    }
    const double zb = dot(v3(&x_[3 * n_]), t_bit_);
    if (zb > z_rock_) pe += 0.5 * c_.rock_stiffness * (zb - z_rock_) * (zb - z_rock_);
    if (pin_spring_) {
        const V3 d = v3(&rad[3 * n_]);
        pe += 0.5 * c_.rock_stiffness * dot(d, d);
    }
    if (!c_.top_axial_fixed && !(c_.top_servo_stiffness > 0.0)) pe += hook_load_ * x_[2];
    ch[CH_KINETIC_ENERGY] = ke;
    ch[CH_POTENTIAL_ENERGY] = pe;
    ch[CH_EXTERNAL_WORK] = ext_work_;
    ch[CH_DISSIPATED] = dissipated_;
    // the vertical force that holds the top drive: the top element's pull on it plus its
    // node's weight (at a fixed height), or the prescribed hook load
    if (c_.top_axial_fixed) {
        const V3 dx = v3(&x_[3]) - v3(&x_[0]);
        V3 sig = inv_elem_len_[0] * mul_t(&rot_[9], dx);
        sig.z -= 1.0;
        const double ga = shear_stiff_[0];
        const V3 nl = mul(&rot_[9], V3{ga * sig.x, ga * sig.y, axial_stiff_[0] * sig.z});
        ch[CH_HOOK_LOAD] = nl.z + node_mass_[0] * c_.gravity;
    } else if (c_.top_servo_stiffness > 0.0) {
        ch[CH_HOOK_LOAD] = rec_servo_force_;
    } else {
        ch[CH_HOOK_LOAD] = hook_load_;
    }
    for (int m = 0; m < n_monitor_; ++m) {
        const int i = mon_nodes_[m];
        const double w = mon_w_[m];
        const int j = std::min(i + 1, n_);
        ch[N_SCALAR_CHANNELS + 2 * m] = (1.0 - w) * rad[3 * i] + w * rad[3 * j];
        ch[N_SCALAR_CHANNELS + 2 * m + 1] = (1.0 - w) * rad[3 * i + 1] + w * rad[3 * j + 1];
    }
}

void Rod::set_output(const double* times, int n_times, const int* nodes, const double* weights,
                     int n_monitor) {
    if (n_times < 1) throw std::invalid_argument("the output grid is empty");
    for (int k = 0; k < n_times; ++k) {
        if (!std::isfinite(times[k]) || (k > 0 && !(times[k] > times[k - 1])))
            throw std::invalid_argument("output times must be finite and strictly increasing");
    }
    for (int m = 0; m < n_monitor; ++m) {
        if (nodes[m] < 0 || nodes[m] > n_)
            throw std::invalid_argument("monitor node index " + std::to_string(nodes[m]) +
                                        " out of range 0.." + std::to_string(n_));
        if (!(weights[m] >= 0.0 && weights[m] <= 1.0))
            throw std::invalid_argument("monitor weights must lie in [0, 1]");
    }
    const size_t nc = N_SCALAR_CHANNELS + 2 * static_cast<size_t>(n_monitor);
    // allocate first: a failed allocation leaves the previous output in place
    auto buffer = std::make_shared<std::vector<double>>(static_cast<size_t>(n_times) * nc,
                                                        std::numeric_limits<double>::quiet_NaN());
    out_times_.assign(times, times + n_times);
    n_out_ = n_times;
    out_next_ = 0;
    n_monitor_ = n_monitor;
    mon_nodes_.assign(nodes, nodes + n_monitor);
    mon_w_.assign(weights, weights + n_monitor);
    out_ = std::move(buffer);
    ch_prev_.assign(n_channels(), 0.0);
    ch_new_.assign(n_channels(), 0.0);
    ch_prev_valid_ = true;
}

void Rod::record_outputs(double t_old, const double* a, double t_new, const double* b) {
    const int nc = n_channels();
    while (out_next_ < n_out_ && out_times_[out_next_] <= t_new + 1e-12) {
        const double to = out_times_[out_next_];
        const double w = t_new > t_old ? std::clamp((to - t_old) / (t_new - t_old), 0.0, 1.0) : 1.0;
        double* row = out_->data() + static_cast<size_t>(out_next_) * nc;
        for (int k = 0; k < nc; ++k) row[k] = (1.0 - w) * a[k] + w * b[k];
        ++out_next_;
    }
}

int Rod::check_state() {
    // a quick scan first: x * 0 is NaN exactly when x is not finite; the vertical hole's
    // offsets are (x, y, 0); only if anything is off does the scan below find the first
    // failure and its index
    {
        // (NaN exactly when a term is, in any order: independent sums, no long chain)
        v2d z = splat2(0.0), z1 = z, z2 = z;
        for (int i = 0; i <= n_; ++i) {
            z += load2a(&vel_[6 * i]) * splat2(0.0);
            z1 += load2a(&vel_[6 * i + 2]) * splat2(0.0);
            z2 += load2a(&vel_[6 * i + 4]) * splat2(0.0);
        }
        for (int i = 0; i + 1 < 3 * (n_ + 1); i += 2) z += load2(&x_[i]) * splat2(0.0);
        z = z + z1 + z2;
        bool ok = z[0] == z[0] && z[1] == z[1] && x_[3 * n_ + 2] * 0.0 == 0.0;
        for (int i = 0; ok && vertical_axis_ && i <= n_; ++i) {
            const double a = x_[3 * i], b = x_[3 * i + 1];
            ok = !(a * a + b * b + 0.0 * 0.0 > node_diverged_r2_[i]);
        }
        if (ok && vertical_axis_) {
            for (int e = 0; e < n_; ++e) {
                const V3 dx = v3(&x_[3 * (e + 1)]) - v3(&x_[3 * e]);
                const double len2 = dot(dx, dx);
                if (len2 > stretch_hi2_[e] || len2 < stretch_lo2_[e]) {
                    ok = false;
                    break;
                }
            }
            if (ok) return STATUS_RUNNING;
        }
    }
    auto fail = [&](int index, int status) {
        fail_index_ = index;
        fail_time_ = t_;
        return status;
    };
    for (int i = 0; i <= n_; ++i) {
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(x_[3 * i + k]) || !std::isfinite(vel_[6 * i + k]))
                return fail(i, STATUS_NONFINITE);
        V3 t;
        const V3 d = centreline_offset(i, v3(&x_[3 * i]), &t);
        if (dot(d, d) > 100.0 * node_clearance_[i] * node_clearance_[i])
            return fail(i, STATUS_DIVERGED);
    }
    for (int j = 0; j < nl_; ++j)
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(vel_[6 * j + 3 + k])) return fail(std::min(j, n_), STATUS_NONFINITE);
    for (int e = 0; e < n_; ++e) {
        const V3 dx = v3(&x_[3 * (e + 1)]) - v3(&x_[3 * e]);
        const double len2 = dot(dx, dx), hi = 1.1 * elem_len_[e], lo = 0.9 * elem_len_[e];
        if (len2 > hi * hi || len2 < lo * lo) return fail(e, STATUS_DIVERGED);
    }
    return STATUS_RUNNING;
}

void Rod::get_state(double* x, double* v, double* q, double* w) const {
    std::copy(x_.begin(), x_.end(), x);
    for (int i = 0; i <= n_; ++i)
        for (int k = 0; k < 3; ++k) v[3 * i + k] = vel_[6 * i + k];
    std::copy(q_.begin(), q_.end(), q);
    for (int j = 0; j < nl_; ++j)
        for (int k = 0; k < 3; ++k) w[3 * j + k] = vel_[6 * j + 3 + k];
}

void Rod::set_state(const double* x, const double* v, const double* q, const double* w) {
    std::copy(x, x + 3 * (n_ + 1), x_.begin());
    for (int i = 0; i <= n_; ++i)
        for (int k = 0; k < 3; ++k) vel_[6 * i + k] = fixed_[6 * i + k] ? 0.0 : v[3 * i + k];
    std::copy(q, q + 4 * nl_, q_.begin());
    normalise_quaternions();
    for (int j = 0; j < nl_; ++j)
        for (int k = 0; k < 3; ++k) vel_[6 * j + 3 + k] = fixed_[6 * j + 3 + k] ? 0.0 : w[3 * j + k];
    // angles follow the new orientations (continuously from their previous values)
    phi_top_ = unwrap_to(twist_angle(&q_[0]), phi_top_);
    bit_angle_ = unwrap_to(bit_twist(&q_[4 * n_]), bit_angle_);
    reset_feet();
    consistent_acceleration();
}

// Spatial angular acceleration of link j from the torques in f_ and the frames in rot_ (as
// left by the last forces() call): I_s dw = tau - w x I_s w, I_s = R J R^T.
}  // namespace uqdrill
