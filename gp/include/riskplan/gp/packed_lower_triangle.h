#pragma once
// A lower-triangular matrix L grown one row at a time and stored at (nearly) its exact size:
// rows come in blocks of kRowsPerBlock; block b holds rows [r₀, r₁) = [32b, 32b + 32) as a
// row-major 32 × r₁ rectangle (the zeros above the diagonal of its own 32×32 corner are the
// only padding, 16 doubles per row). Blocks are allocated exactly when first needed and never
// moved, so an n-row factor holds n(n+1)/2 + O(16n) doubles (not capacity² as with doubling)
// and an append copies only the new row. docs/math.md#gp-hazard (storage).
//
// The solves go block by block, so the bulk of the work is one matrix-vector product per
// block (Eigen's GEMV) rather than a dot product per row:
//   L v = b:   v_B = L_BB⁻¹ (b_B − L_{B,0:r₀} v_{0:r₀})
//   Lᵀ u = v:  for B from the last block: u_B = L_BB⁻ᵀ v_B, v_{0:r₀} −= L_{B,0:r₀}ᵀ u_B
#include <Eigen/Core>
#include <algorithm>
#include <cstddef>
#include <memory>
#include <vector>

namespace riskplan::detail {

class PackedLowerTriangle {
 public:
  static constexpr Eigen::Index kRowsPerBlock = 32;

  Eigen::Index rows() const { return rows_; }

  // Appends row n = rows(): `lower` holds L_{n,0:n} (n entries), `diagonal` L_nn.
  void appendRow(const Eigen::Ref<const Eigen::VectorXd>& lower, double diagonal) {
    const Eigen::Index n = rows_;
    if (n % kRowsPerBlock == 0) {
      const std::size_t entries = static_cast<std::size_t>(kRowsPerBlock * (n + kRowsPerBlock));
      blocks_.emplace_back(new double[entries]());  // zeroed: the corner's upper part
    }
    double* row = rowData(n);
    Eigen::Map<Eigen::VectorXd>(row, n) = lower;
    row[n] = diagonal;
    ++rows_;
  }

  // Replaces the whole factor by the lower triangle of `dense` (n×n).
  void assign(const Eigen::Ref<const Eigen::MatrixXd>& dense) {
    clear();
    Eigen::VectorXd row;
    for (Eigen::Index i = 0; i < dense.rows(); ++i) {
      row = dense.row(i).head(i).transpose();
      appendRow(row, dense(i, i));
    }
  }

  void clear() {
    blocks_.clear();
    rows_ = 0;
  }

  // L_{i,0:i+1}: row i including its diagonal entry.
  Eigen::Map<const Eigen::VectorXd> row(Eigen::Index i) const {
    return Eigen::Map<const Eigen::VectorXd>(rowData(i), i + 1);
  }

  // b ← L⁻¹b and b ← L⁻ᵀb over the first rows() entries of b.
  void solveInPlace(Eigen::Ref<Eigen::VectorXd> b) const { forwardSolve(b); }
  void transposeSolveInPlace(Eigen::Ref<Eigen::VectorXd> b) const { backwardSolve(b); }

  // The same for every column of B at once: the block recursions with matrix products (GEMM)
  // in place of the matrix-vector ones, so m right-hand sides stream L through the cache once
  // instead of m times (docs/math.md#risk-batch).
  void solveColumnsInPlace(Eigen::Ref<Eigen::MatrixXd> b) const { forwardSolve(b); }
  void transposeSolveColumnsInPlace(Eigen::Ref<Eigen::MatrixXd> b) const { backwardSolve(b); }

  // The factor as a dense n×n lower-triangular matrix (zeros above the diagonal).
  Eigen::MatrixXd toDense() const {
    Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(rows_, rows_);
    for (Eigen::Index i = 0; i < rows_; ++i) dense.row(i).head(i + 1) = row(i).transpose();
    return dense;
  }

  // Bytes allocated for the entries (blocks), excluding the small block table.
  std::size_t allocatedBytes() const {
    std::size_t entries = 0;
    for (std::size_t b = 0; b < blocks_.size(); ++b) {
      entries += static_cast<std::size_t>(kRowsPerBlock * kRowsPerBlock) * (b + 1);
    }
    return entries * sizeof(double);
  }

  PackedLowerTriangle() = default;
  PackedLowerTriangle(PackedLowerTriangle&&) noexcept = default;
  PackedLowerTriangle& operator=(PackedLowerTriangle&&) noexcept = default;
  PackedLowerTriangle(const PackedLowerTriangle& other) { copyFrom(other); }
  PackedLowerTriangle& operator=(const PackedLowerTriangle& other) {
    if (this != &other) copyFrom(other);
    return *this;
  }

 private:
  // The block recursions of the header comment, for a vector or a matrix of right-hand sides.
  template <typename Rhs>
  void forwardSolve(Rhs& b) const {
    for (Eigen::Index first = 0; first < rows_; first += kRowsPerBlock) {
      const Eigen::Index m = std::min(kRowsPerBlock, rows_ - first);
      auto b_block = b.middleRows(first, m);
      if (first > 0) b_block.noalias() -= rectangle(first, m) * b.topRows(first);
      corner(first, m).template triangularView<Eigen::Lower>().solveInPlace(b_block);
    }
  }
  template <typename Rhs>
  void backwardSolve(Rhs& b) const {
    if (rows_ == 0) return;
    for (Eigen::Index first = (rows_ - 1) / kRowsPerBlock * kRowsPerBlock; first >= 0;
         first -= kRowsPerBlock) {
      const Eigen::Index m = std::min(kRowsPerBlock, rows_ - first);
      auto b_block = b.middleRows(first, m);
      corner(first, m).transpose().template triangularView<Eigen::Upper>().solveInPlace(b_block);
      if (first > 0) b.topRows(first).noalias() -= rectangle(first, m).transpose() * b_block;
    }
  }

  using RowMajorMap = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                                     Eigen::RowMajor>,
                                 0, Eigen::OuterStride<>>;

  // Block of row i: rows [r₀, r₀ + 32), row stride r₀ + 32.
  double* rowData(Eigen::Index i) const {
    const Eigen::Index block = i / kRowsPerBlock;
    const Eigen::Index first = block * kRowsPerBlock;
    return blocks_[static_cast<std::size_t>(block)].get() + (i - first) * (first + kRowsPerBlock);
  }
  // L_{r₀:r₀+m, 0:r₀} and L_{r₀:r₀+m, r₀:r₀+m} of the block starting at row `first`.
  RowMajorMap rectangle(Eigen::Index first, Eigen::Index m) const {
    return RowMajorMap(rowData(first), m, first, Eigen::OuterStride<>(first + kRowsPerBlock));
  }
  RowMajorMap corner(Eigen::Index first, Eigen::Index m) const {
    return RowMajorMap(rowData(first) + first, m, m, Eigen::OuterStride<>(first + kRowsPerBlock));
  }

  void copyFrom(const PackedLowerTriangle& other) {
    clear();
    for (Eigen::Index i = 0; i < other.rows_; ++i) {
      const auto r = other.row(i);
      appendRow(r.head(i), r(i));
    }
  }

  std::vector<std::unique_ptr<double[]>> blocks_;
  Eigen::Index rows_ = 0;
};

}  // namespace riskplan::detail
