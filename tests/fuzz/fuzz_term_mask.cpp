// tests/fuzz/fuzz_term_mask.cpp — libFuzzer harness of TermMask::add on arbitrary NUL-terminated
// byte strings. Invariants (docs/fuzzing.md): bad_parameter ⇒ bits unchanged; ok ⇒ the name is
// one of the 15 documented names "gyro.<kind>" / "accel.<kind>" (listed here from the header's
// documentation, not from its table; "accel.g_sensitivity" is not one: an accelerometer has no
// g-sensitivity) and exactly that term's bit is set afterwards, no other bit changed.
#include <cstring>
#include <string>

#include "fuzz_input.hpp"
#include "sins/analysis/error_terms.hpp"

namespace {
const char* const kKinds[] = {"bias", "white_noise", "random_walk", "bias_instability", "scale_factor",
                              "misalignment", "quantization", "g_sensitivity"};
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  sins::TermMask m;
  m.bits = std::uint32_t(data[0]) * 0x01010101u;  // some prior bits
  const std::string name(reinterpret_cast<const char*>(data + 1), size - 1);  // may hold NULs
  const std::uint32_t before = m.bits;
  const sins::Status s = m.add(name.c_str());
  if (!sins::is_ok(s)) {
    SINS_FUZZ_CHECK(s == sins::Status::bad_parameter);
    SINS_FUZZ_CHECK(m.bits == before);
    return 0;
  }
  const std::string c = name.c_str();  // what add() saw
  int sensor = -1, kind = -1;
  for (int sn = 0; sn < 2; ++sn)
    for (int k = 0; k < 8; ++k)
      if (!(sn == 1 && k == 7) && c == std::string(sn == 0 ? "gyro." : "accel.") + kKinds[k]) {
        sensor = sn;
        kind = k;
      }
  SINS_FUZZ_CHECK(sensor >= 0);
  SINS_FUZZ_CHECK(m.has(sensor, sins::TermKind(kind)));
  SINS_FUZZ_CHECK((m.bits & ~before) == 0 || (m.bits & ~before) == sins::TermMask::bit(sensor, sins::TermKind(kind)));
  SINS_FUZZ_CHECK((m.bits & before) == before);
  return 0;
}
