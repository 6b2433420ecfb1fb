cmake_minimum_required(VERSION 3.18)
project(sins VERSION 0.1.0 DESCRIPTION "Strapdown inertial navigation simulation and error analysis"
        LANGUAGES CXX)

# Options. Under scikit-build-core (pip install .) only the Python module is built. Otherwise the
# tests, benchmarks and examples default to ON only for a top-level build with CMake's usual
# BUILD_TESTING on (include(CTest) defines it, ON by default): a project that adds sins with
# add_subdirectory/FetchContent, or a user who installs with -DBUILD_TESTING=OFF or
# -DSINS_BUILD_TESTS=OFF, needs no Catch2. The install recipe is in the README.
if(SKBUILD)
  set(_sins_default_tests OFF)
  set(_sins_default_python ON)
else()
  set(_sins_default_tests OFF)
  if(PROJECT_IS_TOP_LEVEL)
    include(CTest)
    set(_sins_default_tests ${BUILD_TESTING})
  endif()
  set(_sins_default_python OFF)
endif()
option(SINS_BUILD_TESTS "Build the Catch2 unit tests (needs Catch2 2.x)" ${_sins_default_tests})
option(SINS_BUILD_PYTHON "Build the pybind11 module sins._core" ${_sins_default_python})
option(SINS_BUILD_BENCHMARKS "Build the C++ benchmarks" ${_sins_default_tests})
option(SINS_BUILD_EXAMPLES "Build the C++ examples in-tree" ${_sins_default_tests})
option(SINS_SANITIZE "Build our tests with AddressSanitizer + UBSan" OFF)
option(SINS_WERROR "Treat warnings as errors in our own targets" ON)
option(SINS_UNITY_TESTS "Compile the unit tests of sins_tests as two unity translation units (CI: half the CPU)" OFF)

include(cmake/FindEigenWithCmeel.cmake)
include(GNUInstallDirs)  # before the target: its INSTALL_INTERFACE uses CMAKE_INSTALL_INCLUDEDIR

# ---- the library: header-only INTERFACE target sins::sins -------------------------------------
add_library(sins INTERFACE)
add_library(sins::sins ALIAS sins)
target_include_directories(sins INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(sins INTERFACE Eigen3::Eigen)
target_compile_features(sins INTERFACE cxx_std_17)

# Flags for our own binaries only (never forced on users): warnings, and -O3 -fno-math-errno
# -ffp-contract=off (lets GCC vectorise sqrt; never -ffast-math, which config.hpp rejects).
add_library(sins_warnings INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(sins_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wdouble-promotion
                         $<$<BOOL:${SINS_WERROR}>:-Werror>)
endif()
add_library(sins_fast INTERFACE)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  # -ffp-contract=off: no a·b + c fusion, so results are bit-identical on FMA and non-FMA
  # targets alike (docs/random_streams.md).
  target_compile_options(sins_fast INTERFACE -O3 -fno-math-errno -ffp-contract=off)
endif()
find_package(Threads REQUIRED)

if(NOT SKBUILD)
  include(CMakePackageConfigHelpers)
  install(DIRECTORY include/sins DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS sins EXPORT sinsTargets)
  install(EXPORT sinsTargets NAMESPACE sins:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sins)
  configure_package_config_file(cmake/sinsConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/sinsConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sins)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sinsConfigVersion.cmake
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sinsConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/sinsConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sins)
endif()

if(SINS_BUILD_PYTHON)
  # Found here (not in bindings/) so that tests/ sees Python_EXECUTABLE for the pytest case.
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  add_subdirectory(bindings)
endif()

if(SINS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(SINS_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(SINS_BUILD_EXAMPLES)
  add_subdirectory(examples/cpp)
endif()
