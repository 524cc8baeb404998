// Time integration of the rod (see solver/README.md for the method):
// - generalized-alpha on the Lie group R^3 x SO(3) per node/link (Bruls, Cardona & Arnold
//   2012) with spatial rotation increments R_{n+1} = exp(d) R_n;
// - Newton on the step increments d, with the Newton matrix assembled from the loads'
//   analytic tangents (loads.cpp) and the inertia, or by finite differences (verification);
// - step control on a Zienkiewicz-Xie type local error estimate;
// - an explicit reference integrator (position Verlet) used to verify the implicit one.
#include <algorithm>
#include <cmath>

#include "rod.hpp"
#include "simd.hpp"
#include "so3.hpp"

namespace uqdrill {

namespace {

// quat_left_exp (so3.hpp) of L = Lanes<V>::n links at once (2 or 4), the same operations
// lane by lane (simd.hpp): out_j = exp(th_j) (x) q_j for j = 0 .. L - 1, with th_j at
// d + 6 j and q_j at q + 4 j. Every rotation below 1 rad takes the series; otherwise each
// link goes through quat_left_exp.
template <class V>
inline void quat_left_exp_lanes(const double* d, const double* q, double* out) {
    using L = Lanes<V>;
    constexpr int n = L::n;
    const V tx = L::gather(d, 6), ty = L::gather(d + 1, 6), tz = L::gather(d + 2, 6);
    const V a2 = tx * tx + ty * ty + tz * tz;
    bool series = true;
    for (int l = 0; l < n; ++l) series = series && L::get(a2, l) < 1.0;
    if (!series) {
        for (int l = 0; l < n; ++l) quat_left_exp(v3(d + 6 * l), q + 4 * l, out + 4 * l);
        return;
    }
    const V x = L::splat(0.25) * a2, one = L::splat(1.0);
    const V c = one + x * (L::splat(-1.0 / 2) + x * (L::splat(1.0 / 24) + x * (L::splat(-1.0 / 720) + x * (L::splat(1.0 / 40320) + x * (L::splat(-1.0 / 3628800) + x * (L::splat(1.0 / 479001600) + x * (L::splat(-1.0 / 87178291200.0) + x / L::splat(20922789888000.0))))))));
    const V sn = L::splat(0.5) * (one + x * (L::splat(-1.0 / 6) + x * (L::splat(1.0 / 120) + x * (L::splat(-1.0 / 5040) + x * (L::splat(1.0 / 362880) + x * (L::splat(-1.0 / 39916800) + x * (L::splat(1.0 / 6227020800.0) + x * (L::splat(-1.0 / 1307674368000.0) + x / L::splat(355687428096000.0)))))))));
    const V pw = c, px = sn * tx, py = sn * ty, pz = sn * tz;
    const V w = L::gather(q, 4), qx = L::gather(q + 1, 4), qy = L::gather(q + 2, 4),
            qz = L::gather(q + 3, 4);
    const V o0 = pw * w - px * qx - py * qy - pz * qz;
    const V o1 = pw * qx + px * w + py * qz - pz * qy;
    const V o2 = pw * qy - px * qz + py * w + pz * qx;
    const V o3 = pw * qz + px * qy - py * qx + pz * w;
    for (int j = 0; j < n; ++j) {
        out[4 * j] = L::get(o0, j);
        out[4 * j + 1] = L::get(o1, j);
        out[4 * j + 2] = L::get(o2, j);
        out[4 * j + 3] = L::get(o3, j);
    }
}

}  // namespace

// Trial state of the step from its increments d: generalized-alpha acceleration a (pacct_),
// velocities, true accelerations, positions and orientations.
void Rod::configure_from_increment(const double* d) {
    const double dt = dt_;
    double ib[6], cd[6], cg1[6], cg[6], cam[6], cpm[6], caf[6];
    for (int k = 0; k < 6; ++k) {
        const double iaf = 1.0 / (1.0 - af_[k]);
        ib[k] = 1.0 / (dt * dt * beta_[k]);
        cd[k] = dt * dt * (0.5 - beta_[k]);
        cg1[k] = dt * (1.0 - gamma_[k]);
        cg[k] = dt * gamma_[k];
        cam[k] = (1.0 - am_[k]) * iaf;
        cpm[k] = am_[k] * iaf;
        caf[k] = af_[k] * iaf;
    }
    // the same expressions per dof, two components at a time (simd.hpp)
    v2d vib[3], vcd[3], vcg1[3], vcg[3], vcam[3], vcpm[3], vcaf[3];
    for (int p = 0; p < 3; ++p) {
        vib[p] = v2d{ib[2 * p], ib[2 * p + 1]};
        vcd[p] = v2d{cd[2 * p], cd[2 * p + 1]};
        vcg1[p] = v2d{cg1[2 * p], cg1[2 * p + 1]};
        vcg[p] = v2d{cg[2 * p], cg[2 * p + 1]};
        vcam[p] = v2d{cam[2 * p], cam[2 * p + 1]};
        vcpm[p] = v2d{cpm[2 * p], cpm[2 * p + 1]};
        vcaf[p] = v2d{caf[2 * p], caf[2 * p + 1]};
    }
    const v2d vdt = splat2(dt);
    const double* __restrict vel = vel_.data();
    const double* __restrict pacc = pacc_.data();
    const double* __restrict acc = acc_.data();
    double* __restrict pacct = pacct_.data();
    double* __restrict velt = velt_.data();
    double* __restrict acct = acct_.data();
    for (int b = 0; b < nb_; ++b) {
        for (int p = 0; p < 3; ++p) {
            const int i = 6 * b + 2 * p;
            const v2d v = load2a(vel + i), pa = load2a(pacc + i);
            const v2d a = (load2a(d + i) - vdt * v - vcd[p] * pa) * vib[p];
            store2a(pacct + i, a);
            store2a(velt + i, v + vcg1[p] * pa + vcg[p] * a);
            store2a(acct + i, vcam[p] * a + vcpm[p] * pa - vcaf[p] * load2a(acc + i));
        }
    }
    const double* __restrict x = x_.data();
    double* __restrict xt = xt_.data();
    for (int i = 0; i <= n_; ++i)
        for (int k = 0; k < 3; ++k) xt[3 * i + k] = x[3 * i + k] + d[6 * i + k];
    int j = 0;
    for (; j + 3 < nl_; j += 4)
        quat_left_exp_lanes<v2dx2>(&d[6 * j + 3], &q_[4 * j], &qt_[4 * j]);
    for (; j + 1 < nl_; j += 2) quat_left_exp_lanes<v2d>(&d[6 * j + 3], &q_[4 * j], &qt_[4 * j]);
    for (; j < nl_; ++j) quat_left_exp(v3(&d[6 * j + 3]), &q_[4 * j], &qt_[4 * j]);
    phit_ = phi_top_ + d[5];
}

// Residual of the implicit step for increments d: r = M acc + w x I w - f (per node / link),
// zero on the fixed dofs. With tangent = true the loads' tangents are assembled too.
void Rod::residual(const double* d, double* r, bool tangent) {
    ++counters_.residuals;
    configure_from_increment(d);
    forces(xt_.data(), qt_.data(), velt_.data(), t_ + dt_, phit_, r, false, tangent);
    for (int i = 0; i <= n_; ++i) {  // the nodes' M acc - f (x, y as a pair)
        double* ri = &r[6 * i];
        const double* ai = &acct_[6 * i];
        store2a(ri, splat2(node_mass_[i]) * load2a(ai) - load2a(ri));
        ri[2] = node_mass_[i] * ai[2] - ri[2];
    }
    // the links' inertia, I a + w x I w with I = R J R^T, two links at a time (simd.hpp)
    int j = 0;
    for (; j + 1 < nl_; j += 2) {
        const M3x2 R = load_m3x2(&rot_[9 * j], 9);
        const double* jj = &link_inertia_[3 * j];
        const v2d j0{jj[0], jj[3]}, j1{jj[1], jj[4]}, j2{jj[2], jj[5]};
        auto apply = [&](const V3x2& a) {  // inertia_apply
            V3x2 b = mul_t(R, a);
            b = {j0 * b.x, j1 * b.y, j2 * b.z};
            return mul(R, b);
        };
        const V3x2 w = load_v3x2(&velt_[6 * j + 3], 6);
        const V3x2 ia = apply(load_v3x2(&acct_[6 * j + 3], 6));
        const V3x2 g = cross(w, apply(w));
        const V3x2 s = ia + g;
        for (int l = 0; l < 2; ++l) {
            double* rj = &r[6 * (j + l) + 3];
            double v[3];
            lane(s, l, v);
            for (int k = 0; k < 3; ++k) rj[k] = -rj[k] + v[k];
        }
    }
    for (; j < nl_; ++j) {
        const double* R = &rot_[9 * j];
        const double* jj = &link_inertia_[3 * j];
        const V3 w = v3(&velt_[6 * j + 3]);
        const V3 ia = inertia_apply(R, jj, v3(&acct_[6 * j + 3]));
        const V3 g = cross(w, inertia_apply(R, jj, w));
        for (int k = 0; k < 3; ++k) r[6 * j + 3 + k] = -r[6 * j + 3 + k];
        add(&r[6 * j + 3], ia + g);
    }
    for (int i : fixed_dofs_) r[i] = 0.0;
}

namespace {

// Fixed dofs: identity rows and zero columns, in the block rows from first_row on.
void constrain_fixed(BlockTridiagonal& A, const std::vector<uint8_t>& fixed, int first_row) {
    const int nb = A.n_blocks();
    for (int r = first_row; r < nb; ++r) {
        for (int c = std::max(0, r - 1); c <= std::min(nb - 1, r + 1); ++c) {
            double* blk = A.block(r, c);
            for (int comp = 0; comp < 6; ++comp) {
                if (fixed[6 * c + comp])
                    for (int k = 0; k < 6; ++k) blk[k * 6 + comp] = 0.0;  // column
                if (fixed[6 * r + comp])
                    for (int k = 0; k < 6; ++k) blk[comp * 6 + k] = 0.0;  // row
            }
        }
        for (int comp = 0; comp < 6; ++comp)
            if (fixed[6 * r + comp]) A.diag(r)[comp * 6 + comp] = 1.0;
    }
}

}  // namespace

// Newton matrix dr/dd from the loads' tangents at the increments d:
//   J = M c_a (nodes) + d(I a + w x I w)/d(phi, w, a) (links) + K T + C c_v,
// with c_a = d acc / d d, c_v = d vel / d d of generalized-alpha, K = -df/d(x, phi) and
// C = -df/d(v, w) from the loads, and T = J_l(d) the left Jacobian of exp on the rotation
// columns (dphi = J_l(d) dd).
void Rod::newton_matrix_analytic(const double* d) {
    ++counters_.jacobians;
    residual(d, r_.data(), true);
    newton_contact_ = contact_;
    const double dt = dt_;
    double ca[6], cv[6];  // d acc / d d and d vel / d d per component
    for (int k = 0; k < 6; ++k) {
        ca[k] = (1.0 - am_[k]) / ((1.0 - af_[k]) * beta_[k] * dt * dt);
        cv[k] = gamma_[k] / (beta_[k] * dt);
    }
    // K T: position-dependent part; then the inertia's rotation dependence
    for (int b = 0; b < nb_; ++b) {
        const double* R = &rot_[9 * b];
        const double* jj = &link_inertia_[3 * b];
        const M3 Is = spatial_inertia(R, jj);
        const V3 w = v3(&velt_[6 * b + 3]);
        const V3 a = v3(&acct_[6 * b + 3]);
        // d(I a + w x I w)/dphi = -[I a]x + I [a]x + [w]x (-[I w]x + I [w]x)
        const M3 sw = skew(w);
        const M3 dphi = (Is * skew(a) - skew(Is * a)) + sw * (Is * sw - skew(Is * w));
        double* blk = stiffness_.diag(b);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) blk[(3 + i) * 6 + 3 + j] += dphi(i, j);
    }
    // rotation columns of every block column c times T_c
    for (int c = 0; c < nb_; ++c) {
        const M3 T = left_jacobian(v3(&d[6 * c + 3]));
        for (int r = std::max(0, c - 1); r <= std::min(nb_ - 1, c + 1); ++r) {
            double* blk = stiffness_.block(r, c);
            for (int i = 0; i < 6; ++i) {
                const double x0 = blk[i * 6 + 3], x1 = blk[i * 6 + 4], x2 = blk[i * 6 + 5];
                for (int j = 0; j < 3; ++j)
                    blk[i * 6 + 3 + j] = x0 * T(0, j) + x1 * T(1, j) + x2 * T(2, j);
            }
        }
    }
    // J = K T + c_v C + inertia
    for (int r = 0; r < nb_; ++r) {
        for (int c = std::max(0, r - 1); c <= std::min(nb_ - 1, r + 1); ++c) {
            double* out = newton_.block(r, c);
            const double* k = stiffness_.block(r, c);
            const double* cd = damping_.block(r, c);
            for (int i = 0; i < 36; ++i) out[i] = k[i] + cv[i % 6] * cd[i];
        }
        double* D = newton_.diag(r);
        for (int k = 0; k < 3; ++k) D[k * 6 + k] += node_mass_[r] * ca[k];
        const double* R = &rot_[9 * r];
        const double* jj = &link_inertia_[3 * r];
        const M3 Is = spatial_inertia(R, jj);
        const V3 w = v3(&velt_[6 * r + 3]);
        // d(I a)/da c_a + d(w x I w)/dw c_v, d(w x I w)/dw = [w]x I - [I w]x
        const M3 dw = Is * diag3(ca[3], ca[4], ca[5]) +
                      (skew(w) * Is - skew(Is * w)) * diag3(cv[3], cv[4], cv[5]);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) D[(3 + i) * 6 + 3 + j] += dw(i, j);
    }
    constrain_fixed(newton_, fixed_, 0);
}

