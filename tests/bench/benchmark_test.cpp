// render/benchmark.h: the pure helpers against hand-computed values and published FNV-1a test
// vectors, the reference cache's reuse and invalidation, and the method runs on the furnace
// (radiance 2 everywhere, docs/DESIGN.md §11.2) so that the wiring solve -> image pass -> image is
// checked against an analytic image rather than against itself.
#include "metrolux/bench/benchmark.h"

#include "metrolux/scene/builtin.h"
#include "metrolux/util/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace metrolux {
namespace {

// Published FNV-1a 64-bit test vectors (Fowler/Noll/Vo reference test suite).
TEST(BenchmarkHelpers, Fnv1aTestVectors) {
  EXPECT_EQ(Fnv1a().digest(), 0xcbf29ce484222325ull);
  EXPECT_EQ(Fnv1a().bytes("a", 1).digest(), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(Fnv1a().bytes("foobar", 6).digest(), 0x85944171f73967e8ull);
}

Camera small_camera(const Scene& scene, int w, int h) {
  Camera c = scene.camera;
  c.width = w;
  c.height = h;
  return c;
}

TEST(BenchmarkHelpers, ReferenceKeyIsStableAndSeesEveryInput) {
  const Scene a = make_builtin_scene("cornell");
  const Camera cam = small_camera(a, 32, 24);
  const ReferenceSpec spec;
  const std::string key = reference_cache_key(a, cam, spec);
  EXPECT_EQ(key.size(), 16u);
  EXPECT_EQ(key.find_first_not_of("0123456789abcdef"), std::string::npos) << key;
  // The same content built again (and under another name) gives the same key.
  Scene b = make_builtin_scene("cornell");
  b.name = "elsewhere/cornell.obj";
  EXPECT_EQ(reference_cache_key(b, cam, spec), key);

  std::vector<std::string> keys = {key};
  auto differs = [&](const Scene& s, const Camera& c, const ReferenceSpec& r, const char* what) {
    const std::string k = reference_cache_key(s, c, r);
    for (const auto& other : keys) EXPECT_NE(k, other) << what;
    keys.push_back(k);
  };
  Camera c2 = cam;
  c2.width = 33;
  differs(a, c2, spec, "width");
  c2 = cam;
  c2.eye.x += 1e-3f;
  differs(a, c2, spec, "eye");
  c2 = cam;
  c2.fov_y_deg += 1;
  differs(a, c2, spec, "fov");
  ReferenceSpec r2 = spec;
  r2.spp += 1;
  differs(a, cam, r2, "spp");
  r2 = spec;
  r2.seed += 1;
  differs(a, cam, r2, "seed");
  Scene s2 = a;
  s2.materials[0].kd.g *= 0.5f;
  differs(s2, cam, spec, "kd");
  s2 = a;
  s2.mesh.positions[3].y += 1.0f;
  differs(s2, cam, spec, "vertex");
  s2 = a;
  for (auto& m : s2.materials)
    if (m.is_emissive()) m.Le = m.Le * 2.0f;
  differs(s2, cam, spec, "emission");
}

TEST(BenchmarkHelpers, ReferenceFileName) {
  Camera c;
  c.width = 128;
  c.height = 96;
  ReferenceSpec spec;
  spec.spp = 512;
  EXPECT_EQ(reference_file_name("cornell", c, spec, "0123456789abcdef"), "cornell-128x96-512spp-0123456789abcdef.exr");
  EXPECT_EQ(reference_file_name("../shared/scenes/a b/Cornell Box.v2.obj", c, spec, "k"),
            "Cornell_Box_v2-128x96-512spp-k.exr");
}

TEST(BenchmarkHelpers, SolverSecondsAndImagePlan) {
  EXPECT_DOUBLE_EQ(solver_seconds_for(4, 1), 3);
  EXPECT_DOUBLE_EQ(solver_seconds_for(1, 5), kMinSolverFraction);

  // Measured: 0.1 s fixed + 0.2 s of films at 8 spp (0.025 s per spp). Half of 4 s = 2 s:
  // (2 - 0.1) / 0.025 = 76 spp, estimate 0.1 + 76 * 0.025 = 2.0 s.
  ImagePassPlan p = plan_image_pass(4, 0.5, 8, 0.1, 0.2);
  EXPECT_EQ(p.spp, 76);
  EXPECT_NEAR(p.seconds_estimate, 2.0, 1e-12);
  // Not even one spp fits: 1 spp.
  p = plan_image_pass(0.1, 0.5, 8, 0.1, 0.2);
  EXPECT_EQ(p.spp, 1);
  EXPECT_NEAR(p.seconds_estimate, 0.125, 1e-12);
  // Capped.
  EXPECT_EQ(plan_image_pass(1e6, 0.5, 8, 0, 0.2, 4096).spp, 4096);
  // Fraction 0 or nothing measured: the base spp.
  p = plan_image_pass(4, 0, 8, 0.1, 0.2);
  EXPECT_EQ(p.spp, 8);
  EXPECT_NEAR(p.seconds_estimate, 0.3, 1e-12);
  EXPECT_EQ(plan_image_pass(4, 0.5, 8, 0, 0).spp, 8);
}

ScoredRun scored(const std::string& scene, const std::string& method, MethodBudget::Kind kind, double budget,
                 double rel_mse) {
  ScoredRun s;
  s.scene = scene;
  s.run.method = method;
  s.run.budget.kind = kind;
  s.run.budget.value = budget;
  s.error.rel_mse = rel_mse;
  return s;
}

TEST(BenchmarkHelpers, ErrorRatios) {
  using K = MethodBudget::Kind;
  std::vector<ScoredRun> runs = {
      scored("a", "metropolis", K::time, 1, 0.2), scored("a", "shooting", K::time, 1, 0.4),
      scored("a", "path", K::time, 1, 0.8),       scored("a", "metropolis", K::time, 4, 0.1),
      scored("a", "path", K::time, 4, 0.0),       scored("a", "metropolis", K::rays, 1e6, 0.3),
      scored("a", "shooting", K::rays, 1e6, 0.6), scored("b", "shooting", K::time, 1, 0.5),
      scored("b", "metropolis", K::time, 1, 0.25)};
  auto r = error_ratios(runs);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0].scene, "a");
  EXPECT_EQ(r[0].budget, 1);
  EXPECT_DOUBLE_EQ(*r[0].metropolis_over_shooting, 0.5);
  EXPECT_DOUBLE_EQ(*r[0].metropolis_over_path, 0.25);
  EXPECT_FALSE(r[1].metropolis_over_shooting);  // no shooting run at 4 s
  EXPECT_FALSE(r[1].metropolis_over_path);      // path relMSE 0: no ratio
  EXPECT_EQ(r[2].kind, K::rays);
  EXPECT_DOUBLE_EQ(*r[2].metropolis_over_shooting, 0.5);
  EXPECT_EQ(r[3].scene, "b");
  EXPECT_DOUBLE_EQ(*r[3].metropolis_over_shooting, 0.5);
  EXPECT_FALSE(r[0].metropolis_over_path_net) << "no reference spp given";
}

