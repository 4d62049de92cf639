# fdem examples: the paper reproduction (scripts/run_main.sh runs table1 and fig13).

# fdem_add_example(<name> <source>...): an executable linking fdem::fdem, with fdem's warnings.
function(fdem_add_example name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE fdem::fdem)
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
fdem_add_example(vtk_slope vtk_slope.cpp)
fdem_add_example(table4 table4.cpp)
# ---- end of example executables ----------------------------------------------------------------
