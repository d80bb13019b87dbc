// The bad-input table (README, Bad input and faults), end to end with the release binary: bad
// files end in a clean error, faults
// (disk full, /dev/full, unwritable folders, signals, concurrent writers) never leave a corrupt
// output or exit 0 with a broken one. Fault injection uses a small tmpfs mount where the OS
// allows it (root); those tests are skipped elsewhere.
#include "run_cli.h"

#include "metrolux/image/formats.h"
#include "metrolux/image/image.h"
#include "metrolux/util/error.h"

#include <sys/mount.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <thread>

namespace metrolux {
namespace {

namespace fs = std::filesystem;
using test::CliResult;
using test::run_metrolux;
using test::run_metrolux_signals;
using test::TimedSignal;

// A tmpfs mounted on dir/name for the test's lifetime (ok() false if mounting is not allowed).
class TmpfsMount {
 public:
  TmpfsMount(const fs::path& dir, const std::string& name, const char* options, bool read_only = false)
      : path_(dir / name) {
    fs::create_directories(path_);
    ok_ = ::mount("tmpfs", path_.c_str(), "tmpfs", read_only ? MS_RDONLY : 0, options) == 0;
  }
  ~TmpfsMount() {
    if (ok_) ::umount2(path_.c_str(), MNT_DETACH);
  }
  bool ok() const { return ok_; }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
  bool ok_ = false;
};

// Sets an environment variable for the scope (inherited by the children run_metrolux forks).
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) { setenv(name, value, 1); }
  ~ScopedEnv() { unsetenv(name_); }

 private:
  const char* name_;
};

std::string corpus(const std::string& rel) { return test::source_dir() + "/tests/fuzz/corpus/" + rel; }

std::string bytes_of(const fs::path& p) { return test::read_text(p); }

// No ".NAME.tmp.XXXXXX" left behind in dir.
void expect_no_temp_files(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "temporary file left: " << e.path();
}

// Fills the file system of `dir` (tmpfs) until a write fails.
void fill_up(const fs::path& dir) {
  FILE* f = std::fopen((dir / "filler").c_str(), "wb");
  ASSERT_NE(f, nullptr);
  std::vector<char> block(4096, 'x');
  while (std::fwrite(block.data(), 1, block.size(), f) == block.size() && std::fflush(f) == 0) {
  }
  std::fclose(f);
}

const std::vector<std::string> kQuick = {"--rays", "20000", "--width", "24", "--height", "24", "--spp", "1", "-q"};

std::vector<std::string> render_args(std::vector<std::string> extra, const std::vector<std::string>& base = kQuick) {
  std::vector<std::string> args = {"render"};
  args.insert(args.end(), base.begin(), base.end());
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

double mean_of(const Image& img) {
  double sum = 0;
  for (const Rgb& p : img.pixels) sum += p.r + p.g + p.b;
  return sum / (3.0 * static_cast<double>(img.pixels.size()));
}

// ---- bad files ---------------------------------------------------------------------------------

// Table rows 1-4: assimp's assert, segfault and hang on PLY never happen; each is exit 1 naming
// the file, well within the timeout (a hang would be killed and fail here).
TEST(Robustness, MalformedPlyEndsInACleanError) {
  for (const char* name :
       {"beethoven_first3000.ply", "garbled_face_list.ply", "binary_no_end_header.ply", "ascii_no_end_header.ply",
        "ascii_end_header_semicolon.ply", "malformed_header.ply", "huge_count.ply", "index_out_of_range.ply"}) {
    const std::string file = corpus(std::string("ply/") + name);
    CliResult r = run_metrolux_signals({"render", file, "--dry-run", "-q"}, {}, /*timeout_seconds=*/60);
    EXPECT_EQ(r.signal, 0) << name << ": killed (crash or hang)";
    EXPECT_EQ(r.exit_code, 1) << name << ": " << r.err;
    EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("PLY"), std::string::npos) << r.err;
  }
  // The good samples still load.
  for (const char* name : {"triangle_ascii.ply", "triangle_binary.ply", "bunny_small.ply"}) {
    CliResult r =
        run_metrolux_signals({"render", corpus(std::string("ply/") + name), "--sky", "1", "--dry-run", "-q"}, {}, 60);
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
  }
}

