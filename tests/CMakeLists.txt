include(GoogleTest)

add_library(granshear_test_support STATIC Support.cpp)
target_link_libraries(granshear_test_support PUBLIC granshear_protocols granshear_cvode GTest::gtest rapidcheck rapidcheck_gtest)

# Fast tests: unit and property tests, also run under ASan+UBSan. Physics tests run long
# trajectories and run in the Release build only.
function(granshear_test name label)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE granshear_test_support GTest::gtest_main)
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

granshear_test(test_pair_law fast)
granshear_test(test_engine_properties fast)
granshear_test(test_collision fast)
granshear_test(test_quench fast)
granshear_test(test_trajectory physics)
granshear_test(test_scene fast)
granshear_test(test_shear_run fast)

# The command line end to end (exit statuses, refusals, signals, resume).
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:granshear>)
set_tests_properties(cli PROPERTIES LABELS physics TIMEOUT 300)

# LAMMPS (the oracle, run as a program) reads granshear's packing files.
find_program(LMP_EXECUTABLE lmp)
if(LMP_EXECUTABLE)
  add_test(NAME lammps_read_data COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lammps_read_test.sh
    $<TARGET_FILE:granshear> ${LMP_EXECUTABLE})
  set_tests_properties(lammps_read_data PROPERTIES LABELS physics TIMEOUT 120)
endif()
granshear_test(test_integrators physics)
if(LMP_EXECUTABLE)
  # Issue 5 case 1 at small N: forces, bulk virial and Σ from LAMMPS and both engines.
  add_test(NAME lammps_forces COMMAND /usr/bin/python3
    ${CMAKE_SOURCE_DIR}/validation/lammps/compare_forces.py $<TARGET_FILE:granshear>
    ${LMP_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/lammps_forces 128)
  set_tests_properties(lammps_forces PROPERTIES LABELS physics TIMEOUT 300)
endif()
if(LMP_EXECUTABLE)
  # Issue 5 case 2 at small N: a damped periodic trajectory of 1000 steps against LAMMPS.
  add_test(NAME lammps_trajectory COMMAND /usr/bin/python3
    ${CMAKE_SOURCE_DIR}/validation/lammps/compare_trajectory.py $<TARGET_FILE:granshear>
    ${LMP_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/lammps_trajectory 128 1000)
  set_tests_properties(lammps_trajectory PROPERTIES LABELS physics TIMEOUT 300)
endif()
if(LMP_EXECUTABLE)
  # Issue 5 case 3 at small N: constant-velocity shear, Σ and wall stresses every step vs LAMMPS.
  add_test(NAME lammps_shear COMMAND /usr/bin/python3
    ${CMAKE_SOURCE_DIR}/validation/lammps/compare_shear.py $<TARGET_FILE:granshear>
    ${LMP_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/lammps_shear 128 500)
  set_tests_properties(lammps_shear PROPERTIES LABELS physics TIMEOUT 300)
endif()
if(LMP_EXECUTABLE)
  # Issue 5 case 4 at small N: constant-force shear (fix aveforce) vs LAMMPS.
  add_test(NAME lammps_force_shear COMMAND /usr/bin/python3
    ${CMAKE_SOURCE_DIR}/validation/lammps/compare_shear.py $<TARGET_FILE:granshear>
    ${LMP_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/lammps_force_shear 128 500 force)
  set_tests_properties(lammps_force_shear PROPERTIES LABELS physics TIMEOUT 300)
endif()
if(LMP_EXECUTABLE)
  # Issue 5 case 5 (first part): LAMMPS's tabulated harmonic energy at granshear's minimum.
  add_test(NAME lammps_quench COMMAND /usr/bin/python3
    ${CMAKE_SOURCE_DIR}/validation/lammps/compare_quench.py $<TARGET_FILE:granshear>
    ${LMP_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/lammps_quench 128 20000)
  set_tests_properties(lammps_quench PROPERTIES LABELS physics TIMEOUT 300)
endif()
