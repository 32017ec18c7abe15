#pragma once
/// \file
/// The law set is open: a law of the user's own, a class in the user's own file that
/// models the law concept (tfc/control/control_law.hpp), is held by tfc::UserLaw behind
/// one virtual interface, and tfc::Law holds a UserLaw beside the library's kinds; the
/// hosts (the heading autopilot, a formation link, the NXT follower) and the engines run it
/// as they run those. register_law("lead_lag", factory) makes it readable from a scenario's
/// `type = "lead_lag"`: the factory gets the table's numbers (LawParameters) and returns
/// the law. No edit under include/tfc is needed for either.

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "tfc/control/control_law.hpp"
#include "tfc/core/error.hpp"

namespace tfc {

class UserLaw {
  struct Model {
    virtual ~Model() = default;
    virtual std::unique_ptr<Model> clone() const = 0;
    virtual int states() const = 0;
    virtual double output(const LoopSignals& s, const double* x) const = 0;
    virtual void derivatives(const LoopSignals& s, const double* x, double* dx) const = 0;
    virtual void sample(const LoopSignals& s, double* x, double dt) const = 0;
    virtual void rebase(double u, const LoopSignals& s, double* x) const = 0;
    virtual void set_limit(double limit) = 0;
    virtual bool affine() const = 0;
    virtual double output_bound() const = 0;
    virtual bool switching() const = 0;
    virtual double switching_function(const LoopSignals& s) const = 0;
    virtual int on_switch() = 0;
    virtual int settle(const LoopSignals& s) = 0;
  };
  template <typename L>
  struct Of final : Model {
    L law;
    explicit Of(L l) : law(std::move(l)) {}
    std::unique_ptr<Model> clone() const override { return std::make_unique<Of>(law); }
    int states() const override { return law.states(); }
    double output(const LoopSignals& s, const double* x) const override { return law.output(s, x); }
    void derivatives(const LoopSignals& s, const double* x, double* dx) const override { law.derivatives(s, x, dx); }
    void sample(const LoopSignals& s, double* x, double dt) const override { law.sample(s, x, dt); }
    void rebase(double u, const LoopSignals& s, double* x) const override { law.rebase(u, s, x); }
    void set_limit(double limit) override { law.set_limit(limit); }
    bool affine() const override { return law.affine(); }
    double output_bound() const override { return detail::output_bound(law); }
    bool switching() const override { return law.switching(); }
    double switching_function(const LoopSignals& s) const override { return law.switching_function(s); }
    int on_switch() override { return law.on_switch(); }
    int settle(const LoopSignals& s) override { return law.settle(s); }
  };

 public:
  /// Any type modelling the law concept, under a name (for errors and summaries).
  template <typename L, typename = std::enable_if_t<!std::is_same_v<std::decay_t<L>, UserLaw>>>
  UserLaw(std::string name, L&& law) : name_(std::move(name)), m_(std::make_unique<Of<std::decay_t<L>>>(std::forward<L>(law))) {}
  UserLaw(const UserLaw& o) : name_(o.name_), m_(o.m_->clone()) {}
  UserLaw& operator=(const UserLaw& o) {
    if (this != &o) name_ = o.name_, m_ = o.m_->clone();
    return *this;
  }
  UserLaw(UserLaw&&) noexcept = default;
  UserLaw& operator=(UserLaw&&) noexcept = default;

  const std::string& name() const { return name_; }
  /// The user's law itself, if it is an L.
  template <typename L>
  const L* get() const {
    const auto* of = dynamic_cast<const Of<L>*>(m_.get());
    return of ? &of->law : nullptr;
  }

