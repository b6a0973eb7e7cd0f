include(GoogleTest)

add_library(granshear_test_support STATIC Support.cpp)
target_link_libraries(granshear_test_support PUBLIC granshear_protocols granshear_cvode GTest::gtest rapidcheck rapidcheck_gtest)

# Labels: GoogleTest binaries are `fast` (unit and property tests) or `physics` (long
# trajectories, CVODE), and all of them also run under ASan+UBSan (ci/test.sh); the scripts that
# drive the command line, LAMMPS and Python are `end_to_end`.
add_custom_target(granshear_unit_tests)
function(granshear_test name label)
  add_executable(${name} ${name}.cpp ScratchDirectory.cpp)
  target_link_libraries(${name} PRIVATE granshear_test_support GTest::gtest_main)
  # Prefixed with the executable, so that `ctest -R test_x` selects one file's tests.
  gtest_discover_tests(${name} TEST_PREFIX "${name}." PROPERTIES LABELS ${label}
    DISCOVERY_TIMEOUT 60)
  add_dependencies(granshear_unit_tests ${name})
endfunction()

# One file per module (src/<folder>/<Module> → tests/test_<module>.cpp); the test_engine_* files
# are properties of every engine behind the Engine interface.
granshear_test(test_pair_law fast)
granshear_test(test_engine_properties fast)
granshear_test(test_minimum_image fast)
granshear_test(test_floor fast)
granshear_test(test_random fast)
granshear_test(test_placement fast)
granshear_test(test_minimizer fast)
granshear_test(test_packing_diagnostics fast)
granshear_test(test_velocity_verlet physics)
granshear_test(test_scene fast)
granshear_test(test_scene_schema fast)
granshear_test(test_preparation fast)
granshear_test(test_stress_bins fast)
granshear_test(test_stress fast)
granshear_test(test_linear_profile fast)
granshear_test(test_block_average fast)
granshear_test(test_shear_run fast)
granshear_test(test_checkpoint fast)
granshear_test(test_data_file fast)
granshear_test(test_reach fast)
granshear_test(test_check fast)
granshear_test(test_wrong_models fast)
granshear_test(test_run_plan fast)
granshear_test(test_run_directory fast)
granshear_test(test_cvode_reference physics)
granshear_test(test_integrator physics)
# Both engines against the stored LAMMPS and analytic answers of tests/golden/ (no lmp needed).
granshear_test(test_engine_golden fast)
granshear_test(test_spatial_order fast)
granshear_test(test_cell_grid fast)
granshear_test(test_neighbor_list fast)
granshear_test(test_state fast)
granshear_test(test_engine_determinism fast)
granshear_test(test_faster_of_two fast)
granshear_test(test_stop_criterion fast)
granshear_test(test_run_summary fast)
granshear_test(test_type_roles fast)
granshear_test(test_streamed_file fast)
granshear_test(test_atomic_file fast)
granshear_test(test_text_fields fast)
granshear_test(test_run_health fast)
granshear_test(test_cluster_pairs fast)
# It holds Highway's dispatch on each target in turn.
target_link_libraries(test_cluster_pairs PRIVATE granshear_clusters PkgConfig::HWY)
target_compile_definitions(test_engine_golden PRIVATE GRANSHEAR_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")

# The command line end to end (exit statuses, refusals, signals, resume).
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:granshear>)
set_tests_properties(cli PROPERTIES LABELS end_to_end TIMEOUT 300)
# Issue 12's fault classes end to end: run directories, checks before work, signals, limits.
add_test(NAME run_faults COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_faults_test.sh
  $<TARGET_FILE:granshear>)
set_tests_properties(run_faults PROPERTIES LABELS end_to_end TIMEOUT 300)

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
  set_tests_properties(${name} PROPERTIES LABELS end_to_end TIMEOUT 300 SKIP_RETURN_CODE 77)
endfunction()
# A scene and packing become the equivalent LAMMPS input (validation/lammps/to_lammps.py).
granshear_lammps_test(lammps_export bash ${CMAKE_CURRENT_SOURCE_DIR}/lammps_export_test.sh
  ${gs} ${LMP_EXECUTABLE} ${CMAKE_SOURCE_DIR})
# LAMMPS reads our packing and dump files (MODEL.md §2b).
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
# The golden files regenerated by this lmp from the committed states, against the committed
# answers at their stated tolerances: a different LAMMPS shows as drift (tests/golden/).
granshear_lammps_test(golden_drift ${lmp_py} ${CMAKE_CURRENT_SOURCE_DIR}/golden/regenerate.py
  --lmp ${LMP_EXECUTABLE} --states-from ${CMAKE_CURRENT_SOURCE_DIR}/golden
  -o ${CMAKE_CURRENT_BINARY_DIR}/golden_drift --check ${CMAKE_CURRENT_SOURCE_DIR}/golden)
# The README's gate for other codes (validation/gate/): LAMMPS's run of the default scene's
# packing passes `granshear check`; one force moved by 1e-6 fails naming the atom; a %g dump
# and bad input are not judged (exit 2); LAMMPS's write_data file is read.
granshear_lammps_test(lammps_gate bash ${CMAKE_CURRENT_SOURCE_DIR}/gate_test.sh ${gs}
  ${LMP_EXECUTABLE} ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/lammps_gate)
