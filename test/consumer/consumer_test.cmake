# ctest "package.consumer": install this build into a scratch prefix, then
# configure test/consumer against it with the compiler's default flags (no
# build type, none of this project's options) and run the whole pipeline on a
# bundled flight. This is how another performance tool links the engine.
set(_prefix ${CMAKE_BINARY_DIR}/consumer_prefix)
set(_build ${CMAKE_BINARY_DIR}/consumer_build)
add_test(NAME package.consumer
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${CMAKE_BINARY_DIR} -DPREFIX=${_prefix} -DCONSUMER_SRC=${CMAKE_CURRENT_LIST_DIR}
    -DCONSUMER_BUILD=${_build} -DGENERATOR=${CMAKE_GENERATOR}
    -DFLIGHT=${PROJECT_SOURCE_DIR}/data/examples/B744_7c4779_202007220528_climb.csv
    -P ${CMAKE_CURRENT_LIST_DIR}/run_consumer.cmake)
set_tests_properties(package.consumer PROPERTIES LABELS package TIMEOUT 900)
