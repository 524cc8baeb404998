// A pair of doubles for the loops the compiler does not vectorise by itself (SSE2 is the
// baseline of x86-64; other targets lower it to what they have). Element-wise IEEE operations
// only, so a loop over pairs gives the bits of the same loop over scalars.
#pragma once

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
inline v2d& operator+=(v2d& x, v2d y) { return x = x + y; }
inline v2d load2(const double* p) { return {{p[0], p[1]}}; }
inline void store2(double* p, v2d v) { p[0] = v.a[0]; p[1] = v.a[1]; }
inline v2d splat2(double a) { return {{a, a}}; }
#endif

}  // namespace uqdrill
