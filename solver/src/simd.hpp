// A pair of doubles for the loops the compiler does not vectorise by itself (SSE2 is the
// baseline of x86-64; other targets lower it to what they have). Element-wise IEEE operations
// only, so a loop over pairs gives the bits of the same loop over scalars.
#pragma once

#include <cmath>

namespace uqdrill {

#if defined(__GNUC__)
typedef double v2d __attribute__((vector_size(16)));
inline v2d load2(const double* p) {
    v2d v;
    __builtin_memcpy(&v, p, sizeof v);
    return v;
}
inline void store2(double* p, v2d v) { __builtin_memcpy(p, &v, sizeof v); }
inline v2d splat2(double a) { return v2d{a, a}; }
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
#endif

// |x| lane by lane, and max(x, m) lane by lane with std::max(m, x)'s result when x is NaN
// or equal to m (m); a lane of x kept where mask is all ones, +0 where it is zero
#if defined(__GNUC__)
typedef long long v2i __attribute__((vector_size(16)));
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
#if defined(__SSE2__) && defined(__GNUC__)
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

}  // namespace uqdrill
