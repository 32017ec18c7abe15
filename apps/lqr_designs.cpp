// Prints the dissertation's seed LQR servo designs (chapters 3, 4 and 5).
#include <cstdio>
#include <tfc/control/seed_designs.hpp>

int main() {
  try {
    for (const auto& design : tfc::seed_designs()) {
      const auto servo = design.solve();
      std::printf("%-44s K = [%.7g, %.7g, %.7g]  residual %.1e\n", design.name, servo.K(0, 0),
                  servo.K(0, 1), servo.K(0, 2), servo.relative_residual);
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "lqr_designs: %s\n", e.what());
    return 1;
  }
}
