// Linear algebra of the Newton step: a block-tridiagonal matrix of 6x6 blocks, factorised by
// block Thomas (block LU without pivoting between blocks, partial pivoting inside each block),
// with the inverses of the pivot blocks stored so that a solve is only 6x6 products.
#pragma once

#include <vector>

namespace uqdrill {

class BlockTridiagonal {
public:
    static constexpr int kBlock = 6;
    static constexpr int kBlockSize = kBlock * kBlock;

    explicit BlockTridiagonal(int n_blocks = 0, bool factors = true) { resize(n_blocks, factors); }
    // factors = false: storage of the matrix only (no factorise / solve)
    void resize(int n_blocks, bool factors = true);
    int n_blocks() const { return nb_; }

    // The blocks of the matrix (row-major 6x6): lower(b) = A(b, b-1), diag(b) = A(b, b),
    // upper(b) = A(b, b+1). lower(0) and upper(n-1) are not part of the matrix.
    double* lower(int b) { return &lower_[kBlockSize * b]; }
    double* diag(int b) { return &diag_[kBlockSize * b]; }
    double* upper(int b) { return &upper_[kBlockSize * b]; }
    const double* lower(int b) const { return &lower_[kBlockSize * b]; }
    const double* diag(int b) const { return &diag_[kBlockSize * b]; }
    const double* upper(int b) const { return &upper_[kBlockSize * b]; }
    // zero the block rows from `first_row` on
    void set_zero(int first_row = 0);
    // the block A(row, col) for |row - col| <= 1
    double* block(int row, int col);

    // Factorise the current matrix (it is kept); false if a pivot block is singular. With
    // first_row > 0 only the block rows from first_row on changed since the last
    // factorisation, and only their factors are made anew (block Thomas runs top down).
    bool factorise(int first_row = 0);
    // Solve A y = rhs in place with the last factorisation.
    void solve(double* y) const;

    // doubles allocated per block, with and without the factors (for memory accounting)
    static constexpr int kDoublesPerBlock = 7 * kBlockSize;
    static constexpr int kDoublesPerBlockMatrixOnly = 3 * kBlockSize;

private:
    int nb_ = 0;
    std::vector<double> lower_, diag_, upper_;
    // factors: inv_[b] = D'_b^{-1}, M_b = A(b, b-1) D'_{b-1}^{-1}, B_b = D'_b^{-1} A(b, b+1);
    // the solve reads them transposed (column-major: inv_t_, mult_t_, back_t_), so that its
    // 6x6 products run over the rows side by side
    std::vector<double> inv_, inv_t_, mult_t_, back_t_;
};

}  // namespace uqdrill
