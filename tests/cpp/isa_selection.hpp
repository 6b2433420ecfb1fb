// tests/cpp/isa_selection.hpp — which lane paths the lane tests of sins_lane_tests compare with
// the scalar kernel.
//
// The tests tagged [isa_path] compare the scalar kernel with a lane path bit for bit. ctest runs
// each of them once per path (tests/CMakeLists.txt: cpp:avx2:<case>, cpp:avx512:<case>) as
// `sins_lane_tests --isa <path> <case>`; lane_main.cpp exits with kIsaSkipCode (ctest's
// SKIP_RETURN_CODE: "***Skipped", counted) before running anything when this CPU lacks that path,
// so a missing path can never pass by comparing the scalar kernel with itself. Without --isa (a
// run by hand) every path the CPU has is compared, and lane_main.cpp prints which ones it left
// out (a CPU with none fails those cases rather than compare the scalar kernel with itself).
// SINS_TEST_ISA_FEATURE_MASK=<n> applies sins::set_isa_feature_mask_for_testing(n) first (n = 0:
// pretend the CPU has no lane path; 1: AVX2 only), to check the skip on a CPU that has the path.
#pragma once

#include <vector>

#include "sins/analysis/isa.hpp"

namespace sins_test {

/// ctest's SKIP_RETURN_CODE of the per-path entries (77, the automake convention); a Catch run
/// with 77 failed assertions is reported as 78 by lane_main.cpp, so it cannot read as a skip.
inline constexpr int kIsaSkipCode = 77;

/// The path named by --isa (automatic: none named, every supported path).
inline sins::IsaPath selected_isa = sins::IsaPath::automatic;

/// The lane paths a [isa_path] case compares with the scalar kernel: the one named by --isa
/// (lane_main.cpp has already skipped the run if the CPU lacks it), else every one this CPU has.
inline std::vector<sins::IsaPath> lane_paths() {
  std::vector<sins::IsaPath> p;
  for (sins::IsaPath i : {sins::IsaPath::avx2, sins::IsaPath::avx512})
    if ((selected_isa == sins::IsaPath::automatic || selected_isa == i) && sins::isa_supported(i)) p.push_back(i);
  return p;
}

}  // namespace sins_test
