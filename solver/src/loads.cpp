// The loads of the drill-string model, one function each (see rod.hpp for the discretisation).
//
// Every load adds its generalised force (lab frame: f[6i..6i+2] force on node i,
// f[6j+3..6j+5] torque on link j) to f and, when a tangent is requested, its derivatives to
// the two block-tridiagonal tangent matrices of the Newton step:
//   stiffness_ = -df/d(x, phi)  (node displacements, spatial rotations of the links)
//   damping_   = -df/d(v, w)    (node velocities, spatial angular velocities)
// The integrator (integrator.cpp) combines them with the inertia into the Newton matrix.
#include <algorithm>
#include <cmath>

#include "rod.hpp"
#include "simd.hpp"
#include "so3.hpp"

namespace uqdrill {

namespace {

// A(row block rb, offset ro; column block cb, offset co) += s m (3x3), for |rb - cb| <= 1
inline void add_block3(BlockTridiagonal& A, int rb, int ro, int cb, int co, const M3& m,
                       double s = 1.0) {
    double* blk = A.block(rb, cb);
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) blk[(ro + i) * 6 + co + j] += s * m(i, j);
}
inline void add_entry(BlockTridiagonal& A, int rb, int ri, int cb, int ci, double v) {
    A.block(rb, cb)[ri * 6 + ci] += v;
}

constexpr int kT = 0;  // offset of the translational (node) part of a block
constexpr int kR = 3;  // offset of the rotational (link) part of a block

}  // namespace

// Generalised forces at (x, q, vel, t, phi_top): all loads; inertial terms are not included.
// With record = true the diagnostics are stored; with tangent = true the tangent matrices
// are assembled as well. The element frames are left in rot_.
void Rod::forces(const double* x, const double* q, const double* vel, double t, double phi_top,
                 double* f, bool record, bool tangent) {
    std::fill(f, f + ndof_, 0.0);
    if (tangent) {
        stiffness_.set_zero();
        damping_.set_zero();
    }
    frames(q);
    load_elastic_elements(x, f, tangent);
    load_elastic_joints(q, f, tangent);
    LoadPowers p;
    non_elastic_loads(x, vel, t, phi_top, f, record, tangent, &p);
}

// The frames of the links (rot_) from their quaternions q: quat_to_mat, two links at a time
// (simd.hpp).
void Rod::frames(const double* q) {
    int j = 0;
    for (; j + 1 < nl_; j += 2) {
        const double* a = &q[4 * j];
        const v2d w{a[0], a[4]}, qx{a[1], a[5]}, qy{a[2], a[6]}, qz{a[3], a[7]};
        const v2d one = splat2(1.0), two = splat2(2.0);
        const v2d r[9] = {one - two * (qy * qy + qz * qz), two * (qx * qy - w * qz),
                          two * (qx * qz + w * qy),        two * (qx * qy + w * qz),
                          one - two * (qx * qx + qz * qz), two * (qy * qz - w * qx),
                          two * (qx * qz - w * qy),        two * (qy * qz + w * qx),
                          one - two * (qx * qx + qy * qy)};
        double* R = &rot_[9 * j];
        for (int k = 0; k < 9; ++k) {
            R[k] = r[k][0];
            R[9 + k] = r[k][1];
        }
    }
    for (; j < nl_; ++j) quat_to_mat(&q[4 * j], &rot_[9 * j]);
}

// The loads other than the rod's elasticity, and the powers and diagnostics they give.
void Rod::non_elastic_loads(const double* x, const double* vel, double t, double phi_top,
                            double* f, bool record, bool tangent, LoadPowers* p) {
    load_gravity(f);
    load_mud_damping(vel, f, tangent, record ? p : nullptr);  // its power only when recorded
    load_wall_contact(x, vel, f, record, tangent, p);
    load_top_drive(x, vel, t, phi_top, f, tangent, p);
    const double fc = load_rock_contact(x, f, tangent);
    if (pin_spring_) load_bit_pin(x, f, tangent);
    load_bit_torque(vel, fc, f, tangent, p);
    if (record) {
        rec_top_torque_ = p->top_torque;
        rec_tob_ = p->bit_torque;
        rec_bit_force_ = fc;
        rec_rop_ = p->rop;
        rec_wall_force_ = p->wall_force;
        rec_power_ext_ = p->external;
        rec_power_diss_ = p->dissipated;
        rec_servo_force_ = p->servo_force;
    }
}

