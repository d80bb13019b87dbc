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

int automatic_burn_in(double albedo, long long expected_iterations, double start_error) {
  constexpr double kTarget = 1e-3;
  const double orders = std::log(kTarget / std::clamp(start_error, kTarget, 1.0));  // ln 1e-3 from scratch
  int b = albedo > 0 && albedo < 1 ? static_cast<int>(std::ceil(orders / std::log(albedo)))
                                   : static_cast<int>(std::ceil(40 * orders / std::log(kTarget)));
  b = std::clamp(b, 1, 40);
  return static_cast<int>(std::min<long long>(b, (expected_iterations * 3) / 10));
}

BurnInPolicy::BurnInPolicy(const SolverOptions& o, double albedo, long long steps_per_iteration, double start_error)
    : albedo_(albedo), start_error_(start_error), time_budget_seconds_(o.time_seconds) {
  if (!o.burn_in.automatic) {
    count_ = o.burn_in.iterations;
  } else if (o.time_seconds > 0) {
    decided_ = false;
  } else {
    count_ = automatic_burn_in(albedo, std::max(1LL, o.rays / steps_per_iteration), start_error);
  }
}

void BurnInPolicy::iteration_ended(double elapsed_seconds) {
  if (decided_) return;
  const double per_iteration = std::max(elapsed_seconds, 1e-6);
  count_ = std::max(
      1, automatic_burn_in(albedo_, static_cast<long long>(time_budget_seconds_ / per_iteration), start_error_));
  decided_ = true;
}

int BurnInPolicy::count_among(int iterations_run) const {
  return decided_ ? std::max(0, std::min(count_, iterations_run)) : 0;
}

}  // namespace metrolux
