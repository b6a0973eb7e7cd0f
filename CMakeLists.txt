cmake_minimum_required(VERSION 3.25)
project(granshear VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(GRANSHEAR_WERROR "Treat warnings as errors" OFF)
option(GRANSHEAR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GRANSHEAR_BENCHMARKS "Build the benchmark executables" ON)
option(GRANSHEAR_FUZZ "Build the libFuzzer targets of tests/fuzz instead of the tests (clang)" OFF)
# The Python package (src/python/: pybind11 over the engines and check). Not in sanitizer or
# fuzz builds, whose runtimes a Python process would have to preload.
if(GRANSHEAR_SANITIZE OR GRANSHEAR_FUZZ)
  set(python_default OFF)
else()
  set(python_default ON)
endif()
option(GRANSHEAR_PYTHON "Build the Python package granshear (pybind11)" ${python_default})
if(GRANSHEAR_PYTHON)
  # Debian's interpreter, whose numpy the package and its tests use (not another python3 on PATH).
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the package is built for")
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG REQUIRED)
  # The static libraries end up in a shared module.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(GTest REQUIRED)
find_package(rapidcheck REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(SUNDIALS REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(OpenMP REQUIRED) # threads of the cell engine and the integrator (GCC's libgomp)
pkg_check_modules(XXHASH REQUIRED IMPORTED_TARGET libxxhash) # checkpoint checksums
pkg_check_modules(HWY REQUIRED IMPORTED_TARGET libhwy) # Highway: the cluster kernel's SIMD targets

# The commit recorded in outputs, taken at every build (not at configure time).
set(GRANSHEAR_COMMIT_CPP ${CMAKE_BINARY_DIR}/generated/GitCommit.cpp)
add_custom_target(granshear_git_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${GRANSHEAR_COMMIT_CPP}
          -P ${CMAKE_SOURCE_DIR}/cmake/WriteGitCommit.cmake
  BYPRODUCTS ${GRANSHEAR_COMMIT_CPP}
  COMMENT "Recording the git commit")

# Warnings, floating-point semantics and sanitizers for every granshear target.
add_library(granshear_flags INTERFACE)
target_compile_options(granshear_flags INTERFACE -Wall -Wextra -Wshadow -Wpedantic -Wconversion
  $<$<BOOL:${GRANSHEAR_WERROR}>:-Werror>)
# No fused multiply-adds: both engines, the list builder and LAMMPS must round a*b + c the same
# way for separations (and so forces, trajectories) to be bit-identical, whatever the target CPU.
target_compile_options(granshear_flags INTERFACE -ffp-contract=off)
# sqrt need not set errno (it never sees a negative argument): the pair loop's square root is
# then one instruction, without a branch to the library. Its result is IEEE's either way.
target_compile_options(granshear_flags INTERFACE -fno-math-errno)
if(GRANSHEAR_SANITIZE)
  target_compile_options(granshear_flags INTERFACE -fsanitize=address,undefined
    -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(granshear_flags INTERFACE -fsanitize=address,undefined)
endif()
if(GRANSHEAR_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GRANSHEAR_FUZZ needs clang: CXX=clang++-14 cmake -DGRANSHEAR_FUZZ=ON ...")
  endif()
  # The libraries get libFuzzer's coverage hooks; tests/fuzz links the fuzzer's main.
  target_compile_options(granshear_flags INTERFACE -fsanitize=fuzzer-no-link,address,undefined
    -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(granshear_flags INTERFACE -fsanitize=address,undefined)
endif()
target_include_directories(granshear_flags INTERFACE ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR})
target_link_libraries(granshear_flags INTERFACE OpenMP::OpenMP_CXX)

# One static library per folder of src/ (and reference/), linked in the folders' one direction:
# core ← engines (reference, cells) ← registry, cells ← clusters; integrate, quench, constraints, io ← observe,
# scene ← check ← protocols ← commands. A run links only what it uses.
add_library(granshear_core STATIC # core/ and the engine interface's checks (engine/)
  ${GRANSHEAR_COMMIT_CPP}
  src/core/State.cpp
  src/core/Random.cpp
  src/core/Interrupt.cpp
  src/core/StressBins.cpp
  src/core/Threads.cpp
  src/core/InstructionSet.cpp
  src/engine/Validate.cpp)
target_link_libraries(granshear_core PUBLIC granshear_flags)
add_dependencies(granshear_core granshear_git_commit)
target_compile_definitions(granshear_core PUBLIC GRANSHEAR_VERSION="${PROJECT_VERSION}")

# The two engines behind the one interface, and the registry that names them.
add_library(granshear_reference STATIC reference/ReferenceEngine.cpp)
target_link_libraries(granshear_reference PUBLIC granshear_core)
add_library(granshear_cells STATIC
  src/cells/CellGrid.cpp
  src/cells/NeighborList.cpp
  src/cells/SpatialOrder.cpp
  src/cells/CellEngine.cpp)
target_link_libraries(granshear_cells PUBLIC granshear_core)
# The list build's four-lane vectors pass only through functions that are always inlined
# (core/MinimumImage.hpp, the build's own helpers), so no such vector crosses a call, and GCC's
# note that their ABI differs without AVX does not apply.
set_source_files_properties(src/cells/NeighborList.cpp PROPERTIES COMPILE_OPTIONS -Wno-psabi)
# The cluster-pair kernel (issue 26), not yet behind the Engine interface: the one library that
# links Highway (clusters/ClusterPairs.hpp says why no other should yet).
add_library(granshear_clusters STATIC src/clusters/ClusterPairs.cpp)
target_link_libraries(granshear_clusters PUBLIC granshear_cells PRIVATE PkgConfig::HWY)
add_library(granshear_registry STATIC src/registry/EngineRegistry.cpp)
target_link_libraries(granshear_registry PUBLIC granshear_reference granshear_cells)

add_library(granshear_integrate STATIC
  src/integrate/VelocityVerlet.cpp
  src/integrate/RungeKutta4.cpp
  src/integrate/Gear5.cpp
  src/integrate/IntegratorRegistry.cpp)
target_link_libraries(granshear_integrate PUBLIC granshear_core)
# CVODE ground truth for the integrators (tests and the work–precision study only).
add_library(granshear_cvode STATIC src/integrate/CvodeReference.cpp)
target_link_libraries(granshear_cvode PUBLIC granshear_integrate SUNDIALS::cvode_shared
  SUNDIALS::nvecserial_shared SUNDIALS::sunlinsoldense_shared SUNDIALS::sunmatrixdense_shared)

add_library(granshear_quench STATIC src/quench/Placement.cpp src/quench/Minimizer.cpp)
target_link_libraries(granshear_quench PUBLIC granshear_core Eigen3::Eigen)
add_library(granshear_constraints STATIC src/constraints/LinearProfile.cpp)
target_link_libraries(granshear_constraints PUBLIC granshear_core)

add_library(granshear_io STATIC
  src/io/AtomicFile.cpp
  src/io/TextFields.cpp
  src/io/TypeRoles.cpp
  src/io/Sha256.cpp
  src/io/OutputSchema.cpp
  src/io/DataFile.cpp
  src/io/LammpsDump.cpp
  src/io/StreamedFile.cpp
  src/io/Checkpoint.cpp
  src/io/RunDirectory.cpp)
target_link_libraries(granshear_io PUBLIC granshear_core OpenSSL::Crypto PkgConfig::XXHASH)

add_library(granshear_observe STATIC
  src/observe/PackingDiagnostics.cpp
  src/observe/Stress.cpp
  src/observe/BlockAverage.cpp
  src/observe/RunSummary.cpp
  src/observe/RunSampler.cpp)
target_link_libraries(granshear_observe PUBLIC granshear_io nlohmann_json::nlohmann_json)

add_library(granshear_scene STATIC src/scene/Scene.cpp src/scene/SceneSchema.cpp)
target_link_libraries(granshear_scene PUBLIC granshear_io tomlplusplus::tomlplusplus)

add_library(granshear_check STATIC
  src/check/Check.cpp
  src/check/FramePairs.cpp
  src/check/WrongModels.cpp
  src/check/CheckInput.cpp)
target_link_libraries(granshear_check PUBLIC granshear_registry granshear_scene Eigen3::Eigen
  nlohmann_json::nlohmann_json)

# The run protocols: prepare a packing, plan and shear a run, the check command's test states.
add_library(granshear_protocols STATIC
  src/protocols/Preparation.cpp
  src/protocols/RunPlan.cpp
  src/protocols/StopCriterion.cpp
  src/protocols/RunCheckpoint.cpp
  src/protocols/RunHealth.cpp
  src/protocols/ShearRun.cpp
  src/protocols/SummaryWriter.cpp
  src/protocols/TestState.cpp)
target_link_libraries(granshear_protocols PUBLIC granshear_check granshear_integrate
  granshear_quench granshear_constraints granshear_observe)

# The forces and check commands, shared by the command line and the Python package.
add_library(granshear_commands STATIC src/app/Commands.cpp)
target_link_libraries(granshear_commands PUBLIC granshear_protocols)

add_executable(granshear src/app/main.cpp src/app/Demo.cpp)
target_link_libraries(granshear PRIVATE granshear_commands CLI11::CLI11)

# The Python package: the compiled core (granshear._core) and the pure-Python modules beside it,
# laid out in build/python/granshear (PYTHONPATH=build/python) and installed by cmake --install
# into <prefix>/${GRANSHEAR_PYTHON_DIR}.
if(GRANSHEAR_PYTHON)
  set(GRANSHEAR_PYTHON_DIR lib/python3/dist-packages CACHE PATH
      "where cmake --install puts the package, under the prefix")
  pybind11_add_module(granshear_python MODULE NO_EXTRAS src/python/core.cpp) # no LTO: the engines are built without
  target_link_libraries(granshear_python PRIVATE granshear_commands)
  set_target_properties(granshear_python PROPERTIES OUTPUT_NAME _core
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/granshear)
  # The pure-Python modules and subpackages are linked, not copied, into build/python: an edit
  # shows at once, and a subpackage's new files too (a new top-level module needs a configure).
  file(GLOB granshear_py LIST_DIRECTORIES true CONFIGURE_DEPENDS
    ${CMAKE_SOURCE_DIR}/src/python/granshear/*)
  list(FILTER granshear_py EXCLUDE REGEX "/__pycache__$")
  file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/python/granshear)
  foreach(f ${granshear_py})
    get_filename_component(name ${f} NAME)
    file(CREATE_LINK ${f} ${CMAKE_BINARY_DIR}/python/granshear/${name} SYMBOLIC)
    if(IS_DIRECTORY ${f})
      install(DIRECTORY ${f} DESTINATION ${GRANSHEAR_PYTHON_DIR}/granshear
        PATTERN __pycache__ EXCLUDE)
    else()
      install(FILES ${f} DESTINATION ${GRANSHEAR_PYTHON_DIR}/granshear)
    endif()
  endforeach()
  install(TARGETS granshear_python LIBRARY DESTINATION ${GRANSHEAR_PYTHON_DIR}/granshear)
endif()
install(TARGETS granshear RUNTIME DESTINATION bin)

if(GRANSHEAR_BENCHMARKS)
  add_executable(granshear_bench validation/benchmark/bench_engines.cpp)
  target_link_libraries(granshear_bench PRIVATE granshear_registry granshear_integrate granshear_quench)
  # The cluster-pair kernel against the cell engine's forces (issue 26 §1).
  add_executable(granshear_bench_clusters validation/benchmark/bench_cluster_pairs.cpp)
  target_link_libraries(granshear_bench_clusters PRIVATE granshear_clusters granshear_registry
    granshear_quench PkgConfig::HWY)
  # STREAM-like triad: the memory bandwidth at 1 and 2 threads beside validation/lammps/speed.py's
  # table (built only where the compiler has OpenMP).
  find_package(OpenMP COMPONENTS CXX)
  if(OpenMP_CXX_FOUND)
    add_executable(granshear_triad validation/benchmark/triad.cpp)
    target_link_libraries(granshear_triad PRIVATE granshear_flags OpenMP::OpenMP_CXX)
  else()
    message(STATUS "No OpenMP: granshear_triad (validation/benchmark/triad.cpp) is not built")
  endif()
endif()

if(GRANSHEAR_FUZZ)
  add_subdirectory(tests/fuzz)
else()
  enable_testing()
  add_subdirectory(tests)
endif()

# Integrator study (issue 4): work–precision against CVODE and stability limits.
add_executable(granshear_study_integrators validation/work_precision/study_integrators.cpp)
target_link_libraries(granshear_study_integrators PRIVATE granshear_cvode granshear_protocols)