// Newton matrix by finite differences with a 3-colouring of the blocks (18 residuals); kept
// to verify the analytic one.
void Rod::newton_matrix_finite_difference(const double* d) {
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
                    double* blk = newton_.block(rb, b);
                    for (int k = 0; k < 6; ++k)
                        blk[k * 6 + comp] = (rpert_[6 * rb + k] - r_[6 * rb + k]) / eps;
                }
            }
        }
    }
    constrain_fixed(newton_, fixed_, 0);
}

// Newton matrix of the current step at increments d, for verification (row-major blocks).
void Rod::newton_matrix(const double* d, double dt, bool analytic, double* lower,
                        double* diag, double* upper) {
    dt_ = dt;
    std::copy(d, d + ndof_, d_.begin());
    newton_.set_zero();
    if (analytic) newton_matrix_analytic(d_.data());
    else newton_matrix_finite_difference(d_.data());
    for (int b = 0; b < nb_; ++b) {
        std::copy(newton_.lower(b), newton_.lower(b) + 36, lower + 36 * b);
        std::copy(newton_.diag(b), newton_.diag(b) + 36, diag + 36 * b);
        std::copy(newton_.upper(b), newton_.upper(b) + 36, upper + 36 * b);
    }
    newton_valid_ = false;
}

bool Rod::update_contact_tangents() {
    if (c_.wall_friction > 0.0 || contact_.back() != newton_contact_.back()) return false;
    const int m = static_cast<int>(stab_node_.size());
    int first = nb_;
    for (int s = 0; s <= n_ + m; ++s) {
        if (contact_[s] == newton_contact_[s]) continue;
        const int i = s <= n_ ? s : stab_node_[s - n_ - 1];
        double* kc = &contact_tangent_[9 * s];
        if (contact_[s]) {  // closed: add its tangent at this iterate
            const double k = s <= n_ ? c_.wall_stiffness * node_len_[i] : stab_stiffness_[s - n_ - 1];
            const double cl = s <= n_ ? node_clearance_[i] : stab_clearance_[s - n_ - 1];
            // the offset and axis of this contact at the last forces() call (the trial state)
            const double* g = &contact_geom_[6 * s];
            const M3 t = contact_penalty_tangent(k, cl, v3(g), v3(g + 3));
            std::copy(t.m, t.m + 9, kc);
        } else {  // opened: remove the tangent it had in the matrix
            for (int k = 0; k < 9; ++k) kc[k] = -kc[k];
        }
        double* D = newton_.diag(i);
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
                if (!fixed_[6 * i + a] && !fixed_[6 * i + b]) D[a * 6 + b] += kc[3 * a + b];
        if (!contact_[s]) std::fill(kc, kc + 9, 0.0);
        newton_contact_[s] = contact_[s];
        first = std::min(first, i);
    }
    if (first < nb_ && !newton_.factorise(first)) return false;
    return true;
}

