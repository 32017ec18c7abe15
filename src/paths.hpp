#pragma once
// Where the checkout's scenarios are, for tfc's own tests, benchmarks and programs.
// Defined in one generated unit (src/paths.cpp.in) so that no other unit's compile line
// names a path of the machine, and a clean clone reuses the compiler cache.
#include <string>

namespace tfc::paths {
extern const char* const scenario_dir;  ///< the checkout's scenarios/

/// The shipped scenario file scenarios/<name>.toml.
inline std::string scenario(const std::string& name) {
  return std::string(scenario_dir) + "/" + name + ".toml";
}
}  // namespace tfc::paths
