cmake_minimum_required(VERSION 3.18)
project(locoman CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O2")
add_compile_options(-Wall -Wextra -Wpedantic -Wno-unused-parameter)
# Every Eigen matrix starts at zero: `std::array<Vec3, N> a{}` and `Vec3 v;` are
# otherwise uninitialised, and a value read before it is written would make a
# run depend on stack garbage (replay must be bit-exact). One rule for every
# target, so no translation unit disagrees about Eigen's constructors.
add_compile_definitions(EIGEN_INITIALIZE_MATRICES_BY_ZERO)

option(LOCOMAN_SANITIZE "Build with AddressSanitizer + UBSan" OFF)
# libFuzzer targets (tests/fuzz/*_fuzz.cpp, clang only): everything is built
# with coverage instrumentation + ASan + UBSan; `make fuzz` drives it in build-fuzz/.
option(LOCOMAN_FUZZ "Build the libFuzzer targets (clang) instead of the tests" OFF)
if(LOCOMAN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LOCOMAN_FUZZ needs clang++ (cmake -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  option(LOCOMAN_FUZZ_ASAN "Fuzz targets with AddressSanitizer (besides UBSan)" ON)
  set(fuzz_sanitizers undefined)
  if(LOCOMAN_FUZZ_ASAN)
    set(fuzz_sanitizers address,undefined)
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,${fuzz_sanitizers} -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=${fuzz_sanitizers})
endif()
if(LOCOMAN_SANITIZE)
  # -O1 and line tables only (-g1): what ASan needs for its reports (function,
  # file, line), at less than half the compile time of -O2 -g with gcc under
  # ASan + UBSan (mission_controller.cpp: 15.9 s against 35.6 s of CPU).
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -g1 -DNDEBUG")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(EIGEN REQUIRED IMPORTED_TARGET eigen3)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(YAMLCPP REQUIRED IMPORTED_TARGET yaml-cpp)
# Tests and benchmarks need GoogleTest and Google Benchmark, which running a
# mission does not (`make run` installs only the run's packages): ON requires
# them, auto builds them where both are installed, OFF leaves them out.
set(LOCOMAN_TESTS auto CACHE STRING "Build the tests and benchmarks: ON, OFF or auto")
set_property(CACHE LOCOMAN_TESTS PROPERTY STRINGS ON OFF auto)
if(LOCOMAN_TESTS STREQUAL "ON")
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  set(LOCOMAN_BUILD_TESTS ON)
elseif(LOCOMAN_TESTS STREQUAL "auto")
  find_package(GTest QUIET)
  find_package(benchmark QUIET)
  if(GTest_FOUND AND benchmark_FOUND)
    set(LOCOMAN_BUILD_TESTS ON)
  else()
    message(STATUS "locoman: GoogleTest or Google Benchmark not found: no tests or benchmarks (make test installs them)")
    set(LOCOMAN_BUILD_TESTS OFF)
  endif()
else()
  set(LOCOMAN_BUILD_TESTS OFF)
endif()
find_library(ALGLIB_LIB alglib REQUIRED)
find_path(ALGLIB_INCLUDE_DIR ap.h PATHS /usr/include/libalglib REQUIRED)
find_package(Threads REQUIRED)
add_library(locoman_alglib INTERFACE)
target_include_directories(locoman_alglib SYSTEM INTERFACE ${ALGLIB_INCLUDE_DIR})
target_link_libraries(locoman_alglib INTERFACE ${ALGLIB_LIB})

# Precompiled headers for the test programs: gtest, Eigen/Dense (core/types.hpp
# brings it into almost every file) and the standard headers most files
# include take about 1.5-3 s of gcc's front end per file; the test programs
# share one, made by the first of them. (For a library of a few files a header
# of its own costs about as much as it saves: 5.5 s to make, 0.6-0.9 s saved a file.)
option(LOCOMAN_NO_PCH "Build the tests without precompiled headers" OFF)
set(LOCOMAN_TEST_PCH <gtest/gtest.h> <Eigen/Dense> <array> <cstdint> <memory> <string> <vector>)

# --- Core modules: one static library per folder under src/, in layer order.
# A module may only depend on modules listed before it (lower layers).
function(locoman_module name)
  cmake_parse_arguments(M "" "" "DEPS;EXTERNAL" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${name}/*.cpp)
  if(srcs)
    add_library(locoman_${name} STATIC ${srcs})
    target_include_directories(locoman_${name} PUBLIC ${CMAKE_SOURCE_DIR}/include)
    target_link_libraries(locoman_${name} PUBLIC ${M_DEPS} ${M_EXTERNAL} PkgConfig::EIGEN)
  else()
    add_library(locoman_${name} INTERFACE)
    target_include_directories(locoman_${name} INTERFACE ${CMAKE_SOURCE_DIR}/include)
    target_link_libraries(locoman_${name} INTERFACE ${M_DEPS} ${M_EXTERNAL} PkgConfig::EIGEN)
  endif()
endfunction()

locoman_module(core)
locoman_module(config     DEPS locoman_core EXTERNAL PkgConfig::YAMLCPP)
locoman_module(model      DEPS locoman_config)
locoman_module(can        DEPS locoman_core)
locoman_module(arm        DEPS locoman_can locoman_config)
locoman_module(qp         DEPS locoman_core EXTERNAL PkgConfig::IPOPT locoman_alglib)
locoman_module(mpc        DEPS locoman_qp locoman_model)
locoman_module(planner    DEPS locoman_qp locoman_model)
locoman_module(pose       DEPS locoman_model EXTERNAL PkgConfig::IPOPT)
locoman_module(locomotion DEPS locoman_mpc locoman_model)
# The state estimator ranks with locomotion: core, config and model only.
locoman_module(estimation DEPS locoman_model)
locoman_module(mission    DEPS locoman_locomotion locoman_planner locoman_pose locoman_arm)
locoman_module(runtime    DEPS locoman_mission locoman_planner locoman_pose locoman_arm locoman_locomotion locoman_estimation)
locoman_module(manipulation DEPS locoman_runtime)
locoman_module(replay     DEPS locoman_manipulation locoman_runtime)
locoman_module(campaign   DEPS locoman_config)
# The run log's build id: the commit at configure time (no clock, so two builds of one commit agree).
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
  OUTPUT_VARIABLE LOCOMAN_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT LOCOMAN_GIT_COMMIT)
  set(LOCOMAN_GIT_COMMIT unknown)
endif()
target_compile_definitions(locoman_replay PRIVATE LOCOMAN_GIT_COMMIT="${LOCOMAN_GIT_COMMIT}")

add_library(locoman_all INTERFACE)
target_link_libraries(locoman_all INTERFACE locoman_replay locoman_manipulation locoman_runtime locoman_mission
  locoman_locomotion locoman_estimation locoman_pose locoman_planner locoman_mpc locoman_qp locoman_arm
  locoman_can locoman_model locoman_config locoman_core locoman_campaign)

# --- Simulator (ODE plant, simulated motor, sim IO backend): beside the core.
# sim/sensors/: the sensor and perception models (what the robot would measure, from the truth).
file(GLOB sim_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/sim/*.cpp ${CMAKE_SOURCE_DIR}/sim/sensors/*.cpp)
if(sim_srcs)
  add_library(locoman_sim STATIC ${sim_srcs})
  target_include_directories(locoman_sim PUBLIC ${CMAKE_SOURCE_DIR})
  target_link_libraries(locoman_sim PUBLIC locoman_all PkgConfig::ODE)
else()
  add_library(locoman_sim INTERFACE)
  target_include_directories(locoman_sim INTERFACE ${CMAKE_SOURCE_DIR})
  target_link_libraries(locoman_sim INTERFACE locoman_all PkgConfig::ODE)
endif()

# --- Hardware-in-the-loop IO (SocketCAN arm + sim body).
file(GLOB hil_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/hil/*.cpp)
if(hil_srcs)
  add_library(locoman_hil STATIC ${hil_srcs})
  target_link_libraries(locoman_hil PUBLIC locoman_sim)
else()
  add_library(locoman_hil INTERFACE)
  target_link_libraries(locoman_hil INTERFACE locoman_sim)
endif()

# LD_PRELOAD shim letting Debian's linux.uml 6.1 boot on hosts with a larger
# XSAVE area (AMX); loaded only by hil/run-vcan-tests.sh, never sanitized
# (ASan must come first in a process, and UML is not ours).
add_library(uml_xstate_shim MODULE ${CMAKE_SOURCE_DIR}/hil/uml/xstate_shim.cpp)
target_compile_options(uml_xstate_shim PRIVATE -fno-sanitize=all)
target_link_options(uml_xstate_shim PRIVATE -fno-sanitize=all)
target_link_libraries(uml_xstate_shim PRIVATE ${CMAKE_DL_LIBS})

# --- The command-line program.
file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/cli/*.cpp)
add_executable(locoman ${cli_srcs})
target_link_libraries(locoman PRIVATE locoman_hil)
# The viewer page (src/cli/viewer/) is embedded into the program at build time.
set(viewer_dir ${CMAKE_SOURCE_DIR}/src/cli/viewer)
set(viewer_header ${CMAKE_BINARY_DIR}/generated/viewer_assets.hpp)
add_custom_command(OUTPUT ${viewer_header}
  COMMAND ${CMAKE_COMMAND} -DDIR=${viewer_dir} -DOUT=${viewer_header} -P ${viewer_dir}/embed.cmake
  DEPENDS ${viewer_dir}/viewer.html ${viewer_dir}/viewer.css ${viewer_dir}/viewer.js ${viewer_dir}/embed.cmake
  COMMENT "Embedding the viewer page")
target_sources(locoman PRIVATE ${viewer_header})
# The campaign report's plot script (matplotlib) is embedded the same way.
set(campaign_plots_header ${CMAKE_BINARY_DIR}/generated/campaign_plots_script.hpp)
add_custom_command(OUTPUT ${campaign_plots_header}
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_SOURCE_DIR}/src/cli/campaign_plots.py -DOUT=${campaign_plots_header}
          -DNAME=k_campaign_plots -P ${CMAKE_SOURCE_DIR}/src/cli/embed_text.cmake
  DEPENDS ${CMAKE_SOURCE_DIR}/src/cli/campaign_plots.py ${CMAKE_SOURCE_DIR}/src/cli/embed_text.cmake
  COMMENT "Embedding the campaign plot script")
target_sources(locoman PRIVATE ${campaign_plots_header})
target_include_directories(locoman PRIVATE ${CMAKE_BINARY_DIR}/generated)
# Line editing and history for `locoman replay` on a terminal (libedit, BSD licence; optional).
find_path(LIBEDIT_INCLUDE_DIR editline/readline.h)
find_library(LIBEDIT_LIB edit)
if(LIBEDIT_INCLUDE_DIR AND LIBEDIT_LIB)
  target_include_directories(locoman SYSTEM PRIVATE ${LIBEDIT_INCLUDE_DIR})
  target_link_libraries(locoman PRIVATE ${LIBEDIT_LIB})
  target_compile_definitions(locoman PRIVATE LOCOMAN_HAVE_LIBEDIT=1)
endif()

# --- Fuzz targets: tests/fuzz/<name>_fuzz.cpp -> fuzz_<name>; `fuzz_all` builds them.
if(LOCOMAN_FUZZ)
  file(GLOB fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/fuzz/*_fuzz.cpp)
  add_custom_target(fuzz_all)
  foreach(f ${fuzz_srcs})
    get_filename_component(fname ${f} NAME_WE)
    string(REGEX REPLACE "_fuzz$" "" fname ${fname})
    # Each target links the modules its own includes name ("locoman/<module>/...")
    # and compiles the simulator files it includes ("sim/<file>.hpp"), so the
    # instrumented build compiles only what some fuzz target reaches (no ODE
    # plant, no hil, no program).
    file(STRINGS ${f} fuzz_includes REGEX "^#include \"(locoman/[a-z_]+|sim)/")
    set(fuzz_libs locoman_core)
    set(fuzz_sim_srcs "")
    foreach(line ${fuzz_includes})
      if(line MATCHES "^#include \"locoman/([a-z_]+)/")
        list(APPEND fuzz_libs locoman_${CMAKE_MATCH_1})
      elseif(line MATCHES "^#include \"sim/([a-z_]+)\\.hpp\"")
        list(APPEND fuzz_sim_srcs ${CMAKE_SOURCE_DIR}/sim/${CMAKE_MATCH_1}.cpp)
      endif()
    endforeach()
    list(REMOVE_DUPLICATES fuzz_libs)
    add_executable(fuzz_${fname} ${f} ${fuzz_sim_srcs})
    target_include_directories(fuzz_${fname} PRIVATE ${CMAKE_SOURCE_DIR}/tests/fuzz ${CMAKE_SOURCE_DIR})
    target_link_libraries(fuzz_${fname} PRIVATE ${fuzz_libs})
    target_link_options(fuzz_${fname} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz_all fuzz_${fname})
  endforeach()
  return()  # no tests, benchmarks or program in the fuzz build
endif()
if(NOT LOCOMAN_BUILD_TESTS)
  return()
endif()

# --- Tests: one program per folder (tests/unit -> unit_tests, tests/integration
# -> integration_tests), so the static libraries are linked twice, not once per
# test file. ctest still lists one test per file (its name, its label, its
# timeout): the file's test suites as a --gtest_filter on its folder's program,
# so `ctest -R mission_run_test` runs what it always ran, and a suite's shared
# set-up (SetUpTestSuite) runs once per file as before. A suite name may be used
# by one file only (checked below), so no test runs twice or under two names.
enable_testing()
# Every test's temporary files (std::filesystem::temp_directory_path, Python's
# tempfile, the runs they start) go under this build folder: two builds' suites
# (build/ and build-san/) can run at once without sharing output folders.
set(LOCOMAN_TEST_TMPDIR ${CMAKE_BINARY_DIR}/test-tmp)
file(MAKE_DIRECTORY ${LOCOMAN_TEST_TMPDIR})
set(LOCOMAN_SLOW_TESTS walk_test plant_snapshot_test)
# Programs of their own: sim_alloc_test replaces malloc for its whole process.
set(LOCOMAN_STANDALONE_TESTS sim_alloc_test)

function(locoman_test_program target)
  add_executable(${target} ${ARGN})
  target_include_directories(${target} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(${target} PRIVATE locoman_hil GTest::gtest GTest::gtest_main)
  if(NOT LOCOMAN_NO_PCH)
    get_property(pch_from GLOBAL PROPERTY LOCOMAN_TEST_PCH_FROM)
    if(NOT pch_from)
      set_property(GLOBAL PROPERTY LOCOMAN_TEST_PCH_FROM ${target})
      target_precompile_headers(${target} PRIVATE ${LOCOMAN_TEST_PCH})
    else()
      target_precompile_headers(${target} REUSE_FROM ${pch_from})
    endif()
  endif()
  # Tests of the program itself run the binary of this build.
  target_compile_definitions(${target} PRIVATE LOCOMAN_BINARY="$<TARGET_FILE:locoman>")
  add_dependencies(${target} locoman)
endfunction()

function(locoman_add_file_test tname kind program filter)
  add_test(NAME ${tname} COMMAND ${program} ${filter} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(${tname} PROPERTIES ENVIRONMENT "TMPDIR=${LOCOMAN_TEST_TMPDIR}")
  # Whole-walk runs, labelled slow: `ctest -LE slow` leaves them out.
  if(tname IN_LIST LOCOMAN_SLOW_TESTS)
    set_tests_properties(${tname} PROPERTIES LABELS "${kind};slow" TIMEOUT 900)
  else()
    set_tests_properties(${tname} PROPERTIES LABELS ${kind} TIMEOUT 900)
  endif()
endfunction()

set(suite_owners "")
foreach(kind unit integration)
  file(GLOB kind_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${kind}/*_test.cpp)
  set(program_srcs "")
  foreach(t ${kind_srcs})
    get_filename_component(tname ${t} NAME_WE)
    if(tname IN_LIST LOCOMAN_STANDALONE_TESTS)
      locoman_test_program(${tname} ${t} ${CMAKE_SOURCE_DIR}/tests/support/alloc_counter.cpp)
      locoman_add_file_test(${tname} ${kind} ${tname} "")
      continue()
    endif()
    list(APPEND program_srcs ${t})
    # The file's suites: TEST(Suite, ...), TEST_F, TEST_P (Prefix/Suite.Name/0), TYPED_TEST (Suite/0.Name).
    file(STRINGS ${t} test_lines REGEX "^[ \t]*(TEST|TEST_F|TEST_P|TYPED_TEST|TYPED_TEST_P)\\([ \t]*[A-Za-z0-9_]+")
    set(filter "")
    set(file_suites "")
    foreach(line ${test_lines})
      # (a line with a ';' arrives in pieces: only the piece with the macro counts)
      if(NOT line MATCHES "^[ \t]*(TEST|TEST_F|TEST_P|TYPED_TEST|TYPED_TEST_P)\\([ \t]*([A-Za-z0-9_]+)")
        continue()
      endif()
      set(suite ${CMAKE_MATCH_2})
      if(suite IN_LIST file_suites)
        continue()
      endif()
      list(APPEND file_suites ${suite})
      foreach(owner ${suite_owners})
        if(owner MATCHES "^${suite}=(.*)$")
          message(FATAL_ERROR "test suite ${suite} is used by ${CMAKE_MATCH_1} and ${tname}: "
                              "give each test file suites of its own (its ctest entry filters by suite)")
        endif()
      endforeach()
      list(APPEND suite_owners "${suite}=${tname}")
      string(APPEND filter "${suite}.*:*/${suite}.*:${suite}/*:")
    endforeach()
    if(NOT file_suites)
      message(FATAL_ERROR "${t}: no TEST, TEST_F or TEST_P found at the start of a line")
    endif()
    locoman_add_file_test(${tname} ${kind} ${kind}_tests "--gtest_filter=${filter}")
  endforeach()
  locoman_test_program(${kind}_tests ${program_srcs} ${CMAKE_SOURCE_DIR}/tests/support/alloc_counter.cpp)
endforeach()

# Each test of unit_tests / integration_tests is run by exactly one ctest entry above.
add_test(NAME test_filters_test
  COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/make/check-test-filters.py ${CMAKE_BINARY_DIR})
set_tests_properties(test_filters_test PROPERTIES LABELS unit TIMEOUT 300)

# The viewer page in headless Chromium (a script: it drives locoman and chromium, decodes the screenshots).
add_test(NAME viewer_test
  COMMAND python3 ${CMAKE_SOURCE_DIR}/tests/integration/viewer_test.py $<TARGET_FILE:locoman> ${CMAKE_BINARY_DIR}/viewer_test
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(viewer_test PROPERTIES LABELS integration TIMEOUT 900 ENVIRONMENT "TMPDIR=${LOCOMAN_TEST_TMPDIR}")

# The paper's cheapest claims (issue 9, criteria of issue 20): E1, E2 at 5, 6 and 8 kg with both controllers,
# E3 at every lift time with both variants, E5 at the shipped door and at 1.5x with three controllers (each experiment's
# quick_points); each verdict must be the one config/missions/experiments/plan.yaml records.
add_test(NAME experiment_claims_test
  COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/experiments/run_experiments.py --binary $<TARGET_FILE:locoman>
          --quick --only E1,E2,E3,E5 --check --no-plots --jobs 2 --out ${CMAKE_BINARY_DIR}/experiment_claims
          --doc ${CMAKE_BINARY_DIR}/experiment_claims/results.md
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(experiment_claims_test PROPERTIES LABELS integration TIMEOUT 900
                     ENVIRONMENT "TMPDIR=${LOCOMAN_TEST_TMPDIR}")
# The verdicts of those criteria on hand-built run results (no runs).
add_test(NAME experiment_verdicts_test
  COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/experiments/verdicts_test.py
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(experiment_verdicts_test PROPERTIES LABELS unit TIMEOUT 60)

# SocketCAN tests need a real kernel vcan; run by hil/run-vcan-tests.sh, not by ctest.
file(GLOB hil_test_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/hil/*_test.cpp)
foreach(t ${hil_test_srcs})
  get_filename_component(tname ${t} NAME_WE)
  add_executable(${tname} ${t})
  target_include_directories(${tname} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(${tname} PRIVATE locoman_hil GTest::gtest GTest::gtest_main)
endforeach()

# --- Benchmarks (not in the sanitizer build: nothing there measures speed).
if(NOT LOCOMAN_SANITIZE)
  file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/bench/*.cpp)
endif()
if(bench_srcs)
  add_executable(locoman-bench ${bench_srcs})
  target_link_libraries(locoman-bench PRIVATE locoman_hil benchmark::benchmark benchmark::benchmark_main)
  target_include_directories(locoman-bench PRIVATE ${CMAKE_SOURCE_DIR}/tests)
endif()
