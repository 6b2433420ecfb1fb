# tests/profile/per_step.cmake — the per-step path calls no allocation, no exception machinery
# and no thread (issue 12 item 2), checked on the object code, not by reading:
#   cmake -DCXX=<compiler> -DNM=<nm> -DSOURCE_DIR=<repo> -DEIGEN=<dir;...> -DWORK=<dir> -DOPT=<-O0|-O2>
#         [-DCONTROL=ALLOC|THROW|THREAD] -P per_step.cmake
# compiles tests/profile/per_step.cpp (Mechanization::step_increment/step_rates and
# SensorErrorModel::corrupt_* for float and double, nothing else) and fails if `nm -C -u` lists
# any symbol of the forbidden families below. -O0 keeps every Eigen/std helper out of line (so
# their own calls are visible); -O2 is what flies. A CONTROL build adds a function that
# allocates, throws or starts a thread and must make this script fail (ctest WILL_FAIL).
cmake_minimum_required(VERSION 3.18)
foreach(v CXX NM SOURCE_DIR EIGEN WORK OPT)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "per_step.cmake: -D${v}= is required")
  endif()
endforeach()
set(flags -std=c++17 ${OPT} -c -I${SOURCE_DIR}/include)
foreach(d IN LISTS EIGEN)
  list(APPEND flags -isystem ${d})
endforeach()
set(tag "${OPT}")
if(DEFINED CONTROL AND NOT CONTROL STREQUAL "")
  list(APPEND flags -DSINS_PER_STEP_CONTROL_${CONTROL})
  set(tag "${OPT}-control-${CONTROL}")
else()
  list(APPEND flags -fno-exceptions -fno-rtti)  # what a flight build uses; controls need throw
endif()
file(MAKE_DIRECTORY ${WORK})
set(obj ${WORK}/per_step${tag}.o)
execute_process(COMMAND ${CXX} ${flags} ${SOURCE_DIR}/tests/profile/per_step.cpp -o ${obj}
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "compile failed:\n${err}")
endif()

# The object really holds the per-step functions (else an empty object would pass).
execute_process(COMMAND ${NM} -C --defined-only ${obj} OUTPUT_VARIABLE defined RESULT_VARIABLE rc)
foreach(fn sins_step_increment_f sins_step_rates_f sins_corrupt_increment_f sins_corrupt_rate_f
           sins_step_increment_d sins_step_rates_d sins_corrupt_increments_d sins_corrupt_rates_d
           sins_guidance_update_f sins_guidance_cutoff_f sins_guidance_update_d sins_guidance_cutoff_d)
  if(NOT defined MATCHES "${fn}\\(")
    message(FATAL_ERROR "${fn} is not defined in ${obj}")
  endif()
endforeach()

execute_process(COMMAND ${NM} -C -u ${obj} OUTPUT_VARIABLE undefined RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${NM} failed on ${obj}")
endif()
# Forbidden families: heap (operator new/delete, C allocators), exceptions (the C++ ABI's throw
# path and libstdc++'s __throw_* helpers), threads (pthread, std::thread).
set(forbidden
  "operator new" "operator delete" "[^a-z_]malloc$" "[^a-z_]calloc$" "[^a-z_]realloc$" "[^a-z_]free$"
  "aligned_alloc" "posix_memalign"
  "__cxa_throw" "__cxa_allocate_exception" "__cxa_begin_catch" "__cxa_rethrow" "std::__throw_"
  "pthread_" "std::thread")
string(REPLACE "\n" ";" lines "${undefined}")
set(bad "")
foreach(line IN LISTS lines)
  foreach(pat IN LISTS forbidden)
    if(line MATCHES "${pat}")
      string(APPEND bad "  ${line}   (matches '${pat}')\n")
    endif()
  endforeach()
endforeach()
if(NOT bad STREQUAL "")
  message(FATAL_ERROR "the per-step object (${tag}) references forbidden symbols:\n${bad}")
endif()
message("per-step object (${tag}): no allocation, exception or thread symbol among:\n${undefined}")
