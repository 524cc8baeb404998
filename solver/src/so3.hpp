// Small vectors, 3x3 matrices and the rotation group SO(3): unit quaternions, the exponential
// and logarithm, and the Jacobians of the exponential map. Header-only, no allocation.
#pragma once

#include <cmath>

namespace uqdrill {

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

// 3x3 matrix, row-major.
struct M3 {
    double m[9];
    double& operator()(int i, int j) { return m[3 * i + j]; }
    double operator()(int i, int j) const { return m[3 * i + j]; }
};
inline M3 zero3() { return {{0, 0, 0, 0, 0, 0, 0, 0, 0}}; }
inline M3 diag3(double a, double b, double c) { return {{a, 0, 0, 0, b, 0, 0, 0, c}}; }
inline M3 eye3(double s = 1.0) { return diag3(s, s, s); }
// [a]x: the matrix of the cross product a x .
inline M3 skew(const V3& a) { return {{0, -a.z, a.y, a.z, 0, -a.x, -a.y, a.x, 0}}; }
inline M3 outer(const V3& a, const V3& b) {
    return {{a.x * b.x, a.x * b.y, a.x * b.z, a.y * b.x, a.y * b.y, a.y * b.z, a.z * b.x,
             a.z * b.y, a.z * b.z}};
}
inline M3 operator+(const M3& a, const M3& b) {
    M3 c;
    for (int k = 0; k < 9; ++k) c.m[k] = a.m[k] + b.m[k];
    return c;
}
inline M3 operator-(const M3& a, const M3& b) {
    M3 c;
    for (int k = 0; k < 9; ++k) c.m[k] = a.m[k] - b.m[k];
    return c;
}
inline M3 operator*(double s, const M3& a) {
    M3 c;
    for (int k = 0; k < 9; ++k) c.m[k] = s * a.m[k];
    return c;
}
inline M3 operator*(const M3& a, const M3& b) {
    M3 c;
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            c.m[3 * i + j] = a.m[3 * i] * b.m[j] + a.m[3 * i + 1] * b.m[3 + j] +
                             a.m[3 * i + 2] * b.m[6 + j];
    return c;
}
inline M3 transpose(const M3& a) {
    return {{a.m[0], a.m[3], a.m[6], a.m[1], a.m[4], a.m[7], a.m[2], a.m[5], a.m[8]}};
}
inline M3 mat3(const double* R) {
    return {{R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8]}};
}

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
// R a and R^T a for a row-major 3x3 R
inline V3 mul(const double* R, const V3& a) {
    return {R[0] * a.x + R[1] * a.y + R[2] * a.z, R[3] * a.x + R[4] * a.y + R[5] * a.z,
            R[6] * a.x + R[7] * a.y + R[8] * a.z};
}
inline V3 mul_t(const double* R, const V3& a) {
    return {R[0] * a.x + R[3] * a.y + R[6] * a.z, R[1] * a.x + R[4] * a.y + R[7] * a.z,
            R[2] * a.x + R[5] * a.y + R[8] * a.z};
}
inline V3 operator*(const M3& A, const V3& a) { return mul(A.m, a); }
// R diag(j) R^T: the spatial inertia of a body with principal inertia j and orientation R
inline M3 spatial_inertia(const double* R, const double* j) {
    M3 out;
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
            out.m[3 * a + b] = R[3 * a] * j[0] * R[3 * b] + R[3 * a + 1] * j[1] * R[3 * b + 1] +
                               R[3 * a + 2] * j[2] * R[3 * b + 2];
    return out;
}
// (R diag(j) R^T) a
inline V3 inertia_apply(const double* R, const double* j, const V3& a) {
    V3 b = mul_t(R, a);
    b = {j[0] * b.x, j[1] * b.y, j[2] * b.z};
    return mul(R, b);
}