// The reference's noise: a path run at s = 100 spp against a reference of S = 300 spp has
// relMSE v/100 + v/300; with relMSE 0.01 the reference's part is 0.01 * 100/400 = 0.0025, taken
// from the run with the most samples, and the net ratio subtracts it from both.
TEST(BenchmarkHelpers, ReferenceNoiseAndNetRatios) {
  using K = MethodBudget::Kind;
  std::vector<ScoredRun> runs = {scored("a", "metropolis", K::time, 1, 0.02), scored("a", "path", K::time, 1, 0.04),
                                 scored("a", "metropolis", K::time, 4, 0.005), scored("a", "path", K::time, 4, 0.01),
                                 scored("b", "metropolis", K::time, 1, 0.1)};
  for (ScoredRun& run : runs) run.error.pixels = 10;
  runs[1].run.camera_samples = 250;   // 25 spp
  runs[3].run.camera_samples = 1000;  // 100 spp
  EXPECT_NEAR(reference_noise(runs, "a", 300), 0.0025, 1e-12);
  EXPECT_EQ(reference_noise(runs, "b", 300), 0.0) << "no path run";
  const auto r = error_ratios(runs, 300);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_NEAR(*r[1].metropolis_over_path_net, (0.005 - 0.0025) / (0.01 - 0.0025), 1e-12);
  EXPECT_NEAR(*r[0].metropolis_over_path_net, (0.02 - 0.0025) / (0.04 - 0.0025), 1e-12);
  EXPECT_DOUBLE_EQ(*r[1].metropolis_over_path, 0.5);
  EXPECT_FALSE(r[2].metropolis_over_path_net);
}

