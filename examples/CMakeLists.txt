# fdem examples: the paper reproduction (scripts/run_main.sh runs table1 and fig13).

# fdem_add_example(<name> <source>...): an executable linking fdem::fdem, with fdem's warnings.
function(fdem_add_example name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE fdem::fdem CLI11::CLI11)
  fdem_target_warnings(${name})
  fdem_target_native(${name})
endfunction()

# ---- example executables: add one line per example ---------------------------------------------
fdem_add_example(accuracy_cost accuracy_cost.cpp)
fdem_add_example(fig07 fig07.cpp)
fdem_add_example(fig08 fig08.cpp)
fdem_add_example(fig09 fig09.cpp)
fdem_add_example(fig10 fig10.cpp)
fdem_add_example(fig11 fig11.cpp)
fdem_add_example(fig12 fig12.cpp)
fdem_add_example(fig13 fig13.cpp)
fdem_add_example(table1 table1.cpp)
fdem_add_example(fig03 fig03.cpp)
fdem_add_example(fig04 fig04.cpp)
fdem_add_example(fig05 fig05.cpp)
fdem_add_example(fig06 fig06.cpp)
# ---- end of example executables ----------------------------------------------------------------

# ---- bad command lines: every program refuses what an option cannot mean ----------------------
# fdem_cli_test(<name> <regex> <program> <args>...): the program exits 2 with <regex> on stderr
# and writes nothing (its --out directory is not created).
if(FDEM_BUILD_TESTS)
  function(fdem_cli_test name regex program)
    set(out "${CMAKE_CURRENT_BINARY_DIR}/cli_tests/${name}")
    add_test(NAME cli.${name}
      COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:${program}>;${ARGN};--out;${out}"
              -DEXPECT_RC=2 "-DEXPECT_STDERR=${regex}" "-DNOT_CREATED=${out}"
              -P ${PROJECT_SOURCE_DIR}/tests/cli/expect_exit.cmake)
  endfunction()
  foreach(p fig03 fig04 fig05 fig06 fig07 fig08 fig09 fig10 fig11 fig12 fig13 table1 accuracy_cost)
    fdem_cli_test(${p}.threads_abc "${p}: --threads: 'abc' is not a thread count" ${p} --threads abc)
    fdem_cli_test(${p}.threads_2x "--threads: '2x' is not a thread count" ${p} --threads 2x)
    fdem_cli_test(${p}.threads_0 "--threads: '0' is not a thread count: give an integer in \\[1, 4096\\] or auto" ${p} --threads 0)
    fdem_cli_test(${p}.threads_negative "--threads: '-1' is not a thread count" ${p} --threads -1)
    fdem_cli_test(${p}.unknown_option "${p}: The following argument was not expected: --bogus" ${p} --bogus)
  endforeach()
  fdem_cli_test(fig03.step_negative "--step: -1 is out of range: must be > 0 m" fig03 --step -1)
  fdem_cli_test(fig03.to_text "--to: 'deep' is not a number" fig03 --to deep)
  fdem_cli_test(fig06.final_nan "--final: 'nan' is not a number" fig06 --final nan)
  fdem_cli_test(fig06.c_tolerance_zero "--c-tolerance: 0 is out of range: must be > 0 MPa" fig06 --c-tolerance 0)
  fdem_cli_test(fig13.cohesion_negative "--cohesion: -0.1 is out of range: must be >= 0 MPa" fig13 --cohesion -0.1)
  fdem_cli_test(fig13.resolution_inf "--resolution: 'inf' is not a number" fig13 --resolution inf)
  fdem_cli_test(fig13.step_zero "--step: 0 is out of range" fig13 --step 0)
  fdem_cli_test(fig13.spacing_text "--spacing: '2m' is not a number" fig13 --spacing 2m)
  fdem_cli_test(fig13.shift_out "--shift: 3 is out of range: must be in \\[-1, 1\\]" fig13 --shift 3)
  fdem_cli_test(fig13.intact_tensile_negative "--intact-tensile: -1 is out of range" fig13 --intact-tensile -1)
  fdem_cli_test(fig13.theta_90 "--theta: list item 2: 90 is out of range: must be in \\(0, 90\\) deg" fig13 --theta 60,90)
  fdem_cli_test(fig13.parallel_word "--parallel: 'both' is not one of auto\\|across\\|inside" fig13 --parallel both)
  fdem_cli_test(table1.tensile_text "--tensile: 'high' is not a number" table1 --tensile high)
  fdem_cli_test(table1.resolution_negative "--resolution: -1 is out of range" table1 --resolution -1)
  fdem_cli_test(table1.step_text "--step: '1,5' is not a number" table1 --step 1,5)
  fdem_cli_test(table1.theta_empty_item "--theta: list item 2: '' is not a number" table1 --theta 60,,70)
  fdem_cli_test(table1.parallel_word "--parallel: 'x' is not one of" table1 --parallel x)
  fdem_cli_test(fig07.resolution_zero "--resolution: 0 is out of range: must be > 0 m" fig07 --resolution 0)
  fdem_cli_test(fig08.step_text "--step: 'four' is not a number" fig08 --step four)
  fdem_cli_test(fig09.spacing_negative "--spacing: -2 is out of range" fig09 --spacing -2)
  fdem_cli_test(fig10.parallel_word "--parallel: 'all' is not one of" fig10 --parallel all)
  fdem_cli_test(fig11.fresh_value "fig11: The following argument was not expected: yes" fig11 --fresh yes)
  fdem_cli_test(fig12.resolution_nan "--resolution: 'nan' is not a number" fig12 --resolution nan)
  fdem_cli_test(accuracy_cost.knob_unknown "--knob: 'speed' is not one of" accuracy_cost --knob step_m,speed)
endif()
