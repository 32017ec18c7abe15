#pragma once
/// \file
/// The follower's NXT program of the dissertation's section 5.2 (Fig. 5.6-5.9) as
/// sampled-data logic, run every `period`:
///  - the virtual spring-mass-damper of the formation link, whose elongation is the
///    ultrasonic distance and whose speed, through the (negative) speed gain, is the
///    follower's speed command; an LQR servo or a PID sets its force;
///  - a rate limiter on the speed command, wheel power clipped to +-60 %;
///  - beyond 100 cm the robot stops but keeps tracking the light, below 20 cm all
///    three motors stop;
///  - the light-tracking head: a PID on the difference of the two light readings
///    drives the head motor, and the robot steers from the head angle.
/// The program sees only what the sensors return (whole centimetres, 255 = no echo,
/// whole-percent light readings, whole-degree head encoder), never the truth.

#include <cmath>

#include <vector>

#include "tfc/control/law.hpp"
#include "tfc/control/limits.hpp"
#include "tfc/core/error.hpp"
#include "tfc/core/angles.hpp"
#include "tfc/models/spring_mass_damper.hpp"

namespace tfc::nxt {

/// running: formation loop active; holding: beyond range, wheels stop, head tracks;
/// halted: collision threat, all motors stop.
enum class FollowerMode { running = 0, holding = 1, halted = 2 };

struct FollowerProgramConfig {
  static LqrServoLaw default_lqr() {
    LqrServoLaw lqr;
    lqr.Ki = -0.8165;
    lqr.Kx = (Eigen::RowVectorXd(2) << 5.2837, 12.3504).finished();
    return lqr;
  }
  double period = 0.005;  ///< [s]
  /// The link's law, sampled every period: by default the dissertation's LQR servo gains over
  /// [xi; d, d'] (a PID in the dissertation's other experiment: Pid{2, 2.2, 0.5, 100}).
  Law law = default_lqr();
  SpringMassDamper smd{};
  bool rest_at_setpoint = true;        ///< spring rest length = reference (else 0)
  double setpoint_time_constant = 0;   ///< first-order filter on the received setpoint [s]; 0 = none
  double speed_gain = -200.6;  ///< wheel power [%] per SMD speed [m/s] (-100 / top speed); negative: motor mounting
  double rate_limit = 100;             ///< [% per s] on the speed command
  double power_limit = 60;             ///< [%] per wheel
  int stop_beyond_cm = 100, halt_below_cm = 20;
  Pid head_pid{0.5, 0, 0.02, 50};      ///< light difference [%] -> head motor power [%]
  double head_power_limit = 100;       ///< [%]
  double steering_gain = 40;           ///< wheel power difference [%] per rad of head angle
};

struct FollowerInputs {
  int distance_cm = 255;
  double light_left = 0, light_right = 0;  ///< [%]
  double head_angle = 0;                   ///< encoder [rad]
  double setpoint = 0;                     ///< formation distance [m], as received
};

struct FollowerCommands {
  double left = 0, right = 0, head = 0;  ///< motor powers [%]
  double speed = 0;                      ///< speed command after the rate limiter and clip [%]
  double force = 0;                      ///< SMD control force
};

class FollowerProgram {
 public:
  explicit FollowerProgram(FollowerProgramConfig config = {}) : c_(std::move(config)) {
    if (!(c_.period > 0)) throw InputError(ErrorCode::invalid_argument, "follower program: period must be > 0");
    if (const auto* lqr = c_.law.get<LqrServoLaw>(); lqr && (lqr->Kx.size() != 2 || lqr->Ki == 0))
      throw InputError(ErrorCode::invalid_argument, "follower program: the LQR gain needs K = [Ki, Kd, Kv] with Ki != 0");
    law_.assign(std::size_t(c_.law.states()), 0.0);
    if (!(c_.halt_below_cm < c_.stop_beyond_cm))
      throw InputError(ErrorCode::invalid_argument, "follower program: halt distance must be below the stop distance");
    limiter_ = {c_.rate_limit, c_.rate_limit, 0};
  }
  const FollowerProgramConfig& config() const { return c_; }

  /// Called when the program starts: the setpoint filter starts at the setpoint and
  /// the formation loop at rest (see engage).
  void start(const FollowerInputs& in) {
    reference_ = in.setpoint;
    engage(in.distance_cm / 100.0);
    started_ = true;
  }
  bool started() const { return started_; }

  FollowerCommands step(const FollowerInputs& in) {
    if (!started_) start(in);
    const double dt = c_.period;
    reference_ = c_.setpoint_time_constant > 0
                     ? reference_ + (1 - std::exp(-dt / c_.setpoint_time_constant)) * (in.setpoint - reference_)
                     : in.setpoint;
    const FollowerMode previous = mode_;
    mode_ = in.distance_cm < c_.halt_below_cm    ? FollowerMode::halted
            : in.distance_cm > c_.stop_beyond_cm ? FollowerMode::holding
                                                  : FollowerMode::running;
    if (mode_ == FollowerMode::running && previous != FollowerMode::running) engage(in.distance_cm / 100.0);
    FollowerCommands out;
    if (mode_ == FollowerMode::halted) {
      limiter_.output = 0;
      smd_[1] = 0;
      return out;
    }
    if (mode_ == FollowerMode::running) {
      smd_[0] = in.distance_cm / 100.0;  // the link's elongation is the measured distance
      const auto s = signals();
      c_.law.settle(s);  // a sampled relay takes the level its switching function asks for at each tick
      out.force = c_.law.output(s, law_.data());
      c_.law.sample(s, law_.data(), dt);
      double dsmd[2];
      c_.smd.derivatives(smd_, out.force, 0.0, c_.rest_at_setpoint ? reference_ : 0.0, dsmd);
      smd_[1] += dt * dsmd[1];
      limiter_.update(c_.speed_gain * smd_[1], dt);
      limiter_.output = saturate(limiter_.output, c_.power_limit);
    } else {
      smd_[1] = 0;  // out of range: stop driving, keep tracking the light
      limiter_.output = 0;
    }
    out.speed = limiter_.output;
    const LoopSignals light{in.light_left - in.light_right, 0.0, nullptr};
    out.head = saturate(c_.head_pid.output(light, head_pid_), c_.head_power_limit);
    c_.head_pid.sample(light, head_pid_, dt);
    const double steer = c_.steering_gain * in.head_angle;
    out.left = saturate(out.speed - steer, c_.power_limit);
    out.right = saturate(out.speed + steer, c_.power_limit);
    return out;
  }

  FollowerMode mode() const { return mode_; }
  double reference() const { return reference_; }
  double smd_speed() const { return smd_[1]; }

 private:
  /// Starts the formation loop at distance d with zero force and the SMD at rest, so
  /// that neither the program's start nor a return into range kicks the follower.
  void engage(double d) {
    smd_[0] = d;
    smd_[1] = 0;
    c_.law.rebase(0.0, signals(), law_.data());
    c_.law.settle(signals());
  }
  /// The link's loop: e = reference - d on the SMD states [d, d'].
  LoopSignals signals() const { return {reference_ - smd_[0], -smd_[1], smd_}; }

  FollowerProgramConfig c_;
  RateLimiter limiter_;
  bool started_ = false;
  FollowerMode mode_ = FollowerMode::running;  ///< engage() ran in start()
  double reference_ = 0;
  double smd_[2] = {0, 0};  ///< SMD [elongation, speed]
  std::vector<double> law_;  ///< the law's states, as many as it has
  double head_pid_[2] = {0, 0};
};

}  // namespace tfc::nxt
