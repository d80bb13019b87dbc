// The same metrolux under mpirun (docs/DESIGN.md §13, util/cluster.h): 2 and 3 ranks of one
// thread on this machine (--oversubscribe) give the same image bits as one process, for the path
// tracer, the image pass and both solver methods; rank 0 alone writes; a failing rank ends the
// job with its rank and cause and leaves no output, and so does a rank killed mid-solve (no rank
// waits for it forever). Skipped (with a message) where CMake found no
// MPI launcher.
#include "run_cli.h"

#include "metrolux/image/formats.h"
#include "metrolux/image/image.h"

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

namespace metrolux {
namespace {

std::string mpiexec() { return METROLUX_MPIEXEC; }

// Skips the test unless an MPI launcher is there; lets Open MPI run as root (as in a container).
#define REQUIRE_MPI()                                                                                  \
  do {                                                                                                 \
    if (mpiexec().empty() || !std::filesystem::exists(mpiexec()))                                      \
      GTEST_SKIP() << "no MPI launcher (CMake found no MPI; scripts/setup.sh installs libopenmpi-dev " \
                      "and openmpi-bin)";                                                              \
    setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);                                                          \
    setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);                                                  \
    setenv("OMPI_MCA_rmaps_base_oversubscribe", "1", 1);                                               \
  } while (0)

// mpirun -np n metrolux args...
test::CliResult run_ranks(int n, const std::vector<std::string>& args) {
  std::vector<std::string> a = {"--oversubscribe", "-np", std::to_string(n), test::metrolux_binary()};
  a.insert(a.end(), args.begin(), args.end());
  return test::run_program_signals(mpiexec(), a, {}, 300);
}