// Elastic rod, shear and extension of element e (link e + 1, frame R): strain
// sigma = R^T dx / l_e - e3, internal force n = R diag(GA, GA, EA) sigma (lab), pulling node e
// towards node e + 1, and the torque dx x n on the element.
void Rod::load_elastic_elements(const double* x, double* f, bool tangent) {
    for (int e = 0; e < n_; ++e) {
        // without the tangent, two elements at a time (the same operations lane by lane)
        if (!tangent && e + 1 < n_) {
            element_forces_pair(e, x, f);
            ++e;
            continue;
        }
        const double* R = &rot_[9 * (e + 1)];
        const double len = elem_len_[e];
        const V3 dx = v3(&x[3 * (e + 1)]) - v3(&x[3 * e]);
        V3 sig = (1.0 / len) * mul_t(R, dx);
        sig.z -= 1.0;
        const double ga = shear_stiff_[e];
        const V3 nl = mul(R, V3{ga * sig.x, ga * sig.y, axial_stiff_[e] * sig.z});
        add(&f[6 * e], nl);
        sub(&f[6 * (e + 1)], nl);
        add(&f[6 * (e + 1) + 3], cross(dx, nl));
        if (!tangent) continue;
        // dn = Kn d(dx) + Pn dphi, Kn = R C R^T / l, Pn = Kn [dx]x - [n]x;
        // d(dx x n) = Tx d(dx) + [dx]x Pn dphi, Tx = [dx]x Kn - [n]x
        const double c[3] = {ga, ga, axial_stiff_[e]};
        const M3 kn = (1.0 / len) * spatial_inertia(R, c);
        const M3 sdx = skew(dx), sn = skew(nl);
        const M3 pn = kn * sdx - sn;
        const M3 tx = sdx * kn - sn;
        const M3 tp = sdx * pn;
        BlockTridiagonal& K = stiffness_;
        add_block3(K, e, kT, e, kT, kn);
        add_block3(K, e, kT, e + 1, kT, kn, -1.0);
        add_block3(K, e, kT, e + 1, kR, pn, -1.0);
        add_block3(K, e + 1, kT, e, kT, kn, -1.0);
        add_block3(K, e + 1, kT, e + 1, kT, kn);
        add_block3(K, e + 1, kT, e + 1, kR, pn);
        add_block3(K, e + 1, kR, e, kT, tx);
        add_block3(K, e + 1, kR, e + 1, kT, tx, -1.0);
        add_block3(K, e + 1, kR, e + 1, kR, tp, -1.0);
    }
}

// The forces of elements e and e + 1 (as load_elastic_elements, tangent = false), added to
// f in the order of the element loop.
void Rod::element_forces_pair(int e, const double* x, double* f) const {
    const M3x2 R = load_m3x2(&rot_[9 * (e + 1)], 9);
    const V3x2 x0 = load_v3x2(&x[3 * e], 3), x1 = load_v3x2(&x[3 * (e + 1)], 3);
    const V3x2 dx = x1 - x0;
    const v2d il = load2(&inv_elem_len_[e]);  // 1 / h
    V3x2 sig = il * mul_t(R, dx);
    sig.z = sig.z - splat2(1.0);
    const v2d ga{shear_stiff_[e], shear_stiff_[e + 1]};
    const v2d ea{axial_stiff_[e], axial_stiff_[e + 1]};
    const V3x2 nl = mul(R, V3x2{ga * sig.x, ga * sig.y, ea * sig.z});
    const V3x2 tq = cross(dx, nl);
    for (int j = 0; j < 2; ++j) {
        double n[3], t[3];
        lane(nl, j, n);
        lane(tq, j, t);
        add(&f[6 * (e + j)], v3(n));
        sub(&f[6 * (e + j + 1)], v3(n));
        add(&f[6 * (e + j + 1) + 3], v3(t));
    }
}

