# One GoogleTest executable per layer: tests/<layer>/*_test.cpp -> test_<layer>, linked against
# metrolux_<layer> (which brings its dependencies). Every test is visible to CTest on its own.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(metrolux_test_support INTERFACE)
target_include_directories(metrolux_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(metrolux_test_support INTERFACE
  METROLUX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  METROLUX_SCENES_DIR="${PROJECT_SOURCE_DIR}/data/scenes"
  METROLUX_LARGE_SCENES_DEFAULT="${PROJECT_SOURCE_DIR}/../shared/scenes"
  METROLUX_BINARY="$<TARGET_FILE:metrolux>")
# The MPI tests (tests/cli/cluster_test.cpp) run the binary under this launcher; "" skips them.
if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(metrolux_test_support INTERFACE METROLUX_MPIEXEC="${MPIEXEC_EXECUTABLE}")
else()
  target_compile_definitions(metrolux_test_support INTERFACE METROLUX_MPIEXEC="")
endif()

file(GLOB layer_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${layer_dirs})
  if(NOT IS_DIRECTORY ${dir})
    continue()
  endif()
  get_filename_component(layer ${dir} NAME)
  if(layer STREQUAL "support" OR NOT TARGET metrolux_${layer})
    continue()
  endif()
  file(GLOB srcs CONFIGURE_DEPENDS ${dir}/*_test.cpp)
  if(NOT srcs)
    continue()
  endif()
  add_executable(test_${layer} ${srcs})
  target_link_libraries(test_${layer} PRIVATE metrolux_link_order metrolux_${layer} metrolux_test_support
    metrolux_warnings GTest::gtest GTest::gtest_main)
  if(layer STREQUAL "raycast")  # the procedural test mesh lives in the bench layer
    target_link_libraries(test_raycast PRIVATE metrolux_bench)
  endif()
  if(layer STREQUAL "cli")  # the fuzz corpus runs through the dispatch (app/dispatch.h)
    add_dependencies(test_cli metrolux)
    target_link_libraries(test_cli PRIVATE metrolux_app)
  endif()
  if(layer STREQUAL "image" OR layer STREQUAL "cli")  # AOV layers read back by OpenEXR itself
    target_link_libraries(test_${layer} PRIVATE OpenEXR::OpenEXR)
  endif()
  gtest_discover_tests(test_${layer}
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    DISCOVERY_TIMEOUT 60
    PROPERTIES LABELS ${layer})
endforeach()

# docs/DESIGN.md's sections are unique and in order, and every section the code, tests and docs
# cite exists (scripts/check_design_citations.py).
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME DesignNote.CitedSectionsExist
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_design_citations.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(DesignNote.CitedSectionsExist PROPERTIES LABELS docs)
endif()

# Every C++ file of src, tests, bench and python/src is as clang-format-14 formats it with
# .clang-format (scripts/check_format.sh; scripts/setup.sh installs clang-format-14).
add_test(NAME Format.SourcesFollowClangFormat COMMAND ${PROJECT_SOURCE_DIR}/scripts/check_format.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(Format.SourcesFollowClangFormat PROPERTIES LABELS docs)
