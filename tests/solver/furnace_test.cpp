// Furnace tests (docs/DESIGN.md §11.2): a closed enclosure with uniform diffuse albedo rho and
// uniform emission Le has radiance Le / (1 - rho) on every patch, for any tessellation; with any
// emission layout the total power is Phi_e / (1 - rho). Both methods.
//
// Tolerances come from the measured variance: the per-patch variance is modelled as c / A_i
// (the number of rays a patch receives grows with its area) and c is pooled over all patches
// and independent seeds, so the per-patch bound k * sqrt(c / A_i) is itself accurate; k = 5.5
// keeps the family-wise false alarm rate below 1% over all patches and runs (Sidak, Gaussian).
#include "solver_test_util.h"

#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <string_view>

namespace metrolux::test {
namespace {

struct FurnaceCase {
  const char* scene;
  long long patches;  // 0: native tessellation
  SolverMethod method;
  bool large_step_mis = true;         // false: the paper's plain b F / I deposits
  const char* proposals = "default";  // apply_proposals: the proposals of docs/DESIGN.md §6.1, §6.5, §6.6 one at a time
  // > 0: the solves start from a carried-over state (solve()'s start, as auto patches give it)
  // that is this times the solution everywhere: a wrong start must not change the result.
  float start_scale = 0;
};

// The chain's proposals and target (docs/DESIGN.md §6.1, §6.5): "default" as SolverOptions has
// them; "paper" the paper's uniform large steps and box steps; "connect", "gather": only that
// independent technique besides the uniform steps; "floor": the default with the area floor;
// "plainweights": the default with the receiver weights that are not the uniform steps'
// complement (connection.h; the default has the complement); "unstratified": the default with the
// independent steps from the chain's pseudo-random numbers (the default has them stratified,
// docs/DESIGN.md §6.6).
void apply_proposals(SolverOptions& o, const std::string& proposals) {
  if (proposals == "default") return;
  if (proposals == "plainweights") {
    o.receiver_complement = false;
    return;
  }
  if (proposals == "unstratified") {
    o.stratified_independent_steps = false;
    return;
  }
  if (proposals == "floor") {
    o.area_floor_quantile = 0.5;
    return;
  }
  o.connection_share = o.gathering_share = 0;
  o.local_small_steps = proposals != "paper";
  if (proposals == "paper")
    o.large_step_probability = 0.5;
  else if (proposals == "connect")
    o.connection_share = 0.6;
  else if (proposals == "gather")
    o.gathering_share = 0.6;
  else
    FAIL() << "unknown proposals " << proposals;
}

// "" for the default proposals, else "_<proposals>" (test names).
std::string suffix(const char* proposals) {
  std::string s;
  if (std::string_view(proposals) != "default") s.append("_").append(proposals);
  return s;
}

class FurnacePerPatch : public ::testing::TestWithParam<FurnaceCase> {};

TEST_P(FurnacePerPatch, EveryPatchHasLeOverOneMinusRho) {
  const FurnaceCase& fc = GetParam();
  constexpr float kLe = 1.0f, kRho = 0.5f;
  WorldOptions wo;
  wo.tessellation.target_patches = fc.patches;
  World world(uniform_furnace(make_builtin_scene(fc.scene), kLe, kRho), wo);
  SolverOptions o;
  o.method = fc.method;
  o.large_step_mis = fc.large_step_mis;
  apply_proposals(o, fc.proposals);
  o.rays = 60 * static_cast<long long>(world.patch_count()) + 200000;
  o.threads = 2;
  const int runs = 4;
  const double expected = kLe / (1.0 - kRho);
  std::optional<RadianceState> start;
  if (fc.start_scale > 0) {
    start.emplace(world);
    for (size_t s = 0; s < start->side_count(); ++s) {
      start->set_side(s, SideState{Rgb{float(fc.start_scale * (expected - kLe))},
                                   Rgb{float(fc.start_scale * (expected - kLe - kRho * kLe))}});
    }
  }
  SeedRuns r = run_seeds(world, o, runs, start ? &*start : nullptr);

  // Sides that face the inside of the enclosure: those that receive light.
  std::vector<size_t> lit;
  for (size_t s = 0; s < r.values[0].size(); ++s)
    if (r.values[0][s] > 0.5 * kLe) lit.push_back(s);
  ASSERT_GT(lit.size(), world.patch_count() / 2) << "the inside of the enclosure should be lit";

  // Pool c = Var(v_i) * A_i over patches and runs.
  double c = 0;
  for (size_t s : lit) {
    std::vector<double> v;
    for (int k = 0; k < runs; ++k) v.push_back(r.values[k][s]);
    double sd = sample_stddev(v);
    c += sd * sd * world.patch(s / 2).area;
  }
  c /= static_cast<double>(lit.size());
  ASSERT_GT(c, 0);
  const double k_sigma = 5.5;
  size_t worst = 0;
  double worst_z = 0, mean_all = 0;
  for (size_t s : lit) {
    double sigma = std::sqrt(c / world.patch(s / 2).area);
    for (int k = 0; k < runs; ++k) {
      double z = std::abs(r.values[k][s] - expected) / sigma;
      if (z > worst_z) {
        worst_z = z;
        worst = s;
      }
      mean_all += r.values[k][s];
    }
  }
  mean_all /= static_cast<double>(lit.size() * runs);
  EXPECT_LT(worst_z, k_sigma) << "side " << worst << " of " << world.patch_count() << " patches, sigma "
                              << std::sqrt(c / world.patch(worst / 2).area);
  // The mean over all patches and runs: a bias of the estimator (b, weights) shows here even
  // when it hides in per-patch noise. Its noise is bounded by the run-to-run spread of the mean.
  std::vector<double> run_means;
  for (int k = 0; k < runs; ++k) {
    double m = 0;
    for (size_t s : lit) m += r.values[k][s];
    run_means.push_back(m / static_cast<double>(lit.size()));
  }
  double se = sample_stddev(run_means) / std::sqrt(double(runs));
  EXPECT_NEAR(mean_all, expected, std::max(6.0 * se, 2e-3 * expected))
      << "run means spread " << sample_stddev(run_means);
}

INSTANTIATE_TEST_SUITE_P(
    Furnaces, FurnacePerPatch,
    ::testing::Values(FurnaceCase{"furnace", 0, SolverMethod::metropolis},
                      FurnaceCase{"furnace", 0, SolverMethod::shooting},
                      FurnaceCase{"furnace", 3000, SolverMethod::metropolis},
                      FurnaceCase{"furnace", 3000, SolverMethod::shooting},
                      FurnaceCase{"furnace_lshape", 0, SolverMethod::metropolis},
                      FurnaceCase{"furnace_lshape", 0, SolverMethod::shooting},
                      FurnaceCase{"furnace_lshape", 2500, SolverMethod::metropolis},
                      FurnaceCase{"furnace_lshape", 0, SolverMethod::metropolis, false},
                      FurnaceCase{"furnace_lshape", 2500, SolverMethod::metropolis, true, "paper"},
                      FurnaceCase{"furnace_lshape", 2500, SolverMethod::metropolis, true, "connect"},
                      FurnaceCase{"furnace_lshape", 2500, SolverMethod::metropolis, true, "gather"},
                      FurnaceCase{"furnace", 3000, SolverMethod::metropolis, true, "floor"},
                      FurnaceCase{"furnace_lshape", 2500, SolverMethod::metropolis, true, "plainweights"},
                      FurnaceCase{"furnace_lshape", 2500, SolverMethod::metropolis, true, "unstratified"},
                      FurnaceCase{"furnace_lshape", 2500, SolverMethod::metropolis, true, "default", 1.3f},
                      FurnaceCase{"furnace_lshape", 2500, SolverMethod::shooting, true, "default", 0.7f}),
    [](const auto& param_info) {
      const FurnaceCase& c = param_info.param;
      return std::string(c.scene) + "_" + std::to_string(c.patches) + "_" + to_string(c.method) +
             (c.large_step_mis ? "" : "_nomis") + suffix(c.proposals) +
             (c.start_scale > 0 ? "_start" + std::to_string(int(std::lround(100 * c.start_scale))) : "");
    });

// Power balance with a non-uniform emission layout (furnace_lshape as built: only some faces
// emit) and uniform albedo: Phi_out = Phi_e / (1 - rho).
struct BalanceCase {
  SolverMethod method;
  const char* proposals = "default";
};
class PowerBalance : public ::testing::TestWithParam<BalanceCase> {};

TEST_P(PowerBalance, ClosedEnclosureOutputsEmittedOverOneMinusRho) {
  Scene scene = make_builtin_scene("furnace_lshape");
  float rho = scene.materials[0].kd.r;
  for (const Material& m : scene.materials) ASSERT_FLOAT_EQ(m.kd.r, rho) << "uniform albedo expected";
  World world(std::move(scene));
  SolverOptions o;
  o.method = GetParam().method;
  apply_proposals(o, GetParam().proposals);
  o.rays = 400000;
  o.threads = 2;
  SeedRuns r = run_seeds(world, o, 4);
  RadianceState probe(world);
  double phi_e = emitted_power(probe);
  ASSERT_GT(phi_e, 0);
  double expected = phi_e / (1.0 - rho);
  double m = mean(r.power), se = sample_stddev(r.power) / 2.0;
  EXPECT_NEAR(m, expected, std::max(6.0 * se, 3e-3 * expected)) << "spread " << sample_stddev(r.power);
}

INSTANTIATE_TEST_SUITE_P(Methods, PowerBalance,
                         ::testing::Values(BalanceCase{SolverMethod::metropolis}, BalanceCase{SolverMethod::shooting},
                                           BalanceCase{SolverMethod::metropolis, "paper"},
                                           BalanceCase{SolverMethod::metropolis, "connect"},
                                           BalanceCase{SolverMethod::metropolis, "gather"},
                                           BalanceCase{SolverMethod::metropolis, "floor"},
                                           BalanceCase{SolverMethod::metropolis, "plainweights"},
                                           BalanceCase{SolverMethod::metropolis, "unstratified"}),
                         [](const auto& param_info) {
                           return std::string(to_string(param_info.param.method)) + suffix(param_info.param.proposals);
                         });

}  // namespace
}  // namespace metrolux::test
