#include "metrolux/solver/reference_radiosity.h"

#include "metrolux/math/frame.h"
#include "metrolux/math/sampling.h"
#include "metrolux/util/log.h"
#include "metrolux/util/rng.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>

namespace metrolux {

namespace {

struct FormFactorRow {
  std::vector<uint32_t> to;   // target side indices, sorted
  std::vector<double> value;  // F_st
  float escaped = 0;
};

FormFactorRow form_factor_row(const World& world, size_t side, int grid, uint64_t seed) {
  FormFactorRow row;
  const size_t patch = side / 2;
  const bool front = side % 2 == 0;
  const PatchGeometry& g = world.patch(patch);
  if (!(g.area > 0)) return row;
  const Vec3 n = front ? g.normal : -g.normal;
  const Frame frame(n);
  Rng rng(seed, side);
  std::vector<uint32_t> hits;
  hits.reserve(static_cast<size_t>(grid) * grid);
  int escaped = 0, used = 0;
  const OpenArea& open = world.open_area();
  for (int iy = 0; iy < grid; ++iy) {
    for (int ix = 0; ix < grid; ++ix) {
      const float u1 = std::min((ix + rng.uniform()) / grid, 0x1.fffffep-1f);
      const float u2 = std::min((iy + rng.uniform()) / grid, 0x1.fffffep-1f);
      auto [b1, b2] = sample_uniform_triangle(u1, u2);
      inset_barycentrics(b1, b2);
      if (!open.open(side, b1, b2)) continue;  // buried: not part of the side (open_area.h)
      ++used;
      const Vec3 p = g.point(b1, b2);
      const Vec3 dir = normalize(frame.to_world(sample_cosine_hemisphere(rng.uniform(), rng.uniform())));
      Ray ray;
      ray.org = offset_origin(p, n, dir, world.scene_scale());
      ray.dir = dir;
      Hit hit;
      if (is_finite(dir) && world.caster().intersect(ray, hit) &&
          open.open(side_index(hit.prim, hit.front), hit.b1, hit.b2))
        hits.push_back(static_cast<uint32_t>(side_index(hit.prim, hit.front)));
      else
        ++escaped;
    }
  }
  if (used == 0) return row;
  const double inv = 1.0 / static_cast<double>(used);
  std::sort(hits.begin(), hits.end());
  for (size_t i = 0; i < hits.size();) {
    size_t j = i;
    while (j < hits.size() && hits[j] == hits[i]) ++j;
    row.to.push_back(hits[i]);
    row.value.push_back(static_cast<double>(j - i) * inv);
    i = j;
  }
  row.escaped = static_cast<float>(escaped * inv);
  return row;
}

}  // namespace

RadiosityReference solve_reference_radiosity(const World& world, const RadiosityOptions& options) {
  const size_t patches = world.patch_count(), sides = 2 * patches;
  const int grid = std::max(1, static_cast<int>(std::ceil(std::sqrt(double(std::max(1, options.rays_per_side))))));

  size_t glossy = 0;
  for (size_t p = 0; p < patches; ++p) glossy += world.material(p).is_glossy() ? 1 : 0;
  if (glossy > 0) log::warn("reference radiosity: ks of {} glossy patches ignored (diffuse reference only)", glossy);

  // --- form factors, one row per side, rays from stratified points ---------------------------
  std::vector<FormFactorRow> rows(sides);
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, sides), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t s = r.begin(); s < r.end(); ++s) rows[s] = form_factor_row(world, s, grid, options.seed);
    });
  });

  // --- Gauss-Seidel on B = Le + kd * F B (in side order: deterministic) ---------------------
  std::vector<Rgbd> B(sides), Le(sides);
  std::vector<Rgb> kd(sides);
  for (size_t s = 0; s < sides; ++s) {
    const Material& m = world.material(s / 2);
    const bool front = s % 2 == 0;
    if (m.emits_from(front)) Le[s] = Rgbd{m.Le.r, m.Le.g, m.Le.b};
    kd[s] = m.kd * world.textures().patch_tint(uint32_t(s / 2)).kd;  // the texture's mean over the patch
    B[s] = Le[s];
  }
  RadiosityReference out;
  for (int it = 0; it < options.max_iterations; ++it) {
    double change = 0;
    for (size_t s = 0; s < sides; ++s) {
      Rgbd gathered;
      const FormFactorRow& row = rows[s];
      for (size_t k = 0; k < row.to.size(); ++k) {
        const Rgbd& b = B[row.to[k]];
        gathered.r += row.value[k] * b.r;
        gathered.g += row.value[k] * b.g;
        gathered.b += row.value[k] * b.b;
      }
      const Rgbd next{Le[s].r + kd[s].r * gathered.r, Le[s].g + kd[s].g * gathered.g, Le[s].b + kd[s].b * gathered.b};
      change = std::max({change, std::abs(next.r - B[s].r), std::abs(next.g - B[s].g), std::abs(next.b - B[s].b)});
      B[s] = next;
    }
    out.iterations = it + 1;
    out.max_change = change;
    if (change <= options.tolerance) break;
  }
  if (out.max_change > options.tolerance)
    log::warn("reference radiosity: not converged after {} sweeps (last change {:.3g})", out.iterations,
              out.max_change);

  const double rays = static_cast<double>(grid) * grid;
  out.reflected_std_error.resize(sides);
  for (size_t s = 0; s < sides; ++s) {
    Rgbd m1, m2;
    const FormFactorRow& row = rows[s];
    for (size_t k = 0; k < row.to.size(); ++k) {
      const Rgbd& b = B[row.to[k]];
      m1.r += row.value[k] * b.r;
      m1.g += row.value[k] * b.g;
      m1.b += row.value[k] * b.b;
      m2.r += row.value[k] * b.r * b.r;
      m2.g += row.value[k] * b.g * b.g;
      m2.b += row.value[k] * b.b * b.b;
    }
    auto se = [&](double a1, double a2, float k) {
      return static_cast<float>(k * std::sqrt(std::max(0.0, a2 - a1 * a1) / std::max(1.0, rays - 1)));
    };
    out.reflected_std_error[s] = Rgb{se(m1.r, m2.r, kd[s].r), se(m1.g, m2.g, kd[s].g), se(m1.b, m2.b, kd[s].b)};
  }
  out.radiance.resize(sides);
  out.reflected.resize(sides);
  out.escaped.resize(sides);
  for (size_t s = 0; s < sides; ++s) {
    out.radiance[s] = B[s].to_rgb();
    out.reflected[s] = Rgb{static_cast<float>(B[s].r - Le[s].r), static_cast<float>(B[s].g - Le[s].g),
                           static_cast<float>(B[s].b - Le[s].b)};
    out.escaped[s] = rows[s].escaped;
  }
  return out;
}

}  // namespace metrolux
