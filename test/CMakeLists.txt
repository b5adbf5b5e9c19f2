# One GoogleTest executable per folder of test/unit (ctest label "unit"),
# one for test/slow (label "slow": recovery and calibration studies),
# CLI tests (label "cli") and the find_package consumer test (label "package").
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB unit_dirs LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*)
foreach(dir ${unit_dirs})
  if(IS_DIRECTORY ${dir})
    get_filename_component(name ${dir} NAME)
    file(GLOB srcs CONFIGURE_DEPENDS ${dir}/*_test.cc)
    if(srcs)
      ste_add_test(NAME ste_test_${name} SOURCES ${srcs} LABELS unit)
    endif()
  endif()
endforeach()

# The plots and the tools' runs are their own layers (ste::plots,
# ste::services), outside the core library.
if(TARGET ste_test_plots)
  target_link_libraries(ste_test_plots PRIVATE ste::plots)
endif()
if(TARGET ste_test_services)
  target_link_libraries(ste_test_services PRIVATE ste::services)
endif()

# The gzip reader's tests write their .csv.gz fixtures with zlib itself.
if(TARGET ste_test_io)
  target_link_libraries(ste_test_io PRIVATE ZLIB::ZLIB)
endif()

file(GLOB slow_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/slow/*_test.cc)
if(slow_srcs)
  ste_add_test(NAME ste_test_slow SOURCES ${slow_srcs} LABELS slow)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()
include(${CMAKE_CURRENT_SOURCE_DIR}/consumer/consumer_test.cmake)

# The layers: every include follows them, and the core library starts no
# process (label "package").
add_test(NAME package.layers COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/architecture/layers_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(package.layers PROPERTIES LABELS package)
add_test(NAME package.core_spawns_no_process
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/architecture/core_spawns_no_process.sh ${CMAKE_NM}
          $<TARGET_FILE:ste> $<TARGET_FILE:ste_plots>)
set_tests_properties(package.core_spawns_no_process PROPERTIES LABELS package)