// One generalized-alpha step of size dt from the current state. On success the trial state
// (xt_, qt_, velt_, acct_, pacct_) holds the new state and err_norm the local error estimate.
bool Rod::implicit_step(double dt, double* err_norm) {
    dt_ = dt;
    auto predictor = [&]() {  // true acceleration unchanged
        v2d vam[3], v1am[3], vhb[3], vb[3];
        for (int p = 0; p < 3; ++p) {
            const int k = 2 * p;
            vam[p] = v2d{am_[k], am_[k + 1]};
            v1am[p] = v2d{1.0 - am_[k], 1.0 - am_[k + 1]};
            vhb[p] = v2d{0.5 - beta_[k], 0.5 - beta_[k + 1]};
            vb[p] = v2d{beta_[k], beta_[k + 1]};
        }
        const v2d vdt = splat2(dt), vdt2 = splat2(dt * dt);
        for (int b = 0; b < nb_; ++b)
            for (int p = 0; p < 3; ++p) {
                const int i = 6 * b + 2 * p;
                const v2d pa = load2(&pacc_[i]);
                const v2d a = (load2(&acc_[i]) - vam[p] * pa) / v1am[p];
                store2(&d_[i], vdt * load2(&vel_[i]) + vdt2 * (vhb[p] * pa + vb[p] * a));
            }
        for (int i : fixed_dofs_) d_[i] = 0.0;
    };
    predictor();
    for (int attempt = 0; attempt < 2; ++attempt) {
        // a matrix from a step size within 10 % is still a good Newton matrix
        // The matrix is reused (modified Newton) while it does well: it is made anew when the
        // step size changed by more than 10 %, or the last step needed more than 4 iterations.
        if (!newton_valid_ || std::fabs(dt - newton_dt_) > 0.1 * newton_dt_ ||
            last_iterations_ > 4) {
            if (c_.newton_matrix == 0) newton_matrix_analytic(d_.data());
            else newton_matrix_finite_difference(d_.data());
            newton_contact_ = contact_;
            if (!newton_.factorise()) {
                newton_valid_ = false;
                return false;
            }
            newton_valid_ = true;
            newton_dt_ = dt;
            attempt = 1;  // a fresh matrix gets no second chance
        }
        double prev = 0.0;
        bool converged = false;
        for (int it = 0; it < c_.max_newton_iterations; ++it) {
            ++counters_.newton_iterations;
            last_iterations_ = it + 1;
            residual(d_.data(), delta_.data());
            if (contact_ != newton_contact_ && c_.newton_matrix == 0) {
                // a contact opened or closed since the matrix was made: the penalty is not
                // smooth, so the matrix is wrong there; update it (or make it anew)
                if (!update_contact_tangents()) {
                    newton_matrix_analytic(d_.data());
                    if (!newton_.factorise()) { newton_valid_ = false; return false; }
                    newton_dt_ = dt;
                    std::copy(r_.begin(), r_.end(), delta_.begin());  // the same residual
                }
            }
            // r -> -r, and x * 0 is NaN exactly when x is not finite (ndof_ = 6 nb_): a sum of
            // such terms is NaN exactly when one is, in any order (two sums, no long chain)
            v2d z = splat2(0.0), z1 = z;
            for (int i = 0; i < ndof_; i += 6) {
                const v2d v0 = load2a(&delta_[i]), v1 = load2a(&delta_[i + 2]),
                          v2 = load2a(&delta_[i + 4]);
                z += v0 * splat2(0.0) + v2 * splat2(0.0);
                z1 += v1 * splat2(0.0);
                store2a(&delta_[i], -v0);
                store2a(&delta_[i + 2], -v1);
                store2a(&delta_[i + 4], -v2);
            }
            z += z1;
            if (!(z[0] == z[0] && z[1] == z[1])) break;
            newton_.solve(delta_.data());
            // max |delta| (exact in any order; a NaN is passed over as std::max(nrm, NaN)
            // does, the check below sees it in d), even and odd dofs in the two lanes
            v2d vn = splat2(0.0);
            for (int i = 0; i < ndof_; i += 2) {
                const v2d v = load2a(&delta_[i]);
                store2a(&d_[i], load2a(&d_[i]) + v);
                vn = max2(fabs2(v), vn);
            }
            double nrm = std::max(vn[0], vn[1]);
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
            double ce[6];
            for (int k = 0; k < 6; ++k) ce[k] = dt * dt * std::fabs(beta_[k] - 1.0 / 6.0);
            double atol[6];
            for (int k = 0; k < 6; ++k) atol[k] = k >= 3 ? c_.atol_rotation : c_.atol_position;
            // e_i^2 over the free dofs in index order: the quotients two at a time, the
            // squares of the fixed dofs made +0 (e2 + 0 = e2 exactly), then the plain sum
            v2d vce[3], vatol[3];
            for (int p = 0; p < 3; ++p) {
                vce[p] = v2d{ce[2 * p], ce[2 * p + 1]};
                vatol[p] = v2d{atol[2 * p], atol[2 * p + 1]};
            }
            const v2d vrtol = splat2(c_.rtol);
            double e2 = 0.0;
            for (int b = 0; b < nb_; ++b) {
                for (int p = 0; p < 3; ++p) {
                    const int i = 6 * b + 2 * p;
                    const v2d sc = vatol[p] + vrtol * fabs2(load2a(&d_[i]));
                    const v2d e = vce[p] * (load2a(&pacct_[i]) - load2a(&pacc_[i])) / sc;
                    const v2d e_sq = keep2(e * e, &free_mask_[i]);
                    e2 += e_sq[0];
                    e2 += e_sq[1];
                }
            }
            const int cnt = ndof_ - static_cast<int>(fixed_dofs_.size());
            *err_norm = std::sqrt(e2 / std::max(cnt, 1));
            return true;
        }
        // stale matrix: refresh and retry from the predictor
        newton_valid_ = false;
        predictor();
    }
    newton_valid_ = false;
    return false;
}

