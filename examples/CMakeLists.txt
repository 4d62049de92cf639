# fdem examples: the paper reproduction (scripts/run_main.sh runs table1 and fig13).

# fdem_add_example(<name> <source>...): an executable linking fdem::fdem, with fdem's warnings.
function(fdem_add_example name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE fdem::fdem CLI11::CLI11)
  if(FDEM_HAS_MPI) # the sweep examples share their points over ranks under mpirun
    target_link_libraries(${name} PRIVATE fdem::mpi)
  endif()
  fdem_target_warnings(${name})
  fdem_target_native(${name})
  # The ci preset compiles its examples at -O0 (their CTests parse options and run small scenes):
  # under its sanitizers -O0 costs a third less compile time than -O1 (README, sanitizers).
  separate_arguments(_fdem_example_flags UNIX_COMMAND "${FDEM_EXAMPLE_FLAGS}")
  target_compile_options(${name} PRIVATE ${_fdem_example_flags})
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
fdem_add_example(probability probability.cpp)
fdem_add_example(fig03 fig03.cpp)
fdem_add_example(fig04 fig04.cpp)
fdem_add_example(fig05 fig05.cpp)
fdem_add_example(fig06 fig06.cpp)
fdem_add_example(fos_depth fos_depth.cpp)
fdem_add_example(vtk_slope vtk_slope.cpp)
fdem_add_example(table4 table4.cpp)
fdem_add_example(stage_steps stage_steps.cpp) # steps per stage by damping policy (PERFORMANCE.md)
# ---- end of example executables ----------------------------------------------------------------