// Elastic rod, bending and torsion at joint k between links k and k + 1: curvature
// theta = log(R_k^T R_{k+1}) (body), moment m = diag(EI, EI, G Ip) theta / l_k; the torque is
// the exact gradient of the strain energy, R_{k+1} J_r^{-T}(theta) m.
void Rod::load_elastic_joints(const double* q, double* f, bool tangent) {
    for (int k = 0; k < n_; ++k) {
        // without the tangent, four or two joints at a time where they can (simd.hpp)
        if (!tangent && k + 3 < n_ && joint_torque_quad(k, q, f)) {
            k += 3;
            continue;
        }
        if (!tangent && k + 1 < n_ && joint_torque_pair(k, q, f)) {
            ++k;
            continue;
        }
        const V3 th = quat_rel_log(&q[4 * k], &q[4 * (k + 1)]);
        const double bi = bend_per_len_[k], ti = twist_per_len_[k];  // EI / l, G Ip / l
        const V3 m{bi * th.x, bi * th.y, ti * th.z};
        const double s = dot(th, th);
        double c, dc;
        jr_inv_coefficient(s, &c, tangent ? &dc : nullptr);
        const V3 tm = cross(th, m);
        const V3 ttm = cross(th, tm);
        const double* R = &rot_[9 * (k + 1)];
        const V3 tl = mul(R, m - 0.5 * tm + c * ttm);
        add(&f[6 * k + 3], tl);
        sub(&f[6 * (k + 1) + 3], tl);
        if (!tangent) continue;
        // d theta = J_r^{-1}(theta) R^T (dphi_{k+1} - dphi_k); d tl = -[tl]x dphi_{k+1} +
        // R G d theta with G = d/d theta [m - theta x m / 2 + c theta x (theta x m)]
        const M3 B = diag3(bi, bi, ti);
        const M3 sth = skew(th);
        const M3 G = B - 0.5 * (sth * B - skew(m)) +
                     c * (eye3(dot(th, m)) + 2.0 * outer(th, m) - s * B - 2.0 * outer(m, th)) +
                     (2.0 * dc) * outer(ttm, th);
        const M3 Rm = mat3(R);
        const M3 S = Rm * G * jr_inv(th) * transpose(Rm);
        const M3 stl = skew(tl);
        BlockTridiagonal& K = stiffness_;
        add_block3(K, k, kR, k, kR, S);
        add_block3(K, k, kR, k + 1, kR, stl - S);
        add_block3(K, k + 1, kR, k, kR, S, -1.0);
        add_block3(K, k + 1, kR, k + 1, kR, S - stl);
    }
}