void Rod::normalise_quaternions() {
    int j = 0;
    for (; j + 1 < nl_; j += 2) {  // two links at a time, the same operations
        double* q = &q_[4 * j];
        const v2d w{q[0], q[4]}, x{q[1], q[5]}, y{q[2], q[6]}, z{q[3], q[7]};
        const v2d nq = splat2(1.0) / sqrt_lanes(w * w + x * x + y * y + z * z);
        const v2d o[4] = {w * nq, x * nq, y * nq, z * nq};
        for (int k = 0; k < 4; ++k) {
            q[k] = o[k][0];
            q[4 + k] = o[k][1];
        }
    }
    for (; j < nl_; ++j) {
        double* q = &q_[4 * j];
        const double nq = 1.0 / std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        for (int k = 0; k < 4; ++k) q[k] *= nq;
    }
}

// After a step: diagnostics, energy bookkeeping (trapezoid on the external and dissipated
// power between the old and the new state) and the unwrapped bit angle.
void Rod::finish_step(double p_ext_old, double p_diss_old) {
    record_diagnostics();
    ext_work_ += 0.5 * dt_ * (p_ext_old + rec_power_ext_);
    dissipated_ += 0.5 * dt_ * (p_diss_old + rec_power_diss_);
    bit_angle_ = unwrap_to(bit_twist(&q_[4 * n_]), bit_angle_);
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
    t_ += dt_;
    finish_step(pe0, pd0);
}

