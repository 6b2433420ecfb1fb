// examples/cpp/flight_loop.cpp — a reference flight loop for hardware in the loop (docs/hil.md):
// reads `sins48` IMU frames (48 bytes, little-endian: sync, counter, ns time tag, status, Δθ and
// Δv as int32 with LSBs 2^-31 rad and 2^-26 m/s, CRC-32) from a UDP socket or from a file of
// frames, checks them (size, sync, CRC, counter gaps, repeats, frozen payload, lateness), runs
// sins::Mechanization<double> on the increments and prints (and optionally sends over UDP) its
// navigation solution every --every frames (--send: as a binary `sinsnav100` datagram, below).
// It is meant to be copied into flight software.
//
//   flight_loop (--file FRAMES.bin | --udp [HOST:]PORT) --init t,qw,qx,qy,qz,Vx,Vy,Vz,Rx,Ry,Rz
//               [--every N] [--send HOST:PORT] [--frames N] [--idle-timeout S] [--late-us US]
//               [--max-hold N]
//
// Output (stdout, one line each; the numbers with %.17g so that they read back bit for bit):
//   fault <kind> frame=<k> [...]   kind: size, sync, crc, drop, duplicate, out_of_order, late,
//                                  frozen, saturated, step
//   nav <k> <t> <R_B x y z> <V_B x y z> <q_B_S w x y z>
//   summary frames=<good> held=<n> rejected=<n> duplicate=<n> out_of_order=<n> late=<n> frozen=<n>
//
// Fault policy (docs/hil.md §4):
// - a frame failing size, sync or CRC is rejected (reported with the counter its bytes claim,
//   unverified) and never used;
// - a counter gap of g frames (k_expected … k−1 missing): each missing frame is reported as a
//   drop with its number and *held*: its increment is taken to be the last good frame's, and the
//   interval between the two good tags is shared equally by the g + 1 steps. A gap above
//   --max-hold (default 50) ends the run with exit code 3;
// - a counter equal to the last one is a duplicate (discarded); a counter below it arrives after
//   its slot was held: reported out_of_order and discarded;
// - UDP only: a frame received more than --late-us (default: half a frame period) after the slot
//   its tag implies (first frame's arrival + tag difference) is reported late and used;
// - a payload (all six words) equal to the previous frame's is reported frozen at the first
//   repeat of a run and used (at these LSBs a live sensor's noise never repeats a word);
// - status bits 0/1 (Δθ/Δv saturated) are reported and the frame is used.
//
// The per-frame path (FlightLoop::on_frame and what it calls) allocates nothing and throws
// nothing: fixed buffers, sins::Status returns, snprintf into a stack buffer and stdout given a
// static buffer (setvbuf) before the loop.
#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <sins/flight.hpp>

namespace hil {

constexpr std::size_t kFrameSize = 48;
constexpr std::uint32_t kSync = 0x4C485349u;
constexpr double kDthetaLsb = 1.0 / 2147483648.0;  // 2^-31 rad
constexpr double kDvLsb = 1.0 / 67108864.0;        // 2^-26 m/s
constexpr std::uint32_t kStatusDthetaSaturated = 1u << 0;
constexpr std::uint32_t kStatusDvSaturated = 1u << 1;

/// CRC-32/IEEE 802.3 (reflected polynomial 0xEDB88320, init and final XOR 0xFFFFFFFF): zlib's crc32.
struct Crc32Table {
  std::uint32_t v[256];
  constexpr Crc32Table() : v{} {
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
      v[i] = c;
    }
  }
};
constexpr Crc32Table kCrcTable{};

