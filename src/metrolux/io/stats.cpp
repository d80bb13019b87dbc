#include "metrolux/io/stats.h"

#include "metrolux/util/atomic_file.h"
#include "metrolux/util/error.h"
#include "metrolux/util/version.h"

#include <cmath>

namespace metrolux {

namespace {
// JSON has no NaN/inf: write null instead.
nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json iteration_to_json(const IterationStats& it) {
  return {{"iteration", it.index},
          {"burn_in", it.burn_in},
          {"steps", it.steps},
          {"rays", it.rays},
          {"seconds", number(it.seconds)},
          {"b", number(it.b)},
          {"acceptance", number(it.acceptance)},
          {"reflected_power", number(it.reflected_power)},
          {"relative_change", number(it.relative_change)}};
}
}  // namespace

nlohmann::json solver_stats_to_json(const SolverStats& s) {
  nlohmann::json convergence = nlohmann::json::array();
  for (const auto& it : s.per_iteration) convergence.push_back(iteration_to_json(it));
  return {{"method", to_string(s.method)},
          {"steps", s.steps},
          {"rays", s.rays},
          {"seconds", number(s.seconds)},
          {"rays_per_second", number(s.rays_per_second)},
          {"patches", s.patches},
          {"chains", s.chains},
          {"threads", s.threads},
          {"iterations", s.iterations},
          {"burn_in_iterations", s.burn_in_iterations},
          {"large_steps", s.large_steps},
          {"accepted", s.accepted},
          {"proposed", s.proposed},
          {"acceptance_rate", number(s.acceptance_rate)},
          {"b", number(s.b)},
          {"bytes_per_patch", s.bytes_per_patch},
          {"interrupted", s.interrupted},
          {"per_iteration", convergence}};
}

nlohmann::json memory_to_json(const MemoryFootprint& memory, uint64_t peak_rss_bytes) {
  nlohmann::json parts = nlohmann::json::object();
  for (const MemoryPart& p : memory.parts) parts[p.name] = p.bytes;
  return {{"patches", memory.patches},
          {"total_bytes", memory.total_bytes()},
          {"bytes_per_patch", number(memory.bytes_per_patch())},
          {"peak_rss_bytes", peak_rss_bytes},
          {"parts", parts}};
}

nlohmann::json run_to_json(const RunRecord& run) {
  using nlohmann::json;
  json j;
  j["metrolux_version"] = kVersion;
  j["scene"] = run.scene;
  j["method"] = run.method;
  j["output"] = run.output;
  j["interrupted"] = run.interrupted;
  j["options"] = run.options;
  j["scene_info"] = run.scene_info;
  const json null;
  if (run.solver) {
    const SolverStats& s = *run.solver;
    j["rays"] = s.steps;
    j["rays_total"] = s.rays;
    j["seconds"] = number(s.seconds);
    j["rays_per_second"] = number(s.rays_per_second);
    j["patches"] = s.patches;
    j["acceptance_rate"] = number(s.acceptance_rate);
    j["large_steps"] = s.large_steps;
    j["accepted"] = s.accepted;
    j["proposed"] = s.proposed;
    j["b"] = number(s.b);
    j["iterations"] = s.iterations;
    j["burn_in_iterations"] = s.burn_in_iterations;
    j["chains"] = s.chains;
    j["threads"] = s.threads;
    json convergence = json::array();
    for (const auto& it : s.per_iteration) convergence.push_back(iteration_to_json(it));
    j["convergence"] = convergence;
  } else {
    const bool path = run.image && run.image->kind == "path_tracer";
    j["rays"] = path ? json(run.image->samples) : null;
    j["rays_total"] = null;
    j["seconds"] = path ? number(run.image->seconds) : null;
    j["rays_per_second"] = path && run.image->seconds > 0 ? number(run.image->samples / run.image->seconds) : null;
    j["patches"] = run.scene_info.value("patches", json());
    for (const char* key : {"acceptance_rate", "large_steps", "accepted", "proposed", "b", "iterations",
                            "burn_in_iterations", "chains", "threads"})
      j[key] = null;
    j["convergence"] = json::array();
  }
  j["bytes_per_patch"] = run.memory ? number(std::round(run.memory->bytes_per_patch())) : json();
  j["memory"] = run.memory ? memory_to_json(*run.memory, run.peak_rss_bytes) : json();
  j["timings"] = {{"load", number(run.timings.load)},     {"world_build", number(run.timings.world_build)},
                  {"solver", number(run.timings.solver)}, {"image", number(run.timings.image)},
                  {"bake", number(run.timings.bake)},     {"total", number(run.timings.total)}};
  if (run.image) {
    j["image_pass"] = {{"kind", run.image->kind},
                       {"seconds", number(run.image->seconds)},
                       {"samples", run.image->samples},
                       {"passes", run.image->passes},
                       {"interrupted", run.image->interrupted}};
  } else {
    j["image_pass"] = null;
  }
  j["denoise"] = run.denoise;
  return j;
}

void write_stats(const RunRecord& run, const std::string& path) {
  write_file_atomically(path, run_to_json(run).dump(2) + "\n");
}

}  // namespace metrolux