std::filesystem::path temp_dir(const char* name) {
  auto dir =
      std::filesystem::temp_directory_path() / (std::string("metrolux_bench_") + name + "_" + std::to_string(getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(BenchmarkReference, CachedThenReusedAndReRenderedIfUnusable) {
  const auto dir = temp_dir("cache");
  World world(make_builtin_scene("cornell"));
  const Camera cam = small_camera(world.scene(), 8, 6);
  ReferenceSpec spec;
  spec.spp = 4;
  const std::string path = (dir / "ref.exr").string();
  ReferenceImage first = load_or_render_reference(world, cam, spec, 1, path);
  EXPECT_FALSE(first.from_cache);
  ASSERT_TRUE(std::filesystem::exists(path));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), 1) << "no temporary file left behind";
  ReferenceImage second = load_or_render_reference(world, cam, spec, 1, path);
  EXPECT_TRUE(second.from_cache);
  ASSERT_EQ(second.image.pixels.size(), first.image.pixels.size());
  for (size_t i = 0; i < first.image.pixels.size(); ++i) EXPECT_EQ(second.image.pixels[i], first.image.pixels[i]);

  // A cache entry of the wrong size, or a damaged one, is rendered again.
  Camera bigger = cam;
  bigger.width = 9;
  ReferenceImage third = load_or_render_reference(world, bigger, spec, 1, path);
  EXPECT_FALSE(third.from_cache);
  EXPECT_EQ(third.image.width, 9);
  std::ofstream(path, std::ios::trunc) << "not an exr";
  ReferenceImage fourth = load_or_render_reference(world, cam, spec, 1, path);
  EXPECT_FALSE(fourth.from_cache);
  EXPECT_EQ(read_image(path).width, 8);
  std::filesystem::remove_all(dir);
}

// Furnace: every pixel is 2 (Le = 1, kd = 0.5, closed). Each method's image must have mean 2
// within a few per cent; the equal-ray solver run must cast exactly its transfer steps.
TEST(BenchmarkRuns, FurnaceImagesAreTwo) {
  World world(make_builtin_scene("furnace"));
  const Bounds b = bounds_of(world.mesh());
  Camera cam;
  cam.eye = b.center();
  cam.target = cam.eye + Vec3{0.1f, -0.2f, -1.0f};
  cam.fov_y_deg = 90;
  cam.width = 16;
  cam.height = 16;
  MethodSettings ms;
  ms.image.spp = 2;
  ms.image.glossy_spp = 0;
  auto mean = [](const Image& im) {
    double s = 0;
    for (Rgb p : im.pixels) s += (p.r + p.g + p.b) / 3.0;
    return s / static_cast<double>(im.pixels.size());
  };
  for (SolverMethod method : {SolverMethod::metropolis, SolverMethod::shooting}) {
    MethodBudget rays;
    rays.kind = MethodBudget::Kind::rays;
    rays.value = 100000;
    MethodRun r = run_solver_method(world, cam, method, rays, ms);
    EXPECT_EQ(r.steps, 100000) << r.method;
    EXPECT_GE(r.rays, r.steps);
    EXPECT_EQ(r.camera_samples % (16 * 16 * 2), 0) << "films of 2 spp";
    EXPECT_EQ(r.image_spp, 2);
    EXPECT_NEAR(mean(r.image), 2.0, 0.08) << r.method;
    EXPECT_LE(r.image_fixed_seconds, r.image_seconds);
    // The parts never exceed the whole (no wall-clock tolerance: CI machines are loaded).
    EXPECT_GE(r.seconds + 1e-9, r.solver_seconds + r.image_seconds);
    EXPECT_GT(r.solver_seconds, 0.0);

    MethodBudget time;
    time.value = 0.3;
    time.image_seconds_estimate = 0.1;
    r = run_solver_method(world, cam, method, time, ms);
    EXPECT_DOUBLE_EQ(r.solver_time_budget, 0.2);
    EXPECT_GE(r.solver_seconds, 0.2);
    // How far 0.2 s of solving gets depends on the machine's load, and a short run carries the
    // start-up bias of stochastic iteration (early iterations are dark): the value is checked
    // at the fixed ray budget above, the time budget only for its bookkeeping and sanity.
    EXPECT_GT(mean(r.image), 1.0) << r.method;
    EXPECT_LT(mean(r.image), 2.08) << r.method;

    // The gather's pass by time: it renders passes after the solve until the budget is spent
    // (a timed film: a 1-spp pass, then 4-spp passes, the last one cut at the deadline), so the
    // run takes at least the budget and the spp column is the mean camera samples per pixel.
    time.image_by_time = true;
    r = run_solver_method(world, cam, method, time, ms);
    EXPECT_GE(r.seconds, 0.3);
    EXPECT_GE(r.camera_samples, 16 * 16) << "at least the uncut 1-spp pass";
    EXPECT_EQ(r.image_spp, r.camera_samples / (16 * 16));
    EXPECT_GT(mean(r.image), 1.0) << r.method;
    EXPECT_LT(mean(r.image), 2.08) << r.method;
  }
  MethodBudget time;
  time.value = 0.2;
  MethodRun p = run_path_method(world, cam, time, ms);
  EXPECT_GE(p.image_seconds, 0.2) << "the film renders passes until the budget has passed";
  // A timed film: a quick 1-spp pass, then passes of path_spp_per_pass, the last one cut at the
  // budget (render/film.h): between one sample per pixel and all of those passes.
  EXPECT_GE(p.camera_samples, 16LL * 16);
  EXPECT_LE(p.camera_samples, 16LL * 16 * (1 + static_cast<long long>(p.path_passes - 1) * ms.path_spp_per_pass));
  EXPECT_NEAR(mean(p.image), 2.0, 0.08);
  MethodBudget rays;
  rays.kind = MethodBudget::Kind::rays;
  EXPECT_THROW(run_path_method(world, cam, rays, ms), Error);
}

}  // namespace
}  // namespace metrolux
