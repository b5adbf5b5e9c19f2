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
  # A set of the independent simulator and its effect-free twin (test/data/openap_sim).
  add_test(NAME cli.gap.independent_simulator
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/independent_sim_test.sh $<TARGET_FILE:ste_gap>
                   ${PROJECT_SOURCE_DIR}/test/data ${CMAKE_CURRENT_BINARY_DIR}/cases/independent_sim)
  set_tests_properties(cli.gap.independent_simulator PROPERTIES LABELS cli TIMEOUT 300)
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

# The thrust level: calibration, options, a calibration record, recovery (label "cli").
if(TARGET ste_sim)
  add_test(NAME cli.thrust.calibration_and_recovery
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/thrust_level_test.sh $<TARGET_FILE_DIR:ste_fit>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cases/thrust)
  set_tests_properties(cli.thrust.calibration_and_recovery PROPERTIES LABELS cli TIMEOUT 300)
endif()

# Whole flights: climb and idle descent of the recorder flight, tied masses (label "cli").
if(TARGET ste_fit)
  add_test(NAME cli.fit.whole_flight
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/whole_flight_test.sh $<TARGET_FILE_DIR:ste_fit>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cases/whole_flight)
  set_tests_properties(cli.fit.whole_flight PROPERTIES LABELS cli TIMEOUT 300)
endif()

# The README's commands, as written, on the bundled files (label "cli").
if(TARGET ste_fit)
  add_test(NAME cli.readme.commands_run_as_written
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_commands_test.sh $<TARGET_FILE_DIR:ste_fit>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/cases/readme)
  set_tests_properties(cli.readme.commands_run_as_written PROPERTIES LABELS cli TIMEOUT 600)
endif()

# Conventions every tool shares (label "cli"): --version, -q, progress lines in
# a log, "-" and .csv.gz inputs, schema_version and the JSON Schemas, and what
# ste_fit's outputs say about each flight and polar.
if(TARGET ste_sim AND TARGET ste_gap AND TARGET ste_logdensity)
  set(ste_tools $<TARGET_FILE:ste_fit> $<TARGET_FILE:ste_sim> $<TARGET_FILE:ste_gap> $<TARGET_FILE:ste_logdensity>)
  set(ste_bin $<TARGET_FILE_DIR:ste_fit>)
  if(NOT OpenMP_CXX_FOUND)
    set(OpenMP_CXX_FOUND FALSE)
  endif()
  add_test(NAME cli.conventions.version
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/version_test.sh ${PROJECT_VERSION} "${CMAKE_BUILD_TYPE}"
                   ${STE_NATIVE_ARCH} ${STE_SANITIZE} ${OpenMP_CXX_FOUND} ${PROJECT_SOURCE_DIR} ${ste_tools})
  add_test(NAME cli.conventions.quiet
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/quiet_test.sh ${ste_bin} ${PROJECT_SOURCE_DIR}/data
                   ${CMAKE_CURRENT_BINARY_DIR}/cases/quiet)
  add_test(NAME cli.conventions.progress
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/progress_test.sh $<TARGET_FILE:ste_fit> ${PROJECT_SOURCE_DIR}/data
                   ${CMAKE_CURRENT_BINARY_DIR}/cases/progress)
  add_test(NAME cli.conventions.stdin_gzip
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stdin_gzip_test.sh ${ste_bin} ${PROJECT_SOURCE_DIR}/data
                   ${CMAKE_CURRENT_BINARY_DIR}/cases/stdin_gzip)
  add_test(NAME cli.conventions.json_schema
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/json_schema_test.sh ${ste_bin} ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/cases/json_schema)
  add_test(NAME cli.conventions.fit_outputs
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fit_outputs_test.sh $<TARGET_FILE:ste_fit> ${PROJECT_SOURCE_DIR}/data
                   ${CMAKE_CURRENT_BINARY_DIR}/cases/fit_outputs)
  set_tests_properties(cli.conventions.version cli.conventions.quiet cli.conventions.progress
                       cli.conventions.stdin_gzip cli.conventions.json_schema cli.conventions.fit_outputs
                       PROPERTIES LABELS cli TIMEOUT 300)
  set_tests_properties(cli.conventions.json_schema PROPERTIES SKIP_RETURN_CODE 77)
endif()

# Draws as other tools read them: one fit (fixture) read by a plain parser, by
# cmdstanpy and by ArviZ (the last two skipped, exit 77, where $STE_PYTHON or
# python3 cannot import them) (label "cli").
if(TARGET ste_sim)
  set(draws_work ${CMAKE_CURRENT_BINARY_DIR}/cases/draws)
  add_test(NAME cli.draws.setup
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/draws_readers_test.sh setup $<TARGET_FILE:ste_sim>
                   $<TARGET_FILE:ste_fit> ${draws_work})
  set_tests_properties(cli.draws.setup PROPERTIES LABELS cli TIMEOUT 300 FIXTURES_SETUP ste_draws)
  foreach(mode layout cmdstanpy arviz)
    add_test(NAME cli.draws.${mode}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/draws_readers_test.sh ${mode} $<TARGET_FILE:ste_sim>
                     $<TARGET_FILE:ste_fit> ${draws_work})
    set_tests_properties(cli.draws.${mode} PROPERTIES LABELS cli TIMEOUT 120 FIXTURES_REQUIRED ste_draws
                                                       SKIP_RETURN_CODE 77)
  endforeach()