// Explicit reference integrator: position Verlet (drift-kick-drift), fixed step.
// Velocity-dependent forces use the start-of-step velocities.
void Rod::explicit_step(double dt) {
    dt_ = dt;
    const double pe0 = rec_power_ext_, pd0 = rec_power_diss_;
    for (int i = 0; i <= n_; ++i)
        for (int k = 0; k < 3; ++k) xt_[3 * i + k] = x_[3 * i + k] + 0.5 * dt * vel_[6 * i + k];
    for (int j = 0; j < nl_; ++j)
        quat_left_exp(0.5 * dt * v3(&vel_[6 * j + 3]), &q_[4 * j], &qt_[4 * j]);
    const double phih = phi_top_ + 0.5 * dt * vel_[5];
    forces(xt_.data(), qt_.data(), vel_.data(), t_ + 0.5 * dt, phih, f_.data(), false);
    for (int i = 0; i <= n_; ++i)
        for (int k = 0; k < 3; ++k)
            if (!fixed_[6 * i + k]) vel_[6 * i + k] += dt * f_[6 * i + k] / node_mass_[i];
    for (int j = 0; j < nl_; ++j) {
        double a[3];
        angular_acceleration(j, a);
        double* wv = &vel_[6 * j + 3];
        for (int k = 0; k < 3; ++k)
            if (!fixed_[6 * j + 3 + k]) wv[k] += dt * a[k];
    }
    for (int i = 0; i <= n_; ++i)
        for (int k = 0; k < 3; ++k) x_[3 * i + k] = xt_[3 * i + k] + 0.5 * dt * vel_[6 * i + k];
    for (int j = 0; j < nl_; ++j)
        quat_left_exp(0.5 * dt * v3(&vel_[6 * j + 3]), &qt_[4 * j], &q_[4 * j]);
    normalise_quaternions();
    phi_top_ = phih + 0.5 * dt * vel_[5];
    t_ += dt;
    finish_step(pe0, pd0);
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
    newton_valid_ = false;
}