namespace {

// The torques of the joints k .. k + L - 1 (L = Lanes<V>::n: 2 or 4), as load_elastic_joints
// computes them (tangent = false), added to f in the order of the joint loop. Every one of
// the relative rotations below 0.2 rad takes the series of quat_rel_log and
// jr_inv_coefficient lane by lane (the scalar code's operations, so its bits); otherwise
// false, with nothing done.
template <class V>
bool joint_torques(int k, const double* q, const double* rot, const double* bend_per_len,
                   const double* twist_per_len, double* f) {
    using L = Lanes<V>;
    constexpr int n = L::n;
    V tx, ty, tz;
    if (!rel_log_lanes(&q[4 * k], &tx, &ty, &tz)) return false;
    const V bi = L::gather(&bend_per_len[k], 1), ti = L::gather(&twist_per_len[k], 1);
    const V mx = bi * tx, my = bi * ty, mz = ti * tz;
    const V s = tx * tx + ty * ty + tz * tz;
    for (int l = 0; l < n; ++l)
        if (!(L::get(s, l) < 0.1)) return false;
    const V c = L::splat(1.0 / 12) + s * (L::splat(1.0 / 720) + s * (L::splat(1.0 / 30240) + s * (L::splat(1.0 / 1209600) + s / L::splat(47900160.0))));
    // tm = th x m, ttm = th x tm, v = m - 0.5 tm + c ttm
    const V tmx = ty * mz - tz * my, tmy = tz * mx - tx * mz, tmz = tx * my - ty * mx;
    const V ttx = ty * tmz - tz * tmy, tty = tz * tmx - tx * tmz, ttz = tx * tmy - ty * tmx;
    const V h = L::splat(0.5);
    const V vx = mx - h * tmx + c * ttx, vy = my - h * tmy + c * tty, vz = mz - h * tmz + c * ttz;
    const double* R = &rot[9 * (k + 1)];  // the frames of links k + 1 .. k + n
    V tl[3];
    for (int r = 0; r < 3; ++r)
        tl[r] = L::gather(R + 3 * r, 9) * vx + L::gather(R + 3 * r + 1, 9) * vy +
                L::gather(R + 3 * r + 2, 9) * vz;
    for (int j = 0; j < n; ++j) {
        const V3 t{L::get(tl[0], j), L::get(tl[1], j), L::get(tl[2], j)};
        add(&f[6 * (k + j) + 3], t);
        sub(&f[6 * (k + j + 1) + 3], t);
    }
    return true;
}

}  // namespace

bool Rod::joint_torque_pair(int k, const double* q, double* f) const {
    return joint_torques<v2d>(k, q, rot_.data(), bend_per_len_.data(), twist_per_len_.data(), f);
}
bool Rod::joint_torque_quad(int k, const double* q, double* f) const {
    return joint_torques<v2dx2>(k, q, rot_.data(), bend_per_len_.data(), twist_per_len_.data(),
                                f);
}

// Gravity on the lumped node masses (z points down).
void Rod::load_gravity(double* f) const {
    for (int i = 0; i <= n_; ++i) f[6 * i + 2] += node_mass_[i] * c_.gravity;
}

// Mud damping: viscous, per unit length, on the node velocities and on the elements' angular
// velocities (its power into p when p is given).
void Rod::load_mud_damping(const double* vel, double* f, bool tangent, LoadPowers* p) {
    if (!tangent) {  // the forces (the same products, one per dof), then the power if asked
        const double dt = c_.damping_translational, dr = c_.damping_rotational;
        {
            const double ct = dt * node_len_[0];
            for (int k = 0; k < 3; ++k) f[k] -= ct * vel[k];
        }
        // block i >= 1: node i (ct) and link i = element i - 1 (cr), three pairs
        for (int i = 1; i <= n_; ++i) {
            const v2d ct = splat2(dt * node_len_[i]), cr = splat2(dr * elem_len_[i - 1]);
            const v2d cm{ct[0], cr[0]};
            double* fi = &f[6 * i];
            const double* vi = &vel[6 * i];
            store2a(fi, load2a(fi) - ct * load2a(vi));
            store2a(fi + 2, load2a(fi + 2) - cm * load2a(vi + 2));
            store2a(fi + 4, load2a(fi + 4) - cr * load2a(vi + 4));
        }
        if (p) {  // the sum of the loop below, term by term
            double dis = p->dissipated;
            for (int i = 0; i <= n_; ++i) {
                const V3 v = v3(&vel[6 * i]);
                dis += c_.damping_translational * node_len_[i] * dot(v, v);
            }
            for (int e = 0; e < n_; ++e) {
                const V3 w = v3(&vel[6 * (e + 1) + 3]);
                dis += c_.damping_rotational * elem_len_[e] * dot(w, w);
            }
            p->dissipated = dis;
        }
        return;
    }
    for (int i = 0; i <= n_; ++i) {
        const V3 v = v3(&vel[6 * i]);
        const double ct = c_.damping_translational * node_len_[i];
        sub(&f[6 * i], ct * v);
        if (p) p->dissipated += ct * dot(v, v);
        if (tangent) add_block3(damping_, i, kT, i, kT, eye3(ct));
    }
    for (int e = 0; e < n_; ++e) {
        const V3 w = v3(&vel[6 * (e + 1) + 3]);
        const double cr = c_.damping_rotational * elem_len_[e];
        sub(&f[6 * (e + 1) + 3], cr * w);
        if (p) p->dissipated += cr * dot(w, w);
        if (tangent) add_block3(damping_, e + 1, kR, e + 1, kR, eye3(cr));
    }
}