endif()

# An existing --out: stale files removed, foreign ones refused (label "cli").
if(TARGET ste_sim AND TARGET ste_gap)
  add_test(NAME cli.output_dir.stale_and_foreign
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/output_dir_test.sh $<TARGET_FILE:ste_sim> $<TARGET_FILE:ste_fit>
                   $<TARGET_FILE:ste_gap> ${CMAKE_CURRENT_BINARY_DIR}/cases/output_dir)
  set_tests_properties(cli.output_dir.stale_and_foreign PROPERTIES LABELS cli TIMEOUT 600)
endif()

# One set of defaults: each tool's --help against the library's option structs,
# and the default truth of ste_sim inside ste_fit's default prior (label "cli").
add_executable(ste_cli_library_defaults library_defaults.cc)
target_link_libraries(ste_cli_library_defaults PRIVATE ste::ste)
ste_target_warnings(ste_cli_library_defaults)
if(TARGET ste_sim AND TARGET ste_gap AND TARGET ste_logdensity)
  add_test(NAME cli.defaults.tools_match_library
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/defaults_test.sh $<TARGET_FILE:ste_cli_library_defaults>
                   $<TARGET_FILE_DIR:ste_fit> ${CMAKE_CURRENT_BINARY_DIR}/cases/defaults)
  set_tests_properties(cli.defaults.tools_match_library PROPERTIES LABELS cli TIMEOUT 300)
  add_test(NAME cli.sim.default_truth_inside_prior
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sim_default_truth_test.sh $<TARGET_FILE:ste_cli_library_defaults>
                   $<TARGET_FILE:ste_sim> ${CMAKE_CURRENT_BINARY_DIR}/cases/sim_default_truth)
  set_tests_properties(cli.sim.default_truth_inside_prior PROPERTIES LABELS cli TIMEOUT 300)
  # --aircraft / --engines files on every tool (label "cli").
  add_test(NAME cli.aircraft_file.add_and_override
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/aircraft_file_test.sh $<TARGET_FILE_DIR:ste_fit>
                   ${PROJECT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR}/cases/aircraft_file)
  set_tests_properties(cli.aircraft_file.add_and_override PROPERTIES LABELS cli TIMEOUT 600)
  # --export-openap: OpenAP's drag-polar YAML (label "cli").
  add_test(NAME cli.openap_export.yaml
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/openap_export_test.sh $<TARGET_FILE:ste_sim>
                   $<TARGET_FILE:ste_fit> ${CMAKE_CURRENT_BINARY_DIR}/cases/openap_export)
  set_tests_properties(cli.openap_export.yaml PROPERTIES LABELS cli TIMEOUT 300)
endif()

# Under AddressSanitizer and UndefinedBehaviorSanitizer every run of a tool is
# several times slower than in a release build, and the CLI tests run whole
# fits: their time limits (which guard against hangs, not against slowness)
# are scaled to match, so that the sanitizer run checks the same tests.
if(STE_SANITIZE)
  get_property(ste_cli_tests DIRECTORY PROPERTY TESTS)
  foreach(t IN LISTS ste_cli_tests)
    get_test_property(${t} TIMEOUT limit)
    if(limit)
      math(EXPR limit "${limit} * 4")
      set_tests_properties(${t} PROPERTIES TIMEOUT ${limit})
    endif()
  endforeach()
endif()

# The output stage under faults (a full file system, a failing rename, SIGKILL) and two
# concurrent runs into one --out: whole or nothing (label "cli"). The shim is preloaded,
# so it is built without sanitizers.
if(TARGET ste_sim AND TARGET ste_gap)
  add_library(ste_write_fault_shim SHARED write_fault_shim.cc)
  target_link_libraries(ste_write_fault_shim PRIVATE ${CMAKE_DL_LIBS})
  ste_target_warnings(ste_write_fault_shim)
  add_test(NAME cli.output_fault.whole_or_nothing
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/output_fault_test.sh $<TARGET_FILE:ste_fit> $<TARGET_FILE:ste_sim>
                   $<TARGET_FILE:ste_gap> $<TARGET_FILE:ste_write_fault_shim> ${PROJECT_SOURCE_DIR}/data
                   ${CMAKE_CURRENT_BINARY_DIR}/cases/output_fault)
  set_tests_properties(cli.output_fault.whole_or_nothing PROPERTIES LABELS cli TIMEOUT 600)
endif()

# A memory limit that refuses threads: exit 71 with a message, no abort (label "cli").
add_test(NAME cli.reliability.thread_refused_by_a_memory_limit
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/resource_limit_test.sh $<TARGET_FILE:ste_fit> ${PROJECT_SOURCE_DIR}/data
                 ${CMAKE_CURRENT_BINARY_DIR}/cases/resource_limit)
set_tests_properties(cli.reliability.thread_refused_by_a_memory_limit PROPERTIES LABELS cli TIMEOUT 120
                     SKIP_RETURN_CODE 77)
