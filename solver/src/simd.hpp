// A pair of doubles for the loops the compiler does not vectorise by itself (SSE2 is the
// baseline of x86-64; other targets lower it to what they have). Element-wise IEEE operations
// only, so a loop over pairs gives the bits of the same loop over scalars.
#pragma once

#include <cmath>

#include "so3.hpp"

namespace uqdrill {

// (UQDRILL_PLAIN_PAIRS: the plain C++ pairs on GCC/Clang too, to check that path)
#if defined(__GNUC__) && !defined(UQDRILL_PLAIN_PAIRS)
typedef double v2d __attribute__((vector_size(16)));
typedef long long v2l __attribute__((vector_size(16)));
inline v2d load2(const double* p) {
    v2d v;
    __builtin_memcpy(&v, p, sizeof v);
    return v;
}
inline void store2(double* p, v2d v) { __builtin_memcpy(p, &v, sizeof v); }
inline v2d splat2(double a) { return v2d{a, a}; }
// (v[0], v[0]) and (v[1], v[1]) without a trip through memory
inline v2d splat_lo(v2d v) { return __builtin_shuffle(v, (v2l){0, 0}); }
inline v2d splat_hi(v2d v) { return __builtin_shuffle(v, (v2l){1, 1}); }
// the same at an address that is a multiple of 16 bytes (an even index into a std::vector of
// doubles, whose storage operator new aligns to 16 bytes on x86-64), so that the compiler can
// take the pair straight from memory as an operand
inline v2d load2a(const double* p) {
    return load2(static_cast<const double*>(__builtin_assume_aligned(p, 16)));
}
inline void store2a(double* p, v2d v) {
    store2(static_cast<double*>(__builtin_assume_aligned(p, 16)), v);
}
#else
struct v2d {
    double a[2];
    double operator[](int i) const { return a[i]; }
};
inline v2d operator+(v2d x, v2d y) { return {{x.a[0] + y.a[0], x.a[1] + y.a[1]}}; }
inline v2d operator-(v2d x, v2d y) { return {{x.a[0] - y.a[0], x.a[1] - y.a[1]}}; }
inline v2d operator*(v2d x, v2d y) { return {{x.a[0] * y.a[0], x.a[1] * y.a[1]}}; }
inline v2d operator/(v2d x, v2d y) { return {{x.a[0] / y.a[0], x.a[1] / y.a[1]}}; }
inline v2d operator-(v2d x) { return {{-x.a[0], -x.a[1]}}; }
inline v2d& operator+=(v2d& x, v2d y) { return x = x + y; }
inline v2d load2(const double* p) { return {{p[0], p[1]}}; }
inline void store2(double* p, v2d v) { p[0] = v.a[0]; p[1] = v.a[1]; }
inline v2d splat2(double a) { return {{a, a}}; }
inline v2d splat_lo(v2d v) { return {{v.a[0], v.a[0]}}; }
inline v2d splat_hi(v2d v) { return {{v.a[1], v.a[1]}}; }
inline v2d load2a(const double* p) { return load2(p); }
inline void store2a(double* p, v2d v) { store2(p, v); }
#endif

// |x| lane by lane, and max(x, m) lane by lane with std::max(m, x)'s result when x is NaN
// or equal to m (m); a lane of x kept where mask is all ones, +0 where it is zero
#if defined(__GNUC__) && !defined(UQDRILL_PLAIN_PAIRS)
typedef v2l v2i;
inline v2d fabs2(v2d x) { return (v2d)((v2i)x & ~(v2i)splat2(-0.0)); }
inline v2d max2(v2d x, v2d m) { return x > m ? x : m; }
inline v2d keep2(v2d x, const unsigned long long* mask) {
    v2i m;
    __builtin_memcpy(&m, mask, sizeof m);
    return (v2d)((v2i)x & m);
}
#else
inline v2d fabs2(v2d x) { return {{std::fabs(x.a[0]), std::fabs(x.a[1])}}; }
inline v2d max2(v2d x, v2d m) {
    return {{x.a[0] > m.a[0] ? x.a[0] : m.a[0], x.a[1] > m.a[1] ? x.a[1] : m.a[1]}};
}
inline v2d keep2(v2d x, const unsigned long long* mask) {
    return {{mask[0] ? x.a[0] : 0.0, mask[1] ? x.a[1] : 0.0}};
}
#endif

// Four doubles as two pairs (lanes 0, 1 in lo, 2, 3 in hi), element-wise like v2d: a loop
// over four items whose operations run as two independent chains of pairs, which the CPU
// overlaps (a long dependent chain of one pair, such as a series by Horner's rule, leaves it
// waiting on latency). The same operations lane by lane, so the same bits as the scalar loop.
struct v2dx2 {
    v2d lo, hi;
};
inline v2dx2 operator+(const v2dx2& x, const v2dx2& y) { return {x.lo + y.lo, x.hi + y.hi}; }
inline v2dx2 operator-(const v2dx2& x, const v2dx2& y) { return {x.lo - y.lo, x.hi - y.hi}; }
inline v2dx2 operator*(const v2dx2& x, const v2dx2& y) { return {x.lo * y.lo, x.hi * y.hi}; }
inline v2dx2 operator/(const v2dx2& x, const v2dx2& y) { return {x.lo / y.lo, x.hi / y.hi}; }
inline v2dx2 operator-(const v2dx2& x) { return {-x.lo, -x.hi}; }

// Lane-generic helpers for V = v2d (2 lanes) or v2dx2 (4 lanes).
template <class V>
struct Lanes;
template <>
struct Lanes<v2d> {
    static constexpr int n = 2;
    static v2d splat(double a) { return splat2(a); }
    static double get(const v2d& v, int i) { return v[i]; }
    // p[0], p[stride]
    static v2d gather(const double* p, int stride) { return v2d{p[0], p[stride]}; }
    static v2d from(const double* a) { return v2d{a[0], a[1]}; }
};
template <>
struct Lanes<v2dx2> {
    static constexpr int n = 4;
    static v2dx2 splat(double a) { return {splat2(a), splat2(a)}; }
    static double get(const v2dx2& v, int i) { return i < 2 ? v.lo[i] : v.hi[i - 2]; }
    static v2dx2 gather(const double* p, int stride) {
        return {v2d{p[0], p[stride]}, v2d{p[2 * stride], p[3 * stride]}};
    }
    static v2dx2 from(const double* a) { return {v2d{a[0], a[1]}, v2d{a[2], a[3]}}; }
};
// the correctly rounded square root lane by lane (std::sqrt's bits)
inline v2d sqrt_lanes(const v2d& v) {
#if defined(__SSE2__) && defined(__GNUC__) && !defined(UQDRILL_PLAIN_PAIRS)
    return __builtin_ia32_sqrtpd(v);
#else
    return v2d{std::sqrt(v[0]), std::sqrt(v[1])};
#endif
}
inline v2dx2 sqrt_lanes(const v2dx2& v) { return {sqrt_lanes(v.lo), sqrt_lanes(v.hi)}; }

// Two 3-vectors (lane j: the j-th), with the operations of so3.hpp in its order of terms.
struct V3x2 {
    v2d x, y, z;
};
inline V3x2 operator+(const V3x2& a, const V3x2& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3x2 operator-(const V3x2& a, const V3x2& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3x2 operator*(v2d s, const V3x2& a) { return {s * a.x, s * a.y, s * a.z}; }
inline V3x2 cross(const V3x2& a, const V3x2& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
// the 3-vectors at p and p + stride
inline V3x2 load_v3x2(const double* p, int stride) {
    return {v2d{p[0], p[stride]}, v2d{p[1], p[stride + 1]}, v2d{p[2], p[stride + 2]}};
}
// two row-major 3x3 matrices (at R and R + stride), entry by entry
struct M3x2 {
    v2d m[9];
};
inline M3x2 load_m3x2(const double* R, int stride) {
    M3x2 out;
    for (int k = 0; k < 9; ++k) out.m[k] = v2d{R[k], R[stride + k]};
    return out;
}
// R a and R^T a (so3.hpp's mul and mul_t)
inline V3x2 mul(const M3x2& R, const V3x2& a) {
    const v2d* r = R.m;
    return {r[0] * a.x + r[1] * a.y + r[2] * a.z, r[3] * a.x + r[4] * a.y + r[5] * a.z,
            r[6] * a.x + r[7] * a.y + r[8] * a.z};
}
inline V3x2 mul_t(const M3x2& R, const V3x2& a) {
    const v2d* r = R.m;
    return {r[0] * a.x + r[3] * a.y + r[6] * a.z, r[1] * a.x + r[4] * a.y + r[7] * a.z,
            r[2] * a.x + r[5] * a.y + r[8] * a.z};
}
inline void lane(const V3x2& a, int j, double* out) {
    out[0] = a.x[j];
    out[1] = a.y[j];
    out[2] = a.z[j];
}

// quat_rel_log (so3.hpp) of the links' pairs (q_j, q_{j+1}) for j = 0 .. n - 1 (n lanes of V,
// the quaternions from q on), by its series lane by lane (its operations, so its bits): the
// rotation vectors in tx, ty, tz; false when a rotation of them is beyond the series
// (|theta| >= 0.2 rad: 2 atan(u) with u^2 >= 0.01), with nothing else done.
template <class V>
inline bool rel_log_lanes(const double* q, V* tx, V* ty, V* tz) {
    using L = Lanes<V>;
    constexpr int n = L::n;
    const double* a0 = q;  // links 0 .. n
    const double* a1 = a0 + 4;
    // conj(a) (x) b for (a, b) = (q_j, q_{j+1})
    const V aw = L::gather(a0, 4), ax = -L::gather(a0 + 1, 4), ay = -L::gather(a0 + 2, 4),
            az = -L::gather(a0 + 3, 4);
    const V bw = L::gather(a1, 4), bx = L::gather(a1 + 1, 4), by = L::gather(a1 + 2, 4),
            bz = L::gather(a1 + 3, 4);
    V w = aw * bw - ax * bx - ay * by - az * bz;
    V x = aw * bx + ax * bw + ay * bz - az * by;
    V y = aw * by - ax * bz + ay * bw + az * bx;
    V z = aw * bz + ax * by - ay * bx + az * bw;
    double sga[n];
    for (int l = 0; l < n; ++l) sga[l] = L::get(w, l) < 0 ? -1.0 : 1.0;  // exact negation
    const V sg = L::from(sga);
    w = w * sg;
    x = x * sg;
    y = y * sg;
    z = z * sg;
    const V n2 = x * x + y * y + z * z;
    const V sn = sqrt_lanes(n2);
    for (int l = 0; l < n; ++l)
        if (!(L::get(sn, l) <= L::get(w, l))) return false;
    const V u = sn / w, u2 = u * u;
    for (int l = 0; l < n; ++l)
        if (!(L::get(u2, l) < 0.01)) return false;
    const V one = L::splat(1.0);
    const V at = one + u2 * (L::splat(-1.0 / 3) + u2 * (L::splat(1.0 / 5) + u2 * (L::splat(-1.0 / 7) + u2 * (L::splat(1.0 / 9) + u2 * (L::splat(-1.0 / 11) + u2 * (L::splat(1.0 / 13) + u2 * (L::splat(-1.0 / 15) + u2 / L::splat(17.0))))))));
    const V fa = L::splat(2.0) / w * at;
    *tx = fa * x;
    *ty = fa * y;
    *tz = fa * z;
    return true;
}
// the same with the rotation vectors as 3-vectors th[0 .. n - 1]
template <class V>
inline bool rel_log_lanes(const double* q, V3* th) {
    V tx, ty, tz;
    if (!rel_log_lanes(q, &tx, &ty, &tz)) return false;
    for (int l = 0; l < Lanes<V>::n; ++l)
        th[l] = V3{Lanes<V>::get(tx, l), Lanes<V>::get(ty, l), Lanes<V>::get(tz, l)};
    return true;
}

}  // namespace uqdrill
