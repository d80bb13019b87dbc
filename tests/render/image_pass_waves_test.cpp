// The image pass's waves (docs/DESIGN.md §8.6): a block of camera samples cast together gives
// the image of sample-by-sample casting, whatever the block size.
#include "metrolux/render/image_pass.h"

#include "image_pass_test_util.h"

#include <gtest/gtest.h>

namespace metrolux {
namespace {

// Blocks of 1, 5 (pixels split between blocks at 3 spp) and 256 samples: the same image bit for
// bit, in both modes (the gather with its pixel strata, its continued paths breadth-first or one
// after the other; the smooth mode's direct film).
TEST(ImagePassWaves, BlockSizeDoesNotChangeTheImage) {
  World world(make_builtin_scene("room"));
  const Camera cam = test::with_size(world.scene().camera, 24, 18);
  SolverOptions so;
  so.rays = 30'000;
  so.threads = 1;
  for (const int mode : {0, 1, 2}) {  // gather breadth-first, gather path by path, smooth
    const bool gather = mode < 2;
    std::vector<Image> images;
    for (const int block : {1, 5, 256}) {
      ImagePassOptions po;
      po.gather = gather;
      po.breadth_first = mode == 0;
      po.spp = 3;
      po.threads = 2;
      po.wave_samples = block;
      images.push_back(test::solve_and_compose(world, cam, so, po, 3).image);
    }
    EXPECT_GT(test::image_mean(images[0]), 0.0);
    for (size_t k = 1; k < images.size(); ++k)
      EXPECT_TRUE(images[k].pixels == images[0].pixels) << "mode " << mode << " block " << k;
  }
}

// The path tracer's render (primary rays in one stream, the paths breadth-first, their shadow
// rays in one stream) gives the image of a per-sample film that traces each camera sample's path
// as it goes, on the path's own numbers (path_stream) as the waves draw them.
TEST(ImagePassWaves, PathTracerWavesMatchSampleBySample) {
  World world(make_builtin_scene("room"));
  const Camera cam = test::with_size(world.scene().camera, 24, 18);
  PathTracerOptions pto;
  pto.film.spp = 3;
  pto.film.seed = 9;
  const PathTracer tracer(world, pto);
  const FilmResult waves = tracer.render(cam);
  const CameraRays rays = cam.rays();
  const FilmResult single = render_film(cam.width, cam.height, pto.film, [&](float px, float py, Rng& rng) {
    Hit hit;
    if (!world.caster().intersect(Ray{rays.eye, rays.direction(px, py)}, hit)) return Rgb{0.0f};
    Rng path_rng = path_stream(rng);
    return tracer.outgoing_radiance(make_surface_point(world, hit), -rays.direction(px, py), path_rng);
  });
  EXPECT_GT(test::image_mean(waves.image), 0.0);
  EXPECT_TRUE(waves.image.pixels == single.image.pixels);
}

}  // namespace
}  // namespace metrolux
