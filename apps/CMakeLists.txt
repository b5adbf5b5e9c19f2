# Thin command-line front ends over the ste library.
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
foreach(src ${app_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ste::ste ste::plots ste::services ste::cli CLI11::CLI11 nlohmann_json::nlohmann_json)
  # the option helpers the tools share are in src/cli
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/src/cli)
  target_compile_definitions(${name} PRIVATE STE_VERSION="${PROJECT_VERSION}")
  ste_target_warnings(${name})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