size_t occurrences(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The two images have the same size and the same bits in every pixel.
void expect_same_bits(const std::string& a, const std::string& b) {
  const Image x = read_image(a), y = read_image(b);
  ASSERT_EQ(x.width, y.width);
  ASSERT_EQ(x.height, y.height);
  ASSERT_EQ(x.pixels.size(), y.pixels.size());
  size_t differ = 0;
  for (size_t i = 0; i < x.pixels.size(); ++i) differ += std::memcmp(&x.pixels[i], &y.pixels[i], sizeof(Rgb)) != 0;
  EXPECT_EQ(differ, 0u) << a << " vs " << b;
}

// One process, then 2 and 3 ranks, of `args` plus -o and --stats: the same image bits, the same
// solver totals in the stats, written once.
void expect_rank_independent(const std::vector<std::string>& args, bool solve) {
  const auto dir = test::temp_dir_for_test();
  auto with_outputs = [&](const std::string& name) {
    std::vector<std::string> a = args;
    for (const std::string& s : {std::string("-o"), (dir / (name + ".exr")).string(), std::string("--stats"),
                                 (dir / (name + ".json")).string()})
      a.push_back(s);
    return a;
  };
  const auto one = test::run_metrolux(with_outputs("one"));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const auto j1 = nlohmann::json::parse(test::read_text(dir / "one.json"));
  for (int n : {2, 3}) {
    const std::string name = "ranks" + std::to_string(n);
    const auto r = run_ranks(n, with_outputs(name));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(occurrences(r.err, "wrote " + (dir / (name + ".exr")).string()), 1u) << r.err;  // rank 0 alone
    expect_same_bits((dir / "one.exr").string(), (dir / (name + ".exr")).string());
    const auto j = nlohmann::json::parse(test::read_text(dir / (name + ".json")));
    if (solve) {  // every rank's chains counted once: the totals of one process
      for (const char* key : {"rays", "iterations", "accepted", "proposed", "large_steps"})
        EXPECT_EQ(j[key], j1[key]) << key;
      EXPECT_EQ(j["b"].get<double>(), j1["b"].get<double>());
    }
  }
}

TEST(ClusterRun, PathTracerSameBitsOnTwoAndThreeRanks) {
  REQUIRE_MPI();
  expect_rank_independent({"render", "cornell", "--method", "path", "--threads", "1", "--seed", "3", "--spp", "8",
                           "--width", "40", "--height", "32"},
                          false);
}

TEST(ClusterRun, MetropolisAndFinalGatherSameBitsOnTwoAndThreeRanks) {
  REQUIRE_MPI();
  // Without --spp the image pass runs to a noise target: every pass's noise from all ranks' tiles.
  expect_rank_independent(
      {"render", "cornell", "--threads", "1", "--seed", "3", "--rays", "200000", "--width", "40", "--height", "32"},
      true);
}

TEST(ClusterRun, ShootingAndSmoothImagePassSameBitsOnTwoAndThreeRanks) {
  REQUIRE_MPI();
  expect_rank_independent({"render", "cornell", "--method", "shooting", "--no-gather", "--threads", "1", "--seed", "5",
                           "--rays", "200000", "--spp", "4", "--width", "40", "--height", "32"},
                          true);
}

TEST(ClusterRun, AFailingRankEndsTheJobNamingItAndWritesNothing) {
  REQUIRE_MPI();
  const auto dir = test::temp_dir_for_test();
  const std::string out = (dir / "out.exr").string(), missing = (dir / "no_such_scene.json").string();
  // Rank 0 gets a good scene, rank 1 a missing file (as a node without the file would).
  const std::vector<std::string> common = {"--threads", "1",        "--rays", "200000", "--width",
                                           "40",        "--height", "32",     "-o",     out};
  std::vector<std::string> a = {"--oversubscribe", "-np", "1", test::metrolux_binary(), "render", "cornell"};
  a.insert(a.end(), common.begin(), common.end());
  for (const char* s : {":", "-np", "1"}) a.push_back(s);
  a.push_back(test::metrolux_binary());
  a.push_back("render");
  a.push_back(missing);
  a.insert(a.end(), common.begin(), common.end());
  const auto r = test::run_program_signals(mpiexec(), a, {}, 300);
  EXPECT_NE(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("rank 1 of 2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no_such_scene.json"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  for (const auto& e : std::filesystem::directory_iterator(dir)) ADD_FAILURE() << "left behind: " << e.path();
}

TEST(ClusterRun, SigusrToMpirunStopsEveryRankAndWritesWhatIsDone) {
  REQUIRE_MPI();
  const auto dir = test::temp_dir_for_test();
  const std::string out = (dir / "out.exr").string(), stats = (dir / "out.json").string();
  const std::vector<std::string> a = {"--oversubscribe", "-np",     "2",         test::metrolux_binary(),
                                      "render",          "cornell", "--threads", "1",
                                      "--time",          "60",      "--width",   "40",
                                      "--height",        "32",      "-o",        out,
                                      "--stats",         stats};
  // mpirun forwards SIGUSR1 to every rank (SIGINT/SIGTERM it answers by killing them).
  const auto r = test::run_program_signals(mpiexec(), a, {{1.0, SIGUSR1, "", "world:"}}, 120);
  EXPECT_LT(r.seconds, 50) << r.err;
  EXPECT_EQ(r.exit_code, 128 + SIGUSR1) << r.err;
  const Image img = read_image(out);  // complete
  EXPECT_EQ(img.width, 40);
  const auto j = nlohmann::json::parse(test::read_text(stats));
  EXPECT_TRUE(j["interrupted"].get<bool>());
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().filename().string()[0] == '.') ADD_FAILURE() << "left behind: " << e.path();
}

TEST(ClusterRun, ARankKilledMidSolveEndsTheJobAndWritesNothing) {
  REQUIRE_MPI();
  const auto dir = test::temp_dir_for_test();
  const std::string out = (dir / "out.exr").string();
  // Rank 1 is a shell that starts metrolux (which joins the job as rank 1: it inherits the
  // launcher's environment), kills it with SIGKILL two seconds into a 60-second solve and exits
  // with its status, as a node that crashes or runs out of memory would.
  std::string render = test::metrolux_binary();
  for (const char* s : {"render", "cornell", "--threads", "1", "--time", "60", "--width", "40", "--height", "32", "-o"})
    render += std::string(" ") + s;
  render += " " + out;
  const std::vector<std::string> a = {"--oversubscribe",
                                      "-np",
                                      "1",
                                      "/bin/sh",
                                      "-c",
                                      "exec " + render,
                                      ":",
                                      "-np",
                                      "1",
                                      "/bin/sh",
                                      "-c",
                                      render + " & p=$!; sleep 2; kill -9 $p; wait $p; exit $?"};
  const auto r = test::run_program_signals(mpiexec(), a, {}, 120);
  EXPECT_LT(r.seconds, 50) << r.err;  // rank 0 does not wait for the dead rank until --time
  EXPECT_NE(r.exit_code, 0) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
  for (const auto& e : std::filesystem::directory_iterator(dir)) ADD_FAILURE() << "left behind: " << e.path();
}

}  // namespace
}  // namespace metrolux
