# A tiny downstream project: proves that an installed ste works through
# find_package(ste) + target_link_libraries(... ste::ste).
cmake_minimum_required(VERSION 3.18)
project(ste_consumer LANGUAGES CXX)
find_package(ste REQUIRED)
add_executable(ste_consumer main.cc)
target_link_libraries(ste_consumer PRIVATE ste::ste)
