// The denoiser (image/denoise.h) on a real render: the final gather of the Cornell box at 4 spp,
// filtered with its film's per-pixel variance and the first-hit guides (render/aov.h), is much
// closer to a 128-spp render of the same solution, and is not worse than the noisy image at the
// pixels on geometric edges (box corners, the blocks' silhouettes, the light's rim) — where a
// filter that blurs would be much worse (checked with the guides and the luminance weight off).
#include "metrolux/image/denoise.h"
#include "metrolux/render/aov.h"
#include "metrolux/render/image_pass.h"
#include "metrolux/scene/builtin.h"
#include "metrolux/solver/solver.h"

#include "image_pass_test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace metrolux {
namespace {

constexpr int kSize = 64;

struct Errors {
  double all = 0, edges = 0;  // relMSE (per pixel (d / (ref + 0.01))^2, mean) over the image, its edge pixels
};

// Pixels whose 3x3 neighbours' normals differ (cosine below 0.9) or mix hits and misses.
std::vector<bool> edge_pixels(const Image& normal) {
  std::vector<bool> edge(normal.pixels.size(), false);
  for (int y = 0; y < normal.height; ++y)
    for (int x = 0; x < normal.width; ++x) {
      const Rgb n = normal.at(x, y);
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int qx = std::clamp(x + dx, 0, normal.width - 1), qy = std::clamp(y + dy, 0, normal.height - 1);
          const Rgb m = normal.at(qx, qy);
          if (n.r * m.r + n.g * m.g + n.b * m.b < 0.9f) edge[static_cast<size_t>(y) * normal.width + x] = true;
        }
    }
  return edge;
}

Errors errors(const Image& image, const Image& ref, const std::vector<bool>& edge, const std::vector<bool>& counted) {
  Errors e;
  int edges = 0, pixels = 0;
  for (size_t i = 0; i < ref.pixels.size(); ++i) {
    if (!counted[i]) continue;
    ++pixels;
    const double r = luminance(ref.pixels[i]), d = luminance(image.pixels[i]) - r;
    const double term = d * d / ((r + 0.01) * (r + 0.01));
    e.all += term;
    if (edge[i]) {
      e.edges += term;
      ++edges;
    }
  }
  e.all /= std::max(1, pixels);
  e.edges /= std::max(1, edges);
  return e;
}

