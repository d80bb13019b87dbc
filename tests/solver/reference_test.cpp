// Against the deterministic radiosity reference (ALGORITHM.md §8): on a small diffuse scene the
// solver's per-patch radiance converges to the piecewise-constant radiosity solution (same
// discretisation, so no discretisation error between them), its error falling like
// 1/sqrt(rays) down to the reference's own accuracy, for both methods.
#include "metrolux/solver/reference_radiosity.h"
#include "solver_test_util.h"

#include <gtest/gtest.h>

namespace metrolux::test {
namespace {

struct Fixture {
  // Without the buried regions at contacts (solver/open_area.h): the convergence of the solver
  // itself is what is measured, on the scene and budgets it was calibrated for (with them, the
  // boxes' insides, which only the leak lit, drop out and the error reaches the reference's
  // floor within the largest budget).
  World world = [] {
    WorldOptions wo;
    wo.tessellation.target_patches = 160;
    wo.contacts.enabled = false;
    return World(make_builtin_scene("cornell"), wo);
  }();
  std::vector<double> ref;  // per side: Lum of the mean of two independent references
  double ref_floor2 = 0;    // squared error of that mean, from the two references' difference
  Fixture() {
    RadiosityReference a = solve_reference_radiosity(world, 16384, 1);
    RadiosityReference b = solve_reference_radiosity(world, 16384, 2);
    std::vector<double> la, lb;
    for (size_t s = 0; s < a.radiance.size(); ++s) {
      la.push_back(luminance(a.radiance[s]));
      lb.push_back(luminance(b.radiance[s]));
      ref.push_back(0.5 * (la.back() + lb.back()));
    }
    // Var(mean) = Var(a - b) / 4 for independent a, b.
    ref_floor2 = error2(la, lb) / 4.0;
  }
  // Area-weighted squared error of v against r, relative to the area-weighted square of r, over
  // the reflecting sides the reference lights (emitters excluded: their Le is exact).
  double error2(const std::vector<double>& v, const std::vector<double>& r) const {
    double num = 0, den = 0;
    for (size_t s = 0; s < r.size(); ++s) {
      if (r[s] <= 0 || luminance(world.material(s / 2).Le) > 0) continue;
      double a = world.patch(s / 2).area;
      num += a * (v[s] - r[s]) * (v[s] - r[s]);
      den += a * r[s] * r[s];
    }
    return num / den;
  }
  double error2(const std::vector<double>& v) const { return error2(v, ref); }
};

const Fixture& fixture() {
  static Fixture f;
  return f;
}

class ReferenceConvergence : public ::testing::TestWithParam<SolverMethod> {};

TEST_P(ReferenceConvergence, ErrorFallsLikeInverseSqrtRaysToTheReferenceFloor) {
  const Fixture& f = fixture();
  ASSERT_GT(f.ref_floor2, 0);
  SolverOptions o;
  o.method = GetParam();
  o.threads = 2;
  std::vector<double> err2;
  const long long base = 25000;
  for (long long rays : {base, 4 * base, 16 * base}) {
    o.rays = rays;
    double e = 0;
    const int runs = 2;  // average the squared error over seeds: a steadier estimate
    for (int k = 0; k < runs; ++k) {
      o.seed = 11 + k;
      e += f.error2(side_luminance(solve(f.world, o)));
    }
    err2.push_back(e / runs);
  }
  // Excess over the reference floor must fall by ~4x per 4x rays (variance ~ 1/rays).
  for (size_t i = 0; i + 1 < err2.size(); ++i) {
    double a = err2[i] - f.ref_floor2, b = err2[i + 1] - f.ref_floor2;
    ASSERT_GT(a, 0) << "error at step " << i << " already below the reference floor";
    double ratio = a / std::max(b, 1e-12);
    EXPECT_GT(ratio, 2.2) << "rel. rms errors " << std::sqrt(err2[0]) << " " << std::sqrt(err2[1]) << " "
                          << std::sqrt(err2[2]) << ", floor " << std::sqrt(f.ref_floor2);
    EXPECT_LT(ratio, 8.0) << "suspiciously fast convergence";
  }
  // The solver converges to the reference: at the largest budget its excess error is small.
  EXPECT_LT(std::sqrt(std::max(0.0, err2.back() - f.ref_floor2)), 0.03) << "floor " << std::sqrt(f.ref_floor2);
}

INSTANTIATE_TEST_SUITE_P(Methods, ReferenceConvergence,
                         ::testing::Values(SolverMethod::metropolis, SolverMethod::shooting),
                         [](const auto& param_info) { return std::string(to_string(param_info.param)); });

}  // namespace
}  // namespace metrolux::test
