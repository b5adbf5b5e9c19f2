# CLI tests of ste_fit on hostile and awkward inputs (label "cli"; the 5-million-row case
# "slow"). The table lives in bad_inputs.cc; each row becomes ctest test cli.bad_input.<case>.
# Fixtures are generated at test time under the build directory (nothing large is committed).
if(NOT TARGET ste_fit)
  return()
endif()

add_executable(ste_cli_bad_inputs bad_inputs.cc)
target_link_libraries(ste_cli_bad_inputs PRIVATE nlohmann_json::nlohmann_json)
target_compile_features(ste_cli_bad_inputs PRIVATE cxx_std_17)
ste_target_warnings(ste_cli_bad_inputs)
ste_target_sanitizers(ste_cli_bad_inputs)

# Case names from the table: lines of the form `  {"name", false|true, ...`.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs.cc)
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs.cc case_lines REGEX "^  {\"[a-z0-9_A-Z]+\", (true|false),")
set(n_cases 0)
foreach(line ${case_lines})
  string(REGEX MATCH "^  {\"([a-z0-9_A-Z]+)\", (true|false)," _ "${line}")
  set(case ${CMAKE_MATCH_1})
  set(slow ${CMAKE_MATCH_2})
  add_test(NAME cli.bad_input.${case}
           COMMAND ste_cli_bad_inputs ${case} $<TARGET_FILE:ste_fit>
                   ${CMAKE_CURRENT_BINARY_DIR}/cases/${case} ${PROJECT_SOURCE_DIR}/data)
  if(slow)
    set_tests_properties(cli.bad_input.${case} PROPERTIES LABELS slow TIMEOUT 900)
  else()
    set_tests_properties(cli.bad_input.${case} PROPERTIES LABELS cli TIMEOUT 120 SKIP_RETURN_CODE 77)
  endif()
  math(EXPR n_cases "${n_cases} + 1")
endforeach()
if(n_cases LESS 40)
  message(FATAL_ERROR "test/cli: found only ${n_cases} cases in bad_inputs.cc")
endif()

# Interruption: SIGINT during sampling (label "cli").
add_test(NAME cli.interrupt.sigint_during_sampling
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interrupt_test.sh $<TARGET_FILE:ste_fit> ${PROJECT_SOURCE_DIR}/data
                 ${CMAKE_CURRENT_BINARY_DIR}/cases/interrupt)
set_tests_properties(cli.interrupt.sigint_during_sampling PROPERTIES LABELS cli TIMEOUT 120)

# Reproducibility: identical outputs with 1 and 2 sampler threads (label "cli").
add_test(NAME cli.reproducible.threads
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reproducible_test.sh $<TARGET_FILE:ste_fit> ${PROJECT_SOURCE_DIR}/data
                 ${CMAKE_CURRENT_BINARY_DIR}/cases/reproducible)
set_tests_properties(cli.reproducible.threads PROPERTIES LABELS cli TIMEOUT 300)

# ste_gap: option errors, a missing input, and the files of a run (label "cli").
if(TARGET ste_gap)
  add_test(NAME cli.gap.options_and_outputs
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gap_cli_test.sh $<TARGET_FILE:ste_gap> ${PROJECT_SOURCE_DIR}/data
                   ${CMAKE_CURRENT_BINARY_DIR}/cases/gap)
  set_tests_properties(cli.gap.options_and_outputs PROPERTIES LABELS cli TIMEOUT 300)
endif()

# ste_logdensity: export files and the gradient against finite differences (label "cli").
if(TARGET ste_logdensity)
  add_test(NAME cli.logdensity.export_and_gradient
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/logdensity_test.sh $<TARGET_FILE:ste_logdensity>
                   ${PROJECT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR}/cases/logdensity)
  set_tests_properties(cli.logdensity.export_and_gradient PROPERTIES LABELS cli TIMEOUT 60)
endif()

# ste_sim: the note on a true e outside ste_fit's default prior (label "cli").
if(TARGET ste_sim)
  add_test(NAME cli.sim.prior_note
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sim_prior_note_test.sh $<TARGET_FILE:ste_sim>)
  set_tests_properties(cli.sim.prior_note PROPERTIES LABELS cli TIMEOUT 60)
  add_test(NAME cli.sim.option_ranges
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sim_options_test.sh $<TARGET_FILE:ste_sim>)
  set_tests_properties(cli.sim.option_ranges PROPERTIES LABELS cli TIMEOUT 60)
endif()

# The README's commands, as written, on the bundled files (label "cli").
if(TARGET ste_fit)
  add_test(NAME cli.readme.commands_run_as_written
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_commands_test.sh $<TARGET_FILE_DIR:ste_fit>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cases/readme)
  set_tests_properties(cli.readme.commands_run_as_written PROPERTIES LABELS cli TIMEOUT 600)
endif()
