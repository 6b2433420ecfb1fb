find_package(Catch2 2 QUIET)
if(NOT Catch2_FOUND)
  message(FATAL_ERROR "sins: the unit tests need Catch2 2.x, which was not found (Debian: apt-get install "
          "catch2; or point Catch2_DIR at its CMake package). To configure without the tests (e.g. only to "
          "install the headers): -DSINS_BUILD_TESTS=OFF or -DBUILD_TESTING=OFF.")
endif()
include(Catch)

# Build flags of our test binaries: the sanitizers when SINS_SANITIZE, else -O2. The sanitizer
# build carries line tables only (-g1, after the build type's -g: the last level wins), enough for
# the reports' file:line stacks; full debug info made its compile ≈ 1.5× as long.
add_library(sins_test_flags INTERFACE)
if(SINS_SANITIZE)
  target_compile_options(sins_test_flags INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=all
                         -fno-omit-frame-pointer -O1 -g1)
  target_link_options(sins_test_flags INTERFACE -fsanitize=address,undefined)
  target_compile_definitions(sins_test_flags INTERFACE SINS_TEST_SANITIZED)  # smaller Monte Carlo runs
else()
  target_compile_options(sins_test_flags INTERFACE -O2 -fno-math-errno)
endif()

# Catch2's implementation is third-party code, compiled without our -Werror (GCC 12 at -O1 raises
# false -Wmaybe-uninitialized inside libstdc++'s <regex> that Catch2 includes), once per build
# (catch_impl.cpp, one object linked into both test executables, each with its own small main:
# catch_main.cpp, lane_main.cpp), and at -O0 -g0 without the sanitizers: it is not code under test,
# it runs for microseconds, and uninstrumented objects link into an ASan executable as system
# libraries do. Measured with GCC 12: 11.7 s of CPU against 26.8 s at -O2 and 56 s under ASan -O1.
add_library(sins_catch_impl OBJECT cpp/catch_impl.cpp)
add_library(sins_catch_main OBJECT cpp/catch_main.cpp)
foreach(_lib sins_catch_impl sins_catch_main)
  target_link_libraries(${_lib} PRIVATE Catch2::Catch2)
  target_compile_options(${_lib} PRIVATE -O0 -g0)
endforeach()

