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
set(STE_COMPONENT_FILES "")
foreach(component ${STE_COMPONENTS})
  list(APPEND STE_COMPONENT_FILES $<TARGET_FILE:${component}>)
endforeach()
add_test(NAME package.core_spawns_no_process
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/architecture/core_spawns_no_process.sh ${CMAKE_NM}
          $<TARGET_FILE:ste_plots> ${STE_COMPONENT_FILES})
set_tests_properties(package.core_spawns_no_process PROPERTIES LABELS package)

# The same at the level of symbols, with the symbol named when it fails, and
# a wrong layering (model without io and mcmc) that must fail.
set(base $<TARGET_FILE:ste_core_base>)
set(io $<TARGET_FILE:ste_core_io>)
set(mcmc $<TARGET_FILE:ste_core_mcmc>)
set(model $<TARGET_FILE:ste_core_model>)
set(fitlib $<TARGET_FILE:ste_core_fit>)
set(simlib $<TARGET_FILE:ste_core_sim>)
set(gaplib $<TARGET_FILE:ste_core_gap>)
set(plotslib $<TARGET_FILE:ste_plots>)
set(core ${base},${io},${mcmc},${model},${fitlib},${simlib},${gaplib})
add_test(NAME package.component_symbols
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/architecture/component_symbols_test.sh ${CMAKE_NM}
          ${base}=
          ${io}=${base}
          ${mcmc}=${io},${base}
          ${model}=${mcmc},${io},${base}
          ${fitlib}=${model},${mcmc},${io},${base}
          ${simlib}=${model},${mcmc},${io},${base}
          ${gaplib}=${fitlib},${simlib},${model},${mcmc},${io},${base}
          ${plotslib}=${core}
          $<TARGET_FILE:ste_services>=${plotslib},${core}
          $<TARGET_FILE:ste_cli>=$<TARGET_FILE:ste_services>,${plotslib},${core}
          -- ${model}=${base})
set_tests_properties(package.component_symbols PROPERTIES LABELS package)

# Each component of ste::ste links against the layers below it alone: a call up
# a layer is an undefined reference and fails the build (cmake/SteHelpers.cmake).
if(CMAKE_VERSION VERSION_GREATER_EQUAL 3.24)
  foreach(component ${STE_COMPONENTS} ste_plots ste_services ste_cli)
    ste_add_component_link_check(${component})
  endforeach()
else()
  message(STATUS "CMake ${CMAKE_VERSION} < 3.24: the components' link checks are not built")
endif()

# The Python package (python/, docs/python.md): each file of its pytest suite
# as a test, and a fresh `pip install .` as a user makes it, run by the python
# of scripts/python_package.sh ($STE_PACKAGE_PYTHON, exported by
# scripts/test.sh after staging the engine), skipped (77) without it (label
# "python").
if(TARGET ste_fit AND TARGET ste_sim AND TARGET ste_gap)
  file(GLOB python_tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/python/tests/test_*.py)
  foreach(file ${python_tests})
    get_filename_component(name ${file} NAME_WE)
    string(REGEX REPLACE "^test_" "" name ${name})
    add_test(NAME python.${name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python/run_pytest.sh ${file} $<TARGET_FILE_DIR:ste_fit>)
    set_tests_properties(python.${name} PROPERTIES LABELS python TIMEOUT 900 SKIP_RETURN_CODE 77)
  endforeach()
  add_test(NAME python.fresh_install
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python/fresh_install_test.sh ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR}/prefix ${CMAKE_CURRENT_BINARY_DIR}/cases/python_fresh_install)
  set_tests_properties(python.fresh_install PROPERTIES LABELS python TIMEOUT 900 SKIP_RETURN_CODE 77)
endif()
