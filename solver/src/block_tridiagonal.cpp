#include "block_tridiagonal.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "simd.hpp"

// the factors' blocks (36 doubles) and the right-hand side's (6) start at multiples of 16
// bytes of storage that operator new aligns to 16 (simd.hpp's load2a)
static_assert(__STDCPP_DEFAULT_NEW_ALIGNMENT__ >= 16, "operator new aligns to 16 bytes");

namespace uqdrill {

namespace {

constexpr int N = BlockTridiagonal::kBlock;

// Inverse of a 6x6 matrix by Gauss-Jordan elimination with partial pivoting; false if singular.
bool invert6(const double* A, double* inv) {
    double a[N][2 * N];
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) {
            a[i][j] = A[i * N + j];
            a[i][N + j] = i == j ? 1.0 : 0.0;
        }
    for (int k = 0; k < N; ++k) {
        int p = k;
        double best = std::fabs(a[k][k]);
        for (int i = k + 1; i < N; ++i)
            if (std::fabs(a[i][k]) > best) { best = std::fabs(a[i][k]); p = i; }
        if (!(best > 0.0) || !std::isfinite(best)) return false;
        if (p != k)
            for (int j = 0; j < 2 * N; ++j) std::swap(a[k][j], a[p][j]);
        const double ip = 1.0 / a[k][k];
        for (int j = 0; j < 2 * N; ++j) a[k][j] *= ip;
        for (int i = 0; i < N; ++i) {
            if (i == k) continue;
            const double l = a[i][k];
            if (l == 0.0) continue;
            for (int j = 0; j < 2 * N; ++j) a[i][j] -= l * a[k][j];
        }
    }
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) inv[i * N + j] = a[i][N + j];
    return true;
}
// C = A B: each C_ij summed as (((0 + A_i0 B_0j) + A_i1 B_1j) + ...), two j at a time
inline void matmul6(const double* A, const double* B, double* C) {
    for (int i = 0; i < N; ++i) {
        v2d c0 = splat2(0.0), c1 = c0, c2 = c0;
        for (int k = 0; k < N; ++k) {
            const v2d a = splat2(A[i * N + k]);
            const double* b = B + k * N;
            c0 += a * load2a(b);  // B: a block of the matrix or the factors
            c1 += a * load2a(b + 2);
            c2 += a * load2a(b + 4);
        }
        store2(C + i * N, c0);
        store2(C + i * N + 2, c1);
        store2(C + i * N + 4, c2);
    }
}
// s = A x from the transpose At = A^T (A column-major): each s_i is summed in the order of a
// row-major dot product (((0 + A_i0 x_0) + A_i1 x_1) + ...), so the result is that of the
// plain loop bit for bit, but the six rows run side by side in pairs (simd.hpp; the compiler
// does not vectorise the row-major dot product, whose sum it may not reorder); x and s as
// three pairs in registers (x_{2i}, x_{2i+1} in x[i])
struct Six {  // a block's six values as three pairs
    v2d p0, p1, p2;
};
inline Six matvec6_t(const double* At, const Six& x) {
    v2d a0 = splat2(0.0), a1 = a0, a2 = a0;
    const v2d xs[6] = {splat_lo(x.p0), splat_hi(x.p0), splat_lo(x.p1),
                       splat_hi(x.p1), splat_lo(x.p2), splat_hi(x.p2)};
    for (int k = 0; k < N; ++k) {
        const double* c = At + k * N;
        a0 += load2a(c) * xs[k];
        a1 += load2a(c + 2) * xs[k];
        a2 += load2a(c + 4) * xs[k];
    }
    return {a0, a1, a2};
}
inline Six load6(const double* y) { return {load2a(y), load2a(y + 2), load2a(y + 4)}; }
inline void store6(double* y, const Six& v) {
    store2a(y, v.p0);
    store2a(y + 2, v.p1);
    store2a(y + 4, v.p2);
}
inline Six operator-(const Six& a, const Six& b) { return {a.p0 - b.p0, a.p1 - b.p1, a.p2 - b.p2}; }

inline void transpose6(const double* A, double* At) {
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) At[j * N + i] = A[i * N + j];
}

}  // namespace

void BlockTridiagonal::resize(int n_blocks, bool factors) {
    nb_ = n_blocks;
    for (auto* v : {&lower_, &diag_, &upper_})
        v->assign(static_cast<size_t>(kBlockSize) * nb_, 0.0);
    for (auto* v : {&inv_, &inv_t_, &mult_t_, &back_t_})
        v->assign(factors ? static_cast<size_t>(kBlockSize) * nb_ : 0, 0.0);
}

void BlockTridiagonal::set_zero(int first_row) {
    for (auto* v : {&lower_, &diag_, &upper_})
        std::fill(v->begin() + static_cast<size_t>(kBlockSize) * first_row, v->end(), 0.0);
}

double* BlockTridiagonal::block(int row, int col) {
    if (row == col) return diag(row);
    return col < row ? lower(row) : upper(row);
}

bool BlockTridiagonal::factorise(int first_row) {
    // D'_0 = D_0; M_b = L_b D'_{b-1}^{-1}; D'_b = D_b - M_b U_{b-1}; B_b = D'_b^{-1} U_b
    double dp[kBlockSize];
    for (int b = first_row; b < nb_; ++b) {
        std::copy(diag(b), diag(b) + kBlockSize, dp);
        double tmp[kBlockSize];
        if (b > 0) {
            matmul6(lower(b), &inv_[kBlockSize * (b - 1)], tmp);
            double mu[kBlockSize];
            matmul6(tmp, upper(b - 1), mu);
            for (int k = 0; k < kBlockSize; ++k) dp[k] -= mu[k];
            transpose6(tmp, &mult_t_[kBlockSize * b]);
        }
        if (!invert6(dp, &inv_[kBlockSize * b])) return false;
        transpose6(&inv_[kBlockSize * b], &inv_t_[kBlockSize * b]);
        if (b + 1 < nb_) {
            matmul6(&inv_[kBlockSize * b], upper(b), tmp);
            transpose6(tmp, &back_t_[kBlockSize * b]);
        }
    }
    // the row above first_row keeps its factors; its upper block is part of that row
    return true;
}

void BlockTridiagonal::solve(double* y) const {
    // forward: y_b -= M_b y_{b-1}; backward: y_b = D'_b^{-1} y_b - B_b y_{b+1}. The recursions
    // are sequential (latency-bound), so the independent products D'_b^{-1} y_b run in the
    // forward sweep, as soon as y_b is final, and are kept in y_b; the block that carries a
    // recursion stays in registers. The same operations on the same values as the two plain
    // sweeps, so the same bits.
    if (nb_ == 0) return;
    Six p = load6(y);  // y_{b-1}, final for the forward sweep
    for (int b = 1; b < nb_; ++b) {
        double* yb = &y[N * b];
        const Six n = load6(yb) - matvec6_t(&mult_t_[kBlockSize * b], p);
        store6(yb - N, matvec6_t(&inv_t_[kBlockSize * (b - 1)], p));
        p = n;
    }
    Six z = matvec6_t(&inv_t_[kBlockSize * (nb_ - 1)], p);  // the last block: y = D'^{-1} y
    store6(&y[N * (nb_ - 1)], z);
    for (int b = nb_ - 2; b >= 0; --b) {
        double* yb = &y[N * b];
        z = load6(yb) - matvec6_t(&back_t_[kBlockSize * b], z);
        store6(yb, z);
    }
}

}  // namespace uqdrill
