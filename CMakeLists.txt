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

# The core library, ste::ste: everything but the plots, which run a separate
# program (gnuplot) and live in their own layer, ste::plots (src/plots/), and
# the tools' runs above them, ste::services (src/services/).
file(GLOB_RECURSE STE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
list(FILTER STE_SOURCES EXCLUDE REGEX "/src/(plots|services)/")
add_library(ste STATIC ${STE_SOURCES} ${STE_EMBEDDED_SOURCE})
add_library(ste::ste ALIAS ste)
target_compile_features(ste PUBLIC cxx_std_17)
# Everything that changes how Eigen's types are laid out, allocated or inlined
# is a PUBLIC requirement, so a consumer compiles the library's headers exactly
# as the library did (whatever flags it chose for itself): the alignment of a
# baseline x86-64 build, Eigen's small fixed-size kernels forced inline (GCC
# leaves those inside ceres::Jet as calls, which slows the sampler's gradient),
# and the instruction set when STE_NATIVE_ARCH is on.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" OR CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  target_compile_definitions(ste PUBLIC "EIGEN_STRONG_INLINE=inline __attribute__((always_inline))")
endif()
target_compile_definitions(ste PUBLIC EIGEN_MAX_ALIGN_BYTES=16 EIGEN_MAX_STATIC_ALIGN_BYTES=16)
if(STE_NATIVE_ARCH)
  target_compile_options(ste PUBLIC -march=native)
  # GCC 12 warns falsely inside its own AVX-512 intrinsics (GCC bug 105593,
  # fixed in 13) wherever Eigen's reductions are inlined.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    target_compile_options(ste PUBLIC -Wno-maybe-uninitialized)
  endif()
endif()
target_include_directories(ste
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ste
  PUBLIC Eigen3::Eigen Ceres::ceres Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json NLopt::nlopt_cxx)
if(OpenMP_CXX_FOUND)
  target_link_libraries(ste PUBLIC OpenMP::OpenMP_CXX)
endif()
target_link_libraries(ste PRIVATE ZLIB::ZLIB)
set_target_properties(ste PROPERTIES POSITION_INDEPENDENT_CODE ON)
ste_target_warnings(ste)
ste_target_sanitizers(ste)

include(SteBuildInfo)
ste_add_build_info(ste)

# The PNG plots of ste_fit and ste_gap, drawn by gnuplot (an optional run-time
# tool): the one layer that starts another process.
ste_add_layer_library(NAME plots SOURCE_DIR src/plots PUBLIC ste::ste)
# The tools' runs as library calls (read, fit or diagnose, write the output
# set, return the exit code): what the apps' mains call after parsing.
ste_add_layer_library(NAME services SOURCE_DIR src/services PUBLIC ste::plots PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(ste_services PRIVATE STE_VERSION="${PROJECT_VERSION}")
ste_target_warnings(ste_services)
ste_target_sanitizers(ste_services)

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
