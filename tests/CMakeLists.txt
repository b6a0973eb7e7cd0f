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
granshear_test(test_integrators physics)

# The command line end to end (exit statuses, refusals, signals, resume).
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:granshear>)
set_tests_properties(cli PROPERTIES LABELS physics TIMEOUT 300)

# LAMMPS (the oracle, run as a program, never linked) against granshear, at small N.
# LMP_EXECUTABLE: the LAMMPS command, a path or a launcher and a path ("mpirun -np 2 lmp_mpi");
# -DLMP_EXECUTABLE=..., else $LMP at configure time, else lmp on PATH. Without one (or with
# -DLMP_EXECUTABLE=OFF) the LAMMPS tests are still registered, and ctest lists them as skipped.
if(NOT LMP_EXECUTABLE AND NOT "$ENV{LMP}" STREQUAL "")
  set(LMP_EXECUTABLE "$ENV{LMP}" CACHE STRING "LAMMPS command of the oracle tests" FORCE)
endif()
find_program(LMP_EXECUTABLE lmp DOC "LAMMPS command of the oracle tests")
if(LMP_EXECUTABLE)
  message(STATUS "LAMMPS oracle tests: ${LMP_EXECUTABLE}")
else()
  message(STATUS "LAMMPS oracle tests: no lmp found (set LMP or -DLMP_EXECUTABLE): registered as skipped")
endif()
set(lmp_py /usr/bin/python3)
set(lmp_dir ${CMAKE_SOURCE_DIR}/validation/lammps)
set(gs $<TARGET_FILE:granshear>)
# granshear_lammps_test(name COMMAND...): a test that needs LAMMPS (pass ${LMP_EXECUTABLE} in
# COMMAND); tests/lammps_test.sh skips it (exit 77) when there is none.
function(granshear_lammps_test name)
  add_test(NAME ${name} COMMAND bash ${CMAKE_SOURCE_DIR}/tests/lammps_test.sh "${LMP_EXECUTABLE}" ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS physics TIMEOUT 300 SKIP_RETURN_CODE 77)
endfunction()
# A scene and packing become the equivalent LAMMPS input (validation/lammps/to_lammps.py).
granshear_lammps_test(lammps_export bash ${CMAKE_CURRENT_SOURCE_DIR}/lammps_export_test.sh
  ${gs} ${LMP_EXECUTABLE} ${CMAKE_SOURCE_DIR})
# LAMMPS reads our packing and dump files (SPEC §2b).
granshear_lammps_test(lammps_read_data bash ${CMAKE_CURRENT_SOURCE_DIR}/lammps_read_test.sh
  ${gs} ${LMP_EXECUTABLE})
# Issue 5 case 1: forces, bulk virial and Σ; case 2: a damped 1000-step trajectory.
granshear_lammps_test(lammps_forces ${lmp_py} ${lmp_dir}/compare_forces.py ${gs}
  ${LMP_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/lammps_forces 128)
granshear_lammps_test(lammps_trajectory ${lmp_py} ${lmp_dir}/compare_trajectory.py ${gs}
  ${LMP_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/lammps_trajectory 128 1000)
# Cases 3 and 4: shear at constant velocity and at constant force, every step.
granshear_lammps_test(lammps_shear ${lmp_py} ${lmp_dir}/compare_shear.py ${gs}
  ${LMP_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/lammps_shear 128 500)
granshear_lammps_test(lammps_force_shear ${lmp_py} ${lmp_dir}/compare_shear.py ${gs}
  ${LMP_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/lammps_force_shear 128 500 force)
# Case 5: the tabulated harmonic energy at granshear's minimum; LAMMPS's own CG from our
# random placements (8 seeds).
granshear_lammps_test(lammps_quench ${lmp_py} ${lmp_dir}/compare_quench.py ${gs}
  ${LMP_EXECUTABLE} ${CMAKE_CURRENT_BINARY_DIR}/lammps_quench 128 20000)
# The harness itself (issue 10), with fake lmp programs (tests/fake_lmp/), no LAMMPS needed: a
# crashing, garbage-printing, GRANULAR-less or hung lmp makes compare_all.py / run.sh exit 3
# naming the case; bad arguments exit 2; figures without a tolerance are info.
foreach(mode exit_nonzero garbage no_granular timeout cli)
  add_test(NAME lammps_harness_${mode} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/harness_test.sh
    ${mode} ${gs} ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/lammps_harness_${mode})
  set_tests_properties(lammps_harness_${mode} PROPERTIES LABELS physics TIMEOUT 120)
endforeach()
# ... and with a real LAMMPS given the wrong damping: compared and disagreed, exit 1.
granshear_lammps_test(lammps_harness_disagree bash ${CMAKE_CURRENT_SOURCE_DIR}/harness_test.sh
  disagree ${gs} ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/lammps_harness_disagree
  ${LMP_EXECUTABLE})

# Issue 6's study machinery: task slices, resume, mpirun task farm, merge and report.
add_test(NAME paper_study COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/study_test.sh
  $<TARGET_FILE:granshear> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/paper_study)
set_tests_properties(paper_study PROPERTIES LABELS physics TIMEOUT 600)
