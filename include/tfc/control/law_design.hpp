#pragma once
/// \file
/// A law as a configuration asks for it: an LQR servo by its weights (designed here on
/// the host's linear design model), or any other law as it is. One place turns the
/// request into a tfc::Law, for every host.

#include <optional>
#include <variant>

#include "tfc/control/law.hpp"
#include "tfc/control/lqr.hpp"

namespace tfc {

/// An LQR servo to be designed: Q = diag(q) over [xi; design model states], R = r.
struct LqrServoWeights {
  Eigen::VectorXd q;
  double r = 1;
  bool anti_windup = false;  ///< conditional integration at the actuator limit
};

using LawSpec = std::variant<LqrServoWeights, Pid, RelaySmc, BoundaryLayerSmc, SuperTwistingSmc, UserLaw>;
using DynamicServoDesign = LqrServoResult<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::Dynamic>;

struct DesignedLaw {
  Law law;
  std::optional<DynamicServoDesign> lqr;  ///< the design, for an LQR servo
};

/// The law `spec` asks for, on the design model x' = A x + B u tracking y = C x.
/// limit > 0 bounds the output (the actuator); `host` names the caller in errors.
inline DesignedLaw design_law(const LawSpec& spec, const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                              const Eigen::MatrixXd& C, double limit, const char* host) {
  DesignedLaw out = std::visit(
      [&](const auto& s) -> DesignedLaw {
        if constexpr (std::is_same_v<std::decay_t<decltype(s)>, LqrServoWeights>) {
          if (s.q.size() != A.rows() + C.rows())
            throw InputError(ErrorCode::dimension_mismatch,
                             detail::concat(host, ": lqr Q needs ", A.rows() + C.rows(),
                                            " diagonal entries ([xi; design model states]), got ", s.q.size()));
          auto design = lqr_servo(A, B, C, Eigen::MatrixXd(s.q.asDiagonal()), Eigen::MatrixXd::Constant(1, 1, s.r));
          Law law = LqrServoLaw::from(design, s.anti_windup);
          return {std::move(law), std::move(design)};
        } else {
          return {Law(s), std::nullopt};
        }
      },
      spec);
  if (limit > 0) out.law.set_limit(limit);
  return out;
}

}  // namespace tfc
