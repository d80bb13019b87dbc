// The burn-in policy (docs/DESIGN.md §7.4).
#include "metrolux/solver/burn_in.h"

#include <algorithm>
#include <cmath>

namespace metrolux {

double mean_albedo(const World& world) {
  double num = 0, den = 0;
  for (size_t i = 0; i < world.patch_count(); ++i) {
    const Material& m = world.material(i);
    double a = world.patch(i).area;
    num += a * luminance(m.kd + m.ks);
    den += a;
  }
  return den > 0 ? num / den : 0.0;
}

int automatic_burn_in(double albedo, long long expected_iterations) {
  int b = albedo > 0 && albedo < 1 ? static_cast<int>(std::ceil(std::log(1e-3) / std::log(albedo))) : 40;
  b = std::clamp(b, 1, 40);
  return static_cast<int>(std::min<long long>(b, (expected_iterations * 3) / 10));
}

BurnInPolicy::BurnInPolicy(const SolverOptions& o, double albedo, long long steps_per_iteration)
    : albedo_(albedo), time_budget_seconds_(o.time_seconds) {
  if (o.burn_in_iterations >= 0) {
    count_ = o.burn_in_iterations;
  } else if (o.time_seconds > 0) {
    decided_ = false;
  } else {
    count_ = automatic_burn_in(albedo, std::max(1LL, o.rays / steps_per_iteration));
  }
}

void BurnInPolicy::iteration_ended(double elapsed_seconds) {
  if (decided_) return;
  const double per_iteration = std::max(elapsed_seconds, 1e-6);
  count_ = std::max(1, automatic_burn_in(albedo_, static_cast<long long>(time_budget_seconds_ / per_iteration)));
  decided_ = true;
}

int BurnInPolicy::count_among(int iterations_run) const {
  return decided_ ? std::max(0, std::min(count_, iterations_run)) : 0;
}

}  // namespace metrolux