  int states() const { return m_->states(); }
  double output(const LoopSignals& s, const double* x) const { return m_->output(s, x); }
  void derivatives(const LoopSignals& s, const double* x, double* dx) const { m_->derivatives(s, x, dx); }
  void sample(const LoopSignals& s, double* x, double dt) const { m_->sample(s, x, dt); }
  void rebase(double u, const LoopSignals& s, double* x) const { m_->rebase(u, s, x); }
  void set_limit(double limit) { m_->set_limit(limit); }
  bool affine() const { return m_->affine(); }
  double output_bound() const { return m_->output_bound(); }
  bool switching() const { return m_->switching(); }
  double switching_function(const LoopSignals& s) const { return m_->switching_function(s); }
  int on_switch() { return m_->on_switch(); }
  int settle(const LoopSignals& s) { return m_->settle(s); }

 private:
  std::string name_;
  std::unique_ptr<Model> m_;
};

/// A law's parameters as a scenario's table gives them: each key's numbers (a number is a
/// list of one). A factory reads what it needs; a key it never read is refused by the
/// reader, naming the key, as any other misspelt key.
class LawParameters {
 public:
  explicit LawParameters(std::map<std::string, std::vector<double>> values) : values_(std::move(values)) {}
  bool has(const std::string& key) const { return values_.count(key) > 0; }
  /// The key's one number; `fallback` where it is absent (none: the key is required).
  double number(const std::string& key, std::optional<double> fallback = std::nullopt) const {
    const auto it = values_.find(key);
    read_.insert(key);
    if (it == values_.end()) {
      if (fallback) return *fallback;
      throw InputError(ErrorCode::invalid_argument, "law parameters: the key '" + key + "' is required");
    }
    if (it->second.size() != 1)
      throw InputError(ErrorCode::invalid_argument,
                       detail::concat("law parameters: '", key, "' must be one number, not ", it->second.size()));
    return it->second.front();
  }
  std::vector<double> numbers(const std::string& key) const {
    read_.insert(key);
    const auto it = values_.find(key);
    if (it == values_.end()) throw InputError(ErrorCode::invalid_argument, "law parameters: the key '" + key + "' is required");
    return it->second;
  }
  /// The keys given and never read.
  std::vector<std::string> unread() const {
    std::vector<std::string> keys;
    for (const auto& [k, v] : values_)
      if (!read_.count(k)) keys.push_back(k);
    return keys;
  }

 private:
  std::map<std::string, std::vector<double>> values_;
  mutable std::set<std::string> read_;
};

using LawFactory = std::function<UserLaw(const LawParameters&)>;

namespace detail {
struct LawRegistry {
  std::mutex lock;
  std::map<std::string, LawFactory> factories;
  static LawRegistry& instance() {
    static LawRegistry r;
    return r;
  }
};
}  // namespace detail

/// Makes `type = "<name>"` readable wherever a scenario names a law (a heading autopilot's
/// [controller], a formation's [link_law], the NXT [controller]). The library's own names
/// (lqr, pid, smc) cannot be taken; registering a name again replaces its factory.
inline void register_law(const std::string& name, LawFactory factory) {
  if (name.empty() || name == "lqr" || name == "pid" || name == "smc")
    throw InputError(ErrorCode::invalid_argument, "register_law: '" + name + "' is not a name a user's law can take");
  if (!factory) throw InputError(ErrorCode::invalid_argument, "register_law: '" + name + "' has no factory");
  auto& r = detail::LawRegistry::instance();
  std::lock_guard<std::mutex> guard(r.lock);
  r.factories[name] = std::move(factory);
}
/// The registered names, sorted.
inline std::vector<std::string> registered_laws() {
  auto& r = detail::LawRegistry::instance();
  std::lock_guard<std::mutex> guard(r.lock);
  std::vector<std::string> names;
  for (const auto& [name, f] : r.factories) names.push_back(name);
  return names;
}
/// The factory registered under `name`, or empty.
inline LawFactory registered_law(const std::string& name) {
  auto& r = detail::LawRegistry::instance();
  std::lock_guard<std::mutex> guard(r.lock);
  const auto it = r.factories.find(name);
  return it == r.factories.end() ? LawFactory() : it->second;
}

}  // namespace tfc
