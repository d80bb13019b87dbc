// The gather guide (render/gather_guide.h, docs/DESIGN.md §8.9): a cell's density integrates to
// 1 over the sphere (and is 0 below its axis's horizon), sample() draws with that density
// (chi-square over a grid finer than the cell's bins, in the warped square), the guided gather at
// a point keeps the unguided mean (with the solution as stop and without: against the path
// tracer) and lowers its variance where the solution's light is uneven; the guided image pass
// matches the path tracer block by block and the unguided pass's mean.
#include "metrolux/render/gather_guide.h"

#include "image_pass_test_util.h"
#include "render_test_scenes.h"

#include "metrolux/render/image_pass.h"
#include "metrolux/scene/builtin.h"
#include "metrolux/solver/solver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace metrolux {
namespace {

std::array<double, GuideCell::kBins> uneven_weights(uint64_t seed) {
  Rng rng(seed, 3);
  std::array<double, GuideCell::kBins> w{};
  for (double& v : w) {
    const float u = rng.uniform();
    v = u < 0.3f ? 0.0 : std::pow(static_cast<double>(u), 4.0) * 10.0;  // zeros and a few large bins
  }
  return w;
}

Vec3 uniform_sphere(Rng& rng) {
  const float z = 1.0f - 2.0f * rng.uniform(), phi = 2.0f * kPi * rng.uniform();
  const float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

TEST(GatherGuide, DensityIntegratesToOne) {
  for (int axis = 0; axis < 6; ++axis) {
    const GuideCell cell = GuideCell::from_weights(axis, uneven_weights(10 + static_cast<uint64_t>(axis)));
    Rng rng(20, static_cast<uint64_t>(axis));
    constexpr int kN = 400'000;
    double sum = 0, sq = 0;
    int below_nonzero = 0;
    for (int i = 0; i < kN; ++i) {
      const Vec3 w = uniform_sphere(rng);
      const double v = cell.pdf_w(w) * 4.0 * kPi;  // the estimate of the integral over the sphere
      sum += v;
      sq += v * v;
      if (dot(w, guide_axis_vector(axis)) <= 0 && v != 0) ++below_nonzero;
    }
    const double mean = sum / kN, sigma = std::sqrt((sq / kN - mean * mean) / kN);
    SCOPED_TRACE(testing::Message() << "axis " << axis);
    EXPECT_NEAR(mean, 1.0, 4 * sigma + 1e-3);
    EXPECT_EQ(below_nonzero, 0);
  }
}

TEST(GatherGuide, SamplingMatchesTheDensity) {
  constexpr int kFine = 16;  // 2 x 2 sub-bins per bin of the cell
  constexpr int kN = 256'000;
  for (int axis : {2, 5}) {
    const GuideCell cell = GuideCell::from_weights(axis, uneven_weights(30 + static_cast<uint64_t>(axis)));
    const Frame frame(guide_axis_vector(axis));
    std::vector<double> counts(kFine * kFine, 0.0);
    Rng rng(40, static_cast<uint64_t>(axis));
    int pdf_mismatch = 0;
    for (int i = 0; i < kN; ++i) {
      Vec3 w;
      float pdf = 0;
      ASSERT_TRUE(cell.sample(rng.uniform(), rng.uniform(), w, pdf));
      if (std::abs(pdf - cell.pdf_w(w)) > 1e-3f * pdf) ++pdf_mismatch;
      const Vec3 l = frame.to_local(w);
      const float u1 = std::clamp(l.x * l.x + l.y * l.y, 0.0f, 0.99999f);
      float phi = std::atan2(l.y, l.x);
      if (phi < 0) phi += 2.0f * kPi;
      const int i1 = std::min(kFine - 1, static_cast<int>(u1 * kFine));
      const int i2 = std::min(kFine - 1, static_cast<int>(phi / (2.0f * kPi) * kFine));
      counts[static_cast<size_t>(i1 * kFine + i2)] += 1;
    }
    // pdf_w and sample's density agree except at the few samples on a bin's edge.
    EXPECT_LT(pdf_mismatch, kN / 1000);
    double chi2 = 0, in_zero = 0;
    int cells = 0;
    for (int a = 0; a < kFine; ++a)
      for (int b = 0; b < kFine; ++b) {
        const double expected = kN * cell.pmf[static_cast<size_t>((a / 2) * GuideCell::kRes + b / 2)] / 4.0;
        const double got = counts[static_cast<size_t>(a * kFine + b)];
        if (expected == 0) {  // only a direction rounded across a bin's edge may land here
          in_zero += got;
          continue;
        }
        chi2 += (got - expected) * (got - expected) / expected;
        ++cells;
      }
    // 99.9% quantile of chi-square with (cells - 1) degrees of freedom, Wilson-Hilferty.
    const double k = cells - 1, z = 3.09;
    const double q = k * std::pow(1.0 - 2.0 / (9.0 * k) + z * std::sqrt(2.0 / (9.0 * k)), 3.0);
    std::printf("axis %d: chi2 %.1f over %d cells (99.9%% quantile %.1f)\n", axis, chi2, cells, q);
    EXPECT_LT(chi2, q);
    EXPECT_LT(in_zero, kN * 1e-4) << "samples in bins of probability 0";
  }
}

struct Moments {
  double mean = 0, var = 0;
};
Moments moments(int samples, const std::function<Rgb()>& sample) {
  double s = 0, q = 0;
  for (int i = 0; i < samples; ++i) {
    const double v = luminance(sample());
    s += v;
    q += v * v;
  }
  Moments m;
  m.mean = s / samples;
  m.var = std::max(0.0, q / samples - m.mean * m.mean) * samples / (samples - 1);
  return m;
}

struct Solved {
  World world;
  RadianceState state;
  SolutionGather gather;
  PathTracer tracer;
  Camera camera;
  explicit Solved(long long rays)
      : world(make_builtin_scene("cornell"), options()),
        state(solve(world, solver(rays))),
        gather(world, state, build_smooth_vertices(world.mesh(), kDefaultCreaseAngleDeg)),
        tracer(world, PathTracerOptions{}),
        camera(test::with_size(world.scene().camera, 64, 64)) {}
  static WorldOptions options() {
    WorldOptions wo;
    wo.tessellation.target_patches = 1500;
    return wo;
  }
  static SolverOptions solver(long long rays) {
    SolverOptions so;
    so.rays = rays;
    return so;
  }
  SurfacePoint visible(float fx, float fy, Vec3& wo) const {
    Ray ray;
    ray.org = camera.eye;
    ray.dir = camera.ray_direction(fx * 64, fy * 64);
    Hit hit;
    EXPECT_TRUE(world.caster().intersect(ray, hit));
    wo = -ray.dir;
    return make_surface_point(world, hit);
  }
};

TEST(GatherGuide, GuidedGatherKeepsTheMean) {
  const Solved s(200'000);
  GatherGuideOptions go;
  go.fraction = 0.5f;
  const GatherGuide guide(s.world, s.gather, guide_points(s.world, s.camera.rays(), 64, 64), go, 7);
  ASSERT_GT(guide.stats().cells, 10u);
  constexpr int kSamples = 40'000;
  // The floor in front of the boxes, the ceiling beside the lamp, the red wall, a box's top.
  const float points[][2] = {{0.5f, 0.93f}, {0.3f, 0.04f}, {0.04f, 0.5f}, {0.35f, 0.62f}};
  int lower = 0;
  for (const auto& p : points) {
    Vec3 wo;
    const SurfacePoint x = s.visible(p[0], p[1], wo);
    ASSERT_NE(guide.find(s.world, x), nullptr);
    for (const PathStop* stop : {static_cast<const PathStop*>(&s.gather), static_cast<const PathStop*>(nullptr)}) {
      SCOPED_TRACE(testing::Message() << "point " << p[0] << "," << p[1] << (stop ? " gather" : " path"));
      Rng rng_a(11, 1), rng_b(12, 1);
      const Moments plain =
          stop ? moments(kSamples, [&] { return gather_reflected_radiance(s.tracer, stop, x, wo, 4, rng_a); })
               : moments(kSamples, [&] { return s.tracer.outgoing_radiance(x, wo, rng_a, false); });
      const Moments guided = moments(kSamples, [&] {
        return gather_reflected_radiance(s.tracer, stop, x, wo, 4, rng_b, nullptr, nullptr, &guide);
      });
      const double sigma = std::sqrt(plain.var / kSamples + guided.var / kSamples);
      std::printf("point (%.2f, %.2f) %s: unguided %.5f (var %.3g), guided %.5f (var %.3g), %.2f sigma\n", p[0], p[1],
                  stop ? "gather" : "path  ", plain.mean, plain.var, guided.mean, guided.var,
                  (guided.mean - plain.mean) / sigma);
      EXPECT_GT(plain.mean, 0.0);
      EXPECT_LT(std::abs(guided.mean - plain.mean), 4 * sigma);
      if (stop && guided.var < plain.var) ++lower;
    }
  }
  EXPECT_GE(lower, 3) << "the guide must lower the gather's variance at most of these points";
}

TEST(GatherGuide, GuidedImageMatchesPathTracer) {
  const Solved s(300'000);
  constexpr int kSize = 32, kBlock = 8;
  const Camera cam = test::with_size(s.world.scene().camera, kSize, kSize);
  const FilmResult ref = test::path_reference(s.world, cam, 1024, 77);
  ImagePassOptions guided, plain;
  guided.spp = plain.spp = 256;
  guided.guide.fraction = 0.5f;
  plain.guide.fraction = 0.0f;
  ImagePassStats st;
  const Image g = ImagePass(s.world, cam, guided).compose(s.state, &st);
  const Image u = ImagePass(s.world, cam, plain).compose(s.state);
  EXPECT_GT(st.guide.cells, 10u);
  // The same 3% discretisation allowance as the unguided gather's test (image_pass_gather_test).
  const test::BlockComparison c = test::compare_blocks(g, ref, kBlock, 0.03);
  std::printf("guided: %d of %d blocks off; mean %.5f, unguided %.5f, path %.5f\n", c.failed, c.blocks,
              test::image_mean(g), test::image_mean(u), test::image_mean(ref.image));
  EXPECT_EQ(c.failed, 0);
  EXPECT_NEAR(test::image_mean(g), test::image_mean(ref.image), 0.02 * test::image_mean(ref.image));
  // Guided and unguided read the same solution: their means agree within the images' noise.
  EXPECT_NEAR(test::image_mean(g), test::image_mean(u), 0.01 * test::image_mean(u));
}

}  // namespace
}  // namespace metrolux
