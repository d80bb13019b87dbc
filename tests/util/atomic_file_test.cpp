// util/atomic_file.h and util/memory_budget.h: replacing files whole, keeping links and modes,
// failing without touching the old file; the budget's override and message.
#include "metrolux/util/atomic_file.h"
#include "metrolux/util/error.h"
#include "metrolux/util/memory_budget.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace metrolux {
namespace {

namespace fs = std::filesystem;

struct Dir {
  fs::path path = fs::temp_directory_path() / ("metrolux_atomic_" + std::to_string(std::random_device{}()));
  Dir() { fs::create_directories(path); }
  ~Dir() { fs::remove_all(path); }
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

size_t entries(const fs::path& dir) {
  size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(AtomicFile, ReplacesWholeAndKeepsModeAndLinks) {
  Dir d;
  const fs::path file = d.path / "a.txt";
  write_file_atomically(file.string(), "first");
  EXPECT_EQ(slurp(file), "first");
  ::chmod(file.c_str(), 0640);
  write_file_atomically(file.string(), std::string(100000, 'x'));
  EXPECT_EQ(slurp(file).size(), 100000u);
  struct stat st;
  ASSERT_EQ(::stat(file.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0640u) << "the old file's mode is kept";
  // Through a symbolic link: the target is replaced, the link kept.
  const fs::path link = d.path / "link.txt";
  fs::create_symlink(file, link);
  write_file_atomically(link.string(), "via link");
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(slurp(file), "via link");
  EXPECT_EQ(entries(d.path), 2u) << "no temporary file left";
}

TEST(AtomicFile, FailuresNameTheFileAndLeaveTheOldOne) {
  Dir d;
  const fs::path file = d.path / "keep.txt";
  write_file_atomically(file.string(), "old");
  // A special file is written in place: /dev/full refuses.
  try {
    write_file_atomically("/dev/full", "x");
    ADD_FAILURE() << "no error writing /dev/full";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No space left"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(write_file_atomically("/dev/null", "discarded"));
  EXPECT_THROW(write_file_atomically((d.path / "missing" / "x.txt").string(), "x"), Error);
  EXPECT_THROW(write_file_atomically(d.path.string(), "x"), Error) << "a folder is not a file";
  EXPECT_EQ(slurp(file), "old");
  EXPECT_EQ(entries(d.path), 1u);
}

TEST(AtomicFile, WritabilityProbeCreatesNothing) {
  Dir d;
  EXPECT_NO_THROW(check_output_writable((d.path / "new.exr").string()));
  EXPECT_EQ(entries(d.path), 0u) << "the probe removed its file and created no output";
  EXPECT_THROW(check_output_writable("/sys/o.png"), Error) << "as root too: /sys refuses new files";
  EXPECT_THROW(check_output_writable((d.path / "no" / "such.exr").string()), Error);
  EXPECT_THROW(check_output_writable(d.path.string()), Error);
  EXPECT_NO_THROW(check_output_writable("/dev/null"));
}

TEST(MemoryBudget, OverrideAndMessage) {
  ::setenv("METROLUX_MEMORY_BUDGET", "3M", 1);
  EXPECT_EQ(memory_budget_bytes(), 3u << 20);
  EXPECT_NO_THROW(require_memory(1u << 20, "small"));
  try {
    require_memory(5ull << 30, "x.exr: a 40000x40000 image");
    ADD_FAILURE() << "not refused";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("x.exr: a 40000x40000 image needs about 5 GiB"), std::string::npos) << m;
    EXPECT_NE(m.find("only 3 MiB"), std::string::npos) << m;
  }
  ::setenv("METROLUX_MEMORY_BUDGET", "12G", 1);
  EXPECT_EQ(memory_budget_bytes(), 12ull << 30);
  ::unsetenv("METROLUX_MEMORY_BUDGET");
  EXPECT_GT(memory_budget_bytes(), 1u << 20) << "the system's available memory";
}

}  // namespace
}  // namespace metrolux
