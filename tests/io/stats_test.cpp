// The stats JSON carries the documented keys and the solver's numbers unchanged.
#include "metrolux/io/stats.h"

#include <gtest/gtest.h>

#include <cmath>

namespace metrolux {
namespace {

TEST(Stats, SolverRunKeysAndValues) {
  RunRecord run;
  run.scene = "cornell";
  run.method = "metropolis";
  SolverStats s;
  s.steps = 1000;
  s.rays = 1016;
  s.acceptance_rate = 0.4;
  s.b = NAN;  // not representable in JSON: null
  s.per_iteration.resize(3);
  run.solver = s;
  run.image = ImagePassRecord{"patch_preview", 0.1, 64, 1, false};
  auto j = run_to_json(run);
  for (const char* key : {"metrolux_version", "scene",
                          "method",           "output",
                          "interrupted",      "options",
                          "scene_info",       "rays",
                          "rays_total",       "seconds",
                          "rays_per_second",  "patches",
                          "bytes_per_patch",  "acceptance_rate",
                          "large_steps",      "accepted",
                          "proposed",         "b",
                          "iterations",       "burn_in_iterations",
                          "chains",           "threads",
                          "convergence",      "timings",
                          "image_pass"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["rays"], 1000);
  EXPECT_EQ(j["rays_total"], 1016);
  EXPECT_TRUE(j["b"].is_null());
  EXPECT_EQ(j["convergence"].size(), 3u);
  EXPECT_EQ(j["image_pass"]["kind"], "patch_preview");
  EXPECT_NO_THROW(j.dump());
}

TEST(Stats, PathRunHasNullSolverFields) {
  RunRecord run;
  run.image = ImagePassRecord{"path_tracer", 2.0, 1000, 1, false};
  auto j = run_to_json(run);
  EXPECT_EQ(j["rays"], 1000);
  EXPECT_DOUBLE_EQ(j["rays_per_second"].get<double>(), 500.0);
  EXPECT_TRUE(j["acceptance_rate"].is_null());
  EXPECT_TRUE(j["convergence"].empty());
}

}  // namespace
}  // namespace metrolux