// The channels of a state are needed only where an output time falls into the step that
// ends there or into the next one (whose size is at most min(dt_, dt_max, dt_cap_)); they are
// made there only, and otherwise when advance() returns, so ch_prev_ always holds the channels
// of the current state between calls (the outputs are those of making them at every step).
int Rod::advance(double t_stop, int64_t max_attempts) {
    const int st = advance_steps(t_stop, max_attempts);
    if (!ch_prev_valid_ && (st == STATUS_OK || st == STATUS_RUNNING || st == STATUS_PAUSED)) {
        channels_now(ch_prev_.data());
        ch_prev_valid_ = true;
    }
    return st;
}

int Rod::advance_steps(double t_stop, int64_t max_attempts) {
    if (!out_) return STATUS_OK;
    const double t_final = out_times_[n_out_ - 1];
    t_stop = std::min(t_stop, t_final);
    if (out_next_ == 0 && t_ == 0.0) {
        record_diagnostics();
        channels_now(ch_prev_.data());
        ch_prev_valid_ = true;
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
            double dt = std::min({dt_, c_.dt_max, dt_cap_});
            double err = 0.0;
            while (true) {
                const bool ok = implicit_step(dt, &err);
                if (ok && err <= 1.0) break;
                ++counters_.rejected;
                // Newton failed at this size: remember it, so growth stops short of it
                if (!ok) dt_cap_ = 0.7 * dt;
                const double fac = ok ? std::max(0.2, 0.9 * std::pow(err, -1.0 / 3.0)) : 0.25;
                dt *= fac;
                if (dt < c_.dt_min) {
                    fail_time_ = t_;
                    fail_index_ = -1;
                    dt_ = dt;
                    return STATUS_STEP_TOO_SMALL;
                }
            }
            accept_implicit();
            ++counters_.steps;
            // next step size, with hysteresis so the Newton matrix can be reused
            const double fac = err > 0.0 ? 0.9 * std::pow(err, -1.0 / 3.0) : 2.0;
            double next = dt;
            if (fac > 1.5) next = dt * std::min(fac, 2.0);
            else if (fac < 1.0) next = dt * std::max(fac, 0.5);
            dt_ = std::min(next, c_.dt_max);
            dt_cap_ = std::min(c_.dt_max, dt_cap_ * 1.01);  // and creeps back up slowly
        }
        const int st = check_state();
        if (st != STATUS_RUNNING) return st;
        const bool record = out_next_ < n_out_ && out_times_[out_next_] <= t_ + 1e-12;
        const double reach =
            t_ + (c_.integrator == 1 ? c_.dt_explicit : std::min({dt_, c_.dt_max, dt_cap_}));
        const bool next = out_next_ < n_out_ && out_times_[out_next_] <= reach + 2e-12;
        if (record || next) {
            channels_now(ch_new_.data());
            // a step that records had its start's channels made (the last step's `next`)
            if (record) record_outputs(t_old, ch_prev_.data(), t_, ch_new_.data());
            ch_prev_.swap(ch_new_);
            ch_prev_valid_ = true;
        } else {
            ch_prev_valid_ = false;
        }
    }
    return out_next_ >= n_out_ ? STATUS_OK : STATUS_RUNNING;
}

}  // namespace uqdrill