# ---- the fdem runner (scene files: needs toml++) -------------------------------------------------
# The target is fdem_runner (fdem is the library's); the program is `fdem`, installed in bin/.
if(tomlplusplus_FOUND)
  fdem_add_example(fdem_runner runner/main.cpp runner/cmd_check.cpp runner/cmd_run.cpp
                   runner/cmd_critical_depth.cpp runner/cmd_tilt.cpp runner/cmd_fos.cpp
                   runner/cmd_probability.cpp runner/cmd_design.cpp)
  target_link_libraries(fdem_runner PRIVATE tomlplusplus::tomlplusplus)
  # One TU (a unity build): the seven share runner_support.hpp's and the scene headers'
  # instantiations, which each would otherwise compile again (ci preset: 53-73 CPU-s for the
  # unity TU; six of the seven alone took 228).
  set_target_properties(fdem_runner PROPERTIES OUTPUT_NAME fdem UNITY_BUILD ON
                                               UNITY_BUILD_BATCH_SIZE 0)
  install(TARGETS fdem_runner RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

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
  foreach(p fig03 fig04 fig05 fig06 fig07 fig08 fig09 fig10 fig11 fig12 fig13 table1 table4
            vtk_slope accuracy_cost)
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
  fdem_cli_test(fig09.damping_word "--damping: 'viscous' is not one of local\\|adaptive" fig09 --damping viscous)
  fdem_cli_test(table4.sensitivity_word "--sensitivity: 'yes' is not one of 0\\|1" table4 --sensitivity yes)
  fdem_cli_test(table4.parallel_word "--parallel: 'x' is not one of" table4 --parallel x)
  fdem_cli_test(vtk_slope.step_zero "--step: 0 is out of range: must be > 0 m" vtk_slope --step 0)
  fdem_cli_test(vtk_slope.to_text "--to: 'far' is not a number" vtk_slope --to far)
  fdem_cli_test(vtk_slope.encoding_word "--encoding: 'xml' is not one of auto\\|ascii\\|binary" vtk_slope --encoding xml)
  fdem_cli_test(vtk_slope.space_word "--space: '2d' is not one of plane_strain\\|3d" vtk_slope --space 2d)
  fdem_cli_test(accuracy_cost.knob_unknown "--knob: 'speed' is not one of" accuracy_cost --knob step_m,speed)

  # The runner: every shipped scene checks; bad scene files and options are refused (exit 2,
  # nothing written); a small scene runs to an answer and writes its CSV and JSON.
  if(TARGET fdem_runner)
    set(scenes ${PROJECT_SOURCE_DIR}/examples/scenes)
    set(test_scenes ${PROJECT_SOURCE_DIR}/tests/scenes)
    function(fdem_runner_test name rc stderr_regex)
      set(out "${CMAKE_CURRENT_BINARY_DIR}/runner_tests/${name}")
      add_test(NAME runner.${name}
        COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:fdem_runner>;${ARGN};--out;${out}"
                -DEXPECT_RC=${rc} "-DEXPECT_STDERR=${stderr_regex}" ${FDEM_RUNNER_TEST_EXTRA}
                $<$<EQUAL:${rc},2>:-DNOT_CREATED=${out}>
                -P ${PROJECT_SOURCE_DIR}/tests/cli/expect_exit.cmake)
    endfunction()
    foreach(scene sect41 table1_theta65 table1_theta65_uncertainty benched_four_sets wedge_3d)
      set(FDEM_RUNNER_TEST_EXTRA "-DEXPECT_STDOUT=blocks .*contacts .*lump points .*time step")
      fdem_runner_test(check.${scene} 0 "" check ${scenes}/${scene}.toml)
    endforeach()
    set(FDEM_RUNNER_TEST_EXTRA "-DEXPECT_STDOUT=plane_strain / mohr_coulomb / adaptive / corner")
    fdem_runner_test(check.adaptive_damping 0 "" check ${test_scenes}/small_slope_adaptive.toml)
    set(FDEM_RUNNER_TEST_EXTRA "")
    foreach(cmd check run critical-depth)
      fdem_runner_test(${cmd}.bad_typo 2
        "bad_typo.toml:6:1: unknown key 'resolutoin_m' in \\[search\\] \\(did you mean 'resolution_m'\\?\\)"
        ${cmd} ${test_scenes}/bad_typo.toml)
    endforeach()
    fdem_runner_test(run.bad_range 2 "bad_range.toml:7:13: sets\\[1\\].spacing_m = -2 is invalid: must be > 0 m"
      run ${test_scenes}/bad_range.toml)
    fdem_runner_test(run.bad_combination 2
      "damping = none is not compiled into this runner; compiled: \\{mohr_coulomb/local"
      run ${test_scenes}/bad_combination.toml)
    fdem_runner_test(check.bad_memory 2 "the domain would hold about [0-9]+ blocks, above the limit"
      check ${test_scenes}/bad_memory.toml)
    # Reinforcement: the elements and the joints each crosses; a run writes each link's forces;
    # bad elements are refused by name, nothing written.
    set(FDEM_RUNNER_TEST_EXTRA
      "-DEXPECT_STDOUT=reinforcement +5 elements, 5 links.*anchor: head.*free length \\(tendon\\).*face bolts row 4.*crosses joint set 'bedding'")
    fdem_runner_test(check.bolted_wedge 0 "" check ${test_scenes}/bolted_wedge.toml)
    set(FDEM_RUNNER_TEST_EXTRA "-DEXPECT_STDOUT=stable.*reinforcement.csv")
    fdem_runner_test(run.bolted_wedge 0 "" run ${test_scenes}/bolted_wedge.toml)
    set(FDEM_RUNNER_TEST_EXTRA
      "-DCREATED=${CMAKE_CURRENT_BINARY_DIR}/runner_tests/run.bolted_wedge_vtk/vtk/bolted_wedge_reinforcement_0000.vtp")
    fdem_runner_test(run.bolted_wedge_vtk 0 "" run ${test_scenes}/bolted_wedge.toml --vtk)
    set(FDEM_RUNNER_TEST_EXTRA "")
    set(FDEM_RUNNER_TEST_EXTRA "-DEXPECT_STDOUT=F 1\\.5[0-2][0-9]* >= 1\\.5 at .*design.json")
    fdem_runner_test(design.bolted_wedge 0 "" design ${test_scenes}/bolted_wedge.toml --target 1.5)
    set(FDEM_RUNNER_TEST_EXTRA "")
    fdem_runner_test(run.bad_bolt_head 2 "element anchor: head \\(-3, 5\\) is outside the rock"
      run ${test_scenes}/bad_bolt_head.toml)
    fdem_runner_test(run.bad_bolt_no_joint 2 "element anchor crosses no joint \\(neither its free length"
      run ${test_scenes}/bad_bolt_no_joint.toml)
    fdem_runner_test(run.bad_bolt_capacity 2
      "bad_bolt_capacity.toml:34:21: bolts\\[2\\].axial_capacity_kn = 0 is invalid: must be > 0 kN"
      run ${test_scenes}/bad_bolt_capacity.toml)
    fdem_runner_test(run.bad_bolt_stiffness 2
      "bolts\\[2\\].shear_stiffness_mn_per_m = -5 is invalid: must be > 0 MN/m"
      run ${test_scenes}/bad_bolt_stiffness.toml)
    fdem_runner_test(run.bad_bolt_bonded 2
      "bolts\\[1\\].bonded_length_m = 6.5 is invalid: must not exceed length_m = 5.5 m"
      run ${test_scenes}/bad_bolt_bonded.toml)
    fdem_runner_test(run.bad_bolt_pattern 2
      "bolts\\[2\\].pattern\\[1\\].rows = 7 is invalid: runs off the face: the last row would be 13 m down a face of 11.547"
      run ${test_scenes}/bad_bolt_pattern.toml)
    set(FDEM_RUNNER_TEST_EXTRA "-DEXPECT_STDOUT=warning +excavation.stages\\[2\\] \\(depth_m = 4\\) removes no block.*warning +excavation.stages\\[3\\] \\(depth_m = 6\\) removes no block")
    fdem_runner_test(check.stage_removes_nothing 0 "" check
      ${test_scenes}/polygon_stage_removes_nothing.toml)
    set(FDEM_RUNNER_TEST_EXTRA "")
    fdem_runner_test(check.bad_max_depth 2
      "bad_max_depth.toml:13:15: excavation.max_depth_m = 1 is invalid: is shallower than the first stage's depth_m = 2"
      check ${test_scenes}/bad_max_depth.toml)
    set(loose "${CMAKE_CURRENT_BINARY_DIR}/runner_tests/critical_depth.loose_blocks")
    set(FDEM_RUNNER_TEST_EXTRA "-DEXPECT_STDOUT=Ds 4 m .*failed at 6 m: 6 moving blocks .* on set1 .*depth 4 m: 3 loose blocks of 8.31 m\\^3 per m failed on their own and were taken out"
        "-DCREATED=${loose}/critical_depth.csv\;${loose}/critical_depth.json")
    fdem_runner_test(critical_depth.loose_blocks 0 "" critical-depth
      ${test_scenes}/small_slope_loose.toml --quiet)
    set(FDEM_RUNNER_TEST_EXTRA "")
    set(FDEM_RUNNER_TEST_EXTRA "-DEXPECT_STDOUT=combination +plane_strain / mohr_coulomb / local / corner / joint_water / pseudo_static / surcharge / double.*water +level z_w 6 m, gamma_w 9.81 kN/m\\^3.*seismic +kh 0.1, kv 0 \\(up\\), every stage.*loads +20 kN/m at y 20 m; 15 kPa over y 17..23 m")
    fdem_runner_test(check.effects 0 "" check ${test_scenes}/small_slope_effects.toml)
    set(FDEM_RUNNER_TEST_EXTRA "-DEXPECT_STDOUT=warning +the water surface touches no block")
    fdem_runner_test(check.water_below_rock 0 "" check ${test_scenes}/water_below_rock.toml)
    set(effects "${CMAKE_CURRENT_BINARY_DIR}/runner_tests/run.effects")
    set(FDEM_RUNNER_TEST_EXTRA "-DEXPECT_STDOUT=depth 0 m: stable"
        "-DCREATED=${effects}/run.csv\;${effects}/run.json")
    fdem_runner_test(run.effects 0 "" run ${test_scenes}/small_slope_effects.toml --quiet)
    set(FDEM_RUNNER_TEST_EXTRA "")
    fdem_runner_test(check.missing_file 2 "File does not exist" check ${test_scenes}/none.toml)
    fdem_runner_test(check.threads_abc 2 "--threads: 'abc' is not a thread count"
      check ${scenes}/sect41.toml --threads abc)
    fdem_runner_test(no_subcommand 2 "^fdem: .*\\(try --help\\)")
    set(FDEM_RUNNER_TEST_EXTRA "")
    set(small "${CMAKE_CURRENT_BINARY_DIR}/runner_tests/critical_depth.small_slope")
    set(FDEM_RUNNER_TEST_EXTRA "-DEXPECT_STDOUT=Ds [0-9.]+ m \\(bracket"
        "-DCREATED=${small}/critical_depth.csv\;${small}/critical_depth.json")
    fdem_runner_test(critical_depth.small_slope 0 "" critical-depth ${test_scenes}/small_slope.toml)
    set(small "${CMAKE_CURRENT_BINARY_DIR}/runner_tests/run.small_slope")
    set(FDEM_RUNNER_TEST_EXTRA "-DEXPECT_STDOUT=depth 0 m: stable"
        "-DCREATED=${small}/run.csv\;${small}/run.json")
    fdem_runner_test(run.small_slope 0 "" run ${test_scenes}/small_slope.toml)
    set(tilt "${CMAKE_CURRENT_BINARY_DIR}/runner_tests/tilt.case2")
    set(FDEM_RUNNER_TEST_EXTRA "-DEXPECT_STDOUT=failed at beta 26.10 deg .*sliding"
        "-DCREATED=${tilt}/tilt.csv\;${tilt}/tilt_blocks.csv\;${tilt}/tilt.json")
    fdem_runner_test(tilt.case2 0 "" tilt ${scenes}/tilt_case2.toml --quiet)
    set(FDEM_RUNNER_TEST_EXTRA "")
    fdem_runner_test(tilt.bad_typo 2
      "bad_tilt_typo.toml:6:1: unknown key 'frcition_deg' in \\[tilt\\] \\(did you mean 'friction_deg'\\?\\)"
      tilt ${test_scenes}/bad_tilt_typo.toml)
    fdem_runner_test(tilt.not_a_tilt_file 2 "no \\[tilt\\] table" tilt ${scenes}/sect41.toml)
    # fos on the small slope at stage 1 with a coarse bracket ([fos] tolerance 0.2, one trial
    # per round) so it ends in seconds; the report prints F inside its bracket.
    set(fos "${CMAKE_CURRENT_BINARY_DIR}/runner_tests/fos.small_slope")
    set(FDEM_RUNNER_TEST_EXTRA "-DEXPECT_STDOUT=F [0-9.]+ \\(bracket \\[[0-9.]+, [0-9.]+\\]\\) at depth"
        "-DCREATED=${fos}/fos.csv\;${fos}/fos.json")
    fdem_runner_test(fos.small_slope 0 "" fos ${test_scenes}/small_slope_fos.toml --stage 1 --quiet)
    set(FDEM_RUNNER_TEST_EXTRA "")
    fdem_runner_test(fos.bad_typo 2
      "bad_fos_typo.toml:32:1: unknown key 'tolerence' in \\[fos\\] \\(did you mean 'tolerance'\\?\\)"
      fos ${test_scenes}/bad_fos_typo.toml)
    fdem_runner_test(fos.bad_range 2
      "bad_fos_range.toml:32:20: fos.trials_per_round = 0 is invalid: must be an integer in \\[1, 64\\]"
      fos ${test_scenes}/bad_fos_range.toml)
    fdem_runner_test(fos.bad_stage 2 "--stage 99 is beyond the plan"
      fos ${test_scenes}/small_slope.toml --stage 99)
    # probability: 4 realisations of the small slope (seconds); a rerun resumes all 4; bad
    # [uncertainty] tables and a bad --shard are refused before anything is written.
    set(prob "${CMAKE_CURRENT_BINARY_DIR}/runner_tests/probability.small_slope")
    set(FDEM_RUNNER_TEST_EXTRA "-DEXPECT_STDOUT=4 realisations \\(0 resumed, 4 computed\\), median DEM Ds"
        "-DCREATED=${prob}/probability_points.csv\;${prob}/probability_fragility.csv\;${prob}/probability.json")
    fdem_runner_test(probability.small_slope 0 "" probability
      ${test_scenes}/small_slope_probability.toml --fresh --quiet)
    set(FDEM_RUNNER_TEST_EXTRA "-DEXPECT_STDOUT=4 realisations \\(4 resumed, 0 computed\\)")
    add_test(NAME runner.probability.resume
      COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:fdem_runner>;probability;${test_scenes}/small_slope_probability.toml;--quiet;--out;${prob}"
              -DEXPECT_RC=0 -DEXPECT_STDERR= ${FDEM_RUNNER_TEST_EXTRA}
              -P ${PROJECT_SOURCE_DIR}/tests/cli/expect_exit.cmake)
    set_tests_properties(runner.probability.resume PROPERTIES DEPENDS runner.probability.small_slope)
    # Realisation i is the same on any thread count: one thread (points in turn) writes the file
    # that the default run (points across the threads) wrote, byte for byte.
    set(FDEM_RUNNER_TEST_EXTRA "")
    fdem_runner_test(probability.threads1 0 "" probability
      ${test_scenes}/small_slope_probability.toml --fresh --quiet --threads 1)
    add_test(NAME runner.probability.same_file
      COMMAND ${CMAKE_COMMAND} -E compare_files ${prob}/probability_points.csv
              ${CMAKE_CURRENT_BINARY_DIR}/runner_tests/probability.threads1/probability_points.csv)
    set_tests_properties(runner.probability.same_file PROPERTIES
      DEPENDS "runner.probability.small_slope;runner.probability.threads1")
    fdem_runner_test(probability.bad_range 2
      "bad_uncertainty_range.toml:37:10: uncertainty.friction.hi_deg = 95 is invalid: must be in \\[0, 90\\) deg"
      probability ${test_scenes}/bad_uncertainty_range.toml)
    fdem_runner_test(probability.bad_typo 2
      "unknown key 'lo_mpaa' in \\[uncertainty.cohesion\\] \\(did you mean 'lo_mpa'\\?\\)"
      probability ${test_scenes}/bad_uncertainty_typo.toml)
    fdem_runner_test(probability.bad_set 2
      "uncertainty.offset_sets\\[2\\] = 4 is invalid: must be a set number \\(an integer in \\[1, 3\\]\\)"
      probability ${test_scenes}/bad_uncertainty_set.toml)
    fdem_runner_test(probability.bad_spread 2
      "\\[uncertainty.cohesion\\]: give exactly one of stdev_mpa and cov"
      probability ${test_scenes}/bad_uncertainty_spread.toml)
    fdem_runner_test(probability.bad_shard 2 "--shard = 3/2 is invalid"
      probability ${test_scenes}/small_slope_probability.toml --shard 3/2)
    # Per-stage output as a user sees it: a progress line per stage (stderr not a terminal),
    # --quiet silent, a ParaView step per stage a search visits (tests/cli/check_runner_stages.py).
    find_package(Python3 COMPONENTS Interpreter REQUIRED)
    add_test(NAME runner.stages_progress_vtk
      COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/cli/check_runner_stages.py
              $<TARGET_FILE:fdem_runner> ${test_scenes}/small_slope.toml
              ${CMAKE_CURRENT_BINARY_DIR}/runner_tests/stages_progress_vtk)
    set_tests_properties(runner.stages_progress_vtk PROPERTIES TIMEOUT 600)
    fdem_runner_test(run.bad_progress_env 2 "FDEM_PROGRESS_AFTER_S = 'soon' is invalid"
      run ${test_scenes}/small_slope.toml)
    set_tests_properties(runner.run.bad_progress_env PROPERTIES
      ENVIRONMENT FDEM_PROGRESS_AFTER_S=soon)
  endif()
endif()