// Borehole wall contact and friction on every node (stiffness per unit length, clearance of
// the node), and the stabilisers' concentrated ring contacts.
void Rod::load_wall_contact(const double* x, const double* vel, double* f, bool record,
                            bool tangent, LoadPowers* p) {
    for (int i = 0; i <= n_; ++i) {
        // in the vertical hole the offset is (x, y, 0): a node well inside its clearance is
        // open (radial_contact would note that and add nothing), without the offset's search
        if (vertical_axis_ &&
            x[3 * i] * x[3 * i] + x[3 * i + 1] * x[3 * i + 1] < node_open_r2_[i]) {
            contact_[i] = 0;
            continue;
        }
        p->wall_force += radial_contact(i, i, c_.wall_stiffness * node_len_[i],
                                        node_clearance_[i], node_radius_[i], x, vel, f, record,
                                        tangent, p);
    }
    for (size_t k = 0; k < stab_node_.size(); ++k)
        p->wall_force += radial_contact(n_ + 1 + static_cast<int>(k), stab_node_[k],
                                        stab_stiffness_[k], stab_clearance_[k], stab_radius_[k],
                                        x, vel, f, record, tangent, p);
}

// Regularised Coulomb friction of a contact: the friction force on the node and the torque it
// exerts about the node (to be shared by the adjacent elements), from the node's radial offset
// d from the hole's axis, velocity v and the mean angular velocity wm of the adjacent
// elements. It opposes the sliding velocity of the contact point, axial (drag) and
// circumferential (torque) parts alike.
void Rod::contact_friction(double k, double clearance, double radius, const V3& d,
                           const V3& v, const V3& wm, V3* ff, V3* tq, V3* vc_out) const {
    const double rr = std::sqrt(dot(d, d));
    const double fn = k * (rr - clearance);
    const V3 nrm{d.x / rr, d.y / rr, d.z / rr};
    // contact point velocity: node velocity without its normal part plus the pipe's surface
    // speed (so the friction power is exactly -ff . vc)
    const V3 vc = v - dot(v, nrm) * nrm + cross(wm, radius * nrm);
    const double reg = c_.friction_regularisation;
    const double sp = std::sqrt(dot(vc, vc) + reg * reg);
    *ff = (-c_.wall_friction * fn / sp) * vc;
    *tq = cross(radius * nrm, *ff);
    if (vc_out) *vc_out = vc;
}

// Tangent of a closed radial penalty contact at offset d across the axis t: -d(-fn n)/dx =
// k n n^T + fn / r (P - n n^T), P = I - t t^T the projector across the axis (the coupling
// through the foot's motion, relative size |d| kappa, is left out of the matrix).
M3 Rod::contact_penalty_tangent(double k, double clearance, const V3& d, const V3& t) const {
    const double rr = std::sqrt(dot(d, d));
    const V3 nrm{d.x / rr, d.y / rr, d.z / rr};
    const M3 nn = outer(nrm, nrm);
    return k * nn + (k * (rr - clearance) / rr) * ((eye3() - outer(t, t)) - nn);
}

