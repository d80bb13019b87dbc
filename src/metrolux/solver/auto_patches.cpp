// Automatic patches: budget, initial split of big faces, pilot solve, contrast refinement
// (auto_patches.h has the rules).
#include "metrolux/solver/auto_patches.h"
#include "metrolux/scene/lights.h"

#include "metrolux/geometry/position_key.h"
#include "metrolux/geometry/tessellate.h"
#include "metrolux/util/error.h"
#include "metrolux/util/log.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>

namespace metrolux {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double budget_rays(const SolverOptions& solver, const AutoPatchOptions& o) {
  return solver.time_seconds > 0 ? solver.time_seconds * o.nominal_rays_per_second : double(solver.rays);
}

struct EdgeKey {
  PositionKey a, b;
  bool operator==(const EdgeKey&) const = default;
};
struct EdgeKeyHash {
  size_t operator()(const EdgeKey& k) const { return PositionKeyHash{}(k.a) * 31 + PositionKeyHash{}(k.b); }
};
bool key_less(const PositionKey& p, const PositionKey& q) {
  return std::tie(p.x, p.y, p.z) < std::tie(q.x, q.y, q.z);
}

}  // namespace

long long auto_patch_budget(const SolverOptions& solver, const AutoPatchOptions& o) {
  double n = budget_rays(solver, o) / o.rays_per_patch;
  return std::clamp(static_cast<long long>(n), o.min_patches, o.max_patches);
}

std::vector<uint32_t> patches_to_refine(const RadianceState& state, long long pilot_rays, double min_area,
                                        const AutoPatchOptions& o, size_t max_marked) {
  const World& world = state.world();
  const TriangleMesh& mesh = world.mesh();
  const size_t n = world.patch_count();
  if (pilot_rays <= 0) return {};
  // Neighbours across geometric edges (bit-identical endpoints).
  std::unordered_map<EdgeKey, std::array<uint32_t, 2>, EdgeKeyHash> edges;
  edges.reserve(n * 3 / 2 + 16);
  std::vector<std::pair<uint32_t, uint32_t>> pairs;
  for (uint32_t t = 0; t < n; ++t)
    for (int i = 0; i < 3; ++i) {
      PositionKey a = position_key(mesh.vertex(t, i)), b = position_key(mesh.vertex(t, (i + 1) % 3));
      if (key_less(b, a)) std::swap(a, b);
      auto [it, fresh] = edges.try_emplace(EdgeKey{a, b}, std::array<uint32_t, 2>{t, UINT32_MAX});
      if (!fresh && it->second[1] == UINT32_MAX) {
        it->second[1] = t;
        pairs.emplace_back(it->second[0], t);
      }
    }
  edges.clear();
  auto lum = [&](size_t side) { return double(luminance(state.side(side).Ld)); };
  // Shooting puts hits where the power lands: hits_i ~ rays * A_i L_i / sum_j A_j L_j, so the
  // relative variance of L_i is 1 / hits_i.
  double power = 0;
  for (size_t s = 0; s < 2 * n; ++s) power += world.patch(s / 2).area * lum(s);
  if (!(power > 0)) return {};
  auto sigma2 = [&](size_t p, double l) {
    double hits = std::max(1.0, double(pilot_rays) * world.patch(p).area * l / power);
    return l * l / hits;
  };
  std::vector<float> score(n, 0);
  for (auto [i, j] : pairs) {
    if (dot(world.patch(i).normal, world.patch(j).normal) < 0.7f) continue;  // a crease, not a gradient
    for (bool front : {true, false}) {
      double li = lum(side_index(i, front)), lj = lum(side_index(j, front));
      double mean = 0.5 * (li + lj);
      if (!(mean > 0)) continue;
      double diff = std::abs(li - lj);
      if (diff < o.contrast * mean || diff * diff < o.k_sigma * o.k_sigma * (sigma2(i, li) + sigma2(j, lj))) continue;
      auto s = static_cast<float>(diff / mean);
      for (uint32_t p : {i, j})
        if (world.patch(p).area > min_area) score[p] = std::max(score[p], s);
    }
  }
  std::vector<uint32_t> marked;
  for (uint32_t p = 0; p < n; ++p)
    if (score[p] > 0) marked.push_back(p);
  if (marked.size() > max_marked) {
    std::stable_sort(marked.begin(), marked.end(), [&](uint32_t a, uint32_t b) { return score[a] > score[b]; });
    marked.resize(max_marked);
  }
  std::sort(marked.begin(), marked.end());
  return marked;
}

