# ctest "package.consumer": install this build into a scratch prefix, then
# configure, build and run test/consumer against it.
set(_prefix ${CMAKE_BINARY_DIR}/consumer_prefix)
set(_build ${CMAKE_BINARY_DIR}/consumer_build)
add_test(NAME package.consumer
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${CMAKE_BINARY_DIR} -DPREFIX=${_prefix} -DCONSUMER_SRC=${CMAKE_CURRENT_LIST_DIR}
    -DCONSUMER_BUILD=${_build} -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_LIST_DIR}/run_consumer.cmake)
set_tests_properties(package.consumer PROPERTIES LABELS package TIMEOUT 600)