// Table rows 5-6: PFM and EXR headers claiming huge images are refused before any allocation.
TEST(Robustness, ImageHeadersClaimingHugeSizesAreRefusedFast) {
  for (const char* rel : {"pfm/claims_32768.pfm", "exr/window_20000.exr", "exr/window_46340.exr"}) {
    const std::string file = corpus(rel);
    CliResult r = run_metrolux_signals({"compare", file, file}, {}, 60);
    EXPECT_EQ(r.exit_code, 1) << rel << ": " << r.err;
    EXPECT_NE(r.err.find(fs::path(rel).filename().string()), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << r.err;
    EXPECT_LT(r.seconds, 20.0) << rel;
  }
}

// The memory budget: a valid image that does not fit is refused with a message that says so.
TEST(Robustness, MemoryBudgetRefusesWhatCannotFit) {
  const fs::path dir = test::temp_dir_for_test();
  const std::string pfm = (dir / "big.pfm").string();
  write_image(Image(1024, 1024, Rgb{0.5f}), pfm);
  {
    ScopedEnv budget("METROLUX_MEMORY_BUDGET", "4M");
    CliResult r = run_metrolux({"compare", pfm, pfm});
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("memory"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("big.pfm"), std::string::npos) << r.err;
    // Table: --width 16384 --height 16384 is refused before any work when it cannot fit.
    r = run_metrolux({"render", "--width", "16384", "--height", "16384", "-o", (dir / "o.exr").string(), "-q"});
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("cannot fit"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("16384x16384"), std::string::npos) << r.err;
    EXPECT_LT(r.seconds, 20.0);
  }
  CliResult r = run_metrolux({"compare", pfm, pfm});
  EXPECT_EQ(r.exit_code, 0) << "fits without the low budget: " << r.err;
}

// Table row 7: budgets have upper limits; out-of-range, empty and negative values exit 2 from the
// command line (1 from a scene file) with the real limit in the message (cli/settings.h).
TEST(Robustness, BudgetsAreBoundedAndEmptyValuesRefused) {
  const fs::path dir = test::temp_dir_for_test();
  const std::string out = (dir / "o.exr").string();
  struct Case {
    std::vector<std::string> args;
    std::string limit;
  };
  for (const Case& c : {Case{{"--time", "1e30"}, "604800"}, Case{{"--rays", "99999999999999999999"}, "1000000000000"},
                        Case{{"--seed", "-1"}, "[0, "}, Case{{"--time", ""}, "--time"}, Case{{"--rays="}, "--rays"},
                        Case{{"--seed", ""}, "--seed"}, Case{{"--width", "16385"}, "16384"},
                        Case{{"--height", ""}, "--height"}, Case{{"--spp", "0"}, "1048576"}}) {
    std::vector<std::string> args = {"render", "-q", "-o", out, "--dry-run"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    CliResult r = run_metrolux(args);
    EXPECT_EQ(r.exit_code, 2) << c.args[0] << ": " << r.err;
    EXPECT_NE(r.err.find(c.limit), std::string::npos) << c.args[0] << ": " << r.err;
  }
  const fs::path scene = dir / "forever.json";
  std::ofstream(scene) << R"({"meshes": [{"builtin": "cornell"}], "render": {"time_seconds": 1e308}})";
  CliResult r = run_metrolux({"render", scene.string(), "-q", "-o", out, "--dry-run"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("render.time_seconds"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("604800"), std::string::npos) << r.err;
}

// ---- outputs -----------------------------------------------------------------------------------

// Table row 8: `-o` a link to /dev/full is an error naming the file, not exit 0.
TEST(Robustness, OutputLinkedToDevFullIsAnError) {
  const fs::path dir = test::temp_dir_for_test();
  for (const char* name : {"link.exr", "link.png", "link.pfm"}) {
    fs::create_symlink("/dev/full", dir / name);
    CliResult r = run_metrolux(render_args({"-o", (dir / name).string()}));
    EXPECT_EQ(r.exit_code, 1) << name << ": " << r.err;
    EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("No space left"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::is_symlink(dir / name)) << "the link itself is kept";
  }
  for (const char* name : {"bake.glb", "stats.json"}) {
    fs::create_symlink("/dev/full", dir / name);
    const std::string option = std::string(name) == "bake.glb" ? "--bake" : "--stats";
    CliResult r = run_metrolux(render_args({"-o", (dir / "ok.exr").string(), option, (dir / name).string()}));
    EXPECT_EQ(r.exit_code, 1) << name << ": " << r.err;
    EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
  }
}

// Table rows 8-9: a full disk gives exit 1 naming the file, the old file intact, no temp file.
TEST(Robustness, DiskFullKeepsTheOldFileAndFails) {
  const fs::path dir = test::temp_dir_for_test();
  TmpfsMount small(dir, "small", "size=256k");
  if (!small.ok()) GTEST_SKIP() << "cannot mount a tmpfs here (not root?)";
  const fs::path out = small.path() / "out.exr";
  CliResult r = run_metrolux(render_args({"-o", out.string()}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string old_bytes = bytes_of(out);
  fill_up(small.path());
  // The image, a .glb and a .gltf bake, and the stats, each on the full disk.
  struct Case {
    std::vector<std::string> args;
    std::string named;
  };
  const std::string elsewhere = (dir / "elsewhere.exr").string();
  for (const Case& c : {Case{{"-o", out.string()}, "out.exr"},
                        Case{{"-o", elsewhere, "--bake", (small.path() / "b.glb").string()}, "b.glb"},
                        Case{{"-o", elsewhere, "--bake", (small.path() / "b.gltf").string()}, "b.gltf"},
                        Case{{"-o", elsewhere, "--stats", (small.path() / "s.json").string()}, "s.json"}}) {
    r = run_metrolux(render_args(c.args));
    EXPECT_EQ(r.exit_code, 1) << c.named << ": " << r.err;
    EXPECT_NE(r.err.find(c.named), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("No space left"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(small.path() / c.named) && c.named != "out.exr") << c.named << " left behind";
  }
  EXPECT_EQ(bytes_of(out), old_bytes) << "the old EXR was replaced";
  EXPECT_NO_THROW(read_image(out.string()));
  expect_no_temp_files(small.path());
}

// Table row 14: unwritable outputs fail up front (exit 2), before any work, even as root.
TEST(Robustness, UnwritableOutputsFailBeforeTheWork) {
  const fs::path dir = test::temp_dir_for_test();
  const std::vector<std::string> long_run = {"--rays", "2000000000", "-q"};
  CliResult r = run_metrolux_signals(render_args({"-o", "/sys/o.png"}, long_run), {}, 60);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("/sys/o.png"), std::string::npos) << r.err;
  r = run_metrolux_signals(render_args({"-o", (dir / "o.png").string(), "--stats", "/proc/s.json"}, long_run), {}, 60);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("/proc/s.json"), std::string::npos) << r.err;
  TmpfsMount ro(dir, "ro", "size=16k", /*read_only=*/true);
  if (!ro.ok()) GTEST_SKIP() << "cannot mount a read-only tmpfs here";
  r = run_metrolux_signals(render_args({"-o", (ro.path() / "o.exr").string()}, long_run), {}, 60);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("Read-only file system"), std::string::npos) << r.err;
  r = run_metrolux_signals(
      render_args({"-o", (dir / "o.exr").string(), "--bake", (ro.path() / "b.ply").string()}, long_run), {}, 60);
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

// Table row 12: two renders writing the same path, with --write-every, always leave a valid file.
TEST(Robustness, ConcurrentRendersLeaveAValidFile) {
  const fs::path dir = test::temp_dir_for_test();
  for (const char* name : {"same.exr", "same.png"}) {
    const std::string out = (dir / name).string();
    const std::vector<std::string> base = {"--rays", "300000",        "--width", "48", "--height", "48", "--spp",
                                           "1",      "--write-every", "0.01",    "-q", "-o",       out};
    CliResult a, b;
    std::thread other([&] { b = run_metrolux(render_args({"--seed", "2"}, base)); });
    a = run_metrolux(render_args({"--seed", "1"}, base));
    other.join();
    EXPECT_EQ(a.exit_code, 0) << a.err;
    EXPECT_EQ(b.exit_code, 0) << b.err;
    if (std::string(name) == "same.exr") {
      Image img = read_image(out);
      EXPECT_EQ(img.width, 48);
      EXPECT_GT(mean_of(img), 0.0);
    } else {
      const std::string png = bytes_of(out);
      EXPECT_EQ(png.substr(1, 3), "PNG");
      EXPECT_EQ(png.substr(png.size() - 8, 4), "IEND");
    }
    expect_no_temp_files(dir);
  }
}

// ---- signals -----------------------------------------------------------------------------------

// Table rows 10-11: SIGTERM is handled like SIGINT: exit 143 with a valid image of the work done,
// also while --write-every rewrites the output.
TEST(Robustness, SigtermWritesAValidImage) {
  const fs::path dir = test::temp_dir_for_test();
  const std::string out = (dir / "term.exr").string();
  double signal_at = 0;
  CliResult r = run_metrolux_signals(
      {"render", "--time", "60", "--width", "32", "--height", "32", "--write-every", "0.05", "-q", "-o", out},
      {{1.5, SIGTERM, "", ""}}, 120, &signal_at);
  EXPECT_EQ(r.signal, 0) << "killed instead of exiting";
  EXPECT_EQ(r.exit_code, 143) << r.err;
  EXPECT_LT(r.seconds - signal_at, 10.0) << "seconds from SIGTERM to exit";
  Image img = read_image(out);
  EXPECT_EQ(img.width, 32);
  EXPECT_GT(mean_of(img), 0.0);
  expect_no_temp_files(dir);
}

// Table row 13 and the path tracer: a signal during the image phase stops it within a short time
// (unfinished tiles at 1 spp), and the image is complete (no black tiles).
TEST(Robustness, InterruptStopsTheImagePhaseQuickly) {
  const fs::path dir = test::temp_dir_for_test();
  struct Case {
    std::vector<std::string> args;
    const char* name;
  };
  for (const Case& c : {Case{{"--rays", "20000", "--spp", "4096", "--direct-samples", "16"}, "image pass"},
                        Case{{"--method", "path", "--spp", "4096"}, "path tracer"}}) {
    const std::string out = (dir / "int.pfm").string();
    std::vector<std::string> args = {"render", "--width", "64", "--height", "64", "-q", "-o", out};
    args.insert(args.end(), c.args.begin(), c.args.end());
    double signal_at = 0;
    CliResult r = run_metrolux_signals(args, {{2.0, SIGINT, "", ""}}, 300, &signal_at);
    EXPECT_EQ(r.exit_code, 130) << c.name << ": " << r.err;
    const double stop_seconds = r.seconds - signal_at;
    EXPECT_LT(stop_seconds, 10.0) << c.name << ": seconds from SIGINT to exit";
    std::printf("%s: %.2f s from SIGINT to exit\n", c.name, stop_seconds);
    Image img = read_image(out);
    // The film's 16x16 tiles: none may be left entirely black.
    int black_tiles = 0;
    for (int ty = 0; ty < img.height; ty += 16)
      for (int tx = 0; tx < img.width; tx += 16) {
        bool black = true;
        for (int y = ty; y < std::min(ty + 16, img.height); ++y)
          for (int x = tx; x < std::min(tx + 16, img.width); ++x) black = black && luminance(img.at(x, y)) == 0;
        black_tiles += black;
      }
    EXPECT_EQ(black_tiles, 0) << c.name << ": unfinished tiles left black";
  }
}

// A second signal ends the process at once (killed by the signal) without touching the outputs:
// the old file stays as it was (or is a complete new one), and no temporary file is left.
TEST(Robustness, SecondSignalExitsAtOnceWithoutTouchingOutputs) {
  const fs::path dir = test::temp_dir_for_test();
  const std::string out = (dir / "keep.exr").string();
  ASSERT_EQ(run_metrolux(render_args({"-o", out})).exit_code, 0);
  const std::string old_bytes = bytes_of(out);
  for (int sig : {SIGTERM, SIGINT}) {
    // 1024x1024: the image pass (at 1 spp after the first signal) is still running at the
    // second, sent once the first was handled (two pending signals would merge into one).
    CliResult r =
        run_metrolux_signals({"render", "--time", "60", "--width", "1024", "--height", "1024", "-q", "-o", out},
                             {{2.0, sig, "", ""}, {0.0, sig, "", "interrupted: stopping"}}, 120);
    EXPECT_EQ(r.signal, sig) << "a second signal ends the process by that signal: " << r.err;
    const std::string now = bytes_of(out);
    if (now != old_bytes) {
      EXPECT_NO_THROW(read_image(out)) << "replaced by a broken file";
    }
    expect_no_temp_files(dir);
  }
}

}  // namespace
}  // namespace metrolux
