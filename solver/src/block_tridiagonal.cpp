#include "block_tridiagonal.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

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
// y -= A x
inline void matvec6_sub(const double* A, const double* x, double* y) {
    for (int i = 0; i < N; ++i) {
        double s = 0.0;
        for (int k = 0; k < N; ++k) s += A[i * N + k] * x[k];
        y[i] -= s;
    }
}
// y = A x
inline void matvec6(const double* A, const double* x, double* y) {
    for (int i = 0; i < N; ++i) {
        double s = 0.0;
        for (int k = 0; k < N; ++k) s += A[i * N + k] * x[k];
        y[i] = s;
    }
}

}  // namespace

void BlockTridiagonal::resize(int n_blocks, bool factors) {
    nb_ = n_blocks;
    for (auto* v : {&lower_, &diag_, &upper_})
        v->assign(static_cast<size_t>(kBlockSize) * nb_, 0.0);
    for (auto* v : {&inv_, &mult_, &back_})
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
        if (b > 0) {
            double* m = &mult_[kBlockSize * b];
            matmul6(lower(b), &inv_[kBlockSize * (b - 1)], m);
            double mu[kBlockSize];
            matmul6(m, upper(b - 1), mu);
            for (int k = 0; k < kBlockSize; ++k) dp[k] -= mu[k];
        }
        if (!invert6(dp, &inv_[kBlockSize * b])) return false;
        if (b + 1 < nb_) matmul6(&inv_[kBlockSize * b], upper(b), &back_[kBlockSize * b]);
    }
    // the row above first_row keeps its factors; its upper block is part of that row
    return true;
}

void BlockTridiagonal::solve(double* y) const {
    for (int b = 1; b < nb_; ++b) matvec6_sub(&mult_[kBlockSize * b], &y[N * (b - 1)], &y[N * b]);
    double t[N];
    for (int b = nb_ - 1; b >= 0; --b) {
        matvec6(&inv_[kBlockSize * b], &y[N * b], t);
        if (b + 1 < nb_) matvec6_sub(&back_[kBlockSize * b], &y[N * (b + 1)], t);
        std::copy(t, t + N, &y[N * b]);
    }
}

}  // namespace uqdrill