# The harness itself (issue 10), with fake lmp programs (tests/fake_lmp/), no LAMMPS needed: a
# crashing, garbage-printing, GRANULAR-less or hung lmp makes compare_all.py / run.sh exit 3
# naming the case; bad arguments exit 2; figures without a tolerance are info.
foreach(mode exit_nonzero garbage no_granular timeout cli)
  add_test(NAME lammps_harness_${mode} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/harness_test.sh
    ${mode} ${gs} ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/lammps_harness_${mode})
  set_tests_properties(lammps_harness_${mode} PROPERTIES LABELS end_to_end TIMEOUT 120)
endforeach()
# ... and with a real LAMMPS given the wrong damping: compared and disagreed, exit 1.
granshear_lammps_test(lammps_harness_disagree bash ${CMAKE_CURRENT_SOURCE_DIR}/harness_test.sh
  disagree ${gs} ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/lammps_harness_disagree
  ${LMP_EXECUTABLE})
# ... and speed.py (issue 13) on its smallest slice with a real LAMMPS: a table, and a rerun
# that takes every row from its cache.
granshear_lammps_test(lammps_harness_speed bash ${CMAKE_CURRENT_SOURCE_DIR}/harness_test.sh
  speed ${gs} ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/lammps_harness_speed
  ${LMP_EXECUTABLE})

# Issue 6's study machinery: task slices, resume, merge and report; issue 12:
# bad study input refused up front, runs and packings cached by content, atomic writes.
add_test(NAME paper_study COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/study_test.sh
  $<TARGET_FILE:granshear> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/paper_study)
set_tests_properties(paper_study PROPERTIES LABELS end_to_end TIMEOUT 600)
# Issue 13: the same tiny study as a dynamic MPI task farm (mpirun -n 3, mpi4py): every task
# once, by the worker ranks, results as the local pool's, a farm efficiency in (0, 1]; without
# mpi4py a one-line refusal. Fails (not skipped) without mpirun or mpi4py.
add_test(NAME paper_study_farm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/study_farm_test.sh
  $<TARGET_FILE:granshear> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/paper_study_farm)
set_tests_properties(paper_study_farm PROPERTIES LABELS end_to_end TIMEOUT 300)

# Every committed study reproduces: the first steps of its pinned runs (the cheapest recorded run
# of each kind, rerun whole and checked against its record when pinned) come out the same bits
# (validation/paper/reproduce.py --pinned; a study directory without records.jsonl or
# pinned.json fails). The full runs are reproduced by reproduce.py without --pinned, outside
# ctest: at N0 4096 they cost minutes.
file(GLOB paper_results LIST_DIRECTORIES true ${CMAKE_SOURCE_DIR}/validation/paper/results/*)
foreach(dir ${paper_results})
  if(IS_DIRECTORY ${dir})
    get_filename_component(study ${dir} NAME)
    add_test(NAME paper_reproduce_${study} COMMAND /usr/bin/python3
      ${CMAKE_SOURCE_DIR}/validation/paper/reproduce.py ${dir}/records.jsonl
      --granshear $<TARGET_FILE:granshear> --pinned ${dir}/pinned.json
      --work ${CMAKE_CURRENT_BINARY_DIR}/paper_reproduce_${study})
    set_tests_properties(paper_reproduce_${study} PROPERTIES LABELS end_to_end TIMEOUT 120)
  endif()
endforeach()
# The Python package (issue 23): bindings against the command on the same inputs, arrays refused
# as the reader refuses files, the pytest helper (tests/python/, with Debian's pytest).
if(GRANSHEAR_PYTHON)
  add_test(NAME python_package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python_suite.sh
    ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/python_package)
  set_tests_properties(python_package PROPERTIES LABELS end_to_end TIMEOUT 600)
  if(LMP_EXECUTABLE) # the oracle's tests use this LAMMPS (skipped without one)
    set_tests_properties(python_package PROPERTIES ENVIRONMENT "LMP=${LMP_EXECUTABLE}")
  endif()
  # cmake --install puts the command and every module of the package into a prefix.
  add_test(NAME python_install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/python_install_test.sh
    ${CMAKE_CURRENT_BINARY_DIR}/python_install ${CMAKE_BINARY_DIR} ${GRANSHEAR_PYTHON_DIR})
  set_tests_properties(python_install PROPERTIES LABELS end_to_end TIMEOUT 60)
endif()
# The README's quick starts as printed, and the pytest example passing and failing as stated.
if(GRANSHEAR_PYTHON)
  add_test(NAME quickstart COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/quickstart_test.sh
    ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/quickstart)
  set_tests_properties(quickstart PROPERTIES LABELS end_to_end TIMEOUT 120)
endif()
# The "Scene keys" and "Output columns" tables of src/scene/README.md are exactly what the
# schemas give (`scene --schema`, `outputs`).
add_test(NAME readme_tables COMMAND /usr/bin/python3
  ${CMAKE_SOURCE_DIR}/validation/schema/readme_tables.py $<TARGET_FILE:granshear>
  --check ${CMAKE_SOURCE_DIR}/src/scene/README.md)
set_tests_properties(readme_tables PROPERTIES LABELS end_to_end TIMEOUT 60)
# Every Python script answers --help (exit 0, a usage line) and writes nothing doing so.
add_test(NAME python_help COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python_help.py
  ${CMAKE_SOURCE_DIR})
set_tests_properties(python_help PROPERTIES LABELS end_to_end TIMEOUT 300)

# Every test registered here finds the package (build/python) and the command: the Python
# commands in validation/ import granshear, and pytest's helpers run build/granshear.
get_property(registered DIRECTORY PROPERTY TESTS)
set_property(TEST ${registered} APPEND PROPERTY ENVIRONMENT
  "PYTHONPATH=${CMAKE_BINARY_DIR}/python" "GRANSHEAR=$<TARGET_FILE:granshear>")
