# Google Benchmark micro-benchmarks of the hot loops (not run by CTest).
find_package(benchmark REQUIRED)
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(bench_srcs)
  add_executable(metrolux_microbench ${bench_srcs})
  target_link_libraries(metrolux_microbench PRIVATE metrolux_link_order metrolux_benchcli metrolux_warnings benchmark::benchmark_main)
endif()
