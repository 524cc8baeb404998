#include "block_tridiagonal.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "simd.hpp"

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
// C = A B
inline void matmul6(const double* A, const double* B, double* C) {
    for (int i = 0; i < N; ++i)
        for (int j = 0; j < N; ++j) {
            double s = 0.0;
            for (int k = 0; k < N; ++k) s += A[i * N + k] * B[k * N + j];
            C[i * N + j] = s;
        }
}
// s = A x from the transpose At = A^T (A column-major): each s_i is summed in the order of a
// row-major dot product (((0 + A_i0 x_0) + A_i1 x_1) + ...), so the result is that of the
// plain loop bit for bit, but the six rows run side by side in pairs (simd.hpp; the compiler
// does not vectorise the row-major dot product, whose sum it may not reorder)
inline void matvec6_t(const double* At, const double* x, double* s) {
    v2d a0 = splat2(0.0), a1 = a0, a2 = a0;
    for (int k = 0; k < N; ++k) {
        const v2d xk = splat2(x[k]);
        const double* c = At + k * N;
        a0 += load2(c) * xk;
        a1 += load2(c + 2) * xk;
        a2 += load2(c + 4) * xk;
    }
    store2(s, a0);
    store2(s + 2, a1);
    store2(s + 4, a2);
}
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
    // forward: y_b -= M_b y_{b-1}; backward: y_b = D'_b^{-1} y_b - B_b y_{b+1}
    double s[N];
    for (int b = 1; b < nb_; ++b) {
        matvec6_t(&mult_t_[kBlockSize * b], &y[N * (b - 1)], s);
        for (int i = 0; i < N; ++i) y[N * b + i] -= s[i];
    }
    double t[N];
    for (int b = nb_ - 1; b >= 0; --b) {
        matvec6_t(&inv_t_[kBlockSize * b], &y[N * b], t);
        if (b + 1 < nb_) {
            matvec6_t(&back_t_[kBlockSize * b], &y[N * (b + 1)], s);
            for (int i = 0; i < N; ++i) t[i] -= s[i];
        }
        std::copy(t, t + N, &y[N * b]);
    }
}

}  // namespace uqdrill