# Two executables hold every tests/cpp/<group>/test_<header>.cpp (groups mirror include/sins/):
# sins_lane_tests the files that test the Monte Carlo's SIMD-lane paths against its scalar kernel
# (each compiles the lane kernel for its AVX2 and AVX-512 targets, the costliest code to build),
# sins_tests all others, built with SINS_NO_LANES (their Monte Carlo runs the scalar kernel, which
# the lane paths equal bit for bit). Two executables, so that no inline function is compiled both
# with and without the lanes in one program.
file(GLOB SINS_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/*/test_*.cpp)
set(SINS_LANE_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cpp/analysis/test_monte_carlo_lanes.cpp
                           ${CMAKE_CURRENT_SOURCE_DIR}/cpp/analysis/test_pad_alignment.cpp)
list(REMOVE_ITEM SINS_TEST_SOURCES ${SINS_LANE_TEST_SOURCES})
add_executable(sins_tests $<TARGET_OBJECTS:sins_catch_impl> $<TARGET_OBJECTS:sins_catch_main> ${SINS_TEST_SOURCES})
target_compile_definitions(sins_tests PRIVATE SINS_NO_LANES)
# SINS_UNITY_TESTS (scripts/test.sh sets it): the test files of sins_tests compiled as three unity
# TUs grouped by the templates they share — the filter's (flight/test_error_state_filter and the
# aided analysis), the other analysis tests' (covariance, Monte Carlo, replay), the rest (flight,
# imu, truth) — and the two of sins_lane_tests as one, so that Eigen, the mechanization, the filter
# and the Monte Carlo kernels are instantiated and optimised once per group instead of once per
# file, and the two heavy groups build side by side on two cores (file order in batches of 14 put
# both in one TU of 267–354 s, the build's long pole). Off by default: editing one test file then
# recompiles one file, not a group (docs/architecture.md, "CI time").
if(SINS_UNITY_TESTS)
  set_target_properties(sins_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
  foreach(_src IN LISTS SINS_TEST_SOURCES)
    if(_src MATCHES "/(flight/test_error_state_filter|analysis/test_aided_[a-z_]+|analysis/test_gnss_simulation)\\.cpp$")
      set(_group filter)
    elseif(_src MATCHES "/analysis/test_closed_loop\\.cpp$")
      set(_group core)  # the launch vehicle's templates are the core group's (and it is the lightest)
    elseif(_src MATCHES "/analysis/test_triad_calibration\\.cpp$")
      set(_group core)  # 12×12 fixed-size Eigen only: the lightest group, not the analysis kernels'
    elseif(_src MATCHES "/(analysis/test_[a-z_]+|flight/test_earth_frames|flight/test_float_flight)\\.cpp$")
      set(_group analysis)
    else()
      set(_group core)
    endif()
    set_source_files_properties(${_src} PROPERTIES UNITY_GROUP ${_group})
  endforeach()
endif()
# sins_lane_tests has its own main (cpp/lane_main.cpp: the --isa option, isa_selection.hpp),
# third-party code like Catch2's main, so also without -Werror.
add_library(sins_lane_main OBJECT cpp/lane_main.cpp)
target_link_libraries(sins_lane_main PRIVATE sins::sins Catch2::Catch2 sins_test_flags)
add_executable(sins_lane_tests $<TARGET_OBJECTS:sins_catch_impl> $<TARGET_OBJECTS:sins_lane_main> ${SINS_LANE_TEST_SOURCES})
if(SINS_UNITY_TESTS)
  set_target_properties(sins_lane_tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE BATCH UNITY_BUILD_BATCH_SIZE 0)
endif()
foreach(exe sins_tests sins_lane_tests)
  target_link_libraries(${exe} PRIVATE sins::sins sins_warnings sins_test_flags Catch2::Catch2 Threads::Threads)
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp)
endforeach()
# SINS_TEST_CACHE: where the test processes of one ctest run share the default launch scenario
# (tests/cpp/launch_vehicle_fixture.hpp: computed by the first process that needs it, 5.4 s each
# under ASan otherwise); emptied by every build of the executables, so never older than the code.
set(_cache ${CMAKE_CURRENT_BINARY_DIR}/fixture_cache)
foreach(exe sins_tests sins_lane_tests)
  add_custom_command(TARGET ${exe} POST_BUILD COMMAND ${CMAKE_COMMAND} -E rm -rf ${_cache}
                     COMMAND ${CMAKE_COMMAND} -E make_directory ${_cache})
endforeach()
# --warn NoTests: an entry whose name matches no case fails (exit 2) instead of passing with
# "No tests ran" (a ';' in a case name split it into two such entries).
catch_discover_tests(sins_tests TEST_PREFIX "cpp:" EXTRA_ARGS --order decl --warn NoTests
                     PROPERTIES ENVIRONMENT SINS_TEST_CACHE=${_cache})
# The lane tests: the cases tagged [isa_path] (scalar kernel vs one lane path, bit for bit) once
# per path, cpp:avx2:<case> and cpp:avx512:<case>, each a `--isa <path>` run that exits with 77
# (SKIP_RETURN_CODE: ctest prints "***Skipped" and counts it) when the CPU lacks the path, so a
# missing path is one visible skip per case, never a pass; the other cases once, as cpp:<case>.
catch_discover_tests(sins_lane_tests TEST_SPEC "~[isa_path]" TEST_PREFIX "cpp:" EXTRA_ARGS --order decl --warn NoTests
                     PROPERTIES ENVIRONMENT SINS_TEST_CACHE=${_cache})
foreach(_isa avx2 avx512)
  catch_discover_tests(sins_lane_tests TEST_SPEC "[isa_path]" TEST_PREFIX "cpp:${_isa}:"
                       EXTRA_ARGS --order decl --warn NoTests --isa ${_isa}
                       PROPERTIES SKIP_RETURN_CODE 77 ENVIRONMENT SINS_TEST_CACHE=${_cache})
endforeach()

# Consumer test: install the package into a scratch prefix and build examples/cpp against it
# through find_package(sins).
if(NOT SINS_SANITIZE)
  set(_prefix ${CMAKE_BINARY_DIR}/install-test/prefix)
  add_test(NAME install:consumer
    COMMAND ${CMAKE_COMMAND}
      -DSINS_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DSINS_BINARY_DIR=${CMAKE_BINARY_DIR}
      -DPREFIX=${_prefix} -DWORK=${CMAKE_BINARY_DIR}/install-test
      -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.cmake)
endif()

# The README's install recipe, exactly as written, on a fresh copy of the repository and without
# Catch2 in that configure; then a consumer made of the README's CMake snippet.
if(NOT SINS_SANITIZE)
  find_program(SINS_GIT git)
  find_program(SINS_BASH bash)
  if(SINS_GIT AND SINS_BASH AND EXISTS ${PROJECT_SOURCE_DIR}/.git)
    add_test(NAME install:recipe
      COMMAND ${CMAKE_COMMAND} -DSINS_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK=${CMAKE_BINARY_DIR}/install-recipe
        -DCXX=${CMAKE_CXX_COMPILER} -P ${CMAKE_CURRENT_SOURCE_DIR}/install_recipe.cmake)
    set_tests_properties(install:recipe PROPERTIES TIMEOUT 900)
  endif()
endif()

# A missing dependency stops the configure with one message naming the package and the way out.
set(_fresh "")
if(CMAKE_VERSION VERSION_GREATER_EQUAL 3.24)
  set(_fresh --fresh)  # no cache left over from an earlier run
endif()
foreach(_case "Catch2;the unit tests need Catch2 2.x;" "Eigen3;needs Eigen 3.4;-DSINS_BUILD_TESTS=OFF"
              "pybind11;the Python module needs pybind11;-DSINS_BUILD_TESTS=OFF;-DSINS_BUILD_PYTHON=ON")
  list(GET _case 0 _pkg)
  list(GET _case 1 _msg)
  list(SUBLIST _case 2 -1 _extra)
  if(_pkg STREQUAL "pybind11" AND NOT SINS_BUILD_PYTHON AND NOT Python_EXECUTABLE)
    continue()  # with a Python given (CI's release build, which leaves the module to pip), still checked
  endif()
  add_test(NAME cmake:missing_${_pkg}_is_named
    COMMAND ${CMAKE_COMMAND} ${_fresh} -S ${PROJECT_SOURCE_DIR} -B ${CMAKE_BINARY_DIR}/missing-${_pkg} -G ${CMAKE_GENERATOR}
      -DCMAKE_DISABLE_FIND_PACKAGE_${_pkg}=ON -DPython_EXECUTABLE=${Python_EXECUTABLE} ${_extra})
  set_tests_properties(cmake:missing_${_pkg}_is_named PROPERTIES PASS_REGULAR_EXPRESSION "${_msg}")
endforeach()

# pytest through ctest, against the module built in this tree (SINS_BUILD_PYTHON=ON).
if(SINS_BUILD_PYTHON AND NOT SINS_SANITIZE)
  add_test(NAME python:pytest
    COMMAND ${Python_EXECUTABLE} -m pytest -q ${CMAKE_CURRENT_SOURCE_DIR}/python
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(python:pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;MPLBACKEND=Agg")
endif()

# The no-heap proof (EIGEN_RUNTIME_NO_MALLOC + counting operator new) in its own executable; a
# property of the optimised build, so not repeated in the sanitizer build (whose step code the
# unit tests run under ASan + UBSan anyway).
if(NOT SINS_SANITIZE)
  add_executable(sins_no_malloc nomalloc/test_no_malloc.cpp)
  target_link_libraries(sins_no_malloc PRIVATE sins::sins sins_warnings Threads::Threads)
  # -O0, not the tests' -O2: the optimiser may only remove allocations ([expr.new] lets it elide a
  # new/delete pair), so the less it optimises the more the count sees; and it is the one build of
  # the lane kernels without optimisation, where their helpers are called instead of inlined (an
  # AVX2 helper compiled for the generic target crashed there: imu/random_lanes.hpp's to_double).
  # It compiles in the CPU of -O1 (GCC 12: 97.6 s against 99 s) and runs in 1.8 s.
  target_compile_options(sins_no_malloc PRIVATE -O0 -fno-math-errno)
  add_test(NAME cpp:no_malloc_in_step COMMAND sins_no_malloc)
endif()

# -ffast-math must be refused at compile time (include/sins/flight/config.hpp).
get_target_property(_eigen_inc Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
add_test(NAME cpp:fast_math_is_refused
  COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -ffast-math -fsyntax-only -I${PROJECT_SOURCE_DIR}/include
          "-I$<JOIN:${_eigen_inc},;-I>" ${CMAKE_CURRENT_SOURCE_DIR}/fastmath/refuse_fast_math.cpp)
set_tests_properties(cpp:fast_math_is_refused PROPERTIES WILL_FAIL TRUE)
# And the same file without -ffast-math compiles, so the failure above is the #error itself.
add_test(NAME cpp:fast_math_control_compiles
  COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -fsyntax-only -I${PROJECT_SOURCE_DIR}/include
          "-I$<JOIN:${_eigen_inc},;-I>" ${CMAKE_CURRENT_SOURCE_DIR}/fastmath/refuse_fast_math.cpp)

# ---- flight profile (issue 12 item 2): strict-warning consumer builds with GCC and clang ------
# One ctest per (compiler, header group): the group's umbrella with every template instantiated
# for float and double, and each header alone, under -Wconversion -Wsign-conversion
# -Wold-style-cast -Wshadow -Wdouble-promotion -Wcast-qual (-Wuseless-cast on GCC) -Werror
# -fno-exceptions -fno-rtti, Eigen as -isystem (tests/profile/profile.cmake).
# They compile with their own flags (no sanitizer), so the sanitizer build does not repeat them.
if(NOT SINS_SANITIZE)
find_program(SINS_CLANGXX NAMES clang++ clang++-19 clang++-16 clang++-15 clang++-14)
set(_profile_compilers "gcc=${CMAKE_CXX_COMPILER}")
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  set(_profile_compilers "clang=${CMAKE_CXX_COMPILER}")
  find_program(SINS_GXX NAMES g++)
  if(SINS_GXX)
    list(APPEND _profile_compilers "gcc=${SINS_GXX}")
  endif()
elseif(SINS_CLANGXX)
  list(APPEND _profile_compilers "clang=${SINS_CLANGXX}")
else()
  # The profile must be enforced with both compilers: a missing clang is a failing test, not a skip.
  add_test(NAME profile:clang_missing COMMAND ${CMAKE_COMMAND} -E false)
  message(WARNING "clang++ not found: install it (scripts/setup.sh); profile:clang_missing will fail")
endif()
find_program(SINS_NM NAMES nm REQUIRED)
foreach(_pc IN LISTS _profile_compilers)
  string(REPLACE "=" ";" _pc "${_pc}")
  list(GET _pc 0 _cname)
  list(GET _pc 1 _cxx)
  foreach(_group flight imu truth analysis)
    add_test(NAME profile:${_cname}:${_group}
      COMMAND ${CMAKE_COMMAND} -DCXX=${_cxx} -DGROUP=${_group} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
              "-DEIGEN=${_eigen_inc}" -DWORK=${CMAKE_BINARY_DIR}/profile/${_cname}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/profile/profile.cmake)
  endforeach()
  # COST: about the seconds the slower compiler takes (2-core AMD EPYC), so that a fresh build's ctest, which has no
  # timing history yet, starts the longest first instead of after the ~300 unit tests (ctest -j
  # orders by COST; the analysis group's GCC compile is the stage's long pole).
  set_tests_properties(profile:${_cname}:analysis PROPERTIES COST 200)
  set_tests_properties(profile:${_cname}:flight PROPERTIES COST 60)
  set_tests_properties(profile:${_cname}:truth PROPERTIES COST 20)
  # The per-step path references no allocation, exception or thread symbol (per_step.cmake).
  foreach(_opt -O0 -O2)
    add_test(NAME profile:${_cname}:per_step_no_heap_throw_thread${_opt}
      COMMAND ${CMAKE_COMMAND} -DCXX=${_cxx} -DNM=${SINS_NM} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
              "-DEIGEN=${_eigen_inc}" -DWORK=${CMAKE_BINARY_DIR}/profile/${_cname} -DOPT=${_opt}
              -P ${CMAKE_CURRENT_SOURCE_DIR}/profile/per_step.cmake)
  endforeach()
endforeach()
# Controls: the same check on an object that allocates / throws / starts a thread must fail.
foreach(_control ALLOC THROW THREAD)
  add_test(NAME profile:per_step_control_${_control}
    COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DNM=${SINS_NM} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            "-DEIGEN=${_eigen_inc}" -DWORK=${CMAKE_BINARY_DIR}/profile/control -DOPT=-O2 -DCONTROL=${_control}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/profile/per_step.cmake)
  set_tests_properties(profile:per_step_control_${_control} PROPERTIES WILL_FAIL TRUE)
endforeach()
endif()

# ---- benchmarks (not run in CI): a build without them (scripts/test.sh's release build) still
# checks that every benchmarks/bench_*.cpp compiles, with clang's front end and our warnings
# (-fsyntax-only: 31 s of CPU for the six against ~120 s for GCC's -O3 build of them).
if(NOT SINS_BUILD_BENCHMARKS AND NOT SINS_SANITIZE)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    set(_bench_cxx ${CMAKE_CXX_COMPILER})
  else()
    set(_bench_cxx ${SINS_CLANGXX})
  endif()
  if(_bench_cxx)
    file(GLOB _bench_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/benchmarks/bench_*.cpp)
    foreach(_src IN LISTS _bench_sources)
      get_filename_component(_bench ${_src} NAME_WE)
      add_test(NAME bench:compiles:${_bench}
        COMMAND ${_bench_cxx} -std=c++17 -fsyntax-only -Wall -Wextra -Wpedantic -Wshadow -Wdouble-promotion -Werror
                -I${PROJECT_SOURCE_DIR}/include "-isystem$<JOIN:${_eigen_inc},;-isystem>" ${_src})
      set_tests_properties(bench:compiles:${_bench} PROPERTIES COST 10)  # (profile's COST above)
    endforeach()
  endif()
endif()

# ---- fuzz regression corpus (issue 12 item 4) ---------------------------------------------------
# Each libFuzzer harness of tests/fuzz/ linked with a plain main that replays its corpus
# (tests/fuzz/corpus/<harness>/: crash inputs found by scripts/fuzz.sh plus seeds); under
# SINS_SANITIZE they are not built: scripts/fuzz.sh (clang, CI's stage 4) replays the same corpus
# under ASan+UBSan as libFuzzer's first step before it fuzzes, so the sanitizer build's replay
# was the same check compiled a second time.
if(NOT SINS_SANITIZE)
foreach(_harness step_increment step_rates sensor_model term_mask validate)
  add_executable(sins_fuzz_${_harness} fuzz/fuzz_${_harness}.cpp fuzz/standalone_main.cpp)
  target_link_libraries(sins_fuzz_${_harness} PRIVATE sins::sins sins_warnings sins_test_flags Threads::Threads)
  add_test(NAME fuzz:regression:${_harness}
           COMMAND sins_fuzz_${_harness} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${_harness})
endforeach()
endif()

# ---- clang-tidy on include/ (issue 12 item 3): the four consumer TUs as one, .clang-tidy at the root
# requirements-dev.txt's clang-tidy in the repository's .venv (scripts/setup.sh) first, then PATH's.
find_program(SINS_CLANG_TIDY NAMES clang-tidy clang-tidy-19 clang-tidy-16 clang-tidy-15 clang-tidy-14
             HINTS ${PROJECT_SOURCE_DIR}/.venv/bin)
if(SINS_CLANG_TIDY AND NOT SINS_SANITIZE)
  add_test(NAME tidy:include
    COMMAND ${SINS_CLANG_TIDY} --quiet --config-file=${PROJECT_SOURCE_DIR}/.clang-tidy
            ${CMAKE_CURRENT_SOURCE_DIR}/profile/consumer_all.cpp --
            -std=c++17 -I${PROJECT_SOURCE_DIR}/include "-isystem$<JOIN:${_eigen_inc},;-isystem>")
  set_tests_properties(tidy:include PROPERTIES COST 60)  # the longest first (profile's COST above)
elseif(NOT SINS_SANITIZE)
  add_test(NAME tidy:clang_tidy_missing COMMAND ${CMAKE_COMMAND} -E false)
  message(WARNING "clang-tidy not found: install it (scripts/setup.sh puts requirements-dev.txt's in .venv); tidy:clang_tidy_missing will fail")
endif()

# A C++14 compile of sins.hpp fails with config.hpp's "sins needs C++17" as its first error, and
# the same file compiles as C++17 (so the failure is the check itself).
add_test(NAME cpp:cxx14_is_refused
  COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/cxx14/needs_cxx17.cpp
          "-DINCLUDES=${PROJECT_SOURCE_DIR}/include;${_eigen_inc}" -P ${CMAKE_CURRENT_SOURCE_DIR}/cxx14/check_first_error.cmake)
add_test(NAME cpp:cxx14_control_compiles
  COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -fsyntax-only -I${PROJECT_SOURCE_DIR}/include
          "-I$<JOIN:${_eigen_inc},;-I>" ${CMAKE_CURRENT_SOURCE_DIR}/cxx14/needs_cxx17.cpp)

# Portability of the per-step paths (issue 10, defect 5): the object file of the mechanization,
# sensor model and Monte Carlo kernel references no libm transcendental (nm), and the checker does
# see one in a TU that calls atan2/sin (WILL_FAIL control).
if(CMAKE_NM)
  set(_portable ${CMAKE_CURRENT_SOURCE_DIR}/portable)
  add_test(NAME cpp:per_step_path_calls_no_libm
    COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DNM=${CMAKE_NM} -DSOURCE=${_portable}/per_step_kernel.cpp
            -DOBJECT=${CMAKE_CURRENT_BINARY_DIR}/per_step_kernel.o "-DINCLUDES=${PROJECT_SOURCE_DIR}/include;${_eigen_inc}"
            -P ${_portable}/check_no_libm.cmake)
  add_test(NAME cpp:no_libm_check_sees_libm
    COMMAND ${CMAKE_COMMAND} -DCXX=${CMAKE_CXX_COMPILER} -DNM=${CMAKE_NM} -DSOURCE=${_portable}/calls_libm.cpp
            -DOBJECT=${CMAKE_CURRENT_BINARY_DIR}/calls_libm.o "-DINCLUDES=${PROJECT_SOURCE_DIR}/include"
            -P ${_portable}/check_no_libm.cmake)
  set_tests_properties(cpp:no_libm_check_sees_libm PROPERTIES WILL_FAIL TRUE)
endif()
