#pragma once
// The stats JSON of a run (`metrolux render --stats FILE.json`). Keys (all always present;
// null where a part did not run):
//   metrolux_version, scene, method, output, interrupted (bool),
//   options      every key of the settings table, by its key (cli::settings_keys(), the table in
//                 cli/settings.cpp: the list is the table's and is not repeated here; the tests
//                 check that the record has exactly those keys), plus exposure, tonemap, bake, eye,
//                 target, up (the effective values after scene settings and CLI overrides;
//                 width/height/fov those of the camera used; rays null for path)
//   scene_info   {triangles_input, patches, vertices, materials, emitters}
//   rays         transfer rays of the solver (steps) or camera samples of the path tracer
//   rays_total   every ray the solver cast (incl. chain re-evaluation) | null
//   seconds      solver (or path tracer) wall time
//   bytes_per_patch  the run's memory figure over its patches (world/memory_footprint.h: mesh,
//                 patch frames, normals, open area, BVH and solver state) | null
//   memory       {patches, total_bytes, bytes_per_patch, peak_rss_bytes (the process's peak
//                 resident memory), parts: {name: bytes}} | null
//   rays_per_second, patches, acceptance_rate, large_steps, accepted, proposed,
//   b, iterations, burn_in_iterations, chains, threads     (solver; null for --method path)
//   convergence  [{iteration, burn_in, steps, rays, seconds, b, acceptance, reflected_power,
//                  relative_change}] (solver; [] for path)
//   timings      {load, world_build (tessellation + BVH + tables), solver, image, bake, total} s
//   image_pass   {kind ("patch_preview" | "path_tracer"), seconds, samples, passes, interrupted}
//   denoise      {method, guides [...], iterations, seconds (the filter), guide_seconds (the
//                 albedo/normal/depth/emission films), noise_before (relative_noise_of the image
//                 and the film's variance, -1 if none), noise_after (the same of the denoised
//                 image and the cross-filtered streams' variance, -1 if none)} | null (no --denoise)
#include "metrolux/solver/solver.h"
#include "metrolux/world/memory_footprint.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

namespace metrolux {

struct RunTimings {
  double load = 0, world_build = 0, solver = 0, image = 0, bake = 0, total = 0;
};

struct ImagePassRecord {
  std::string kind;  // "patch_preview" or "path_tracer"
  double seconds = 0;
  long long samples = 0;  // camera samples (rays through pixels)
  int passes = 0;
  bool interrupted = false;
};

struct RunRecord {
  std::string scene, method, output;
  nlohmann::json options = nlohmann::json::object();
  nlohmann::json scene_info = nlohmann::json::object();
  std::optional<SolverStats> solver;     // metropolis / shooting
  std::optional<ImagePassRecord> image;  // the pass that made the image
  nlohmann::json denoise;                // --denoise: the object described above; null otherwise
  RunTimings timings;
  std::optional<MemoryFootprint> memory;  // memory_footprint of the run's world and solver
  uint64_t peak_rss_bytes = 0;            // peak_rss_bytes() when the record was completed
  bool interrupted = false;
};

// {patches, total_bytes, bytes_per_patch, peak_rss_bytes, parts: {name: bytes}} of `memory`
// (info, the stats and bench scale print the same object).
nlohmann::json memory_to_json(const MemoryFootprint& memory, uint64_t peak_rss_bytes);

// The JSON object described above.
nlohmann::json run_to_json(const RunRecord& run);
// The solver part alone ({method, steps, rays, ..., per_iteration}), as bench uses it.
nlohmann::json solver_stats_to_json(const SolverStats& stats);
// Writes run_to_json(run) (indented) to path; throws metrolux::Error naming the path on failure.
void write_stats(const RunRecord& run, const std::string& path);

}  // namespace metrolux
