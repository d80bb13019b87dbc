#pragma once
// Helpers for the image-pass tests: solve + compose over seeds, block statistics.
#include "metrolux/render/image_pass.h"
#include "metrolux/render/path_tracer.h"
#include "metrolux/scene/builtin.h"
#include "metrolux/solver/solver.h"

#include <cmath>
#include <cstdio>
#include <vector>

namespace metrolux::test {

struct PassRun {
  Image image, direct, diffuse, glossy;
  ImagePassStats stats;
};

// Solves the world with `so` (seed = seed) while an ImagePass (seed = seed) accumulates, and
// composes. Also returns the three parts.
inline PassRun solve_and_compose(const World& world, const Camera& camera, SolverOptions so, ImagePassOptions po,
                                 uint64_t seed) {
  so.seed = seed;
  po.seed = seed;
  ImagePass pass(world, camera, po);
  SolverCallbacks cb;
  cb.on_iteration = pass.iteration_callback();
  const RadianceState state = solve(world, so, nullptr, cb);
  PassRun r;
  r.image = pass.compose(state, &r.stats);
  r.direct = pass.direct_image();
  r.diffuse = pass.diffuse_indirect_image(state);
  r.glossy = pass.glossy_image(state);
  return r;
}

// The built-in Cornell box with a glossy floor and back wall.
// The path-traced reference of a comparison: spp samples per pixel from `seed`, with the
// per-pixel variance of the mean (FilmResult::variance_of_mean) for the tolerances.
inline FilmResult path_reference(const World& world, const Camera& camera, int spp, uint64_t seed) {
  PathTracerOptions pto;
  pto.film.spp = spp;
  pto.film.seed = seed;
  pto.film.compute_variance = true;
  return PathTracer(world, pto).render(camera);
}

inline Scene cornell_glossy() {
  Scene s = make_builtin_scene("cornell");
  // Floor (y = 0) and back wall (z = 559.2) get a glossy material of their own: a fairly sharp
  // lobe (n = 40) carrying most of the reflection, so that the glossy indirect term matters
  // (dropping it fails several blocks; with n = 12, ks = 0.45 it failed only one).
  const auto glossy = static_cast<uint32_t>(s.materials.size());
  s.materials.push_back({.name = "glossy", .kd = {0.2f, 0.2f, 0.2f}, .ks = Rgb{0.6f}, .exponent = 40.0f});
  for (size_t t = 0; t < s.mesh.triangles.size(); ++t) {
    const auto& tri = s.mesh.triangles[t];
    const Vec3 a = s.mesh.positions[tri[0]], b = s.mesh.positions[tri[1]], c = s.mesh.positions[tri[2]];
    const bool floor = a.y < 1 && b.y < 1 && c.y < 1;
    const bool back = a.z > 559 && b.z > 559 && c.z > 559;
    if (floor || back) s.mesh.material_ids[t] = glossy;
  }
  s.name = "cornell_glossy";
  return s;
}

inline Camera with_size(Camera c, int w, int h) {
  c.width = w;
  c.height = h;
  return c;
}

// Luminance mean of block (bx, by) of b x b pixels.
inline double block_mean(const Image& img, int bx, int by, int b) {
  double s = 0;
  for (int y = by * b; y < (by + 1) * b; ++y)
    for (int x = bx * b; x < (bx + 1) * b; ++x) s += luminance(img.at(x, y));
  return s / (b * b);
}
// Sum of the luminance-weighted variances of the pixel means in a block, divided by (b*b)^2:
// the variance of the block mean for independent pixels (Lum is linear: weights squared).
inline double block_variance_of_mean(const Image& var, int bx, int by, int b) {
  const double wr = 0.2126, wg = 0.7152, wb = 0.0722;
  double s = 0;
  for (int y = by * b; y < (by + 1) * b; ++y)
    for (int x = bx * b; x < (bx + 1) * b; ++x) {
      const Rgb v = var.at(x, y);
      s += wr * wr * v.r + wg * wg * v.g + wb * wb * v.b;
    }
  return s / (double(b * b) * double(b * b));
}

// An image against a path-traced reference block by block (b x b pixels, luminance): a block is
// off where |image - path| > rel * path + 4 sigma, sigma its reference mean's standard error
// (each off block is printed). The means are over the blocks; path_sigma is the standard error
// of the reference's mean.
struct BlockComparison {
  int failed = 0, blocks = 0;
  double image_mean = 0, path_mean = 0, path_sigma = 0;
};
inline BlockComparison compare_blocks(const Image& image, const FilmResult& ref, int b, double rel) {
  BlockComparison c;
  double var_pt = 0;
  for (int by = 0; by < ref.image.height / b; ++by)
    for (int bx = 0; bx < ref.image.width / b; ++bx) {
      const double pt = block_mean(ref.image, bx, by, b), ip = block_mean(image, bx, by, b);
      const double v = block_variance_of_mean(ref.variance_of_mean, bx, by, b);
      c.path_mean += pt;
      c.image_mean += ip;
      var_pt += v;
      ++c.blocks;
      if (std::abs(ip - pt) > rel * pt + 4 * std::sqrt(v)) {
        ++c.failed;
        std::printf("block (%d,%d): default %.5g path %.5g sigma %.3g\n", bx, by, ip, pt, std::sqrt(v));
      }
    }
  c.path_sigma = std::sqrt(var_pt) / c.blocks;
  c.path_mean /= c.blocks;
  c.image_mean /= c.blocks;
  return c;
}

inline double image_mean(const Image& img) {
  double s = 0;
  for (const Rgb& p : img.pixels) s += luminance(p);
  return s / static_cast<double>(img.pixels.size());
}

// Sample mean and variance (n-1) of values.
inline std::pair<double, double> mean_var(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m += x;
  m /= static_cast<double>(v.size());
  double q = 0;
  for (double x : v) q += (x - m) * (x - m);
  return {m, v.size() > 1 ? q / static_cast<double>(v.size() - 1) : 0.0};
}

}  // namespace metrolux::test
