#pragma once
/// \file
/// tfc::Law: any of the library's control laws, or a user's (tfc::UserLaw,
/// tfc/control/user_law.hpp), behind the one interface of tfc/control/control_law.hpp.
/// Hosts hold a Law and never switch over the kinds. A user's law needs no edit here.

#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <variant>

#include "tfc/control/lqr_servo_law.hpp"
#include "tfc/control/pid.hpp"
#include "tfc/control/sliding_mode.hpp"
#include "tfc/control/user_law.hpp"

namespace tfc {

namespace detail {
template <typename L, typename = void>
struct has_surface : std::false_type {};
template <typename L>
struct has_surface<L, std::void_t<decltype(std::declval<L>().surface)>> : std::true_type {};
}  // namespace detail

class Law {
 public:
  using Kinds = std::variant<LqrServoLaw, Pid, RelaySmc, BoundaryLayerSmc, SuperTwistingSmc, UserLaw>;

 private:
  Kinds kind_;
  template <typename F>
  decltype(auto) visit(F&& f) const { return std::visit(std::forward<F>(f), kind_); }

 public:

  template <typename L, typename = std::enable_if_t<!std::is_same_v<std::decay_t<L>, Law>>>
  Law(L&& law) : kind_(std::forward<L>(law)) {}  // NOLINT: implicit from any law

  int states() const { return visit([](const auto& l) { return l.states(); }); }
  double output(const LoopSignals& s, const double* x) const {
    return visit([&](const auto& l) { return l.output(s, x); });
  }
  void derivatives(const LoopSignals& s, const double* x, double* dx) const {
    visit([&](const auto& l) { l.derivatives(s, x, dx); });
  }
  void sample(const LoopSignals& s, double* x, double dt) const { visit([&](const auto& l) { l.sample(s, x, dt); }); }
  void rebase(double u, const LoopSignals& s, double* x) const { visit([&](const auto& l) { l.rebase(u, s, x); }); }
  void set_limit(double limit) {
    std::visit([&](auto& l) { l.set_limit(limit); }, kind_);
  }
  bool affine() const { return visit([](const auto& l) { return l.affine(); }); }
  /// The largest |output| the law can give (infinity where it declares no bound).
  double output_bound() const { return visit([](const auto& l) { return detail::output_bound(l); }); }
  bool switching() const { return visit([](const auto& l) { return l.switching(); }); }
  double switching_function(const LoopSignals& s) const {
    return visit([&](const auto& l) { return l.switching_function(s); });
  }
  int on_switch() {
    return std::visit([](auto& l) { return l.on_switch(); }, kind_);
  }
  int settle(const LoopSignals& s) {
    return std::visit([&](auto& l) { return l.settle(s); }, kind_);
  }

  /// The sliding surface of a sliding-mode law (for monitoring), none for the others.
  std::optional<SlidingSurface> sliding_surface() const {
    return visit([](const auto& l) -> std::optional<SlidingSurface> {
      if constexpr (detail::has_surface<std::decay_t<decltype(l)>>::value) return l.surface;
      return std::nullopt;
    });
  }

  /// The law of kind L, or null.
  template <typename L>
  const L* get() const { return std::get_if<L>(&kind_); }
  const Kinds& kind() const { return kind_; }
};

}  // namespace tfc
