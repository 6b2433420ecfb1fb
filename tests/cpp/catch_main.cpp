// The main of sins_tests: Catch2's session as CATCH_CONFIG_MAIN would run it (the implementation
// is catch_impl.cpp, shared with sins_lane_tests).
#include "catch_run.hpp"

int main(int argc, char** argv) { return sins_test::run_catch(argc, argv); }
