// Catch2 main of sins_lane_tests: takes `--isa avx2|avx512` off the command line (isa_selection.hpp)
// and exits with kIsaSkipCode, running nothing, when this CPU (after SINS_TEST_ISA_FEATURE_MASK)
// lacks that path. Catch2's implementation is catch_impl.cpp, shared with sins_tests.
#include "catch_run.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "isa_selection.hpp"

int main(int argc, char** argv) {
  if (const char* m = std::getenv("SINS_TEST_ISA_FEATURE_MASK"))
    sins::set_isa_feature_mask_for_testing(static_cast<unsigned>(std::strtoul(m, nullptr, 0)));
  std::vector<char*> args;
  bool listing = false;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--isa") == 0) {
      sins::IsaPath p = sins::IsaPath::automatic;
      if (i + 1 >= argc || !sins::isa_path_from_string(argv[i + 1], &p) || p == sins::IsaPath::scalar ||
          p == sins::IsaPath::automatic) {
        std::fprintf(stderr, "sins_lane_tests: --isa needs avx2 or avx512\n");
        return 2;
      }
      sins_test::selected_isa = p;
      ++i;
      continue;
    }
    if (std::strncmp(argv[i], "--list", 6) == 0) listing = true;
    args.push_back(argv[i]);
  }
  if (!listing && sins_test::selected_isa != sins::IsaPath::automatic && !sins::isa_supported(sins_test::selected_isa)) {
    std::printf("SKIPPED: this CPU has no %s path (sins::isa_supported is false); nothing was run\n",
                sins::to_string(sins_test::selected_isa));
    return sins_test::kIsaSkipCode;
  }
  if (!listing && sins_test::selected_isa == sins::IsaPath::automatic) {
    // A run by hand: say which paths the [isa_path] cases compare and which this CPU leaves out
    // (with none, those cases fail: REQUIRE(!lane_paths().empty())).
    std::string compared, missing;
    for (sins::IsaPath p : {sins::IsaPath::avx2, sins::IsaPath::avx512})
      (sins::isa_supported(p) ? compared : missing) += std::string(" ") + sins::to_string(p);
    std::printf("sins_lane_tests: no --isa: [isa_path] cases compare the scalar kernel with:%s; not compared "
                "(this CPU lacks them):%s\n", compared.empty() ? " none" : compared.c_str(),
                missing.empty() ? " none" : missing.c_str());
  }
  const int rc = sins_test::run_catch(static_cast<int>(args.size()), args.data());
  return rc == sins_test::kIsaSkipCode ? rc + 1 : rc;
}
