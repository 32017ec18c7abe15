#pragma once
/// \file
/// The exact flow of a large affine system x' = A x + b whose A is sparse (a consensus
/// formation of thousands of vehicles: each reads a few neighbours), where the dense
/// ladder of tfc/sim/affine_flow.hpp would hold n x n matrices. Only the action of the
/// exponential on the state is formed (Al-Mohy & Higham, "Computing the action of the
/// matrix exponential", SIAM J. Sci. Comput. 33, 2011): the truncated Taylor series of
/// e^{(Ã - mu I) s / q}, q substeps of m terms, on the augmented state [x; 1] with
/// Ã = [A b; 0 0], chosen from the 1-norm by the backward-error bounds theta_m of double
/// precision, with their early stop, and the shift mu = trace(A) / (n + 1) that narrows
/// the norm. Each term is one sparse product: the cost is linear in the nonzeros.

#include <Eigen/SparseCore>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "tfc/core/error.hpp"

namespace tfc::sim {

class SparseAffineFlow {
 public:
  using Matrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;

  explicit SparseAffineFlow(Matrix A) : A_(std::move(A)) {
    if (A_.rows() != A_.cols() || A_.rows() == 0)
      throw InputError(ErrorCode::dimension_mismatch,
                       tfc::detail::concat("sparse flow: A must be square and not empty, got ", A_.rows(), " x ", A_.cols()));
    A_.makeCompressed();
    double trace = 0;
    for (Eigen::Index i = 0; i < A_.rows(); ++i) trace += A_.coeff(i, i);
    if (!std::isfinite(trace)) throw InputError(ErrorCode::non_finite, "sparse flow: A has a non-finite entry");
    mu_ = trace / double(A_.rows() + 1);
    // ||A - mu I||_1: A's column sums with the shift on the diagonal (b's column is
    // bounded at each advance, where b is known).
    std::vector<double> column(std::size_t(A_.cols()), 0.0);
    for (Eigen::Index i = 0; i < A_.outerSize(); ++i)
      for (Matrix::InnerIterator it(A_, i); it; ++it)
        column[std::size_t(it.col())] += std::abs(it.value() - (it.col() == i ? mu_ : 0.0));
    for (Eigen::Index j = 0; j < A_.cols(); ++j)
      if (A_.coeff(j, j) == 0) column[std::size_t(j)] += std::abs(mu_);
    norm_ = *std::max_element(column.begin(), column.end());
    if (!std::isfinite(norm_)) throw InputError(ErrorCode::non_finite, "sparse flow: A has a non-finite entry");
  }

  const Matrix& A() const { return A_; }

  /// x <- x(t + s) under x' = A x + b, s >= 0.
  void advance(Eigen::VectorXd& x, const Eigen::VectorXd& b, double s) const {
    if (!(s > 0)) return;
    // ||(Ã - mu I) s||_1, with b's column scaled to at most ||A||_1 (the augmented state's
    // last entry scaled up alike: the same series, whose backward error is then tol
    // relative to A and to b, as Al-Mohy & Higham's section 2 does).
    const double norm = std::max(norm_, std::min(b.cwiseAbs().sum(), norm_) + std::abs(mu_)) * s;
    // The (m, q) of least m q with ||(Ã - mu I) s|| / q <= theta_m.
    int m = 0;
    long q = 1;
    for (std::size_t k = 0; k < ms.size(); ++k) {
      const long steps = std::max(1L, long(std::ceil(norm / thetas[k])));
      if (m == 0 || long(ms[k]) * steps < long(m) * q) m = ms[k], q = steps;
    }
    const double h = s / double(q), eta = std::exp(mu_ * h), b_size = b.size() ? b.cwiseAbs().maxCoeff() : 0.0;
    Eigen::VectorXd& term = term_;
    for (long step = 0; step < q; ++step) {
      // [v; sigma] <- the series of e^{(Ã - mu I) h} [x; 1], term by term.
      term = x;
      double sigma = 1, previous = std::numeric_limits<double>::infinity();
      for (int k = 1; k <= m; ++k) {
        product_.noalias() = A_ * term;
        product_ += sigma * b - mu_ * term;
        term = (h / k) * product_;
        sigma *= -mu_ * h / k;
        x += term;
        const double size = term.cwiseAbs().maxCoeff() + std::abs(sigma) * b_size * h;  // and what sigma adds next
        if (size + previous <= tolerance * x.cwiseAbs().maxCoeff()) break;  // two small terms: converged
        previous = size;
      }
      x *= eta;
    }
  }

  /// A read off an affine f (f(x) = A x + b) where the columns of each colour share no row:
  /// b = f(0), and per colour f(the sum of its unit vectors) - b gives each of its
  /// columns on its rows (`rows_of(j)`). Exact zeros are dropped.
  template <typename F, typename Rows>
  static Matrix probe(Eigen::Index n, const std::vector<int>& colour, int colours, const F& f, const Rows& rows_of) {
    Eigen::VectorXd b(n), unit = Eigen::VectorXd::Zero(n), fu(n);
    f(unit.data(), b.data());
    std::vector<Eigen::Triplet<double>> entries;
    std::vector<std::vector<Eigen::Index>> columns(static_cast<std::size_t>(colours));
    for (Eigen::Index j = 0; j < n; ++j) columns[std::size_t(colour[std::size_t(j)])].push_back(j);
    for (const auto& group : columns) {
      if (group.empty()) continue;
      for (const auto j : group) unit(j) = 1;
      f(unit.data(), fu.data());
      for (const auto j : group) {
        unit(j) = 0;
        for (const auto r : rows_of(j))
          if (const double a = fu(r) - b(r); a != 0) entries.emplace_back(r, j, a);
      }
    }
    Matrix A(n, n);
    A.setFromTriplets(entries.begin(), entries.end());
    return A;
  }

 private:
  // Al-Mohy & Higham's theta_m for double precision (their table A.3), m >= 20: the
  // larger m, the fewer products per unit of norm.
  static constexpr std::array<int, 8> ms{20, 25, 30, 35, 40, 45, 50, 55};
  static constexpr std::array<double, 8> thetas{1.44, 2.43, 3.54, 4.7, 6.0, 7.2, 8.5, 9.9};
  static constexpr double tolerance = 0x1.0p-53;

  Matrix A_;
  double mu_ = 0, norm_ = 0;
  mutable Eigen::VectorXd term_, product_;
};

}  // namespace tfc::sim
