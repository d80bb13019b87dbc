// Bad command lines and bad input files: a clear message naming the option or file, a non-zero
// exit code (2 for the command line, 1 for input), and no long work first.
#include "run_cli.h"

#include <fstream>

namespace metrolux {
namespace {

using test::run_metrolux;

void expect_usage_error(const std::vector<std::string>& args, const std::string& named) {
  auto r = run_metrolux(args);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("metrolux: error:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(named), std::string::npos) << "stderr should name " << named << ": " << r.err;
  // A huge ray budget is requested too: the error must come before any solving.
  EXPECT_LT(r.seconds, 5.0);
}

TEST(CliErrors, AbsurdRenderOptions) {
  auto dir = test::temp_dir_for_test();
  const std::string out = (dir / "x.exr").string();
  const std::string big = "100000000000";
  expect_usage_error({"render", "--rays", "-5", "-o", out}, "--rays");
  expect_usage_error({"render", "--rays", big, "--width", "0", "-o", out}, "--width");
  expect_usage_error({"render", "--rays", big, "--height", "20000", "-o", out}, "--height");
  expect_usage_error({"render", "--rays", big, "--spp", "0", "-o", out}, "--spp");
  expect_usage_error({"render", "--rays", big, "--fov", "0", "-o", out}, "--fov");
  expect_usage_error({"render", "--rays", big, "--fov", "180", "-o", out}, "--fov");
  expect_usage_error({"render", "--rays", big, "--method", "radiosity", "-o", out}, "radiosity");
  expect_usage_error({"render", "--rays", big, "-o", "/nonexistent_dir_metrolux/x.exr"}, "/nonexistent_dir_metrolux");
  expect_usage_error({"render", "--rays", big, "-o", (dir / "x.tiff").string()}, ".tiff");
  expect_usage_error({"render", "--rays", big, "-o", out, "--bake", (dir / "x.stl").string()}, ".stl");
  expect_usage_error({"render", "--rays", big, "-o", out, "--eye", "1,2"}, "--eye");
  expect_usage_error({"render", "--rays", big, "-o", out, "--large-step", "1.5"}, "--large-step");
  expect_usage_error({"render", "--rays", big, "-o", out, "--patches", "100000000"}, "--patches");
  expect_usage_error({"render", "--rays", big, "-o", out, "--patches", "many"}, "--patches");
  expect_usage_error({"render", "--rays", big, "-o", out, "--patches", "-3"}, "--patches");
  expect_usage_error({"render", "--rays", big, "-o", out, "--direct-samples", "0"}, "--direct-samples");
  expect_usage_error({"render", "--rays", big, "-o", out, "--write-every", "-1"}, "--write-every");
  expect_usage_error({"info", "cornell", "--patches", "100000000"}, "--patches");
  expect_usage_error({"render", "--rays", "10", "--time", "3", "-o", out}, "--time");
  expect_usage_error({"render", "--no-such-option", "-o", out}, "--no-such-option");
  expect_usage_error({"frobnicate"}, "frobnicate");
}

TEST(CliErrors, MissingAndMalformedSceneFiles) {
  auto dir = test::temp_dir_for_test();
  const std::string out = (dir / "x.exr").string();
  auto missing = (dir / "missing.obj").string();
  auto r = run_metrolux({"render", missing, "-o", out});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;

  auto bad_json = (dir / "bad.json").string();
  std::ofstream(bad_json) << "{ \"meshes\": [ { \"file\": ";
  r = run_metrolux({"render", bad_json, "-o", out});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(bad_json), std::string::npos) << r.err;

  auto bad_obj = (dir / "bad.obj").string();
  std::ofstream(bad_obj) << "this is not an obj file\nf 1 2 3\n";
  r = run_metrolux({"info", bad_obj});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find(bad_obj), std::string::npos) << r.err;

  r = run_metrolux({"render", "no_such_builtin", "-o", out});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("no_such_builtin"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

// A scene without emitters would render black with every method: an error, not a black image.
TEST(CliErrors, SceneWithoutEmittersIsAnErrorForEveryMethod) {
  auto dir = test::temp_dir_for_test();
  const std::string ply = test::scene_path("beethoven/beethoven.ply");
  for (const char* method : {"metropolis", "shooting", "path"}) {
    auto out = (dir / (std::string(method) + ".exr")).string();
    auto r = run_metrolux({"render", ply, "--method", method, "--width", "8", "--height", "8", "-o", out});
    EXPECT_EQ(r.exit_code, 1) << method;
    EXPECT_NE(r.err.find("no emitter"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(ply), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << method << ": no image may be written";
  }
}

TEST(CliErrors, CompareRejectsMissingImages) {
  auto r = run_metrolux({"compare", "/nonexistent/a.exr", "/nonexistent/b.exr"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("/nonexistent/a.exr"), std::string::npos) << r.err;
}

TEST(CliGeneral, VersionMatchesCmakeProject) {
  auto r = run_metrolux({"--version"});
  ASSERT_EQ(r.exit_code, 0);
  std::string cmake = test::read_text(test::source_dir() + "/CMakeLists.txt");
  auto pos = cmake.find("VERSION ", cmake.find("project("));
  ASSERT_NE(pos, std::string::npos);
  std::string version = cmake.substr(pos + 8, cmake.find_first_of(" )", pos + 8) - pos - 8);
  EXPECT_EQ(r.out, "metrolux " + version + "\n");
}

TEST(CliGeneral, HelpOnEveryCommand) {
  for (std::vector<std::string> args : std::vector<std::vector<std::string>>{{"--help"},
                                                                             {"render", "--help"},
                                                                             {"info", "--help"},
                                                                             {"compare", "--help"},
                                                                             {"bench", "--help"},
                                                                             {"bench", "raycast", "--help"},
                                                                             {"bench", "solver", "--help"}}) {
    auto r = run_metrolux(args);
    EXPECT_EQ(r.exit_code, 0) << args[0];
    EXPECT_NE(r.out.find("Usage:"), std::string::npos) << args[0] << ": " << r.out;
  }
  auto r = run_metrolux({});
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace metrolux
