// Catch2's implementation, compiled once per build and linked into both test executables: each
// has its own small main (catch_main.cpp for sins_tests, lane_main.cpp for sins_lane_tests) that
// calls sins_test::run_catch. CATCH_CONFIG_RUNNER compiles the implementation without Catch's
// own main; Catch::Session is declared only in such a translation unit, hence the function.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "catch_run.hpp"

int sins_test::run_catch(int argc, char** argv) { return Catch::Session().run(argc, argv); }