std::unique_ptr<World> build_auto_patch_world(Scene scene, const SolverOptions& solver, const AutoPatchOptions& o,
                                              AutoPatchStats* stats_out, const std::atomic<bool>* cancel,
                                              const WorldOptions& world_options) {
  WorldOptions wo = world_options;
  wo.tessellation = TessellationOptions{};  // Morton order only: the patches are made here
  const auto t0 = std::chrono::steady_clock::now();
  add_sky_enclosure(scene);  // if not made yet: its triangles are never split (lights.h)
  AutoPatchStats st;
  st.input_triangles = scene.mesh.triangle_count();
  st.budget_patches = auto_patch_budget(solver, o);
  const double area_total = total_area(scene.mesh);
  st.max_area = area_total / double(st.budget_patches);
  // Coarse patches for the pilot: the largest triangles split first (small ones stay), to
  // N / coarse_factor patches, and none above max_face_factor times the final mean size.
  TessellationOptions tess;
  tess.max_area = o.max_face_factor * st.max_area;
  tess.target_patches = std::max<long long>(1, st.budget_patches / o.coarse_factor);
  tess.morton_order = false;
  tess.unsplit_materials = scene.unsplit_materials;
  tessellate(scene.mesh, tess);
  st.initial_patches = scene.mesh.triangle_count();

  // A mesh already finer than the budget resolves (a 250k-triangle interior at 1M rays) has
  // nothing a pilot could see at this budget: it only gets its big faces split.
  const bool pilot_useful = static_cast<long long>(st.initial_patches) * 2 < st.budget_patches;
  if (pilot_useful) {
    // Pilot: plain shooting on the initial patches, same seed and chains. Its world is freed
    // before the final one is built.
    World pilot_world(scene, wo);
    SolverOptions pilot = solver;
    pilot.method = SolverMethod::shooting;
    // By rays (deterministic), or for a time budget by time: its measured rate then sets N.
    pilot.time_seconds = solver.time_seconds > 0 ? o.pilot_fraction * solver.time_seconds : 0;
    pilot.rays = std::max<long long>(10000, static_cast<long long>(o.pilot_fraction * budget_rays(solver, o)));
    pilot.burn_in_iterations = -1;
    SolverCallbacks callbacks;
    callbacks.cancel = cancel;
    SolverStats pilot_stats;
    const auto tp = std::chrono::steady_clock::now();
    RadianceState state = solve(pilot_world, pilot, &pilot_stats, callbacks);
    st.pilot_seconds = seconds_since(tp);
    st.pilot_rays = pilot_stats.steps;
    st.interrupted = pilot_stats.interrupted || (cancel && cancel->load());
    if (solver.time_seconds > 0 && st.pilot_seconds > 0) {
      const double rate = o.time_rate_factor * double(st.pilot_rays) / st.pilot_seconds;
      st.budget_patches = std::clamp(static_cast<long long>(rate * solver.time_seconds / o.rays_per_patch),
                                     o.min_patches, o.max_patches);
      st.max_area = area_total / double(st.budget_patches);
    }
    // Refinement, on the pilot world's patch ids (its mesh is the initial one, Morton-ordered).
    const auto max_marked = static_cast<size_t>(
        std::min(o.refine_fraction * double(st.initial_patches), double(st.budget_patches / o.refine_per_budget)));
    std::vector<uint32_t> marked =
        patches_to_refine(state, st.pilot_rays, o.min_area_fraction * st.max_area, o, max_marked);
    if (st.interrupted) marked.clear();  // a cut-short pilot: no refinement from its noise
    st.marked = marked.size();
    scene.mesh = pilot_world.mesh();
    refine_triangles(scene.mesh, marked, o.refine_area_fraction, scene.unsplit_materials);
  }
  // Then the rest to the budget, largest first (the refined patches are already small).
  TessellationOptions fill;
  fill.target_patches = st.budget_patches;
  fill.morton_order = false;
  fill.unsplit_materials = scene.unsplit_materials;
  tessellate(scene.mesh, fill);
  st.final_patches = scene.mesh.triangle_count();
  auto world = std::make_unique<World>(std::move(scene), wo);
  st.seconds = seconds_since(t0);
  log::info("auto patches: {} input triangles, budget {} patches (max area {:.3g}), {} after splitting big faces, "
            "pilot {} rays in {:.2f} s, {} refined, {} patches ({:.2f} s)",
            st.input_triangles, st.budget_patches, st.max_area, st.initial_patches, st.pilot_rays, st.pilot_seconds,
            st.marked, st.final_patches, st.seconds);
  if (stats_out) *stats_out = st;
  return world;
}

}  // namespace metrolux
