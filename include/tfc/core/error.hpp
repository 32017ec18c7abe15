#pragma once
/// \file
/// The one exception hierarchy of tfc. Every user-facing check throws a type
/// derived from tfc::Error carrying a machine-readable code and a message that
/// says what is wrong and where. The library never aborts or exits.

#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace tfc {

enum class ErrorCode {
  dimension_mismatch,
  non_finite,
  not_positive_definite,
  not_positive_semidefinite,
  not_stabilisable,
  no_stabilising_solution,
  inaccurate_solution,
  solver_failure,
  invalid_argument,
  scenario,
};

/// Human-readable name of an ErrorCode ("dimension_mismatch", ...).
inline const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::dimension_mismatch: return "dimension_mismatch";
    case ErrorCode::non_finite: return "non_finite";
    case ErrorCode::not_positive_definite: return "not_positive_definite";
    case ErrorCode::not_positive_semidefinite: return "not_positive_semidefinite";
    case ErrorCode::not_stabilisable: return "not_stabilisable";
    case ErrorCode::no_stabilising_solution: return "no_stabilising_solution";
    case ErrorCode::inaccurate_solution: return "inaccurate_solution";
    case ErrorCode::solver_failure: return "solver_failure";
    case ErrorCode::invalid_argument: return "invalid_argument";
    case ErrorCode::scenario: return "scenario";
  }
  return "unknown";
}

class Error : public std::runtime_error {
 public:
  Error(ErrorCode code, const std::string& message)
      : std::runtime_error(message), code_(code) {}
  ErrorCode code() const noexcept { return code_; }

 private:
  ErrorCode code_;
};

/// Wrong matrix sizes, bad values or otherwise invalid arguments to a design function.
struct InputError : Error {
  using Error::Error;
};
/// The Riccati problem has no (accurate) stabilising solution.
struct RiccatiError : Error {
  using Error::Error;
};
/// The ODE solver (CVODE) failed.
struct SolverError : Error {
  using Error::Error;
};
/// An output file could not be written whole (a full disk, a missing gnuplot, a folder
/// that is not tfc's to replace).
struct OutputError : Error {
  using Error::Error;
};

/// A scenario file or command-line setting is invalid.
struct ScenarioError : Error {
  explicit ScenarioError(const std::string& message) : Error(ErrorCode::scenario, message) {}
};

namespace detail {
/// Builds a message from streamable pieces: concat("R is ", 2, "x", 3).
template <typename... Parts>
std::string concat(const Parts&... parts) {
  std::ostringstream out;
  out.precision(10);
  (out << ... << parts);
  return out.str();
}
}  // namespace detail

}  // namespace tfc
