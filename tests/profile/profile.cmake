# tests/profile/profile.cmake — the flight-profile consumer build (issue 12 item 2), run by ctest:
#   cmake -DCXX=<compiler> -DGROUP=<flight|imu|truth|analysis> -DSOURCE_DIR=<repo> -DEIGEN=<dir;...>
#         -DWORK=<scratch dir> -P profile.cmake
# 1. compiles tests/profile/consumer_<GROUP>.cpp (the umbrella header, every template of the group
#    instantiated for float and double) to an object at -O2 with GCC (its middle-end warnings need
#    it), with -fsyntax-only with clang (whose warnings all come from the front end; see below);
# 2. with clang only, compiles every header of the group alone (twice in a row: include guard) with
#    -fsyntax-only: this checks that each header includes what it uses, which does not depend on the
#    compiler (both read the same libstdc++ and Eigen; the consumer TU of step 1 already gives GCC
#    every header's code), so GCC repeating it cost 75 s of CPU for nothing (2-core AMD EPYC);
# both with the strict flags a flight-software user applies, Eigen as a system include (-isystem)
# as a real user's build would, -fno-rtti, -fno-exceptions (all groups but analysis), and -Werror.
# -Wuseless-cast is GCC-only.
cmake_minimum_required(VERSION 3.18)
foreach(v CXX GROUP SOURCE_DIR EIGEN WORK)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "profile.cmake: -D${v}= is required")
  endif()
endforeach()

set(flags -std=c++17 -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wold-style-cast -Wshadow
          -Wdouble-promotion -Wcast-qual -Werror -fno-rtti -I${SOURCE_DIR}/include)
# -fno-exceptions for every group but analysis: the Monte Carlo engine catches std::bad_alloc in
# its worker threads (monte_carlo.hpp), which needs exceptions; it is not flight code.
if(NOT GROUP STREQUAL "analysis")
  list(APPEND flags -fno-exceptions)
endif()
foreach(d IN LISTS EIGEN)
  list(APPEND flags -isystem ${d})
endforeach()
execute_process(COMMAND ${CXX} --version OUTPUT_VARIABLE version ERROR_QUIET)
if(NOT version MATCHES "clang")
  list(APPEND flags -Wuseless-cast)
endif()
# GCC's -Wmaybe-uninitialized, -Warray-bounds and kin come from its optimisers, so GCC compiles the
# consumer at -O2 to an object; clang issues every warning of these flags from its front end
# (Sema and the CFG-based analyses, independent of -O), so for clang -fsyntax-only sees the same
# diagnostics at 0.4 of the CPU (analysis group: 16 s against 39 s, flight: 8.5 s against 22 s).
if(version MATCHES "clang")
  set(consumer_mode -fsyntax-only)
  set(consumer_what "-fsyntax-only")
else()
  set(consumer_mode -O2 -c -o ${WORK}/consumer_${GROUP}.o)
  set(consumer_what "-O2")
endif()

file(MAKE_DIRECTORY ${WORK})
set(failed 0)
function(compile what)
  execute_process(COMMAND ${CXX} ${flags} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message("FAIL ${what}\n${out}${err}")
    set(failed 1 PARENT_SCOPE)
  else()
    message("ok   ${what}")
  endif()
endfunction()

compile("consumer_${GROUP}.cpp (float + double instantiations, ${consumer_what})"
        ${consumer_mode} ${SOURCE_DIR}/tests/profile/consumer_${GROUP}.cpp)
if(failed)
  set(any 1)
endif()

file(GLOB headers RELATIVE ${SOURCE_DIR}/include ${SOURCE_DIR}/include/sins/${GROUP}/*.hpp)
list(APPEND headers sins/${GROUP}.hpp)
list(SORT headers)
if(NOT version MATCHES "clang")
  set(headers "")  # step 2 is clang's (above)
endif()
foreach(h IN LISTS headers)
  string(MAKE_C_IDENTIFIER ${h} stem)
  file(WRITE ${WORK}/alone_${stem}.cpp "#include \"${h}\"\n#include \"${h}\"\n")
  set(failed 0)
  compile("${h} alone" -fsyntax-only ${WORK}/alone_${stem}.cpp)
  if(failed)
    set(any 1)
  endif()
endforeach()
if(any)
  message(FATAL_ERROR "flight-profile consumer build of group '${GROUP}' with ${CXX}: warnings or errors above")
endif()