// Radial penalty contact (stiffness k, N/m) of node i outside `clearance`, with Coulomb
// friction at lever arm `radius`; adds to f (and the tangent), returns the normal force and
// notes in contact_[slot] whether it is closed.
double Rod::radial_contact(int slot, int i, double k, double clearance, double radius,
                           const double* x, const double* vel, double* f, bool record,
                           bool tangent, LoadPowers* p) {
    V3 ax;
    const V3 d = centreline_offset(i, v3(&x[3 * i]), &ax);
    const double rr = std::sqrt(dot(d, d));
    contact_[slot] = rr > clearance;
    put(&contact_geom_[6 * slot], d);
    put(&contact_geom_[6 * slot + 3], ax);
    if (!contact_[slot]) return 0.0;
    const double pen = rr - clearance;
    const double fn = k * pen;
    const V3 nrm{d.x / rr, d.y / rr, d.z / rr};
    sub(&f[6 * i], fn * nrm);
    if (record) max_penetration_ = std::max(max_penetration_, pen);
    if (tangent) {
        const M3 kc = contact_penalty_tangent(k, clearance, d, ax);
        add_block3(stiffness_, i, kT, i, kT, kc);
        std::copy(kc.m, kc.m + 9, &contact_tangent_[9 * slot]);
    }
    if (!(c_.wall_friction > 0.0)) return fn;
    // adjacent elements: i - 1 (link i) and i (link i + 1)
    const bool up = i > 0, down = i < n_;
    const int ne = (up ? 1 : 0) + (down ? 1 : 0);
    auto mean_w = [&](const double* vv) {
        V3 wm{0.0, 0.0, 0.0};
        if (up) wm = wm + v3(&vv[6 * i + 3]);
        if (down) wm = wm + v3(&vv[6 * (i + 1) + 3]);
        return (1.0 / ne) * wm;
    };
    const V3 v = v3(&vel[6 * i]);
    const V3 wm = mean_w(vel);
    V3 ff, tq, vc;
    contact_friction(k, clearance, radius, d, v, wm, &ff, &tq, &vc);
    add(&f[6 * i], ff);
    if (up) add(&f[6 * i + 3], (1.0 / ne) * tq);
    if (down) add(&f[6 * (i + 1) + 3], (1.0 / ne) * tq);
    p->dissipated -= dot(ff, vc);
    if (!tangent) return fn;
    // The friction law's derivatives by central differences of this closed-form local
    // function (steps well inside its regularisation and curvature scales).
    const double hv = 1e-4 * c_.friction_regularisation;
    const double hp = 1e-7 * std::max(rr, 1e-3);
    // the offset moves with the node across the axis: d(d) = P dx, P = I - t t^T
    const M3 proj = eye3() - outer(ax, ax);
    for (int col = 0; col < 9; ++col) {
        // columns: x, y, z (stiffness), vx, vy, vz (damping, node), wx, wy, wz (mean w)
        V3 fp, tp, fm, tm;
        const double hs = col < 3 ? hp : hv;
        V3 pcol{0.0, 0.0, 0.0};
        if (col < 3) {
            pcol = V3{proj.m[col], proj.m[3 + col], proj.m[6 + col]};
            if (pcol.x == 0.0 && pcol.y == 0.0 && pcol.z == 0.0) continue;  // along the axis
        }
        auto eval = [&](double sgn, V3* fo, V3* to) {
            V3 dd = d, vv = v, ww = wm;
            const double dlt = sgn * hs;
            if (col < 3) dd = dd + dlt * pcol;
            else if (col < 6) (col == 3 ? vv.x : col == 4 ? vv.y : vv.z) += dlt;
            else (col == 6 ? ww.x : col == 7 ? ww.y : ww.z) += dlt;
            contact_friction(k, clearance, radius, dd, vv, ww, fo, to, nullptr);
        };
        eval(1.0, &fp, &tp);
        eval(-1.0, &fm, &tm);
        const V3 df = (-0.5 / hs) * (fp - fm);  // minus the derivative
        const V3 dt = (-0.5 / hs) * (tp - tm);
        const double dfa[3] = {df.x, df.y, df.z}, dta[3] = {dt.x, dt.y, dt.z};
        for (int r = 0; r < 3; ++r) {
            if (col < 6) {
                BlockTridiagonal& A = col < 3 ? stiffness_ : damping_;
                const int cc = col < 3 ? col : col - 3;
                add_entry(A, i, kT + r, i, kT + cc, dfa[r]);
                if (up) add_entry(A, i, kR + r, i, kT + cc, dta[r] / ne);
                if (down) add_entry(A, i + 1, kR + r, i, kT + cc, dta[r] / ne);
            } else {
                // d/dw of link i and of link i + 1 are each 1/ne of d/d(mean w)
                const int cc = kR + col - 6;
                for (int lk = 0; lk < 2; ++lk) {
                    if ((lk == 0 && !up) || (lk == 1 && !down)) continue;
                    const int cb = i + lk;
                    add_entry(damping_, i, kT + r, cb, cc, dfa[r] / ne);
                    if (up) add_entry(damping_, i, kR + r, cb, cc, dta[r] / (ne * ne));
                    if (down) add_entry(damping_, i + 1, kR + r, cb, cc, dta[r] / (ne * ne));
                }
            }
        }
    }
    return fn;
}

