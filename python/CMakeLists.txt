# The Python package's extension module, ste._ste, built by scikit-build-core
# (pip install ./python) against the engine's CMake package: an installed one
# (CMAKE_PREFIX_PATH or ste_DIR), else the one scripts/build.sh stages in
# build/prefix. The library's archives are position-independent, so they link
# into the module; the engine is not compiled again.
cmake_minimum_required(VERSION 3.18)
project(ste_python LANGUAGES CXX)

find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

# The package's version is the library's (pyproject.toml reads it from the
# project's CMakeLists.txt); an engine of another version is refused.
find_package(ste ${SKBUILD_PROJECT_VERSION} EXACT CONFIG
             HINTS ${CMAKE_CURRENT_SOURCE_DIR}/../build/prefix)
if(NOT ste_FOUND)
  message(FATAL_ERROR "The engine ${SKBUILD_PROJECT_VERSION} is not built: run ./scripts/run_example.sh (or "
                      "scripts/build.sh) from the project root first, which stages it in build/prefix, or point "
                      "to an installed one with pip install . -C cmake.define.CMAKE_PREFIX_PATH=<prefix>")
endif()

nanobind_add_module(_ste NB_STATIC src/ste_module.cc)
target_link_libraries(_ste PRIVATE ste::cli ste::services ste::ste)
install(TARGETS _ste LIBRARY DESTINATION ste)
