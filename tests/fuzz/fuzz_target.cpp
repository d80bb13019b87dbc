// One libFuzzer target: METROLUX_FUZZ_TARGET (obj, ply, gltf, json, tungsten, texture, exr, pfm,
// options, nodes or camera) names the parser; tests/fuzz/CMakeLists.txt builds one executable per parser.
// See fuzz_entry.h for how an input is fed and what counts as a finding.
#include "fuzz_entry.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  metrolux::fuzz::run_one(metrolux::fuzz::Target::METROLUX_FUZZ_TARGET, data, size);
  return 0;
}