// Top drive: PI speed controller about z (paper eq. 8) and, if its height is free, the
// constant hook load, or the height servo: a critically damped spring pulling the top drive
// towards the height z(0) + v t moving at the set axial speed v (pick-up v < 0, slack-off
// v > 0), whose upward force is then the hook load (an external force: its power is work).
void Rod::load_top_drive(const double* x, const double* vel, double t, double phi_top,
                         double* f, bool tangent, LoadPowers* p) {
    const double om_top = vel[5];
    const double torque =
        c_.kp * (c_.omega_target - om_top) + c_.ki * (c_.omega_target * t - phi_top);
    f[5] += torque;
    p->top_torque = torque;
    p->external += torque * om_top;
    if (c_.top_servo_stiffness > 0.0) {
        const double z_ref = servo_z0_ + c_.top_axial_speed * t;
        const double up = c_.top_servo_stiffness * (x[2] - z_ref) + servo_damping_ * vel[2];
        f[2] -= up;
        p->servo_force = up;
        p->external -= up * vel[2];
        if (tangent) {
            add_entry(stiffness_, 0, 2, 0, 2, c_.top_servo_stiffness);
            add_entry(damping_, 0, 2, 0, 2, servo_damping_);
        }
    } else if (!c_.top_axial_fixed) {
        f[2] -= hook_load_;
    }
    if (tangent) {
        add_entry(damping_, 0, 5, 0, 5, c_.kp);
        add_entry(stiffness_, 0, 5, 0, 5, c_.ki);  // phi_top moves with the spin increment
    }
}

// Rock contact: a one-sided spring on the bit node along the hole's axis t at the bit,
// beyond the rock surface x . t = z_rock_ (in a vertical hole: the depth z).
double Rod::load_rock_contact(const double* x, double* f, bool tangent) {
    const V3& t = t_bit_;
    if (relax_wob_) {  // relax_static at a fixed height: the rock pushes with the WOB
        contact_.back() = 1;
        sub(&f[6 * n_], c_.wob * t);
        return c_.wob;
    }
    const double zb = dot(v3(&x[3 * n_]), t);
    const bool contact = zb > z_rock_;
    contact_.back() = contact;
    const double fc = contact ? c_.rock_stiffness * (zb - z_rock_) : 0.0;
    sub(&f[6 * n_], fc * t);
    if (tangent && contact) {
        const double ta[3] = {t.x, t.y, t.z};
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
                if (ta[a] != 0.0 && ta[b] != 0.0)
                    add_entry(stiffness_, n_, a, n_, b, c_.rock_stiffness * ta[a] * ta[b]);
    }
    return fc;
}

