// `metrolux info`, `compare` and `bench` against independent expectations.
#include "run_cli.h"

#include "metrolux/image/image.h"
#include "metrolux/scene/builtin.h"
#include "metrolux/solver/solver_memory.h"

#include <nlohmann/json.hpp>

#include <cmath>

namespace metrolux {
namespace {

using test::run_metrolux;

nlohmann::json info_json(const std::vector<std::string>& extra) {
  std::vector<std::string> args = {"info", "--json"};
  args.insert(args.end(), extra.begin(), extra.end());
  auto r = run_metrolux(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
}

TEST(CliInfo, BuiltinsMatchTheLibrary) {
  for (const std::string& name : builtin_scene_names()) {
    Scene scene = make_builtin_scene(name);
    auto j = info_json({name});
    ASSERT_FALSE(j.is_null()) << name;
    EXPECT_EQ(j["triangles"].get<size_t>(), scene.mesh.triangle_count()) << name;
    EXPECT_EQ(j["materials"].size(), scene.materials.size()) << name;
    // The per-world figure lies between the all-diffuse and the all-glossy one of its patch
    // count, at the all-diffuse one exactly when no material is glossy.
    const size_t patches = j["patches"].get<size_t>();
    const double bytes = j["solver_bytes_per_patch"].get<double>();
    bool glossy = false;
    for (const Material& m : scene.materials) glossy = glossy || m.is_glossy();
    if (glossy) {
      EXPECT_GT(bytes, solver_bytes_per_patch(patches, 0)) << name;
      EXPECT_LE(bytes, solver_bytes_per_patch(patches, patches)) << name;
    } else {
      EXPECT_DOUBLE_EQ(bytes, solver_bytes_per_patch(patches, 0)) << name;
    }
  }
}

// Triangle counts from data/scenes/README.md (fan triangulation of the files).
TEST(CliInfo, SharedScenesTriangleCounts) {
  const std::vector<std::pair<std::string, size_t>> cases = {
      {"cornell_box_mcguire/CornellBox-Original.obj", 36},
      {"beethoven/beethoven.ply", 5030},
      {"stanford_bunny/bun_zipper_res4.ply", 948},
      {"gltf/Box/Box.gltf", 12},
  };
  for (const auto& [file, triangles] : cases) {
    auto j = info_json({test::scene_path(file), "--patches", "0"});
    ASSERT_FALSE(j.is_null()) << file;
    EXPECT_EQ(j["triangles"].get<size_t>(), triangles) << file;
    // --patches 0: no subdivision; the world render builds drops coincident repeated triangles.
    EXPECT_EQ(j["patches"].get<size_t>() + j["duplicates_dropped"].get<size_t>(), triangles) << file;
  }
  auto j = info_json({test::scene_path("cornell_box_mcguire/CornellBox-Original.obj"), "--patches", "2000"});
  EXPECT_GE(j["patches"].get<double>(), 0.9 * 2000);
  EXPECT_LE(j["patches"].get<double>(), 1.1 * 2000);
  EXPECT_EQ(j["emitters"]["triangles"].get<size_t>(), 2u);  // the light quad
  EXPECT_GT(j["emitters"]["power_luminance"].get<double>(), 0.0);
}

TEST(CliInfo, TextOutput) {
  auto r = run_metrolux({"info", test::scene_path("cornell_box_mcguire/CornellBox-Original.obj"), "--rays", "20000"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("triangles   36"), std::string::npos) << r.out;
  // The default is render's --patches auto: the budget's 2000 patches at least, not the 36 triangles.
  EXPECT_NE(r.out.find("(auto: budget 2000 for 20000 rays"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("light"), std::string::npos) << r.out;
}

// Reference b = 0.5 everywhere; the test image is b + d on the left half, b on the right half:
// RMSE = sqrt(d^2 / 2), MAE = d / 2, relMSE = (d^2 / (b^2 + 0.01)) / 2; the right half alone: 0.
TEST(CliCompare, KnownOffset) {
  auto dir = test::temp_dir_for_test();
  const int w = 20, h = 10;
  const float b = 0.5f, d = 0.25f;
  Image ref(w, h), test_image(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      ref.at(x, y) = Rgb{b};
      test_image.at(x, y) = Rgb{x < w / 2 ? b + d : b};
    }
  auto a_path = (dir / "a.exr").string(), b_path = (dir / "b.exr").string(), err_png = (dir / "err.png").string();
  write_image(test_image, a_path);
  write_image(ref, b_path);
  auto r = run_metrolux({"compare", a_path, b_path, "--json", "--error-image", err_png});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["rmse"].get<double>(), std::sqrt(d * d / 2.0), 1e-6);
  EXPECT_NEAR(j["mae"].get<double>(), d / 2.0, 1e-6);
  EXPECT_NEAR(j["rel_mse"].get<double>(), d * d / (b * b + 1e-2) / 2.0, 1e-5);
  EXPECT_NEAR(j["mean_test"][1].get<double>(), b + d / 2, 1e-6);
  EXPECT_NEAR(j["mean_reference"][0].get<double>(), b, 1e-6);
  EXPECT_EQ(j["pixels"].get<size_t>(), size_t(w * h));
  EXPECT_TRUE(std::filesystem::exists(err_png));

  r = run_metrolux({"compare", a_path, b_path, "--json", "--rect", "10,0,10,10"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["rmse"].get<double>(), 0.0);
  EXPECT_EQ(j["pixels"].get<size_t>(), 100u);

  r = run_metrolux({"compare", a_path, b_path, "--rect", "15,0,10,10"});
  EXPECT_NE(r.exit_code, 0) << "a rectangle outside the image must be rejected";

  Image small(4, 4);
  auto c_path = (dir / "c.exr").string();
  write_image(small, c_path);
  r = run_metrolux({"compare", a_path, c_path});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("metrolux: error:"), std::string::npos);
}

TEST(CliBench, RaycastAndSolverTables) {
  auto dir = test::temp_dir_for_test();
  auto r = run_metrolux({"bench", "raycast", "cornell", "--rays", "20000", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("| cornell | "), std::string::npos) << r.out;

  // --json: JSON on stdout (as info and compare), the table on stderr.
  r = run_metrolux({"bench", "solver", "cornell", "--rays", "20000", "--json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("| cornell | "), std::string::npos) << r.err;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["rows"].size(), 2u);
  EXPECT_EQ(j["rows"][0]["method"], "metropolis");
  EXPECT_EQ(j["rows"][1]["method"], "shooting");
  for (const auto& row : j["rows"]) {
    EXPECT_EQ(row["steps"].get<long long>(), 20000);
    EXPECT_GT(row["mrays_per_s"].get<double>(), 0.0);
    EXPECT_GT(row["raw_mrays_per_s"].get<double>(), 0.0);
  }
  EXPECT_NE(r.err.find("| metropolis |"), std::string::npos);
}

}  // namespace
}  // namespace metrolux