inline std::uint32_t crc32(const std::uint8_t* p, std::size_t n) noexcept {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) c = kCrcTable.v[(c ^ p[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

inline std::uint32_t u32(const std::uint8_t* p) noexcept {
  return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24);
}
inline std::uint64_t u64(const std::uint8_t* p) noexcept { return std::uint64_t(u32(p)) | (std::uint64_t(u32(p + 4)) << 32); }
inline std::int32_t i32(const std::uint8_t* p) noexcept {
  const std::uint32_t u = u32(p);
  std::int32_t s;
  std::memcpy(&s, &u, sizeof s);  // two's complement on every target sins supports
  return s;
}

struct Frame {
  std::uint32_t counter{0};
  std::uint64_t time_ns{0};
  std::uint32_t status{0};
  std::int32_t dtheta[3]{0, 0, 0};
  std::int32_t dv[3]{0, 0, 0};
};

enum class FrameError { ok, size, sync, crc };

inline const char* to_string(FrameError e) noexcept {
  switch (e) {
    case FrameError::ok: return "ok";
    case FrameError::size: return "size";
    case FrameError::sync: return "sync";
    case FrameError::crc: return "crc";
  }
  return "?";
}

/// Decodes n bytes into f; the checks in the order of the Python decoder (size, sync, CRC).
inline FrameError decode(const std::uint8_t* p, std::size_t n, Frame& f) noexcept {
  if (n != kFrameSize) return FrameError::size;
  f.counter = u32(p + 4);  // filled before the checks so that a rejected frame can be named
  if (u32(p) != kSync) return FrameError::sync;
  if (crc32(p, 44) != u32(p + 44)) return FrameError::crc;
  f.time_ns = u64(p + 8);
  f.status = u32(p + 16);
  for (int i = 0; i < 3; ++i) {
    f.dtheta[i] = i32(p + 20 + 4 * i);
    f.dv[i] = i32(p + 32 + 4 * i);
  }
  return FrameError::ok;
}

// The solution message `sinsnav100` (docs/hil.md §6; sins.hil.decode_solution): 100 bytes,
// little-endian: sync 0x4E534853 ("SHSN"), the counter of the frame just stepped (uint32), then
// eleven IEEE-754 doubles t, R_B x y z, V_B x y z, q_B_S w x y z (the base frame B of
// sins::NavState: the mechanization's own state, bit for bit), then the CRC-32 of bytes 0-95.
constexpr std::size_t kSolutionSize = 100;
constexpr std::uint32_t kSolutionSync = 0x4E534853u;

inline void put_u32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = std::uint8_t(v >> (8 * i));
}
inline void put_f64(std::uint8_t* p, double x) noexcept {
  std::uint64_t u;
  std::memcpy(&u, &x, sizeof u);
  for (int i = 0; i < 8; ++i) p[i] = std::uint8_t(u >> (8 * i));
}

inline void encode_solution(std::uint32_t k, const sins::NavState<double>& x, std::uint8_t* p) noexcept {
  put_u32(p, kSolutionSync);
  put_u32(p + 4, k);
  const double v[11] = {x.t, x.R_B.x(), x.R_B.y(), x.R_B.z(), x.V_B.x(), x.V_B.y(), x.V_B.z(),
                        x.q_B_S.w(), x.q_B_S.x(), x.q_B_S.y(), x.q_B_S.z()};
  for (int i = 0; i < 11; ++i) put_f64(p + 8 + 8 * i, v[i]);
  put_u32(p + 96, crc32(p, 96));
}

struct Options {
  const char* file{nullptr};
  const char* udp{nullptr};
  const char* send{nullptr};
  long every{20};
  long frames{0};  // 0: until the end of the file / the idle timeout
  double idle_timeout{1.0};
  double late_us{-1.0};  // < 0: half the frame period
  long max_hold{50};
  double init[11]{0, 1, 0, 0, 0, 0, 0, 0, 0, 6371000.0, 0};
};

/// Lines to stdout (static buffer); solution messages to the solution socket, when one is open.
class Output {
 public:
  void set_socket(int fd, const sockaddr_storage& to, socklen_t len) noexcept {
    fd_ = fd;
    to_ = to;
    len_ = len;
  }
  void line(const char* text) noexcept { std::fputs(text, stdout); }
  /// One solution message (kSolutionSize bytes) to the solution socket, when one is open.
  void datagram(const std::uint8_t* p, std::size_t n) noexcept {
    if (fd_ >= 0) (void)::sendto(fd_, p, n, 0, reinterpret_cast<const sockaddr*>(&to_), len_);
  }

 private:
  int fd_{-1};
  sockaddr_storage to_{};
  socklen_t len_{0};
};

struct Counts {
  long good{0}, held{0}, rejected{0}, duplicate{0}, out_of_order{0}, late{0}, frozen{0};
};

class FlightLoop {
 public:
  FlightLoop(const Options& o, Output& out) noexcept : opt_(o), out_(out) {}

  sins::Status initialize() noexcept {
    const double* x = opt_.init;
    sins::NavState<double> x0;
    x0.t = x[0];
    x0.q_B_S = sins::Quat<double>(x[1], x[2], x[3], x[4]);
    x0.V_B = sins::Vec3<double>(x[5], x[6], x[7]);
    x0.R_B = sins::Vec3<double>(x[8], x[9], x[10]);
    return nav_.initialize(x0);
  }

  /// One received datagram; arrival_ns < 0 when the source has no timing (a file).
  /// Returns 0, or an exit code to stop with.
  int on_frame(const std::uint8_t* p, std::size_t n, std::int64_t arrival_ns) noexcept {
    Frame f;
    const FrameError e = decode(p, n, f);
    char buf[256];
    if (e != FrameError::ok) {
      ++counts_.rejected;
      std::snprintf(buf, sizeof buf, "fault %s frame=%" PRIu32 " bytes=%zu\n", to_string(e), f.counter, n);
      out_.line(buf);
      return 0;
    }
    if (have_last_) {
      if (f.counter == last_.counter) {
        ++counts_.duplicate;
        std::snprintf(buf, sizeof buf, "fault duplicate frame=%" PRIu32 "\n", f.counter);
        out_.line(buf);
        return 0;
      }
      if (std::int32_t(f.counter - last_.counter) < 0) {  // modular: counters wrap at 2^32
        ++counts_.out_of_order;
        std::snprintf(buf, sizeof buf, "fault out_of_order frame=%" PRIu32 " after=%" PRIu32 "\n", f.counter,
                      last_.counter);
        out_.line(buf);
        return 0;
      }
    }
    if (arrival_ns >= 0) check_late(f, arrival_ns);
    if (f.status & (kStatusDthetaSaturated | kStatusDvSaturated)) {
      std::snprintf(buf, sizeof buf, "fault saturated frame=%" PRIu32 " status=0x%08" PRIx32 "\n", f.counter, f.status);
      out_.line(buf);
    }
    // Frozen: the six payload words equal to the previous frame's (reported at the first repeat).
    const bool same = have_last_ && std::memcmp(f.dtheta, last_.dtheta, sizeof f.dtheta) == 0 &&
                      std::memcmp(f.dv, last_.dv, sizeof f.dv) == 0;
    if (same && !in_frozen_run_) {
      ++counts_.frozen;
      std::snprintf(buf, sizeof buf, "fault frozen frame=%" PRIu32 "\n", f.counter);
      out_.line(buf);
    }
    in_frozen_run_ = same;
    // Counter gap: hold the last good increment over each missing frame (the policy above).
    const std::uint32_t expected = have_last_ ? last_.counter + 1u : f.counter;
    const std::uint32_t gap = f.counter - expected;
    if (gap > std::uint32_t(opt_.max_hold)) {
      std::snprintf(buf, sizeof buf, "fault drop frame=%" PRIu32 " count=%" PRIu32 " exceeds --max-hold\n", expected, gap);
      out_.line(buf);
      return 3;
    }
    const std::uint64_t tag0 = have_last_ ? last_.time_ns : std::uint64_t(0);
    const double dt = double(f.time_ns - tag0) * 1e-9 / double(gap + 1u);
    for (std::uint32_t j = 0; j < gap; ++j) {
      std::snprintf(buf, sizeof buf, "fault drop frame=%" PRIu32 "\n", expected + j);
      out_.line(buf);
      ++counts_.held;
      if (const int rc = step(last_, dt, expected + j)) return rc;
    }
    ++counts_.good;
    if (const int rc = step(f, dt, f.counter)) return rc;
    last_ = f;
    have_last_ = true;
    return 0;
  }

  void summary() noexcept {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "summary frames=%ld held=%ld rejected=%ld duplicate=%ld out_of_order=%ld late=%ld frozen=%ld\n",
                  counts_.good, counts_.held, counts_.rejected, counts_.duplicate, counts_.out_of_order, counts_.late,
                  counts_.frozen);
    out_.line(buf);
  }

  long frames_seen() const noexcept { return counts_.good; }

 private:
  int step(const Frame& f, double dt, std::uint32_t k) noexcept {
    const sins::Vec3<double> dtheta(f.dtheta[0] * kDthetaLsb, f.dtheta[1] * kDthetaLsb, f.dtheta[2] * kDthetaLsb);
    const sins::Vec3<double> dv(f.dv[0] * kDvLsb, f.dv[1] * kDvLsb, f.dv[2] * kDvLsb);
    const sins::Status s = nav_.step_increment(dtheta, dv, dt);
    char buf[512];
    if (s != sins::Status::ok) {
      std::snprintf(buf, sizeof buf, "fault step frame=%" PRIu32 " status=%s\n", k, sins::to_string(s));
      out_.line(buf);
      return 4;
    }
    ++steps_;
    if (steps_ % opt_.every == 0) {
      const sins::NavState<double>& x = nav_.state();
      std::snprintf(buf, sizeof buf,
                    "nav %" PRIu32 " %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n", k, x.t,
                    x.R_B.x(), x.R_B.y(), x.R_B.z(), x.V_B.x(), x.V_B.y(), x.V_B.z(), x.q_B_S.w(), x.q_B_S.x(),
                    x.q_B_S.y(), x.q_B_S.z());
      out_.line(buf);
      std::uint8_t msg[kSolutionSize];
      encode_solution(k, x, msg);
      out_.datagram(msg, sizeof msg);
    }
    return 0;
  }

  void check_late(const Frame& f, std::int64_t arrival_ns) noexcept {
    if (!have_arrival0_) {
      arrival0_ = arrival_ns - std::int64_t(f.time_ns);
      have_arrival0_ = true;
      return;
    }
    const std::int64_t expected = arrival0_ + std::int64_t(f.time_ns);
    const std::int64_t period = have_last_ ? std::int64_t(f.time_ns - last_.time_ns) : 0;
    const double limit_ns = opt_.late_us >= 0 ? opt_.late_us * 1e3 : 0.5 * double(period);
    if (double(arrival_ns - expected) > limit_ns) {
      ++counts_.late;
      char buf[128];
      std::snprintf(buf, sizeof buf, "fault late frame=%" PRIu32 " by_us=%.0f\n", f.counter,
                    double(arrival_ns - expected) * 1e-3);
      out_.line(buf);
    } else if (arrival_ns - expected < 0) {
      arrival0_ += arrival_ns - expected;  // an earlier arrival: the tightest baseline so far
    }
  }

  const Options& opt_;
  Output& out_;
  sins::Mechanization<double> nav_{sins::MechanizationConfig<double>{}};
  Frame last_{};
  bool have_last_{false}, in_frozen_run_{false}, have_arrival0_{false};
  std::int64_t arrival0_{0};
  long steps_{0};
  Counts counts_{};
};

