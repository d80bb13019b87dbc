// `metrolux render` end to end: outputs, stats, bakes, Ctrl-C.
#include "run_cli.h"

#include "metrolux/cli/settings.h"
#include "metrolux/image/image.h"
#include "metrolux/scene/load.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <regex>
#include <set>

namespace metrolux {
namespace {

using test::run_metrolux;

double mean_of(const Image& img) {
  double sum = 0;
  for (const Rgb& p : img.pixels) sum += p.r + p.g + p.b;
  return sum / (3.0 * img.pixels.size());
}

TEST(CliRender, DefaultSceneWritesNonBlackExrAndStats) {
  auto dir = test::temp_dir_for_test();
  auto exr = (dir / "out.exr").string(), stats = (dir / "out.json").string();
  auto r = run_metrolux({"render", "--rays", "20000", "--width", "32", "--height", "24", "-o", exr, "--stats", stats});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("image pass: final gather"), std::string::npos) << r.err;
  Image img = read_image(exr);
  ASSERT_EQ(img.width, 32);
  ASSERT_EQ(img.height, 24);
  const double mean = mean_of(img);
  EXPECT_TRUE(std::isfinite(mean));
  EXPECT_GT(mean, 0.0);

  auto j = nlohmann::json::parse(test::read_text(stats));
  for (const char* key : {"metrolux_version", "scene",
                          "method",           "output",
                          "interrupted",      "options",
                          "scene_info",       "rays",
                          "rays_total",       "seconds",
                          "rays_per_second",  "patches",
                          "bytes_per_patch",  "acceptance_rate",
                          "large_steps",      "accepted",
                          "proposed",         "b",
                          "iterations",       "burn_in_iterations",
                          "chains",           "threads",
                          "convergence",      "timings",
                          "image_pass"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["rays"].get<long long>(), 20000);
  EXPECT_EQ(j["scene"], "cornell");
  EXPECT_EQ(j["method"], "metropolis");
  EXPECT_EQ(j["interrupted"], false);
  EXPECT_EQ(j["options"]["width"], 32);
  // The options are the settings table's keys (cli::settings_keys()) and the six output keys.
  const std::vector<std::string> table = cli::settings_keys();
  std::set<std::string> option_keys, expected(table.begin(), table.end());
  for (const char* key : {"exposure", "tonemap", "bake", "eye", "target", "up"}) expected.insert(key);
  for (const auto& [key, value] : j["options"].items()) option_keys.insert(key);
  EXPECT_EQ(option_keys, expected);
  for (const char* key : {"load", "world_build", "solver", "image", "bake", "total"})
    EXPECT_TRUE(j["timings"].contains(key)) << key;
  ASSERT_TRUE(j["convergence"].is_array());
  ASSERT_FALSE(j["convergence"].empty());
  long long steps = 0;
  for (const auto& it : j["convergence"]) steps += it["steps"].get<long long>();
  EXPECT_EQ(steps, 20000);  // the per-iteration record accounts for every requested ray
  EXPECT_GT(j["acceptance_rate"].get<double>(), 0.0);
  EXPECT_LE(j["acceptance_rate"].get<double>(), 1.0);
  EXPECT_EQ(j["image_pass"]["kind"], "image_pass");
  // Camera samples of the gather film: passes of 4 spp until the noise target, at least 2, at
  // most --max-spp (256); a pass may be cut to the even spp the target is projected to need
  // (render/film.h), so every pass has 2 to 4 spp.
  const long long samples = j["image_pass"]["samples"].get<long long>();
  const long long passes = j["image_pass"]["passes"].get<long long>();
  EXPECT_EQ(samples % (2 * 32 * 24), 0);
  EXPECT_GE(samples, 2 * 4 * 32 * 24);
  EXPECT_LE(samples, 256 * 32 * 24);
  EXPECT_LE(samples, passes * 4 * 32 * 24);
  EXPECT_GE(samples, passes * 2 * 32 * 24);
  // --patches auto (the default): the 32 quads of the box are split to at least the smallest
  // budget (2000 patches for 20000 rays), and the options record says "auto".
  EXPECT_EQ(j["options"]["patches"], "auto");
  EXPECT_GE(j["patches"].get<long long>(), 2000);
  EXPECT_LE(j["patches"].get<long long>(), 3 * 2000);
}

TEST(CliRender, PreviewShowsThePatchSolution) {
  auto dir = test::temp_dir_for_test();
  auto exr = (dir / "out.exr").string(), stats = (dir / "out.json").string();
  auto r = run_metrolux(
      {"render", "--preview", "--rays", "20000", "--width", "32", "--height", "24", "-o", exr, "--stats", stats});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("preview: the patch solution"), std::string::npos) << r.err;
  EXPECT_GT(mean_of(read_image(exr)), 0.0);
  auto j = nlohmann::json::parse(test::read_text(stats));
  EXPECT_EQ(j["image_pass"]["kind"], "patch_preview");
  EXPECT_EQ(j["image_pass"]["samples"].get<long long>(), 32 * 24);  // one ray per pixel centre
}

TEST(CliRender, PngOutputAndShootingMethod) {
  auto dir = test::temp_dir_for_test();
  auto png = (dir / "out.png").string();
  auto r = run_metrolux({"render", "room", "--method", "shooting", "--rays", "20000", "--width", "16", "--height", "16",
                         "-o", png, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::string bytes = test::read_text(png);
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  EXPECT_TRUE(r.err.empty()) << "--quiet should print nothing: " << r.err;
}

TEST(CliRender, PathMethodRendersWithSpp) {
  auto dir = test::temp_dir_for_test();
  auto exr = (dir / "path.exr").string(), stats = (dir / "path.json").string();
  auto r = run_metrolux({"render", "--method", "path", "--spp", "2", "--width", "16", "--height", "16", "-o", exr,
                         "--stats", stats, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_GT(mean_of(read_image(exr)), 0.0);
  auto j = nlohmann::json::parse(test::read_text(stats));
  EXPECT_EQ(j["image_pass"]["kind"], "path_tracer");
  EXPECT_EQ(j["image_pass"]["samples"].get<long long>(), 16 * 16 * 2);
  EXPECT_TRUE(j["acceptance_rate"].is_null());
}

TEST(CliRender, SceneSettingsApplyAndCliOverrides) {
  auto dir = test::temp_dir_for_test();
  auto scene = dir / "s.json";
  {
    std::ofstream f(scene);
    f << R"({"meshes": [{"builtin": "cornell"}], "render": {"rays": 12345, "seed": 7}})";
  }
  auto stats = (dir / "s_stats.json").string();
  auto r = run_metrolux({"render", scene.string(), "--width", "8", "--height", "8", "-o", (dir / "a.exr").string(),
                         "--stats", stats, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(test::read_text(stats));
  EXPECT_EQ(j["rays"].get<long long>(), 12345);
  EXPECT_EQ(j["options"]["seed"].get<long long>(), 7);
  r = run_metrolux({"render", scene.string(), "--width", "8", "--height", "8", "--rays", "20000", "-o",
                    (dir / "a.exr").string(), "--stats", stats, "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(test::read_text(stats))["rays"].get<long long>(), 20000);
}

// Ctrl-C during a long solve: the run stops, still writes the image and the stats, says so.
TEST(CliRender, InterruptWritesPartialResults) {
  auto dir = test::temp_dir_for_test();
  auto exr = (dir / "int.exr").string(), stats = (dir / "int.json").string();
  auto r = run_metrolux({"render", "--time", "60", "--width", "16", "--height", "16", "-o", exr, "--stats", stats},
                        /*interrupt_after_seconds=*/1.5);
  EXPECT_EQ(r.signal, 0) << "killed by a signal instead of exiting";
  EXPECT_EQ(r.exit_code, 130) << r.err;
  EXPECT_LT(r.seconds, 30.0);
  EXPECT_NE(r.err.find("interrupted"), std::string::npos) << r.err;
  ASSERT_TRUE(std::filesystem::exists(exr));
  EXPECT_GT(mean_of(read_image(exr)), 0.0);
  auto j = nlohmann::json::parse(test::read_text(stats));
  EXPECT_EQ(j["interrupted"], true);
  EXPECT_GT(j["rays"].get<long long>(), 0);
}

}  // namespace
}  // namespace metrolux

namespace metrolux {
namespace {

// --write-every rewrites the output while the solver runs (progressive), and the final image is
// still the full one.
TEST(CliRender, WriteEveryUpdatesTheOutputWhileSolving) {
  auto dir = test::temp_dir_for_test();
  auto exr = (dir / "progressive.exr").string();
  auto r = test::run_metrolux(
      {"render", "--rays", "300000", "--width", "16", "--height", "16", "--write-every", "0.000001", "-v", "-o", exr});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  size_t writes = 0;
  for (size_t pos = r.err.find("progressive: wrote"); pos != std::string::npos;
       pos = r.err.find("progressive: wrote", pos + 1))
    ++writes;
  EXPECT_GE(writes, 5u) << r.err;
  EXPECT_GT(mean_of(read_image(exr)), 0.0);
}

}  // namespace
}  // namespace metrolux
