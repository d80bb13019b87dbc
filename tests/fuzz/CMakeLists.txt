# libFuzzer targets, one per parser of untrusted input (fuzz_entry.h). Configured by the `fuzz`
# preset (clang, METROLUX_FUZZ=ON: the whole project built with ASan + UBSan); run them with
# scripts/fuzz.sh. The seed corpus is tests/fuzz/corpus/<target>/; the normal suite runs it
# through the same entry points (tests/cli/fuzz_corpus_test.cpp).
foreach(target obj ply gltf json tungsten texture exr pfm options nodes camera)
  add_executable(fuzz_${target} fuzz_target.cpp)
  target_compile_definitions(fuzz_${target} PRIVATE METROLUX_FUZZ_TARGET=${target})
  target_link_libraries(fuzz_${target} PRIVATE metrolux_link_order metrolux_app)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
