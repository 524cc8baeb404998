// Cosserat drill-string model: forces, generalized-alpha (Lie group) and explicit integrators.
// See rod.hpp for the discretisation and solver/README.md for the method.
#include "rod.hpp"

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

constexpr double kPi = 3.14159265358979323846;

struct V3 {
    double x, y, z;
};
inline V3 v3(const double* p) { return {p[0], p[1], p[2]}; }
inline void put(double* p, const V3& a) { p[0] = a.x; p[1] = a.y; p[2] = a.z; }
inline void add(double* p, const V3& a) { p[0] += a.x; p[1] += a.y; p[2] += a.z; }
inline void sub(double* p, const V3& a) { p[0] -= a.x; p[1] -= a.y; p[2] -= a.z; }
inline V3 operator+(const V3& a, const V3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(const V3& a, const V3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(double s, const V3& a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(const V3& a, const V3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(const V3& a, const V3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double norm(const V3& a) { return std::sqrt(dot(a, a)); }

// Rotation matrix (row-major, body -> lab) of a unit quaternion (w, x, y, z).
inline void quat_to_mat(const double* q, double* R) {
    const double w = q[0], x = q[1], y = q[2], z = q[3];
    R[0] = 1 - 2 * (y * y + z * z);
    R[1] = 2 * (x * y - w * z);
    R[2] = 2 * (x * z + w * y);
    R[3] = 2 * (x * y + w * z);
    R[4] = 1 - 2 * (x * x + z * z);
    R[5] = 2 * (y * z - w * x);
    R[6] = 2 * (x * z - w * y);
    R[7] = 2 * (y * z + w * x);
    R[8] = 1 - 2 * (x * x + y * y);
}
inline V3 mul(const double* R, const V3& a) {
    return {R[0] * a.x + R[1] * a.y + R[2] * a.z, R[3] * a.x + R[4] * a.y + R[5] * a.z,
            R[6] * a.x + R[7] * a.y + R[8] * a.z};
}
inline V3 mul_t(const double* R, const V3& a) {
    return {R[0] * a.x + R[3] * a.y + R[6] * a.z, R[1] * a.x + R[4] * a.y + R[7] * a.z,
            R[2] * a.x + R[5] * a.y + R[8] * a.z};
}
// Spatial inertia R J R^T applied to a lab vector, J = diag(j).
inline V3 inertia_apply(const double* R, const double* j, const V3& a) {
    V3 b = mul_t(R, a);
    b = {j[0] * b.x, j[1] * b.y, j[2] * b.z};
    return mul(R, b);
}
// q_out = exp(theta) (x) q  (spatial increment)
inline void quat_left_exp(const V3& th, const double* q, double* out) {
    const double a = norm(th);
    double c, s;
    if (a < 1e-8) {
        c = 1.0 - a * a / 8.0;
        s = 0.5 - a * a / 48.0;
    } else {
        c = std::cos(0.5 * a);
        s = std::sin(0.5 * a) / a;
    }
    const double pw = c, px = s * th.x, py = s * th.y, pz = s * th.z;
    const double w = q[0], x = q[1], y = q[2], z = q[3];
    out[0] = pw * w - px * x - py * y - pz * z;
    out[1] = pw * x + px * w + py * z - pz * y;
    out[2] = pw * y - px * z + py * w + pz * x;
    out[3] = pw * z + px * y - py * x + pz * w;
}
// rotation vector of conj(a) (x) b, i.e. log(R_a^T R_b), expressed in body coordinates
inline V3 quat_rel_log(const double* a, const double* b) {
    const double aw = a[0], ax = -a[1], ay = -a[2], az = -a[3];
    const double bw = b[0], bx = b[1], by = b[2], bz = b[3];
    double w = aw * bw - ax * bx - ay * by - az * bz;
    double x = aw * bx + ax * bw + ay * bz - az * by;
    double y = aw * by - ax * bz + ay * bw + az * bx;
    double z = aw * bz + ax * by - ay * bx + az * bw;
    if (w < 0) {
        w = -w; x = -x; y = -y; z = -z;
    }
    const double s = std::sqrt(x * x + y * y + z * z);
    double f;
    if (s < 1e-8) {
        f = 2.0 / w * (1.0 - s * s / (3.0 * w * w));
    } else {
        f = 2.0 * std::atan2(s, w) / s;
    }
    return {f * x, f * y, f * z};
}
// J_r^{-T}(theta) m  (transpose of the inverse right Jacobian of SO(3))
inline V3 jr_inv_t(const V3& th, const V3& m) {
    const double a2 = dot(th, th);
    double c;
    if (a2 < 1e-6) {
        c = 1.0 / 12.0 + a2 / 720.0;
    } else {
        const double a = std::sqrt(a2);
        c = 1.0 / a2 - (1.0 + std::cos(a)) / (2.0 * a * std::sin(a));
    }
    const V3 tm = cross(th, m);
    return m - 0.5 * tm + c * cross(th, tm);
}
// Spin angle of an orientation about the lab z axis (twist part of a swing-twist split).
inline double twist_angle(const double* q) { return 2.0 * std::atan2(q[3], q[0]); }
inline double unwrap_to(double angle, double reference) {
    double d = angle - reference;
    d -= 2.0 * kPi * std::floor((d + kPi) / (2.0 * kPi));
    return reference + d;
}

// 6x6 LU with partial pivoting, row-major in place.
bool lu6(double* A, int* piv) {
    for (int k = 0; k < 6; ++k) {
        int p = k;
        double best = std::fabs(A[k * 6 + k]);
        for (int i = k + 1; i < 6; ++i) {
            const double v = std::fabs(A[i * 6 + k]);
            if (v > best) { best = v; p = i; }
        }
        if (!(best > 0.0) || !std::isfinite(best)) return false;
        piv[k] = p;
        if (p != k)
            for (int j = 0; j < 6; ++j) std::swap(A[k * 6 + j], A[p * 6 + j]);
        const double inv = 1.0 / A[k * 6 + k];
        for (int i = k + 1; i < 6; ++i) {
            const double l = A[i * 6 + k] * inv;
            A[i * 6 + k] = l;
            for (int j = k + 1; j < 6; ++j) A[i * 6 + j] -= l * A[k * 6 + j];
        }
    }
    return true;
}
void lu6_solve(const double* LU, const int* piv, double* b) {
    for (int k = 0; k < 6; ++k) {
        if (piv[k] != k) std::swap(b[k], b[piv[k]]);
        for (int i = k + 1; i < 6; ++i) b[i] -= LU[i * 6 + k] * b[k];
    }
    for (int k = 5; k >= 0; --k) {
        double s = b[k];
        for (int j = k + 1; j < 6; ++j) s -= LU[k * 6 + j] * b[j];
        b[k] = s / LU[k * 6 + k];
    }
}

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
    positive("rtol", c.rtol, "set numerics.rtol");
    positive("atol_position", c.atol_position, "set numerics.atol_position");
    positive("atol_rotation", c.atol_rotation, "set numerics.atol_rotation");
    positive("newton_tol", c.newton_tol, "set numerics.newton_tol");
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
}

double Rod::memory_bytes(double n_elements, double n_times, double n_monitor) {
    // per node/link/block (n + 1 of each): 289 doubles of state, work arrays and sections
    // (see the constructor), 6 pivot ints and 6 fixed-dof flags; per output row: the row and
    // its time (the few stabilisers are left out)
    const double per_node = 289.0 * sizeof(double) + 6.0 * sizeof(int) + 6.0;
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
    node_radius_ = s.node_radius;
    stab_node_ = s.stabiliser_node;
    stab_clearance_ = s.stabiliser_clearance;
    stab_stiffness_ = s.stabiliser_stiffness;
    stab_radius_ = s.stabiliser_radius;
    const double r = c_.rho_inf;
    am_ = (2.0 * r - 1.0) / (r + 1.0);
    af_ = r / (r + 1.0);
    gamma_ = 0.5 + af_ - am_;
    beta_ = 0.25 * (gamma_ + 0.5) * (gamma_ + 0.5);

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
    if (c_.bit_pinned) fixed_[6 * n_ + 0] = fixed_[6 * n_ + 1] = 1;

    for (auto* v : {&x_, &xt_}) v->assign(3 * nn, 0.0);
    for (auto* v : {&q_, &qt_}) v->assign(4 * nl_, 0.0);
    for (auto* v : {&vel_, &acc_, &pacc_, &velt_, &acct_, &pacct_, &d_, &dpert_, &r_, &rpert_,
                    &f_, &delta_})
        v->assign(ndof_, 0.0);
    rot_.assign(9 * nl_, 0.0);
    for (auto* v : {&jl_, &jd_, &ju_, &lu_, &ltil_}) v->assign(36 * nb_, 0.0);
    piv_.assign(6 * nb_, 0);
    h_ = c_.integrator == 0 ? c_.dt_initial : c_.dt_explicit;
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
    bit_angle_ = twist_angle(&q_[4 * n_]);
    ext_work_ = dissipated_ = 0.0;
    consistent_acceleration();
}

double Rod::tucker_wang(double w, double F, double* rop) const {
    const double e2 = c_.epsilon * c_.epsilon;
    const double s = std::sqrt(w * w + e2);
    const double Z = w / s;
    if (rop) *rop = Z * Z * (-c_.a1 + c_.a2 * F) + Z * c_.a3 * w;
    const double w3 = w * w * w;
    const double s2 = s * s;
    return (-c_.a1 + c_.a2 * F) * c_.a4 * w3 / (s2 * s2) + c_.a3 * c_.a4 * w3 / (s2 * s) +
           c_.a5 * Z;
}

// Generalised forces (lab frame): f[6i..6i+2] on node i, f[6j+3..6j+5] torque on link j
// (0: top drive, 1..n: elements, n+1: bit). Inertial terms are not included. With
// record = true the diagnostics are stored.
void Rod::forces(const double* x, const double* q, const double* vel, double t, double phi_top,
                 double* f, bool record) {
    std::fill(f, f + ndof_, 0.0);
    double* R = rot_.data();
    for (int j = 0; j < nl_; ++j) quat_to_mat(&q[4 * j], &R[9 * j]);
    // shear / extension of element e (link e + 1)
    for (int e = 0; e < n_; ++e) {
        const double* Re = &R[9 * (e + 1)];
        const V3 dx = v3(&x[3 * (e + 1)]) - v3(&x[3 * e]);
        V3 sig = mul_t(Re, dx);
        sig = (1.0 / elem_len_[e]) * sig;
        sig.z -= 1.0;
        const double ga = shear_stiff_[e];
        const V3 nb{ga * sig.x, ga * sig.y, axial_stiff_[e] * sig.z};
        const V3 nl = mul(Re, nb);
        add(&f[6 * e], nl);
        sub(&f[6 * (e + 1)], nl);
        add(&f[6 * (e + 1) + 3], cross(dx, nl));
    }
    // bending / torsion at the joints between links k and k + 1
    for (int k = 0; k < n_; ++k) {
        const double l = joint_len_[k];
        const V3 th = quat_rel_log(&q[4 * k], &q[4 * (k + 1)]);
        const double ei = bend_stiff_[k];
        const V3 m{ei * th.x / l, ei * th.y / l, twist_stiff_[k] * th.z / l};
        const V3 tl = mul(&R[9 * (k + 1)], jr_inv_t(th, m));
        add(&f[6 * k + 3], tl);
        sub(&f[6 * (k + 1) + 3], tl);
    }
    // gravity, damping, wall contact
    double p_diss = 0.0, wall = 0.0;
    for (int i = 0; i <= n_; ++i) {
        f[6 * i + 2] += node_mass_[i] * c_.gravity;
        const V3 v = v3(&vel[6 * i]);
        const double ct = c_.damping_translational * node_len_[i];
        sub(&f[6 * i], ct * v);
        p_diss += ct * dot(v, v);
        wall += radial_contact(i, c_.wall_stiffness * node_len_[i], node_clearance_[i],
                               node_radius_[i], x, vel, f, &p_diss, record);
    }
    // stabilisers: a concentrated ring contact of their own at their node
    for (size_t k = 0; k < stab_node_.size(); ++k)
        wall += radial_contact(stab_node_[k], stab_stiffness_[k], stab_clearance_[k],
                               stab_radius_[k], x, vel, f, &p_diss, record);
    for (int e = 0; e < n_; ++e) {
        const V3 w = v3(&vel[6 * (e + 1) + 3]);
        const double cr = c_.damping_rotational * elem_len_[e];
        sub(&f[6 * (e + 1) + 3], cr * w);
        p_diss += cr * dot(w, w);
    }
    // top drive: PI controller about z; hook load if the height is free
    const double om_top = vel[5];
    const double t_top =
        c_.kp * (c_.omega_target - om_top) + c_.ki * (c_.omega_target * t - phi_top);
    f[5] += t_top;
    double p_ext = t_top * om_top;
    if (!c_.top_axial_fixed) f[2] -= hook_load_;
    // bit: rock contact on the bottom node; the Tucker-Wang torque is the rock's reaction
    // about the hole axis (lab z), a function of the bit's spin about that axis
    const double zb = x[3 * n_ + 2];
    const double fc = zb > z_rock_ ? c_.rock_stiffness * (zb - z_rock_) : 0.0;
    f[6 * n_ + 2] -= fc;
    const double om_bit = vel[6 * n_ + 5];
    double rop = 0.0;
    const double fbit = c_.force_from_contact ? fc : c_.wob;
    const double tob = tucker_wang(om_bit, fbit, &rop);
    f[6 * n_ + 5] -= tob;
    p_ext -= tob * om_bit;
    if (record) {
        rec_top_torque_ = t_top;
        rec_tob_ = tob;
        rec_bit_force_ = fc;
        rec_rop_ = rop;
        rec_wall_force_ = wall;
        rec_power_ext_ = p_ext;
        rec_power_diss_ = p_diss;
    }
}

double Rod::radial_contact(int i, double k, double clearance, double radius, const double* x,
                           const double* vel, double* f, double* p_diss, bool record) {
    const double px = x[3 * i], py = x[3 * i + 1];
    const double rr = std::sqrt(px * px + py * py);
    if (!(rr > clearance)) return 0.0;
    const double pen = rr - clearance;
    const double fn = k * pen;
    const V3 nrm{px / rr, py / rr, 0.0};
    sub(&f[6 * i], fn * nrm);
    if (record) max_penetration_ = std::max(max_penetration_, pen);
    if (c_.wall_friction > 0.0) {
        // contact point velocity: node velocity without its normal part plus the surface
        // speed of the spinning pipe (mean angular velocity of the adjacent elements, the
        // links the friction torque acts on, so the friction power is exactly -ff . vc)
        const V3 v = v3(&vel[6 * i]);
        V3 wm{0.0, 0.0, 0.0};
        int ne = 0;
        if (i > 0) { wm = wm + v3(&vel[6 * i + 3]); ++ne; }          // element i - 1
        if (i < n_) { wm = wm + v3(&vel[6 * (i + 1) + 3]); ++ne; }  // element i
        wm = (1.0 / ne) * wm;
        const V3 vc = v - dot(v, nrm) * nrm + cross(wm, radius * nrm);
        const double sp = std::sqrt(dot(vc, vc) + c_.friction_regularisation *
                                                      c_.friction_regularisation);
        const V3 ff = (-c_.wall_friction * fn / sp) * vc;
        add(&f[6 * i], ff);
        const V3 tq = cross(radius * nrm, ff);
        if (i > 0) add(&f[6 * i + 3], (1.0 / ne) * tq);
        if (i < n_) add(&f[6 * (i + 1) + 3], (1.0 / ne) * tq);
        *p_diss -= dot(ff, vc);
    }
    return fn;
}

void Rod::configure_from_increment(const double* d) {
    const double h = h_;
    const double ib = 1.0 / (h * h * beta_);
    for (int i = 0; i < ndof_; ++i) {
        const double a = (d[i] - h * vel_[i] - h * h * (0.5 - beta_) * pacc_[i]) * ib;
        pacct_[i] = a;
        velt_[i] = vel_[i] + h * ((1.0 - gamma_) * pacc_[i] + gamma_ * a);
        acct_[i] = ((1.0 - am_) * a + am_ * pacc_[i] - af_ * acc_[i]) / (1.0 - af_);
    }
    for (int i = 0; i <= n_; ++i)
        for (int k = 0; k < 3; ++k) xt_[3 * i + k] = x_[3 * i + k] + d[6 * i + k];
    for (int j = 0; j < nl_; ++j) quat_left_exp(v3(&d[6 * j + 3]), &q_[4 * j], &qt_[4 * j]);
    phit_ = phi_top_ + d[5];
}

void Rod::residual(const double* d, double* r) {
    ++counters_.residuals;
    configure_from_increment(d);
    forces(xt_.data(), qt_.data(), velt_.data(), t_ + h_, phit_, r, false);
    // r = M acc + gyro - f
    for (int i = 0; i <= n_; ++i)
        for (int k = 0; k < 3; ++k) r[6 * i + k] = node_mass_[i] * acct_[6 * i + k] - r[6 * i + k];
    for (int j = 0; j < nl_; ++j) {
        const double* R = &rot_[9 * j];
        const double* jj = &link_inertia_[3 * j];
        const V3 w = v3(&velt_[6 * j + 3]);
        const V3 ia = inertia_apply(R, jj, v3(&acct_[6 * j + 3]));
        const V3 g = cross(w, inertia_apply(R, jj, w));
        for (int k = 0; k < 3; ++k) r[6 * j + 3 + k] = -r[6 * j + 3 + k];
        add(&r[6 * j + 3], ia + g);
    }
    for (int i = 0; i < ndof_; ++i)
        if (fixed_[i]) r[i] = 0.0;
}

void Rod::assemble_jacobian(const double* d) {
    ++counters_.jacobians;
    residual(d, r_.data());
    const double eps_x = 1e-7, eps_r = 1e-8;
    for (int color = 0; color < 3; ++color) {
        for (int comp = 0; comp < 6; ++comp) {
            const double eps = comp < 3 ? eps_x : eps_r;
            std::copy(d, d + ndof_, dpert_.begin());
            bool any = false;
            for (int b = color; b < nb_; b += 3) {
                if (!fixed_[6 * b + comp]) {
                    dpert_[6 * b + comp] += eps;
                    any = true;
                }
            }
            if (!any) continue;
            residual(dpert_.data(), rpert_.data());
            for (int b = color; b < nb_; b += 3) {
                if (fixed_[6 * b + comp]) continue;
                for (int rb = std::max(0, b - 1); rb <= std::min(nb_ - 1, b + 1); ++rb) {
                    double* blk = rb == b ? &jd_[36 * b] : (rb < b ? &ju_[36 * rb] : &jl_[36 * rb]);
                    for (int k = 0; k < 6; ++k)
                        blk[k * 6 + comp] = (rpert_[6 * rb + k] - r_[6 * rb + k]) / eps;
                }
            }
        }
    }
    // fixed dofs: identity rows, zero columns
    for (int b = 0; b < nb_; ++b) {
        for (int comp = 0; comp < 6; ++comp) {
            if (!fixed_[6 * b + comp]) continue;
            for (int k = 0; k < 6; ++k) {
                jd_[36 * b + comp * 6 + k] = 0.0;
                jd_[36 * b + k * 6 + comp] = 0.0;
                if (b > 0) { jl_[36 * b + comp * 6 + k] = 0.0; ju_[36 * (b - 1) + k * 6 + comp] = 0.0; }
                if (b + 1 < nb_) { ju_[36 * b + comp * 6 + k] = 0.0; jl_[36 * (b + 1) + k * 6 + comp] = 0.0; }
            }
            jd_[36 * b + comp * 6 + comp] = 1.0;
        }
    }
}

bool Rod::factorise() {
    // block Thomas: D'_0 = D_0, Lt_b = L_b D'_{b-1}^{-1}, D'_b = D_b - Lt_b U_{b-1}
    std::copy(jd_.begin(), jd_.begin() + 36, lu_.begin());
    if (!lu6(&lu_[0], &piv_[0])) return false;
    for (int b = 1; b < nb_; ++b) {
        // Lt_b = L_b D'^{-1}: solve D'^T Lt^T = L^T, column by column of Lt^T (rows of Lt)
        double* lt = &ltil_[36 * b];
        const double* L = &jl_[36 * b];
        // compute D'^{-1} explicitly (6 solves), then multiply
        double inv[36];
        for (int col = 0; col < 6; ++col) {
            double e[6] = {0, 0, 0, 0, 0, 0};
            e[col] = 1.0;
            lu6_solve(&lu_[36 * (b - 1)], &piv_[6 * (b - 1)], e);
            for (int k = 0; k < 6; ++k) inv[k * 6 + col] = e[k];
        }
        for (int i = 0; i < 6; ++i)
            for (int j = 0; j < 6; ++j) {
                double s = 0.0;
                for (int k = 0; k < 6; ++k) s += L[i * 6 + k] * inv[k * 6 + j];
                lt[i * 6 + j] = s;
            }
        double* D = &lu_[36 * b];
        const double* U = &ju_[36 * (b - 1)];
        for (int i = 0; i < 6; ++i)
            for (int j = 0; j < 6; ++j) {
                double s = jd_[36 * b + i * 6 + j];
                for (int k = 0; k < 6; ++k) s -= lt[i * 6 + k] * U[k * 6 + j];
                D[i * 6 + j] = s;
            }
        if (!lu6(D, &piv_[6 * b])) return false;
    }
    return true;
}

void Rod::solve(double* y) const {
    for (int b = 1; b < nb_; ++b) {
        const double* lt = &ltil_[36 * b];
        for (int i = 0; i < 6; ++i) {
            double s = 0.0;
            for (int k = 0; k < 6; ++k) s += lt[i * 6 + k] * y[6 * (b - 1) + k];
            y[6 * b + i] -= s;
        }
    }
    lu6_solve(&lu_[36 * (nb_ - 1)], &piv_[6 * (nb_ - 1)], &y[6 * (nb_ - 1)]);
    for (int b = nb_ - 2; b >= 0; --b) {
        const double* U = &ju_[36 * b];
        for (int i = 0; i < 6; ++i) {
            double s = 0.0;
            for (int k = 0; k < 6; ++k) s += U[i * 6 + k] * y[6 * (b + 1) + k];
            y[6 * b + i] -= s;
        }
        lu6_solve(&lu_[36 * b], &piv_[6 * b], &y[6 * b]);
    }
}

// One generalized-alpha step of size h_ from the current state. On success the trial state
// (xt_, qt_, velt_, acct_, pacct_) holds the new state and err_norm the local error estimate.
bool Rod::implicit_step(double h, double* err_norm) {
    h_ = h;
    // predictor: true acceleration unchanged
    for (int i = 0; i < ndof_; ++i) {
        const double a = (acc_[i] - am_ * pacc_[i]) / (1.0 - am_);
        d_[i] = fixed_[i] ? 0.0 : h * vel_[i] + h * h * ((0.5 - beta_) * pacc_[i] + beta_ * a);
    }
    for (int attempt = 0; attempt < 2; ++attempt) {
        // a matrix from a step size within 10 % is still a good Newton matrix
        if (!jac_valid_ || std::fabs(h - jac_h_) > 0.1 * jac_h_) {
            assemble_jacobian(d_.data());
            if (!factorise()) {
                jac_valid_ = false;  // the stored factors are partly overwritten
                return false;
            }
            jac_valid_ = true;
            jac_h_ = h;
            attempt = 1;  // a fresh matrix gets no second chance
        }
        double prev = 0.0;
        bool converged = false;
        for (int it = 0; it < c_.max_newton_iterations; ++it) {
            ++counters_.newton_iterations;
            residual(d_.data(), delta_.data());
            bool finite = true;
            for (int i = 0; i < ndof_; ++i) {
                if (!std::isfinite(delta_[i])) { finite = false; break; }
                delta_[i] = -delta_[i];
            }
            if (!finite) break;
            solve(delta_.data());
            double nrm = 0.0;
            for (int i = 0; i < ndof_; ++i) {
                d_[i] += delta_[i];
                nrm = std::max(nrm, std::fabs(delta_[i]));
            }
            if (!std::isfinite(nrm)) break;
            if (nrm < c_.newton_tol) { converged = true; break; }
            if (it > 0) {
                const double rate = nrm / prev;
                if (rate >= 1.0) break;
                if (rate / (1.0 - rate) * nrm < c_.newton_tol) { converged = true; break; }
            }
            prev = nrm;
        }
        if (converged) {
            configure_from_increment(d_.data());
            // Zienkiewicz-Xie type estimate of the local error of the configuration
            const double ce = h * h * std::fabs(beta_ - 1.0 / 6.0);
            double e2 = 0.0;
            int cnt = 0;
            for (int i = 0; i < ndof_; ++i) {
                if (fixed_[i]) continue;
                const bool rot = (i % 6) >= 3;
                const double sc = (rot ? c_.atol_rotation : c_.atol_position) +
                                  c_.rtol * std::fabs(d_[i]);
                const double e = ce * (pacct_[i] - pacc_[i]) / sc;
                e2 += e * e;
                ++cnt;
            }
            *err_norm = std::sqrt(e2 / std::max(cnt, 1));
            return true;
        }
        // stale matrix: refresh and retry from the predictor
        jac_valid_ = false;
        for (int i = 0; i < ndof_; ++i) {
            const double a = (acc_[i] - am_ * pacc_[i]) / (1.0 - am_);
            d_[i] = fixed_[i] ? 0.0 : h * vel_[i] + h * h * ((0.5 - beta_) * pacc_[i] + beta_ * a);
        }
    }
    jac_valid_ = false;
    return false;
}

void Rod::normalise_quaternions() {
    for (int j = 0; j < nl_; ++j) {
        double* q = &q_[4 * j];
        const double nq = 1.0 / std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        for (int k = 0; k < 4; ++k) q[k] *= nq;
    }
}

// After a step: diagnostics, energy bookkeeping (trapezoid on the external and dissipated
// power between the old and the new state) and the unwrapped bit angle.
void Rod::finish_step(double p_ext_old, double p_diss_old) {
    forces(x_.data(), q_.data(), vel_.data(), t_, phi_top_, f_.data(), true);
    ext_work_ += 0.5 * h_ * (p_ext_old + rec_power_ext_);
    dissipated_ += 0.5 * h_ * (p_diss_old + rec_power_diss_);
    bit_angle_ = unwrap_to(twist_angle(&q_[4 * n_]), bit_angle_);
}

void Rod::accept_implicit() {
    const double pe0 = rec_power_ext_, pd0 = rec_power_diss_;
    x_.swap(xt_);
    q_.swap(qt_);
    vel_.swap(velt_);
    acc_.swap(acct_);
    pacc_.swap(pacct_);
    normalise_quaternions();
    phi_top_ = phit_;
    t_ += h_;
    finish_step(pe0, pd0);
}

// Explicit reference integrator: position Verlet (drift-kick-drift), fixed step.
// Velocity-dependent forces use the start-of-step velocities.
void Rod::explicit_step(double h) {
    h_ = h;
    const double pe0 = rec_power_ext_, pd0 = rec_power_diss_;
    for (int i = 0; i <= n_; ++i)
        for (int k = 0; k < 3; ++k) xt_[3 * i + k] = x_[3 * i + k] + 0.5 * h * vel_[6 * i + k];
    for (int j = 0; j < nl_; ++j)
        quat_left_exp(0.5 * h * v3(&vel_[6 * j + 3]), &q_[4 * j], &qt_[4 * j]);
    const double phih = phi_top_ + 0.5 * h * vel_[5];
    forces(xt_.data(), qt_.data(), vel_.data(), t_ + 0.5 * h, phih, f_.data(), false);
    for (int i = 0; i <= n_; ++i)
        for (int k = 0; k < 3; ++k)
            if (!fixed_[6 * i + k]) vel_[6 * i + k] += h * f_[6 * i + k] / node_mass_[i];
    for (int j = 0; j < nl_; ++j) {
        double a[3];
        angular_acceleration(j, a);
        const V3 dw{a[0], a[1], a[2]};
        double* wv = &vel_[6 * j + 3];
        if (!fixed_[6 * j + 3]) wv[0] += h * dw.x;
        if (!fixed_[6 * j + 4]) wv[1] += h * dw.y;
        if (!fixed_[6 * j + 5]) wv[2] += h * dw.z;
    }
    for (int i = 0; i <= n_; ++i)
        for (int k = 0; k < 3; ++k) x_[3 * i + k] = xt_[3 * i + k] + 0.5 * h * vel_[6 * i + k];
    for (int j = 0; j < nl_; ++j)
        quat_left_exp(0.5 * h * v3(&vel_[6 * j + 3]), &qt_[4 * j], &q_[4 * j]);
    normalise_quaternions();
    phi_top_ = phih + 0.5 * h * vel_[5];
    t_ += h;
    finish_step(pe0, pd0);
}

void Rod::channels_now(double* ch) const {
    ch[CH_BIT_SPEED] = vel_[6 * n_ + 5];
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
    double rmax = 0.0;
    for (int i = 0; i <= n_; ++i) rmax = std::max(rmax, std::hypot(x_[3 * i], x_[3 * i + 1]));
    ch[CH_MAX_RADIAL] = rmax;
    // energies
    double ke = 0.0, pe = 0.0;
    for (int i = 0; i <= n_; ++i) {
        const V3 v = v3(&vel_[6 * i]);
        ke += 0.5 * node_mass_[i] * dot(v, v);
        pe -= node_mass_[i] * c_.gravity * x_[3 * i + 2];
        const double rr = std::hypot(x_[3 * i], x_[3 * i + 1]);
        if (rr > node_clearance_[i]) {
            const double pen = rr - node_clearance_[i];
            pe += 0.5 * c_.wall_stiffness * node_len_[i] * pen * pen;
        }
    }
    for (size_t k = 0; k < stab_node_.size(); ++k) {
        const int i = stab_node_[k];
        const double rr = std::hypot(x_[3 * i], x_[3 * i + 1]);
        if (rr > stab_clearance_[k]) {
            const double pen = rr - stab_clearance_[k];
            pe += 0.5 * stab_stiffness_[k] * pen * pen;
        }
    }
    for (int j = 0; j < nl_; ++j) {
        const V3 w = v3(&vel_[6 * j + 3]);
        ke += 0.5 * dot(w, inertia_apply(&rot_[9 * j], &link_inertia_[3 * j], w));
    }
    for (int e = 0; e < n_; ++e) {
        const V3 dx = v3(&x_[3 * (e + 1)]) - v3(&x_[3 * e]);
        const double h = elem_len_[e];
        V3 sig = (1.0 / h) * mul_t(&rot_[9 * (e + 1)], dx);
        sig.z -= 1.0;
        pe += 0.5 * h *
              (shear_stiff_[e] * (sig.x * sig.x + sig.y * sig.y) + axial_stiff_[e] * sig.z * sig.z);
    }
    for (int k = 0; k < n_; ++k) {
        const V3 th = quat_rel_log(&q_[4 * k], &q_[4 * (k + 1)]);
        pe += 0.5 / joint_len_[k] *
              (bend_stiff_[k] * (th.x * th.x + th.y * th.y) + twist_stiff_[k] * th.z * th.z);
    }
    const double zb = x_[3 * n_ + 2];
    if (zb > z_rock_) pe += 0.5 * c_.rock_stiffness * (zb - z_rock_) * (zb - z_rock_);
    if (!c_.top_axial_fixed) pe += hook_load_ * x_[2];
    ch[CH_KINETIC_ENERGY] = ke;
    ch[CH_POTENTIAL_ENERGY] = pe;
    ch[CH_EXTERNAL_WORK] = ext_work_;
    ch[CH_DISSIPATED] = dissipated_;
    for (int m = 0; m < n_monitor_; ++m) {
        const int i = mon_nodes_[m];
        const double w = mon_w_[m];
        const int j = std::min(i + 1, n_);
        ch[N_SCALAR_CHANNELS + 2 * m] = (1.0 - w) * x_[3 * i] + w * x_[3 * j];
        ch[N_SCALAR_CHANNELS + 2 * m + 1] = (1.0 - w) * x_[3 * i + 1] + w * x_[3 * j + 1];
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
    auto fail = [&](int index, int status) {
        fail_index_ = index;
        fail_time_ = t_;
        return status;
    };
    for (int i = 0; i <= n_; ++i) {
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(x_[3 * i + k]) || !std::isfinite(vel_[6 * i + k]))
                return fail(i, STATUS_NONFINITE);
        if (std::hypot(x_[3 * i], x_[3 * i + 1]) > 10.0 * node_clearance_[i])
            return fail(i, STATUS_DIVERGED);
    }
    for (int j = 0; j < nl_; ++j)
        for (int k = 0; k < 3; ++k)
            if (!std::isfinite(vel_[6 * j + 3 + k])) return fail(std::min(j, n_), STATUS_NONFINITE);
    for (int e = 0; e < n_; ++e) {
        const double len = norm(v3(&x_[3 * (e + 1)]) - v3(&x_[3 * e]));
        if (len > 1.1 * elem_len_[e] || len < 0.9 * elem_len_[e]) return fail(e, STATUS_DIVERGED);
    }
    return STATUS_RUNNING;
}

int Rod::advance(double t_stop, int64_t max_attempts) {
    if (!out_) return STATUS_OK;
    const double t_final = out_times_[n_out_ - 1];
    t_stop = std::min(t_stop, t_final);
    if (out_next_ == 0 && t_ == 0.0) {
        forces(x_.data(), q_.data(), vel_.data(), t_, phi_top_, f_.data(), true);
        channels_now(ch_prev_.data());
        record_outputs(t_, ch_prev_.data(), t_, ch_prev_.data());
    }
    const int64_t attempts0 = counters_.steps + counters_.rejected;
    while (t_ < t_stop - 1e-12 && out_next_ < n_out_) {
        if (max_attempts >= 0 && counters_.steps + counters_.rejected - attempts0 >= max_attempts)
            return STATUS_PAUSED;
        const double t_old = t_;
        if (c_.integrator == 1) {
            explicit_step(c_.dt_explicit);
            ++counters_.steps;
        } else {
            double h = std::min({h_, c_.dt_max, h_cap_});
            double err = 0.0;
            while (true) {
                const bool ok = implicit_step(h, &err);
                if (ok && err <= 1.0) break;
                ++counters_.rejected;
                // Newton failed at this size: remember it, so growth stops short of it
                if (!ok) h_cap_ = 0.7 * h;
                const double fac = ok ? std::max(0.2, 0.9 * std::pow(err, -1.0 / 3.0)) : 0.25;
                h *= fac;
                if (h < c_.dt_min) {
                    fail_time_ = t_;
                    fail_index_ = -1;
                    h_ = h;
                    return STATUS_STEP_TOO_SMALL;
                }
            }
            accept_implicit();
            ++counters_.steps;
            // next step size, with hysteresis so the Newton matrix can be reused
            const double fac = err > 0.0 ? 0.9 * std::pow(err, -1.0 / 3.0) : 2.0;
            double hn = h;
            if (fac > 1.5) hn = h * std::min(fac, 2.0);
            else if (fac < 1.0) hn = h * std::max(fac, 0.5);
            h_ = std::min(hn, c_.dt_max);
            h_cap_ = std::min(c_.dt_max, h_cap_ * 1.01);  // and creeps back up slowly
        }
        const int st = check_state();
        if (st != STATUS_RUNNING) return st;
        channels_now(ch_new_.data());
        record_outputs(t_old, ch_prev_.data(), t_, ch_new_.data());
        ch_prev_.swap(ch_new_);
    }
    return out_next_ >= n_out_ ? STATUS_OK : STATUS_RUNNING;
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
    bit_angle_ = unwrap_to(twist_angle(&q_[4 * n_]), bit_angle_);
    consistent_acceleration();
}

// Spatial angular acceleration of link j from the torques in f_ and the frames in rot_ (as
// left by the last forces() call): I_s dw = tau - w x I_s w, I_s = R J R^T.
void Rod::angular_acceleration(int j, double* out) const {
    const double* R = &rot_[9 * j];
    const double* jj = &link_inertia_[3 * j];
    const V3 w = v3(&vel_[6 * j + 3]);
    const V3 rhs = v3(&f_[6 * j + 3]) - cross(w, inertia_apply(R, jj, w));
    V3 b = mul_t(R, rhs);
    b = {b.x / jj[0], b.y / jj[1], b.z / jj[2]};
    put(out, mul(R, b));
}

// M acc = f(x, q, vel) at the current state; resets the generalized-alpha history.
void Rod::consistent_acceleration() {
    forces(x_.data(), q_.data(), vel_.data(), t_, phi_top_, f_.data(), true);
    for (int i = 0; i <= n_; ++i)
        for (int k = 0; k < 3; ++k)
            acc_[6 * i + k] = fixed_[6 * i + k] ? 0.0 : f_[6 * i + k] / node_mass_[i];
    for (int j = 0; j < nl_; ++j) {
        angular_acceleration(j, &acc_[6 * j + 3]);
        for (int k = 3; k < 6; ++k)
            if (fixed_[6 * j + k]) acc_[6 * j + k] = 0.0;
    }
    pacc_ = acc_;
    jac_valid_ = false;
}

}  // namespace uqdrill
