cmake_minimum_required(VERSION 3.25)
project(metrolux VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(METROLUX_WERROR "Treat warnings as errors" OFF)
option(METROLUX_BUILD_TESTS "Build the test suite" ON)
option(METROLUX_BUILD_BENCH "Build the micro-benchmarks" ON)
option(METROLUX_FUZZ "Build the libFuzzer targets (tests/fuzz; clang), everything with ASan + UBSan" OFF)
option(METROLUX_MPI "Run under MPI (mpirun/srun) where CMake finds an MPI (util/cluster.h)" ON)
option(METROLUX_BUILD_PYTHON "Build the metrolux Python module (python/; pybind11, NumPy)" ON)
option(METROLUX_SANITIZE "Build everything with AddressSanitizer + UndefinedBehaviorSanitizer (the asan preset)" OFF)

# The layers are static libraries that the Python module (a shared object) links too: position-
# independent code, with -fno-semantic-interposition so that calls within the library are still
# inlined and bound locally as they are in the (PIE) executable.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options(-fno-semantic-interposition)

if(METROLUX_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "METROLUX_FUZZ needs clang (libFuzzer): use the `fuzz` preset")
  endif()
endif()
if(METROLUX_FUZZ OR METROLUX_SANITIZE)
  # Any UB report is an error (it aborts the test that found it); frame pointers for the stacks.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(assimp REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(PNG REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
# stb_image's header reader (util/image_claim.h): Debian's libstb-dev, the library tinygltf uses.
find_library(STB_LIBRARY stb REQUIRED)

# Warnings: on and clean everywhere; third-party headers come in as SYSTEM.
add_library(metrolux_warnings INTERFACE)
target_compile_options(metrolux_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  $<$<BOOL:${METROLUX_WERROR}>:-Werror>)

# One static library per architectural layer (src/metrolux/<layer>), sources globbed so that
# adding a file needs no CMake edit.
function(metrolux_layer name)
  cmake_parse_arguments(L "" "" "DEPS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/metrolux/${name}/*.cpp)
  if(srcs)
    add_library(metrolux_${name} STATIC ${srcs})
    target_include_directories(metrolux_${name} PUBLIC ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(metrolux_${name} PUBLIC ${L_DEPS} PRIVATE metrolux_warnings)
  else()  # header-only layer
    add_library(metrolux_${name} INTERFACE)
    target_include_directories(metrolux_${name} INTERFACE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(metrolux_${name} INTERFACE ${L_DEPS})
  endif()
endfunction()

# Dependencies a layer's sources use but its headers do not expose.
function(metrolux_private_deps name)
  get_target_property(type metrolux_${name} TYPE)
  if(type STREQUAL "INTERFACE_LIBRARY")
    target_link_libraries(metrolux_${name} INTERFACE ${ARGN})
  else()
    target_link_libraries(metrolux_${name} PRIVATE ${ARGN})
  endif()
endfunction()

metrolux_layer(util DEPS fmt::fmt TBB::tbb Threads::Threads)
metrolux_private_deps(util ${STB_LIBRARY})
# MPI, where installed (Debian: libopenmpi-dev, openmpi-bin): only util/cluster.cpp includes mpi.h;
# without it the same executable is a job of one process (docs/DESIGN.md §12).
if(METROLUX_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
endif()
if(MPI_CXX_FOUND)
  metrolux_private_deps(util MPI::MPI_CXX)
  set_source_files_properties(${PROJECT_SOURCE_DIR}/src/metrolux/util/cluster.cpp PROPERTIES
    COMPILE_DEFINITIONS METROLUX_HAVE_MPI=1)
  message(STATUS "metrolux: MPI found (${MPI_CXX_LIBRARIES}); mpirun: ${MPIEXEC_EXECUTABLE}")
else()
  message(STATUS "metrolux: no MPI: one process only (util/cluster.h)")
endif()
metrolux_layer(math DEPS metrolux_util)
metrolux_layer(geometry DEPS metrolux_math)
metrolux_layer(image DEPS metrolux_math)
metrolux_private_deps(image OpenEXR::OpenEXR PNG::PNG)
# Intel Open Image Denoise, where installed (not in Debian 12): the "oidn" denoiser (image/denoise.h).
find_package(OpenImageDenoise QUIET)
if(OpenImageDenoise_FOUND)
  metrolux_private_deps(image OpenImageDenoise)
  target_compile_definitions(metrolux_image PRIVATE METROLUX_HAVE_OIDN=1)
endif()
metrolux_layer(texture DEPS metrolux_image)
metrolux_layer(material DEPS metrolux_texture)
metrolux_layer(scene DEPS metrolux_geometry metrolux_material nlohmann_json::nlohmann_json)
metrolux_private_deps(scene tinyobjloader::tinyobjloader TinyGLTF::TinyGLTF assimp::assimp)
metrolux_layer(raycast DEPS metrolux_geometry)
metrolux_private_deps(raycast embree)
metrolux_layer(world DEPS metrolux_scene metrolux_raycast TBB::tbb)
metrolux_layer(solver DEPS metrolux_world TBB::tbb)
metrolux_layer(render DEPS metrolux_solver metrolux_image)
metrolux_layer(io DEPS metrolux_render nlohmann_json::nlohmann_json)
metrolux_private_deps(io TinyGLTF::TinyGLTF)
# Benchmark code (bench compare's runs and report, ray throughput, the procedural mesh) sits above
# the library layers; the Google Benchmark micro-benchmarks are in the top-level bench/.
metrolux_layer(bench DEPS metrolux_io nlohmann_json::nlohmann_json)
# The commands: cli (render, info, compare, convert, bake, and what every command shares: the
# binding table cli/settings.h, cli/common.h), benchcli beside it (the bench commands, over cli's
# shared pieces and the bench library), and app on top (the dispatch, app/dispatch.h).
metrolux_layer(cli DEPS metrolux_io CLI11::CLI11)
metrolux_layer(benchcli DEPS metrolux_cli metrolux_bench)
# The bench commands' default scenes are found in data/scenes of this source tree (find_scene_file).
target_compile_definitions(metrolux_benchcli PRIVATE METROLUX_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
metrolux_layer(app DEPS metrolux_cli metrolux_benchcli)

# Debian's libdraco (pulled in by assimp) carries its own copy of tinygltf's symbols; if it comes
# first in an executable's DT_NEEDED list, tinygltf calls land in the wrong copy and crash. Every
# executable links this first, so that libtinygltf is loaded (and searched) before libdraco.
add_library(metrolux_link_order INTERFACE)
target_link_libraries(metrolux_link_order INTERFACE "-Wl,--no-as-needed" TinyGLTF::TinyGLTF "-Wl,--as-needed")

add_executable(metrolux src/metrolux/main.cpp)
target_link_libraries(metrolux PRIVATE metrolux_link_order metrolux_app metrolux_warnings)

if(METROLUX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(METROLUX_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(METROLUX_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(METROLUX_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