TEST(DenoiseRender, CornellGatherNearerTheReferenceWithoutBlurringEdges) {
  const World world(make_builtin_scene("cornell"));
  const Camera cam = test::with_size(world.scene().camera, kSize, kSize);
  SolverOptions so;
  so.rays = 100'000;
  so.seed = 3;
  const RadianceState state = solve(world, so);

  ImagePassOptions po;
  po.spp = 4;
  po.seed = 11;
  po.compute_variance = true;
  ImagePassStats st;
  const Image noisy = ImagePass(world, cam, po).compose(state, &st);
  ImagePassOptions ro = po;
  ro.passes = 32;  // 128 spp
  ro.seed = 12;
  const Image ref = ImagePass(world, cam, ro).compose(state);

  FilmOptions film;
  film.spp = 4;
  film.seed = 11;
  const Image albedo = render_first_hit_aov(world, cam, FirstHitAov::albedo, film);
  const Image normal = render_first_hit_aov(world, cam, FirstHitAov::normal, film);
  const Image depth = render_first_hit_aov(world, cam, FirstHitAov::depth, film);
  const Image emission = render_first_hit_aov(world, cam, FirstHitAov::emission, film);
  DenoiseInput in;
  in.color = &noisy;
  in.variance = &st.variance_of_mean;
  in.stream_difference = &st.stream_difference;
  in.albedo = &albedo;
  in.normal = &normal;
  in.depth = &depth;
  in.emission = &emission;
  const DenoiseResult den = make_denoiser("atrous")->denoise(in);

  // The same filter blind to the guides and the luminance: a plain blur of the same reach.
  DenoiseInput blind;
  blind.color = &noisy;
  blind.variance = &st.variance_of_mean;
  DenoiseOptions no_edges;
  no_edges.sigma_luminance = 1e4f;
  const DenoiseResult blur = make_denoiser("atrous", no_edges)->denoise(blind);

  const std::vector<bool> edge = edge_pixels(normal);
  // The pixels that see the lamp (its rim: partly) are kept as they are: counted out.
  std::vector<bool> lit(edge.size());
  for (size_t i = 0; i < lit.size(); ++i) lit[i] = max_component(emission.pixels[i]) <= 0;
  const Errors e_noisy = errors(noisy, ref, edge, lit), e_den = errors(den.image, ref, edge, lit),
               e_blur = errors(blur.image, ref, edge, lit);
  std::printf(
      "cornell %dx%d, 4 spp vs 128 spp: relMSE noisy %.5f (edges %.5f), denoised %.5f (edges %.5f), "
      "blind blur %.5f (edges %.5f)\n",
      kSize, kSize, e_noisy.all, e_noisy.edges, e_den.all, e_den.edges, e_blur.all, e_blur.edges);
  // The light is kept: the lamp seen directly (half of the image's light) is left as it is, the
  // rest filtered without leaking it (unkept, the lamp's pixels lost 7% at 48x48). What is still
  // lost (~2% here, 1% at 128x128) is part of the fireflies' light (gather rays that found the
  // lamp), which the luminance weight keeps from spreading in full.
  double sum_den = 0, sum_noisy = 0, sum_ref = 0;
  for (size_t i = 0; i < ref.pixels.size(); ++i) {
    sum_den += luminance(den.image.pixels[i]);
    sum_noisy += luminance(noisy.pixels[i]);
    sum_ref += luminance(ref.pixels[i]);
  }
  std::printf("mean: denoised / noisy %.5f, noisy / 128 spp %.5f\n", sum_den / sum_noisy, sum_noisy / sum_ref);
  EXPECT_NEAR(sum_den / sum_noisy, 1.0, 0.03);
  EXPECT_LT(e_den.all, e_noisy.all / 2);  // 2.3x measured
  EXPECT_LT(e_den.edges, e_noisy.edges);
  EXPECT_GT(e_blur.edges, 2 * e_noisy.edges);  // the edge criterion can fail
  for (const Rgb& p : den.image.pixels) ASSERT_TRUE(std::isfinite(p.r) && p.r >= 0 && p.g >= 0 && p.b >= 0);
}

TEST(DenoiseRender, GuidesFromTwoFilmsAreEachKindsOwnFilm) {
  const World world(make_builtin_scene("cornell"));
  const Camera cam = test::with_size(world.scene().camera, 24, 24);
  FilmOptions film;
  film.spp = 4;
  film.seed = 5;
  const FirstHitGuides g = render_first_hit_guides(world, cam, film);
  EXPECT_EQ(g.albedo.pixels, render_first_hit_aov(world, cam, FirstHitAov::albedo, film).pixels);
  EXPECT_EQ(g.normal.pixels, render_first_hit_aov(world, cam, FirstHitAov::normal, film).pixels);
  EXPECT_EQ(g.depth.pixels, render_first_hit_aov(world, cam, FirstHitAov::depth, film).pixels);
  EXPECT_EQ(g.emission.pixels, render_first_hit_aov(world, cam, FirstHitAov::emission, film).pixels);
  double lamp = 0, depth = 0;
  for (size_t i = 0; i < g.emission.pixels.size(); ++i) {
    lamp += max_component(g.emission.pixels[i]) > 0;
    depth += g.depth.pixels[i].r;
  }
  EXPECT_GT(lamp, 0);  // the camera sees the lamp
  EXPECT_GT(depth, 0);
}

}  // namespace
}  // namespace metrolux