inline std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

/// "HOST:PORT" or "PORT" → address (host default 0.0.0.0); false on a bad address.
bool parse_address(const char* text, sockaddr_storage& out, socklen_t& len) {
  char host[256] = "0.0.0.0";
  const char* colon = std::strrchr(text, ':');
  const char* port = text;
  if (colon != nullptr) {
    const std::size_t n = std::size_t(colon - text);
    if (n == 0 || n >= sizeof host) return false;
    std::memcpy(host, text, n);
    host[n] = '\0';
    port = colon + 1;
  }
  addrinfo hints{};
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  if (getaddrinfo(host, port, &hints, &res) != 0 || res == nullptr) return false;
  std::memcpy(&out, res->ai_addr, res->ai_addrlen);
  len = res->ai_addrlen;
  freeaddrinfo(res);
  return true;
}

bool parse_init(const char* text, double* x) {
  const char* p = text;
  for (int i = 0; i < 11; ++i) {
    char* end = nullptr;
    x[i] = std::strtod(p, &end);
    if (end == p) return false;
    p = end;
    if (i < 10) {
      if (*p != ',') return false;
      ++p;
    }
  }
  return *p == '\0';
}

int usage(const char* why) {
  std::fprintf(stderr, "flight_loop: error: %s\n", why);
  return 2;
}

}  // namespace hil

