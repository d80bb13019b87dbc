#pragma once
// The report of `metrolux bench compare` (bench/benchmark.h): a markdown table of every run,
// the equal-budget error ratios as the headline, and the same data as JSON.
//
// JSON keys:
//   bench "compare", metrolux_version, settings {...as given by the caller},
//   references [{scene, path, spp, width, height, from_cache, seconds}],
//   rows [{scene, method, budget_kind ("time"|"rays"), budget, seconds, solver_seconds,
//          image_seconds, solver_time_budget, steps, rays, camera_samples, path_passes,
//          mrays_per_s, raw_mrays_per_s, ratio_to_raw (null for path), rmse, rel_mse, mae}],
//   ratios [{scene, budget_kind, budget, metropolis_over_shooting, metropolis_over_path,
//           reference_noise, metropolis_over_path_net}]
//          (relMSE ratios, and net of the reference's own noise, benchmark.h reference_noise;
//          null where not measured), total_seconds
#include "metrolux/bench/benchmark.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace metrolux {

struct ReferenceRecord {
  std::string scene, path;
  int spp = 0, width = 0, height = 0;
  bool from_cache = false;
  double seconds = 0;
};

struct BenchReport {
  int reference_spp = 0;  // of every scene's reference (for the net ratios; 0: none)
  nlohmann::json settings = nlohmann::json::object();
  std::vector<ReferenceRecord> references;
  std::vector<ScoredRun> runs;
  double total_seconds = 0;
};

// ratio_to_raw of a run: its solver Mrays/s over the raw caster's; null for the path tracer
// or if the raw rate is unknown.
nlohmann::json ratio_to_raw_json(const ScoredRun& run);

nlohmann::json bench_report_json(const BenchReport& report);
// Two markdown tables: the runs (one row each), then the relMSE ratios per scene and budget.
std::string bench_report_markdown(const BenchReport& report);

}  // namespace metrolux
