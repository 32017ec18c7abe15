#pragma once
/// \file
/// A block's linearisation about a point (its states x, its inputs u, the time t):
/// dx' = A dx + B du, dy = C dx + D du, the inputs and outputs concatenated in port
/// order. linearise() takes the block's own (Block::linearisation: declared matrices, or
/// the exact Jacobians of tfc/models/model_blocks.hpp) and central differences of its
/// derivatives and outputs only where it has none; difference_linearisation() always
/// takes the differences, the reference a block's own is held against.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "tfc/core/error.hpp"
#include "tfc/sim/block.hpp"

namespace tfc::sim {

/// A point of a block: t, x (state_size()), xd (discrete_size(), held), u (the inputs
/// concatenated in port order).
struct OperatingPoint {
  double t = 0;
  Eigen::VectorXd x, xd, u;
};

namespace detail {
/// Checks the point's sizes against the block's, naming what differs.
inline void require_point(const Block& b, const OperatingPoint& p) {
  const auto check = [](Eigen::Index given, Eigen::Index wanted, const char* what) {
    if (given != wanted)
      throw InputError(ErrorCode::dimension_mismatch,
                       tfc::detail::concat("linearise: the point has ", given, " ", what, ", the block ", wanted));
  };
  check(p.x.size(), b.state_size(), "states");
  check(p.xd.size(), b.discrete_size(), "discrete states");
  check(p.u.size(), total_size(b.input_ports()), "input values");
}
/// Runs f(context) on the point, its input vector split into the block's ports.
template <typename F>
auto with_context(const Block& b, const OperatingPoint& p, const Eigen::VectorXd& x, const Eigen::VectorXd& u, F&& f) {
  std::vector<const double*> ports;
  Eigen::Index at = 0;
  for (const auto& port : b.input_ports()) ports.push_back(u.data() + at), at += port.size;
  return f(BlockContext{p.t, x.data(), p.xd.data(), ports.data()});
}
}  // namespace detail

/// The block's context at a point (pointers into p, which must outlive its use).
template <typename F>
auto at_point(const Block& b, const OperatingPoint& p, F&& f) {
  detail::require_point(b, p);
  return detail::with_context(b, p, p.x, p.u, std::forward<F>(f));
}

/// Central differences of the block's derivatives and outputs about p, each variable
/// moved by step * max(1, |value|).
inline LinearModel difference_linearisation(const Block& b, const OperatingPoint& p, double step = 1e-6) {
  detail::require_point(b, p);
  const Eigen::Index n = b.state_size(), m = p.u.size(), ny = total_size(b.output_ports());
  LinearModel L{Eigen::MatrixXd(n, n), Eigen::MatrixXd(n, m), Eigen::MatrixXd(ny, n), Eigen::MatrixXd(ny, m)};
  Eigen::VectorXd x = p.x, u = p.u, dx_plus(n), dx_minus(n), y_plus(ny), y_minus(ny);
  const auto evaluate = [&](Eigen::VectorXd& dx, Eigen::VectorXd& y) {
    detail::with_context(b, p, x, u, [&](const BlockContext& c) {
      if (n > 0) b.derivatives(c, dx.data());
      if (ny > 0) b.output(c, y.data());
      return 0;
    });
  };
  // Column i of F and G: the derivatives and outputs moved by v(i) (v: x or u).
  const auto column = [&](Eigen::VectorXd& v, Eigen::Index i, Eigen::MatrixXd& F, Eigen::MatrixXd& G) {
    const double saved = v(i), h = step * std::max(1.0, std::abs(saved));
    v(i) = saved + h;
    evaluate(dx_plus, y_plus);
    v(i) = saved - h;
    evaluate(dx_minus, y_minus);
    v(i) = saved;
    F.col(i) = (dx_plus - dx_minus) / (2 * h);
    G.col(i) = (y_plus - y_minus) / (2 * h);
  };
  for (Eigen::Index i = 0; i < n; ++i) column(x, i, L.A, L.C);
  for (Eigen::Index i = 0; i < m; ++i) column(u, i, L.B, L.D);
  return L;
}

/// The block's own linearisation about p where it has one, else difference_linearisation.
inline LinearModel linearise(const Block& b, const OperatingPoint& p) {
  auto own = at_point(b, p, [&](const BlockContext& c) { return b.linearisation(c); });
  return own ? std::move(*own) : difference_linearisation(b, p);
}

}  // namespace tfc::sim