int main(int argc, char** argv) {
  using namespace hil;
  Options o;
  bool have_init = false;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (v == nullptr) return usage("every option takes a value");
    ++i;
    if (!std::strcmp(a, "--file")) o.file = v;
    else if (!std::strcmp(a, "--udp")) o.udp = v;
    else if (!std::strcmp(a, "--send")) o.send = v;
    else if (!std::strcmp(a, "--every")) o.every = std::strtol(v, nullptr, 10);
    else if (!std::strcmp(a, "--frames")) o.frames = std::strtol(v, nullptr, 10);
    else if (!std::strcmp(a, "--idle-timeout")) o.idle_timeout = std::strtod(v, nullptr);
    else if (!std::strcmp(a, "--late-us")) o.late_us = std::strtod(v, nullptr);
    else if (!std::strcmp(a, "--max-hold")) o.max_hold = std::strtol(v, nullptr, 10);
    else if (!std::strcmp(a, "--init")) {
      if (!parse_init(v, o.init)) return usage("--init: expected 11 numbers t,qw,qx,qy,qz,Vx,Vy,Vz,Rx,Ry,Rz");
      have_init = true;
    } else {
      return usage("unknown option (see the header of flight_loop.cpp)");
    }
  }
  if ((o.file == nullptr) == (o.udp == nullptr)) return usage("give one of --file FRAMES.bin or --udp [HOST:]PORT");
  if (!have_init) return usage("--init: the initial state is required");
  if (o.every < 1) return usage("--every: must be >= 1");
  if (o.max_hold < 0) return usage("--max-hold: must be >= 0");
  if (!(o.idle_timeout > 0)) return usage("--idle-timeout: must be > 0");

  static char stdout_buffer[1 << 16];
  std::setvbuf(stdout, stdout_buffer, _IOLBF, sizeof stdout_buffer);  // no heap for stdout later

  Output out;
  int sol_fd = -1;
  if (o.send != nullptr) {
    sockaddr_storage to{};
    socklen_t len = 0;
    if (!parse_address(o.send, to, len)) return usage("--send: expected HOST:PORT");
    sol_fd = ::socket(to.ss_family, SOCK_DGRAM, 0);
    if (sol_fd < 0) return usage("--send: cannot open a UDP socket");
    out.set_socket(sol_fd, to, len);
  }
  FlightLoop loop(o, out);
  if (loop.initialize() != sins::Status::ok) return usage("--init: the state is refused (unit quaternion?)");

  std::array<std::uint8_t, 2048> buf{};
  int rc = 0;
  if (o.file != nullptr) {
    std::FILE* in = std::fopen(o.file, "rb");
    if (in == nullptr) return usage("--file: cannot open the file");
    for (;;) {
      const std::size_t n = std::fread(buf.data(), 1, kFrameSize, in);
      if (n == 0) break;
      rc = loop.on_frame(buf.data(), n, -1);
      if (rc != 0 || (o.frames > 0 && loop.frames_seen() >= o.frames)) break;
    }
    std::fclose(in);
  } else {
    sockaddr_storage addr{};
    socklen_t len = 0;
    if (!parse_address(o.udp, addr, len)) return usage("--udp: expected [HOST:]PORT");
    const int fd = ::socket(addr.ss_family, SOCK_DGRAM, 0);
    if (fd < 0 || ::bind(fd, reinterpret_cast<const sockaddr*>(&addr), len) != 0) {
      std::fprintf(stderr, "flight_loop: error: --udp: cannot bind %s: %s\n", o.udp, std::strerror(errno));
      return 2;
    }
    timeval tv{};
    tv.tv_sec = time_t(o.idle_timeout);
    tv.tv_usec = suseconds_t((o.idle_timeout - double(tv.tv_sec)) * 1e6);
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    for (;;) {
      const ssize_t n = ::recv(fd, buf.data(), buf.size(), 0);
      if (n < 0) break;  // idle timeout (EAGAIN) or an error: the stream has ended
      rc = loop.on_frame(buf.data(), std::size_t(n), monotonic_ns());
      if (rc != 0 || (o.frames > 0 && loop.frames_seen() >= o.frames)) break;
    }
    ::close(fd);
  }
  loop.summary();
  if (sol_fd >= 0) ::close(sol_fd);
  std::fflush(stdout);
  return rc;
}
