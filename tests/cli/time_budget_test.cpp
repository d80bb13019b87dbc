// --time as the whole command's budget and Ctrl-C during the image pass, end to end with the
// release binary. The bounds are loose on purpose (the machine is shared and its speed drifts):
// they catch a phase that ignores the budget (the old path tracer ran whole 16-spp passes, the
// old image pass came after a solve that had used all of --time), not a few percent.
#include "run_cli.h"

#include "metrolux/image/formats.h"
#include "metrolux/image/image.h"

#include <cmath>

namespace metrolux {
namespace {

namespace fs = std::filesystem;
using test::CliResult;
using test::run_metrolux;
using test::run_metrolux_signals;

// Every method: load to written file within the budget (the wall time of the whole process,
// start-up included, at most 40% over; and not ending early: at least 70% of it used).
TEST(TimeBudget, IsTheWholeCommandForEveryMethod) {
  const fs::path dir = test::temp_dir_for_test();
  const double budget = 3.0;
  for (const char* method : {"metropolis", "shooting", "path"}) {
    const std::string out = (dir / (std::string(method) + ".exr")).string();
    const CliResult r =
        run_metrolux({"render", "--method", method, "--time", "3", "--width", "96", "--height", "96", "-q", "-o", out});
    ASSERT_EQ(r.exit_code, 0) << method << ": " << r.err;
    std::printf("%s: --time %.1f took %.2f s\n", method, budget, r.seconds);
    EXPECT_LT(r.seconds, 1.4 * budget) << method;
    EXPECT_GT(r.seconds, 0.7 * budget) << method;
    const Image img = read_image(out);
    EXPECT_EQ(img.width, 96);
  }
}

// SIGINT while the image pass runs (after the solver's log line; the image pass alone would run
// for most of 60 s): exit 130 well before the budget, with a complete, finite EXR.
TEST(TimeBudget, SigintDuringTheImagePassWritesAValidExr) {
  const fs::path dir = test::temp_dir_for_test();
  const std::string out = (dir / "int.exr").string();
  double signal_at = 0;
  const CliResult r = run_metrolux_signals({"render", "--time", "60", "--width", "128", "--height", "128", "-o", out},
                                           {{0.5, SIGINT, "", "solver:"}}, 120, &signal_at);
  EXPECT_EQ(r.signal, 0) << "killed instead of exiting";
  EXPECT_EQ(r.exit_code, 130) << r.err;
  const double stop_seconds = r.seconds - signal_at;
  std::printf("image pass: %.2f s from SIGINT to exit (signal at %.2f s)\n", stop_seconds, signal_at);
  EXPECT_LT(stop_seconds, 5.0);
  const Image img = read_image(out);
  ASSERT_EQ(img.width, 128);
  ASSERT_EQ(img.height, 128);
  double sum = 0;
  for (const Rgb& p : img.pixels) {
    ASSERT_TRUE(std::isfinite(p.r) && std::isfinite(p.g) && std::isfinite(p.b));
    ASSERT_GE(std::min({p.r, p.g, p.b}), 0.0f);
    sum += luminance(p);
  }
  EXPECT_GT(sum, 0.0);
}

}  // namespace
}  // namespace metrolux
