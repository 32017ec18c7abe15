#pragma once
// Where the checkout's scenarios and sources are, for tfc's own tests, benchmarks and
// programs. Defined in one generated unit (src/paths.cpp.in) so that no other unit's
// compile line names a path of the machine, and a clean clone reuses the compiler cache.
namespace tfc::paths {
extern const char* const source_dir;    ///< the checkout
extern const char* const scenario_dir;  ///< source_dir + "/scenarios"
}  // namespace tfc::paths
