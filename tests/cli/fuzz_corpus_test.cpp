// The fuzzing seed corpus (tests/fuzz/corpus/<target>/) through the same entry points as the
// libFuzzer targets (tests/fuzz/fuzz_entry.h), in the normal build: every file loads or fails
// with metrolux::Error (never a crash, a hang or another exception), and the files that stand
// for a case of the robustness table (README, Bad input and faults) or for a good sample give the expected outcome.
#include "fuzz/fuzz_entry.h"
#include "support/test_paths.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <map>
#include <set>

namespace metrolux {
namespace {

namespace fs = std::filesystem;

std::string read_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

// Files whose outcome is known: true loads, false fails with metrolux::Error.
const std::map<std::string, bool>& expected_outcomes() {
  static const std::map<std::string, bool> m = {
      {"obj/CornellBox-Original.obj", true},
      {"obj/cornell_box.obj", true},
      {"obj/face_beyond_vertices.obj", false},
      {"obj/quad_emitter.obj", true},
      {"ply/triangle_ascii.ply", true},
      {"ply/triangle_binary.ply", true},
      {"ply/bunny_small.ply", true},
      {"ply/beethoven_first3000.ply", false},
      {"ply/garbled_face_list.ply", false},
      {"ply/binary_no_end_header.ply", false},
      {"ply/ascii_no_end_header.ply", false},
      {"ply/ascii_end_header_semicolon.ply", false},
      {"ply/malformed_header.ply", false},
      {"ply/huge_count.ply", false},
      {"ply/index_out_of_range.ply", false},
      {"gltf/Box.gltf", true},
      {"gltf/Triangle.gltf", true},
      {"gltf/box.glb", true},
      {"gltf/box_truncated.glb", false},
      {"gltf/truncated.gltf", false},
      {"json/readme_example.json", true},
      {"json/wrong_type.json", false},
      {"json/truncated.json", false},
      {"json/number_overflow_1e328.json", false},
      {"tungsten/minimal.json", true},
      {"tungsten/staircase_cut.json", true},
      {"texture/rgb_2x2.png", true},
      {"texture/huge_claim.png", true},  // an undecodable texture is a warning (0.5 grey)
      {"exr/rgb_4x3.exr", true},
      {"exr/truncated.exr", false},
      {"exr/window_20000.exr", false},
      {"exr/window_46340.exr", false},
      {"pfm/rgb_2x2.pfm", true},
      {"pfm/grey_big_endian.pfm", true},
      {"pfm/claims_32768.pfm", false},
      {"pfm/truncated.pfm", false},
      // Hostile inputs: offsets and counts near 2^64, 2^62 and 2^32, DAGs and cycles, floats beyond
      // float range, a CRLF PFM header, a PNG claiming 30000x30000.
      {"gltf/accessor_end_wraps_2e64.gltf", false},
      {"gltf/accessor_count_2e62.gltf", false},
      {"gltf/image_view_outside_buffer.gltf", false},
      {"gltf/dag_fanout2_40.gltf", false},
      {"gltf/dag_fanout2_10.gltf", true},
      {"gltf/node_cycle.gltf", false},
      {"obj/index_2e32_plus_3.obj", false},
      {"obj/face_4100_corners.obj", false},
      {"json/camera_width_2e32_plus_16.json", false},
      {"json/camera_fov_180.json", false},
      {"json/integer_2e64.json", false},
      {"json/exponent_3e38.json", false},
      {"json/vertex_1e39.json", false},
      {"tungsten/fov_1e300.json", false},
      {"tungsten/resolution_2e32_plus_16.json", false},
      {"tungsten/camera_same_point.json", false},
      {"texture/claims_30000x30000.png", true},  // refused before decoding: a warning (0.5 grey)
      {"pfm/crlf_header.pfm", true},
      {"nodes/single.bin", true},
      {"nodes/chain_8.bin", true},
      {"nodes/dag_fanout2_40.bin", false},
      {"nodes/cycle_3.bin", false},
      {"nodes/self_loop.bin", false},
  };
  return m;
}

TEST(FuzzCorpus, EveryFileLoadsOrFailsCleanly) {
  const fs::path root = fs::path(test::source_dir()) / "tests/fuzz/corpus";
  std::set<std::string> seen;
  size_t files = 0;
  for (fuzz::Target target : fuzz::all_targets()) {
    const fs::path dir = root / fuzz::target_name(target);
    ASSERT_TRUE(fs::is_directory(dir)) << dir << ": every fuzz target has a seed corpus";
    size_t in_dir = 0;
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string key = std::string(fuzz::target_name(target)) + "/" + entry.path().filename().string();
      const std::string bytes = read_bytes(entry.path());
      EXPECT_LE(bytes.size(), 16u * 1024) << key << ": the corpus holds small files only";
      bool loaded = false;
      try {
        loaded = fuzz::run_one(target, reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
      } catch (const std::exception& e) {
        ADD_FAILURE() << key << ": an exception other than metrolux::Error escaped: " << e.what();
        continue;
      }
      auto it = expected_outcomes().find(key);
      if (it != expected_outcomes().end()) {
        EXPECT_EQ(loaded, it->second) << key << (it->second ? ": should load" : ": should be refused");
        seen.insert(key);
      }
      ++in_dir;
    }
    EXPECT_GE(in_dir, 2u) << dir;
    files += in_dir;
  }
  for (const auto& [key, outcome] : expected_outcomes()) EXPECT_TRUE(seen.count(key)) << key << " missing";
  EXPECT_GE(files, 50u);
}

}  // namespace
}  // namespace metrolux
