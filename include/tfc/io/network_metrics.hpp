#pragma once
/// \file
/// The network part of a formation run's summary (issue 15): the messages' counts, the
/// link loop's stability margins (tfc/control/law_loop.hpp), each link's nominal delay
/// against the delay margin, and which links diverged, at what depth of the chain.

#include <nlohmann/json.hpp>

#include <cmath>

#include "tfc/control/law_loop.hpp"
#include "tfc/formation/formation.hpp"
#include "tfc/io/summary.hpp"

namespace tfc::io {

/// The margins of the links' law on the link, the loop broken at the link's force; null
/// for a relay, whose loop is not linear.
inline nlohmann::json link_margins_json(const Formation& formation) {
  const auto& smd = formation.config().link_dynamics;
  if (formation.link_law().switching()) return nullptr;  // a relay: relay_cycle_json
  const auto m = margins(law_loop(formation.link_law(), smd.A(), smd.B(), Eigen::RowVector2d(1, 0)), 0, 1e-4, 1e5);
  return {{"phase_margin_deg", finite_or_null(rad2deg(m.phase_margin))},
          {"gain_crossover_rad_s", finite_or_null(m.gain_crossover)},
          {"gain_margin", finite_or_null(m.gain_margin)},
          {"phase_crossover_rad_s", finite_or_null(m.phase_crossover)},
          {"delay_margin_s", finite_or_null(m.delay_margin)}};
}

/// A relay SMC's limit cycle on the link by the describing function, without a delay and
/// with `delay`; null for any other law.
inline nlohmann::json relay_cycle_json(const Formation& formation, double delay) {
  const auto* smc = formation.link_law().get<RelaySmc>();
  if (!smc) return nullptr;
  const auto& smd = formation.config().link_dynamics;
  const auto L = relay_linear_part(*smc, smd.A(), smd.B(), Eigen::RowVector2d(1, 0));
  const auto json_of = [&](double tau) -> nlohmann::json {
    const auto c = relay_limit_cycle(L, smc->relay.amplitude, tau);
    if (!c) return nullptr;
    return {{"delay_s", tau}, {"frequency_rad_s", c->frequency}, {"amplitude_on_s", c->amplitude}};
  };
  return {{"without_delay", json_of(0)}, {"with_nominal_delay", json_of(delay)}};
}

/// Null without a network.
inline nlohmann::json network_json(const Formation& formation) {
  const FormationNetwork* net = formation.chain().network();
  if (!net) return nullptr;
  const auto& c = net->config();
  const auto s = net->stats();
  const double T = c.channel.period, latency = c.channel.latency;
  const auto margins = link_margins_json(formation);
  const double margin = margins.is_object() && margins["delay_margin_s"].is_number() ? margins["delay_margin_s"].get<double>()
                                                                                      : std::nan("");
  nlohmann::json links = nlohmann::json::array();
  int diverged = 0, first_depth = 0, predicted_depth = 0, realised_depth = 0, agree = 0;
  double peak = 0;
  for (int i = 2; i <= formation.config().vehicles; ++i) {
    const int depth = net->depth(i);
    // The nominal delay: every hop's latency and its wait for the receiver's tick (half a
    // period on average with clocks of their own; on one clock the latency rounded up to
    // whole periods), and half a period for the sender's hold (a sampled signal lags T / 2).
    const int hops = c.architecture == NetworkArchitecture::relay ? depth : 1;
    const double hop = c.own_clocks ? latency + T / 2 : std::ceil(latency / T - 1e-9) * T;
    const double delay = hops * hop + T / 2;
    const double at = net->diverged_at(i);
    peak = std::max(peak, net->peak_error(i));
    if (std::isfinite(at)) {
      ++diverged;
      if (!first_depth || depth < first_depth) first_depth = depth;
    }
    if (std::isfinite(margin) && delay >= margin && (!predicted_depth || depth < predicted_depth)) predicted_depth = depth;
    // The per-link criterion: the link's own realised delay against the margin.
    const double realised = net->realised_delay(i);
    const bool unstable = std::isfinite(margin) && realised >= margin;
    if (unstable && (!realised_depth || depth < realised_depth)) realised_depth = depth;
    if (unstable == std::isfinite(at)) ++agree;
    links.push_back({{"link", i - 1}, {"depth", depth}, {"nominal_delay_s", delay}, {"realised_delay_s", realised},
                     {"predicted", std::isfinite(margin) ? nlohmann::json(unstable ? "unstable" : "stable") : nlohmann::json()},
                     {"diverged_at_s", finite_or_null(at)}, {"peak_error_m", net->peak_error(i)}});
  }
  return {{"architecture", to_string(c.architecture)},
          {"period_s", T},
          {"latency_s", latency},
          {"clocks", c.own_clocks ? "own" : "shared"},
          {"messages", {{"sent", s.sent}, {"lost", s.lost}, {"replaced", s.replaced}, {"received", s.received}}},
          {"ticks", s.ticks},
          {"max_sample_age_s", s.max_age},
          {"link_margins", margins},
          {"relay_limit_cycle", relay_cycle_json(formation, latency + T)},
          {"links", links},
          {"diverged_links", diverged},
          {"peak_link_error_m", peak},
          {"holds", diverged == 0},
          {"first_diverged_depth", first_depth ? nlohmann::json(first_depth) : nlohmann::json()},
          {"predicted_unstable_depth", predicted_depth ? nlohmann::json(predicted_depth) : nlohmann::json()},
          {"realised_unstable_depth", realised_depth ? nlohmann::json(realised_depth) : nlohmann::json()},
          {"links_predicted", agree}};
}

}  // namespace tfc::io
