#pragma once
// Shared test helpers: message matching for tfc errors and deterministic random systems.
#include <catch2/catch.hpp>
#include <random>
#include <string>
#include <tfc/core/error.hpp>

/// Asserts that `expr` throws a tfc::Error with `code` whose message contains `text`.
#define REQUIRE_TFC_ERROR(expr, code_, text)                                    \
  do {                                                                          \
    bool thrown_ = false;                                                       \
    try {                                                                       \
      (void)(expr);                                                             \
    } catch (const tfc::Error& e_) {                                            \
      thrown_ = true;                                                           \
      INFO("message: " << e_.what());                                           \
      CHECK(e_.code() == (code_));                                              \
      CHECK_THAT(std::string(e_.what()), Catch::Matchers::Contains(text));      \
    }                                                                           \
    CHECK(thrown_);                                                             \
  } while (false)

inline Eigen::MatrixXd random_matrix(std::mt19937& rng, Eigen::Index rows, Eigen::Index cols) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index j = 0; j < cols; ++j)
    for (Eigen::Index i = 0; i < rows; ++i) m(i, j) = normal(rng);
  return m;
}
