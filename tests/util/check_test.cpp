// CHECK / DCHECK (util/check.h): a broken invariant ends the process with its own exit code
// (not 1, bad input, nor 2, bad command line) and a message naming the check, the work in
// progress (scene, seed, iteration) and the command line to reproduce it.
#include "metrolux/util/check.h"

#include <gtest/gtest.h>

namespace metrolux {
namespace {

static_assert(kInvariantExitCode != 0 && kInvariantExitCode != 1 && kInvariantExitCode != 2 &&
              kInvariantExitCode != 130);

void broken_invariant() {
  const char* argv[] = {"/some/build/metrolux", "render", "cornell", "--seed", "7", "-o", "a b.png"};
  set_reproduction_command(7, argv);
  ReproductionScope scope("solving 'cornell' (method metropolis, seed 7, 4 chains)");
  scope.set_iteration(12);
  const double power = -1.0;
  CHECK_MSG(power >= 0, "power {} into the CDF", power);
}

TEST(CheckDeathTest, FailedCheckExitsWithItsOwnCodeAndSaysHowToReproduce) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(broken_invariant(), ::testing::ExitedWithCode(kInvariantExitCode),
              "CHECK failed at tests/util/check_test.cpp:[0-9]+: power >= 0 \\(power -1 into the CDF\\).*"
              "while solving 'cornell' \\(method metropolis, seed 7, 4 chains\\), iteration 12.*"
              "to reproduce: metrolux render cornell --seed 7 -o 'a b.png'");
  EXPECT_EXIT(CHECK(1 + 1 == 3), ::testing::ExitedWithCode(kInvariantExitCode), "CHECK failed at .*: 1 \\+ 1 == 3");
}

TEST(Check, PassingChecksDoNothingAndDcheckIsNotEvaluatedInReleaseBuilds) {
  int evaluated = 0;
  CHECK(++evaluated == 1);
  CHECK_MSG(++evaluated == 2, "never printed {}", evaluated);
  EXPECT_EQ(evaluated, 2);
  DCHECK(++evaluated > 0);
#ifdef NDEBUG
  EXPECT_EQ(evaluated, 2);
#else
  EXPECT_EQ(evaluated, 3);
#endif
}

TEST(Check, ReproductionScopesNestAndRestore) {
  {
    ReproductionScope outer("rendering 'room'");
    EXPECT_NE(reproduction_context().find("while rendering 'room'\n"), std::string::npos);
    {
      ReproductionScope inner("solving 'room'");
      inner.set_iteration(3);
      EXPECT_NE(reproduction_context().find("while solving 'room', iteration 3"), std::string::npos);
    }
    EXPECT_NE(reproduction_context().find("while rendering 'room'\n"), std::string::npos);
  }
  EXPECT_EQ(reproduction_context().find("while"), std::string::npos);
}

}  // namespace
}  // namespace metrolux
