// Progress bar drawing rules and the SIGINT flag.
#include "metrolux/util/interrupt.h"
#include "metrolux/util/progress.h"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

namespace metrolux {
namespace {

std::string contents(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  int c;
  while ((c = std::fgetc(f)) != EOF) s += static_cast<char>(c);
  return s;
}

TEST(Progress, ForcedBarDrawsPercentAndEta) {
  std::FILE* f = std::tmpfile();
  ProgressOptions o;
  o.force = true;
  o.delay_seconds = 0;
  o.min_interval_seconds = 0;
  o.stream = f;
  {
    ProgressBar bar("solve", o);
    bar.update(0.5);
    EXPECT_EQ(bar.draw_count(), 1);
  }
  std::string s = contents(f);
  EXPECT_NE(s.find("solve ["), std::string::npos) << s;
  EXPECT_NE(s.find(" 50.0%"), std::string::npos) << s;
  EXPECT_NE(s.find("ETA"), std::string::npos) << s;
  EXPECT_EQ(s.back(), '\n');
  std::fclose(f);
}

TEST(Progress, SilentForShortWorkWhenDisabledOrNotATerminal) {
  std::FILE* f = std::tmpfile();
  ProgressOptions o;
  o.stream = f;  // a file, not a terminal, not forced
  o.delay_seconds = 0;
  {
    ProgressBar bar("x", o);
    bar.update(0.5);
    EXPECT_EQ(bar.draw_count(), 0);
  }
  o.force = true;
  o.delay_seconds = 100;  // work shorter than the delay: nothing
  {
    ProgressBar bar("x", o);
    bar.update(0.5);
    EXPECT_EQ(bar.draw_count(), 0);
  }
  o.delay_seconds = 0;
  o.enabled = false;  // --quiet
  {
    ProgressBar bar("x", o);
    bar.update(0.5);
    EXPECT_EQ(bar.draw_count(), 0);
  }
  EXPECT_TRUE(contents(f).empty());
  std::fclose(f);
}

TEST(Progress, RateLimitedAndThreadSafe) {
  std::FILE* f = std::tmpfile();
  ProgressOptions o;
  o.force = true;
  o.delay_seconds = 0;
  o.min_interval_seconds = 10;  // at most one draw in this test
  o.stream = f;
  ProgressBar bar("x", o);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&bar] {
      for (int i = 0; i <= 10000; ++i) bar.update(i / 10000.0);
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(bar.draw_count(), 1);
  bar.finish();
  EXPECT_NE(contents(f).find("100.0%"), std::string::npos);  // the final state is drawn
  std::fclose(f);
}

TEST(Progress, DurationFormat) {
  EXPECT_EQ(ProgressBar::format_duration(0), "0:00");
  EXPECT_EQ(ProgressBar::format_duration(75), "1:15");
  EXPECT_EQ(ProgressBar::format_duration(3725), "1:02:05");
  EXPECT_EQ(ProgressBar::format_duration(-1), "--:--");
}

TEST(Interrupt, FirstSigintSetsTheFlag) {
  install_interrupt_handler();
  reset_interrupt_flag();
  EXPECT_FALSE(interrupt_requested());
  std::raise(SIGINT);  // handled: the process lives on
  EXPECT_TRUE(interrupt_requested());
  reset_interrupt_flag();
  uninstall_interrupt_handler();
}

}  // namespace
}  // namespace metrolux
