// tests/cpp/catch_run.hpp — the Catch2 session, run from the test executables' mains.
#pragma once

namespace sins_test {
/// Catch::Session().run(argc, argv) (defined in catch_impl.cpp, which holds Catch's implementation).
int run_catch(int argc, char** argv);
}  // namespace sins_test