// q_out = exp(theta) (x) q  (a spatial increment theta applied to the orientation q)
inline void quat_left_exp(const V3& th, const double* q, double* out) {
    const double a2 = dot(th, th);
    double c, s;
    if (a2 < 1.0) {
        // cos(a/2) and sin(a/2)/a by their series in x = a^2/4 <= 1/4, to x^8 (error < 1e-17)
        const double x = 0.25 * a2;
        c = 1.0 + x * (-1.0 / 2 + x * (1.0 / 24 + x * (-1.0 / 720 + x * (1.0 / 40320 + x * (-1.0 / 3628800 + x * (1.0 / 479001600 + x * (-1.0 / 87178291200.0 + x / 20922789888000.0)))))));
        s = 0.5 * (1.0 + x * (-1.0 / 6 + x * (1.0 / 120 + x * (-1.0 / 5040 + x * (1.0 / 362880 + x * (-1.0 / 39916800 + x * (1.0 / 6227020800.0 + x * (-1.0 / 1307674368000.0 + x / 355687428096000.0))))))));
    } else {
        const double a = std::sqrt(a2);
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

// atan(u)/u for |u| <= 1, by its series below 0.1 (error < 1e-17) and atan above
inline double atan_over(double u) {
    const double u2 = u * u;
    if (u2 < 0.01)
        return 1.0 + u2 * (-1.0 / 3 + u2 * (1.0 / 5 + u2 * (-1.0 / 7 + u2 * (1.0 / 9 + u2 * (-1.0 / 11 + u2 * (1.0 / 13 + u2 * (-1.0 / 15 + u2 / 17)))))));
    return std::atan(u) / u;
}

// Rotation vector of conj(a) (x) b, i.e. log(R_a^T R_b), in the body coordinates of a.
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
    // the angle is 2 atan2(s, w); f = angle / s
    double f;
    if (s <= w) f = 2.0 / w * atan_over(s / w);  // angle <= pi/2
    else f = 2.0 * std::atan2(s, w) / s;
    return {f * x, f * y, f * z};
}

// Coefficient c(s), s = |theta|^2, of the inverse right Jacobian of SO(3),
// J_r^{-1}(theta) = I + [theta]x / 2 + c [theta]x^2, c = 1/s - (1 + cos a) / (2 a sin a),
// and its derivative dc/ds. Series below s = 0.1 (error < 1e-14 relative).
inline void jr_inv_coefficient(double s, double* c, double* dc) {
    if (s < 0.1) {
        *c = 1.0 / 12 + s * (1.0 / 720 + s * (1.0 / 30240 + s * (1.0 / 1209600 + s / 47900160)));
        if (dc) *dc = 1.0 / 720 + s * (2.0 / 30240 + s * (3.0 / 1209600 + s * 4.0 / 47900160));
        return;
    }
    const double a = std::sqrt(s), sa = std::sin(a), ca = std::cos(a);
    *c = 1.0 / s - (1.0 + ca) / (2.0 * a * sa);
    if (dc) {
        // dc/ds = (dc/da) / (2 a), with g = (1 + cos a) / (2 a sin a) and
        // dg/da = (-a sin^2 a - (1 + cos a)(sin a + a cos a)) / (2 a^2 sin^2 a)
        const double dg = (-sa * a * sa - (1.0 + ca) * (sa + a * ca)) / (2.0 * a * a * sa * sa);
        *dc = (-2.0 / (s * a) - dg) / (2.0 * a);
    }
}

// J_r^{-T}(theta) m  (transpose of the inverse right Jacobian of SO(3))
inline V3 jr_inv_t(const V3& th, const V3& m) {
    double c;
    jr_inv_coefficient(dot(th, th), &c, nullptr);
    const V3 tm = cross(th, m);
    return m - 0.5 * tm + c * cross(th, tm);
}
// J_r^{-1}(theta) as a matrix
inline M3 jr_inv(const V3& th) {
    double c;
    jr_inv_coefficient(dot(th, th), &c, nullptr);
    const M3 k = skew(th);
    return eye3() + 0.5 * k + c * (k * k);
}
// Left Jacobian of the exponential: exp(theta + delta) = exp(J_l(theta) delta) exp(theta) to
// first order in delta. J_l = I + (1 - cos a)/a^2 [theta]x + (a - sin a)/a^3 [theta]x^2.
inline M3 left_jacobian(const V3& th) {
    const double s = dot(th, th);
    double b, c;
    if (s < 1e-4) {
        b = 0.5 - s / 24.0 + s * s / 720.0;
        c = 1.0 / 6.0 - s / 120.0 + s * s / 5040.0;
    } else {
        const double a = std::sqrt(s);
        b = (1.0 - std::cos(a)) / s;
        c = (a - std::sin(a)) / (s * a);
    }
    const M3 k = skew(th);
    return eye3() + b * k + c * (k * k);
}

// Spin angle of an orientation about the lab z axis (twist part of a swing-twist split).
inline double twist_angle(const double* q) { return 2.0 * std::atan2(q[3], q[0]); }
inline double unwrap_to(double angle, double reference) {
    double d = angle - reference;
    d -= 2.0 * kPi * std::floor((d + kPi) / (2.0 * kPi));
    return reference + d;
}

}  // namespace uqdrill
