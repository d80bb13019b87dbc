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
  World world = make_world("cornell", 160);
  RadiosityReference ref, ref2;
  double ref_floor2 = 0;  // squared error of one reference, from two independent ones
  Fixture() {
    ref = solve_reference_radiosity(world, 16384, 1);
    ref2 = solve_reference_radiosity(world, 16384, 2);
    ref_floor2 = error2(ref2.radiance) / 2.0;
  }
  // Area-weighted mean squared relative error of Lum(radiance) against ref, over lit sides.
  template <typename Values>
  double error2(const Values& v) const {
    double num = 0, den = 0;
    for (size_t s = 0; s < ref.radiance.size(); ++s) {
      double r = luminance(ref.radiance[s]);
      if (r <= 1e-6 || luminance(world.material(s / 2).Le) > 0) continue;
      double a = world.patch(s / 2).area;
      double x = lum_of(v[s]);
      num += a * (x - r) * (x - r) / (r * r);
      den += a;
    }
    return num / den;
  }
  static double lum_of(Rgb c) { return luminance(c); }
  static double lum_of(double d) { return d; }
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
  const long long base = 50000;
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
  // And at the largest budget the error is close to the noise level of the reference itself.
  EXPECT_LT(std::sqrt(err2.back()), 0.05) << "floor " << std::sqrt(f.ref_floor2);
}

INSTANTIATE_TEST_SUITE_P(Methods, ReferenceConvergence,
                         ::testing::Values(SolverMethod::metropolis, SolverMethod::shooting),
                         [](const auto& info) { return std::string(to_string(info.param)); });

}  // namespace
}  // namespace metrolux::test