namespace uqdrill {

// Static equilibrium from the current state: Newton on the static loads f(x, q) = 0 (the
// rod's elasticity, gravity, the wall and rock contacts, the hook; friction off, at rest) with
// the stiffness part K = -df/d(x, phi) of the Newton matrix, the top drive's spin held, and a
// backtracking line search on the residual (the penalty contacts open and close). Converged
// when the largest residual force falls below tol times the largest node weight. At a fixed
// top-drive height with the bit on bottom the rock pushes with the WOB (its surface is then
// put where its spring does), so the relaxed state keeps the WOB as init_static does.
int Rod::relax_static(double tol, int max_iter, double* residual_out) {
    const double friction = c_.wall_friction;
    const uint8_t spin_fixed = fixed_[5];
    c_.wall_friction = 0.0;
    fixed_[5] = 1;
    update_fixed_dofs();
    std::fill(vel_.begin(), vel_.end(), 0.0);
    double scale = 0.0;
    for (int i = 0; i <= n_; ++i) scale = std::max(scale, node_mass_[i] * c_.gravity);
    // at a fixed height with the bit on bottom, the rock holds the bit with the WOB (then the
    // rock surface is put where its spring gives that force): the static state of the WOB
    relax_wob_ = (c_.top_axial_fixed || c_.top_servo_stiffness > 0.0) &&
                 dot(v3(&x_[3 * n_]), t_bit_) > z_rock_;
    auto static_residual = [&](const double* x, const double* q, bool tangent) {
        forces(x, q, vel_.data(), 0.0, phi_top_, f_.data(), false, tangent);
        double r = 0.0;
        for (int i = 0; i < ndof_; ++i)
            if (!fixed_[i]) r = std::max(r, std::fabs(f_[i]));
        return r;
    };
    int it = 0;
    double res = static_residual(x_.data(), q_.data(), true);
    for (; it < max_iter && res > tol * scale; ++it) {
        for (int r = 0; r < nb_; ++r)
            for (int c = std::max(0, r - 1); c <= std::min(nb_ - 1, r + 1); ++c)
                std::copy(stiffness_.block(r, c), stiffness_.block(r, c) + 36, newton_.block(r, c));
        constrain_fixed(newton_, fixed_, 0);
        if (!newton_.factorise()) break;
        for (int i = 0; i < ndof_; ++i) delta_[i] = fixed_[i] ? 0.0 : f_[i];
        newton_.solve(delta_.data());  // K d = f: f(x + d) ~ f - K d = 0
        double alpha = 1.0, trial = res;
        for (int ls = 0; ls < 12; ++ls, alpha *= 0.5) {
            for (int i = 0; i <= n_; ++i)
                for (int k = 0; k < 3; ++k) xt_[3 * i + k] = x_[3 * i + k] + alpha * delta_[6 * i + k];
            for (int j = 0; j < nl_; ++j)
                quat_left_exp(alpha * v3(&delta_[6 * j + 3]), &q_[4 * j], &qt_[4 * j]);
            trial = static_residual(xt_.data(), qt_.data(), false);
            if (trial < res) break;
        }
        if (!(trial < res)) break;
        x_.swap(xt_);
        q_.swap(qt_);
        normalise_quaternions();
        res = static_residual(x_.data(), q_.data(), true);
    }
    c_.wall_friction = friction;
    fixed_[5] = spin_fixed;
    update_fixed_dofs();
    if (relax_wob_) z_rock_ = dot(v3(&x_[3 * n_]), t_bit_) - c_.wob / c_.rock_stiffness;
    relax_wob_ = false;
    newton_valid_ = false;
    bit_angle_ = bit_twist(&q_[4 * n_]);
    reset_feet();
    consistent_acceleration();
    if (residual_out) *residual_out = res / scale;
    return res <= tol * scale ? it : -1;
}

}  // namespace uqdrill
