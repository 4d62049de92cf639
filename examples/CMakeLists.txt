# fdem examples and the main job (scripts/run_main.sh runs build/release/examples/main_job).

# fdem_add_example(<name> <source>...): an executable linking fdem::fdem, with fdem's warnings.
function(fdem_add_example name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE fdem::fdem)
  fdem_target_warnings(${name})
  fdem_target_native(${name})
endfunction()

# ---- example executables: add one line per example ---------------------------------------------
fdem_add_example(main_job main_job.cpp)
fdem_add_example(accuracy_cost accuracy_cost.cpp)
# ---- end of example executables ----------------------------------------------------------------
