#pragma once
// Helpers for the solver's statistical tests: run the solver over independent seeds and
// collect per-side luminance of the outgoing main radiance Le + Ld.
#include "metrolux/scene/builtin.h"
#include "metrolux/solver/solver.h"

#include <cmath>
#include <vector>

namespace metrolux::test {

inline World make_world(const std::string& builtin, long long target_patches = 0) {
  WorldOptions wo;
  wo.tessellation.target_patches = target_patches;
  return World(make_builtin_scene(builtin), wo);
}

// Every material emits Le (front side) and reflects diffusely with albedo rho.
inline Scene uniform_furnace(Scene scene, float Le, float rho) {
  for (Material& m : scene.materials) {
    m.kd = Rgb{rho};
    m.ks = Rgb{0};
    m.Le = Rgb{Le};
  }
  return scene;
}

// Per-side luminance of Le + Ld.
inline std::vector<double> side_luminance(const RadianceState& state) {
  std::vector<double> v(state.side_count());
  for (size_t s = 0; s < v.size(); ++s) v[s] = luminance(state.main_radiance(s));
  return v;
}

// Total main-part power leaving all sides: sum pi A Lum(Le + Ld).
inline double total_power(const RadianceState& state) {
  double p = 0;
  for (size_t s = 0; s < state.side_count(); ++s) p += luminance(state.power(s));
  return p;
}
inline double emitted_power(const RadianceState& state) {
  double p = 0;
  for (size_t s = 0; s < state.side_count(); ++s)
    p += kPi * state.world().patch(RadianceState::patch_of(s)).area * luminance(state.emitted(s));
  return p;
}

struct SeedRuns {
  std::vector<std::vector<double>> values;  // [run][side]
  std::vector<double> power;                // [run]
};

// start (optional): the solves' starting state (solve()).
inline SeedRuns run_seeds(const World& world, SolverOptions options, int runs, const RadianceState* start = nullptr) {
  SeedRuns r;
  for (int k = 0; k < runs; ++k) {
    options.seed = 1000 + 17 * k;
    RadianceState st = solve(world, options, nullptr, {}, start);
    r.values.push_back(side_luminance(st));
    r.power.push_back(total_power(st));
  }
  return r;
}

inline double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
inline double sample_stddev(const std::vector<double>& v) {
  double m = mean(v), s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

}  // namespace metrolux::test
