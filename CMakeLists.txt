cmake_minimum_required(VERSION 3.25)
project(occamview VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(OCCAMVIEW_BUILD_TESTS "Build the GoogleTest suite" ON)
option(OCCAMVIEW_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(OCCAMVIEW_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(OCCAMVIEW_BUILD_PYTHON "Build the Python module (pybind11, Debian's python3)" ON)
option(OCCAMVIEW_FUZZ "Build the libFuzzer targets of fuzz/ (clang; everything under ASan + UBSan)" OFF)

# Where scripts/setup unpacks data taken from Debian packages (Sweet Home 3D jar, CGAL meshes).
set(OCCAMVIEW_DATA_DIR "${CMAKE_SOURCE_DIR}/.data" CACHE PATH "Directory of unpacked data packages")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(embree 3 REQUIRED)
find_package(pugixml REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(assimp REQUIRED)
find_package(PNG REQUIRED)
find_package(OpenMP REQUIRED)
find_package(ZLIB REQUIRED)
# libzip's CMake package in Debian 12 references the missing zipcmp tool; use pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)

# The project's machines are x86-64 with AVX2 + FMA; every target is built for them. This must be
# the same for all translation units: Eigen's fixed-size types (Pose = Isometry3f) change their
# alignment with the instruction set, and mixing flags breaks the ABI between libraries.
# AVX-512 is only used through run-time dispatch (target_clones) in the splatting kernels.
add_compile_options(-mavx2 -mfma)
# Results must not depend on where code sits: with GCC's default -ffp-contract=fast, a multiply and
# an add may or may not be fused depending on inlining, so moving a function could change a
# trajectory. Contraction is off everywhere; a fused multiply-add is written as std::fma (or an FMA
# intrinsic) where it is wanted. (OCCAMVIEW_FP_CONTRACT=fast builds GCC's default, to measure what
# this costs: docs/performance.md.)
set(OCCAMVIEW_FP_CONTRACT off CACHE STRING "-ffp-contract= for every target (off: results independent of inlining)")
set_property(CACHE OCCAMVIEW_FP_CONTRACT PROPERTY STRINGS off fast)
add_compile_options(-ffp-contract=${OCCAMVIEW_FP_CONTRACT})
# The libraries are static and also linked into the Python module (a shared object).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# ccache (outside the checkout) when installed. Paths are hashed relative to the source tree and
# the working directory is left out of the hash, so a fresh clone in another folder (CI) hits the
# entries an earlier clone stored.
find_program(OCCAMVIEW_CCACHE ccache)
if(OCCAMVIEW_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CMAKE_COMMAND}" -E env "CCACHE_BASEDIR=${CMAKE_SOURCE_DIR}" CCACHE_NOHASHDIR=1
                                  "${OCCAMVIEW_CCACHE}")
endif()

if(OCCAMVIEW_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(OCCAMVIEW_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "OCCAMVIEW_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  # The libraries get the coverage instrumentation without libFuzzer's main; the targets link it.
  add_compile_options(-fsanitize=address,undefined,fuzzer-no-link -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings are set per target through this function.
function(occamview_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wold-style-cast -Wcast-align -Woverloaded-virtual
                                           -Wmissing-declarations -Wno-missing-field-initializers)
endfunction()

add_subdirectory(src)
add_subdirectory(apps/occamview)
# cmake --install and find_package(OccamView): not under the sanitizers or the fuzzers.
if(NOT OCCAMVIEW_SANITIZE AND NOT OCCAMVIEW_FUZZ)
  include(cmake/install.cmake)
endif()
# The Python module needs Debian's interpreter and pybind11; it is not built under the sanitizers
# (the interpreter would need the ASan runtime preloaded).
if(OCCAMVIEW_BUILD_PYTHON AND NOT OCCAMVIEW_SANITIZE AND NOT OCCAMVIEW_FUZZ)
  add_subdirectory(python)
endif()
if(OCCAMVIEW_FUZZ)
  add_subdirectory(fuzz)
endif()

if(OCCAMVIEW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(OCCAMVIEW_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
