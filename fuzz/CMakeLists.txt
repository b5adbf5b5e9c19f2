# libFuzzer targets (-DSTE_FUZZ=ON, clang only): one per input entry point. Run them with
# scripts/fuzz.sh; seed corpora come from fuzz/make_corpus.sh.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "STE_FUZZ=ON needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

# The input layer only (reader, manifest, preprocessing), built with coverage instrumentation:
# quicker to build than the whole library and the fuzzer's coverage stays on the code under
# test. The fuzzer runtime (main) is linked only into the targets.
# The whole trajectory layer by glob, so that a file added to it is in the fuzz build too.
set(STE_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
file(GLOB STE_FUZZ_TRAJECTORY_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/trajectory/*.cc)
add_library(ste_fuzz_input STATIC
  ${PROJECT_SOURCE_DIR}/src/io/trajectory_csv.cc
  ${PROJECT_SOURCE_DIR}/src/io/input_stream.cc
  ${PROJECT_SOURCE_DIR}/src/io/manifest.cc
  ${STE_FUZZ_TRAJECTORY_SOURCES})
target_compile_features(ste_fuzz_input PUBLIC cxx_std_17)
target_include_directories(ste_fuzz_input PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(ste_fuzz_input PUBLIC Eigen3::Eigen PRIVATE ZLIB::ZLIB)
target_compile_options(ste_fuzz_input PRIVATE -fsanitize=fuzzer-no-link ${STE_FUZZ_SANITIZERS})

# The writers of text from inputs (gap report, held-out check, drag-polar table).
# The effects' vocabulary comes from their plug-ins (src/model/effects/).
file(GLOB STE_FUZZ_EFFECT_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/model/effects/*.cc)
add_library(ste_fuzz_writers STATIC
  ${PROJECT_SOURCE_DIR}/src/gap/report.cc
  ${PROJECT_SOURCE_DIR}/src/gap/effects.cc
  ${PROJECT_SOURCE_DIR}/src/gap/note.cc
  ${PROJECT_SOURCE_DIR}/src/fit/phase_table.cc
  ${STE_FUZZ_EFFECT_SOURCES})
target_compile_features(ste_fuzz_writers PUBLIC cxx_std_17)
target_include_directories(ste_fuzz_writers PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(ste_fuzz_writers PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Ceres::ceres)
target_compile_options(ste_fuzz_writers PRIVATE -fsanitize=fuzzer-no-link ${STE_FUZZ_SANITIZERS})

foreach(name fuzz_trajectory_csv fuzz_preprocess fuzz_manifest fuzz_report_writers)
  add_executable(${name} ${name}.cc)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)  # the private helpers (src/internal/)
  if(name STREQUAL "fuzz_report_writers")
    target_link_libraries(${name} PRIVATE ste_fuzz_writers)
  else()
    target_link_libraries(${name} PRIVATE ste_fuzz_input)
  endif()
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${STE_FUZZ_SANITIZERS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