// A pinned bit in a hole whose axis at the bit is not z: a stiff spring (the rock stiffness)
// pulls the bit node onto the axis, across it (the fixed-dof mask pins x and y otherwise).
void Rod::load_bit_pin(const double* x, double* f, bool tangent) {
    V3 ax;
    const V3 d = centreline_offset(n_, v3(&x[3 * n_]), &ax);
    sub(&f[6 * n_], c_.rock_stiffness * d);
    if (tangent) add_block3(stiffness_, n_, kT, n_, kT, c_.rock_stiffness * (eye3() - outer(ax, ax)));
}

// Tucker-Wang torque on bit (paper eq. 9) and the rate of penetration, as functions of the
// bit speed w and the axial force F: T = (-a1 + a2 F) a4 w^3 / s^4 + a3 a4 w^3 / s^3 + a5 w / s,
// s = sqrt(w^2 + eps^2). Also its partial derivatives dT/dw and dT/dF when asked.
double Rod::tucker_wang(double w, double F, double* rop, double* dtdw, double* dtdf) const {
    const double e2 = c_.epsilon * c_.epsilon;
    const double s2 = w * w + e2;
    const double s = std::sqrt(s2);
    const double Z = w / s;
    if (rop) *rop = Z * Z * (-c_.a1 + c_.a2 * F) + Z * c_.a3 * w;
    const double w2 = w * w, w3 = w2 * w;
    const double s4 = s2 * s2;
    const double lin = -c_.a1 + c_.a2 * F;
    if (dtdw) {
        *dtdw = lin * c_.a4 * w2 * (3.0 * s2 - 4.0 * w2) / (s4 * s2) +
                3.0 * c_.a3 * c_.a4 * w2 * e2 / (s4 * s) + c_.a5 * e2 / (s2 * s);
    }
    if (dtdf) *dtdf = c_.a2 * c_.a4 * w3 / s4;
    return lin * c_.a4 * w3 / s4 + c_.a3 * c_.a4 * w3 / (s2 * s) + c_.a5 * Z;
}

// Bit-rock interaction: the Tucker-Wang torque is the rock's reaction about the hole axis
// (lab z) on the bit (the last link), a function of the bit's spin about that axis and of the
// rock contact force fc (or the constant WOB).
void Rod::load_bit_torque(const double* vel, double fc, double* f, bool tangent,
                          LoadPowers* p) {
    const V3& t = t_bit_;
    const double om_bit = dot(v3(&vel[6 * n_ + 3]), t);
    const double fbit = c_.force_from_contact ? fc : c_.wob;
    double rop = 0.0, dtdw = 0.0, dtdf = 0.0;
    const double tob =
        tucker_wang(om_bit, fbit, &rop, tangent ? &dtdw : nullptr, tangent ? &dtdf : nullptr);
    sub(&f[6 * n_ + 3], tob * t);
    p->bit_torque = tob;
    p->rop = rop;
    p->external -= tob * om_bit;
    if (tangent) {
        // d(tob t)/dw = dtdw t t^T, d(tob t)/dx = dtdf k t t^T (entries of a zero component
        // left out, so that the vertical hole assembles exactly the entries it always did)
        const double ta[3] = {t.x, t.y, t.z};
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) {
                if (ta[a] == 0.0 || ta[b] == 0.0) continue;
                add_entry(damping_, n_, kR + a, n_, kR + b, dtdw * ta[a] * ta[b]);
                if (c_.force_from_contact && fc > 0.0)
                    add_entry(stiffness_, n_, kR + a, n_, kT + b,
                              dtdf * c_.rock_stiffness * ta[a] * ta[b]);
            }
    }
}

}  // namespace uqdrill
