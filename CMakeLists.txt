cmake_minimum_required(VERSION 3.18)
project(ste VERSION 0.1.0 LANGUAGES CXX)

# STE drag-polar engine: a static library (ste::ste), CLI tools, tests, benchmarks.
option(STE_BUILD_TESTS "Build the test suite" ON)
option(STE_BUILD_APPS "Build the command-line tools" ON)
option(STE_BUILD_BENCHMARKS "Build the benchmarks (google/benchmark)" OFF)
option(STE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(STE_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SteHelpers)
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
# Debian ships the C++ build of NLopt as its own package directory.
find_package(NLopt 2.7 REQUIRED CONFIG NAMES nlopt_cxx CONFIGS NLoptConfig.cmake)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
# Optional: the sampler's gradient over blocks of flights in parallel
# (SteLogDensity::SetGradientThreads); without it the gradient runs serially.
find_package(OpenMP COMPONENTS CXX)
# gzip-compressed trajectory files (.csv.gz) are read through zlib.
find_package(ZLIB REQUIRED)

# The aircraft and engine tables, and the paper's Table VIII that fitted polars
# are compared with, are compiled into the library so that a static link needs
# no data directory at run time.
ste_embed_text_files(STE_EMBEDDED_SOURCE
  ${CMAKE_CURRENT_SOURCE_DIR}/data/aircraft.csv
  ${CMAKE_CURRENT_SOURCE_DIR}/data/engines.csv
  ${CMAKE_CURRENT_SOURCE_DIR}/data/thrust_calibration.csv
  ${CMAKE_CURRENT_SOURCE_DIR}/data/reference/paper_table_viii.csv)

# Instructions of the build machine (AVX2, AVX-512, FMA): off by default, so
# that the installed library, its consumers and binaries copied to another
# machine all use the baseline instruction set. When on, the flag is a PUBLIC
# requirement of ste::ste (below): every consumer is compiled with it too, so
# Eigen's vectorisation and inline functions have one form on both sides of
# the link; such a package is for machines like the one that built it.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=native STE_COMPILER_HAS_MARCH_NATIVE)
option(STE_NATIVE_ARCH "Compile the library, its tools and its consumers for the build machine (-march=native)" OFF)
if(STE_NATIVE_ARCH AND NOT STE_COMPILER_HAS_MARCH_NATIVE)
  message(FATAL_ERROR "STE_NATIVE_ARCH: the compiler does not accept -march=native; configure with -DSTE_NATIVE_ARCH=OFF")
endif()

# The core library, ste::ste, is the layers of src/ as component libraries,
# each linking only the layers below it (docs/developers.md, "Layers"):
#   ste_core_base   physics (headers), diagnostics, the build information
#   ste_core_io     internal helpers, io, trajectory, the embedded data tables
#   ste_core_mcmc   the sampler
#   ste_core_model  aircraft, model (and its effects)
#   ste_core_fit    fit            ste_core_sim  sim          (side by side)
#   ste_core_gap    gap
# Above them, outside ste::ste: ste::plots (the one layer that starts another
# process, gnuplot), ste::services (the tools' runs) and ste::cli (their
# command lines). With the tests on, a
# link check per component (test/architecture/) links all of its objects
# against the layers it names alone, so a call up a layer fails the build.
ste_add_component(NAME core_base DIRS src/diagnostics SOURCES src/build_info.cc
                  PUBLIC Eigen3::Eigen Ceres::ceres Threads::Threads)
ste_add_component(NAME core_io DIRS src/internal src/io src/trajectory SOURCES ${STE_EMBEDDED_SOURCE}
                  PUBLIC ste_core_base PRIVATE ZLIB::ZLIB)
ste_add_component(NAME core_mcmc DIRS src/mcmc PUBLIC ste_core_io)
if(OpenMP_CXX_FOUND)
  target_link_libraries(ste_core_mcmc PUBLIC OpenMP::OpenMP_CXX)
endif()
ste_add_component(NAME core_model DIRS src/aircraft src/model PUBLIC ste_core_mcmc)
ste_add_component(NAME core_fit DIRS src/fit PUBLIC ste_core_model PRIVATE NLopt::nlopt_cxx)
ste_add_component(NAME core_sim DIRS src/sim PUBLIC ste_core_model)
ste_add_component(NAME core_gap DIRS src/gap PUBLIC ste_core_fit ste_core_sim)
set(STE_COMPONENTS ste_core_base ste_core_io ste_core_mcmc ste_core_model ste_core_fit ste_core_sim ste_core_gap)

add_library(ste INTERFACE)
add_library(ste::ste ALIAS ste)
target_link_libraries(ste INTERFACE ${STE_COMPONENTS})
target_compile_features(ste_core_base PUBLIC cxx_std_17)
# Everything that changes how Eigen's types are laid out, allocated or inlined
# is a PUBLIC requirement, so a consumer compiles the library's headers exactly
# as the library did (whatever flags it chose for itself): the alignment of a
# baseline x86-64 build, Eigen's small fixed-size kernels forced inline (GCC
# leaves those inside ceres::Jet as calls, which slows the sampler's gradient),
# and the instruction set when STE_NATIVE_ARCH is on.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" OR CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  target_compile_definitions(ste_core_base PUBLIC "EIGEN_STRONG_INLINE=inline __attribute__((always_inline))")
endif()
target_compile_definitions(ste_core_base PUBLIC EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MAX_STATIC_ALIGN_BYTES=16)
if(STE_NATIVE_ARCH)
  target_compile_options(ste_core_base PUBLIC -march=native)
  # GCC 12 warns falsely inside its own AVX-512 intrinsics (GCC bug 105593,
  # fixed in 13) wherever Eigen's reductions are inlined.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(ste_core_base PUBLIC -Wno-maybe-uninitialized)
  endif()
endif()
target_include_directories(ste_core_base
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

include(SteBuildInfo)
ste_add_build_info(ste_core_base)

# The PNG plots of ste_fit and ste_gap, drawn by gnuplot (an optional run-time
# tool): the one layer that starts another process.
ste_add_component(NAME plots DIRS src/plots PUBLIC ste)
# The tools' runs as library calls (read, fit or diagnose, write the output
# set, return the exit code): what the apps' mains call after parsing.
ste_add_component(NAME services DIRS src/services PUBLIC ste_plots)
target_compile_definitions(ste_services PRIVATE STE_VERSION="${PROJECT_VERSION}")
# The tools' command lines as library calls (the options read and validated
# into a run): what the apps' mains and the Python package share.
find_package(CLI11 REQUIRED)
ste_add_component(NAME cli DIRS src/cli PUBLIC ste_services PRIVATE CLI11::CLI11)
target_compile_definitions(ste_cli PRIVATE STE_VERSION="${PROJECT_VERSION}")

if(STE_BUILD_APPS)
  add_subdirectory(apps)
endif()

if(STE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()

if(STE_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(STE_FUZZ)
  add_subdirectory(fuzz)
endif()

include(SteInstall)
