// examples/cpp/imu_emulator.cpp — the emulator's per-frame core for hardware in the loop
// (docs/hil.md §3): sends the datagrams of a schedule file over UDP, each at its absolute deadline
// on CLOCK_MONOTONIC, and records when each went. `python -m sins emulate --pacer cpp` builds the
// schedule (the frames of one realization with its faults: sins.hil.schedule), writes it with
// sins.hil.encode_schedule, runs this program on it and reads its record back
// (sins.hil.decode_pacer_record) into the same outputs as its Python pacer.
//
//   imu_emulator --schedule FILE (--to HOST:PORT [--bind HOST:PORT] | --fd N)
//                [--record FILE] [--spin-us US] [--lead-us US] [--fifo PRIO]
//
// --schedule  the datagrams and their send offsets (layout `sinssched1`, below).
// --to        where they go (UDP; HOST a name or an address, [v6] in brackets); --bind the local
//             address to send from. --fd N instead: an inherited, connected datagram socket
//             (what `sins emulate` passes, having opened it itself).
// --record    the record of the sends (layout `sinsrec1`, below), written after the stream.
// --spin-us   sleep (clock_nanosleep, TIMER_ABSTIME) until US µs before each deadline, then spin
//             on the clock for the rest (default 200, as sins.hil.pace; 0: sleep only).
// --lead-us   t0 = the clock when the stream starts + US µs (default 10000, as sins.hil.pace).
// --fifo      run at SCHED_FIFO priority PRIO (1–99); refused in one line (exit 2) when the
//             process may not (neither CAP_SYS_NICE nor an RLIMIT_RTPRIO >= PRIO).
//
// Datagram i goes at t0 + offset_i: the deadlines come from the schedule, never from the previous
// send, so a late wake-up delays one datagram and never those after it; a datagram whose deadline
// has passed goes at once. The timer slack is set to 1 ns (Linux prctl PR_SET_TIMERSLACK; the
// default 50 µs would defer each wake-up) — irrelevant under SCHED_FIFO, which has none.
//
// Layout `sinssched1` (little-endian, no padding; the file ends after the last datagram):
//   offset  size  type      field
//   0       8     char[8]   magic "SINSSCH1"
//   8       4     uint32    n, the number of datagrams
//   12      4     uint32    0 (reserved)
//   then n times:
//   +0      8     int64     offset_ns: the send time after the stream's start t0 [ns]
//   +8      4     uint32    L, the datagram's length [bytes], 1–65507
//   +12     L     bytes     the datagram
//
// Layout `sinsrec1` (little-endian): the 16-byte header "SINSREC1", uint32 m (the datagrams
// sent, m = n unless a send failed), uint32 0; then m records of 24 bytes: int64 deadline_ns
// (t0 + offset_i on CLOCK_MONOTONIC), int64 sent_ns (the clock read just before the send, after
// the wait: never below the deadline), int32 the errno of the send (0 when it went; ECONNREFUSED:
// the host refused an earlier datagram — ICMP port unreachable — and UDP goes on), uint32 0.
//
// Errors: a bad option, an unreadable or malformed schedule (the message names the byte offset),
// a host that does not resolve, an address in use or a refused --fifo: one line on stderr
// "imu_emulator: error: --OPTION ...", exit 2, nothing sent or written. A send failing with any
// errno but ECONNREFUSED ends the stream: the record of what went is written, one line, exit 1.
// stdout: one summary line at the end.
//
// The per-datagram loop (stream()) allocates nothing and throws nothing: the schedule is read and
// checked, and the record's memory taken and touched, before it; it calls clock_gettime,
// clock_nanosleep and send only. The file uses no exceptions at all (it builds with
// -fno-exceptions) and no library header of sins: it sends bytes that the Python side encoded.
#include <netdb.h>
#include <sched.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>
#if defined(__linux__)
#include <sys/prctl.h>
#endif

#include <cerrno>
#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace {

constexpr char kScheduleMagic[8] = {'S', 'I', 'N', 'S', 'S', 'C', 'H', '1'};
constexpr char kRecordMagic[8] = {'S', 'I', 'N', 'S', 'R', 'E', 'C', '1'};
constexpr std::size_t kHeaderSize = 16;
constexpr std::size_t kEntryHeaderSize = 12;
constexpr std::size_t kRecordEntrySize = 24;
constexpr std::uint32_t kMaxDatagram = 65507;  // the largest UDP payload over IPv4
constexpr std::int64_t kMaxOffsetNs = std::int64_t(1) << 62;

std::uint32_t u32(const unsigned char* p) noexcept {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

std::int64_t i64(const unsigned char* p) noexcept {
  std::uint64_t v = 0;
  for (int b = 7; b >= 0; --b) v = v << 8 | p[b];
  return std::int64_t(v);
}

void put_u32(unsigned char* p, std::uint32_t v) noexcept {
  for (int b = 0; b < 4; ++b) p[b] = static_cast<unsigned char>(v >> (8 * b));
}

void put_i64(unsigned char* p, std::int64_t v) noexcept {
  const std::uint64_t u = std::uint64_t(v);
  for (int b = 0; b < 8; ++b) p[b] = static_cast<unsigned char>(u >> (8 * b));
}

std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

/// One datagram of the schedule: where its bytes are in the file's buffer.
struct Datagram {
  std::int64_t offset_ns;
  std::uint32_t length;
  const unsigned char* data;
};

int fail(const char* what) {
  std::fprintf(stderr, "imu_emulator: error: %s\n", what);
  return 2;
}

/// A whole decimal integer in [lo, hi] (nothing else); false otherwise.
bool parse_long(const char* text, long lo, long hi, long* v) {
  char* end = nullptr;
  errno = 0;
  *v = std::strtol(text, &end, 10);
  return end != text && *end == '\0' && errno != ERANGE && *v >= lo && *v <= hi;
}

/// "HOST:PORT" → host (brackets of "[v6]" removed) and port text; false unless PORT is 0..65535.
bool split_address(const char* text, char (&host)[256], char (&port)[8]) {
  const char* colon = std::strrchr(text, ':');
  if (colon == nullptr) return false;
  const char* h = text;
  std::size_t n = std::size_t(colon - text);
  if (n >= 2 && h[0] == '[' && h[n - 1] == ']') {
    ++h;
    n -= 2;
  }
  long p = 0;
  if (n == 0 || n >= sizeof host || std::strlen(colon + 1) >= sizeof port || !parse_long(colon + 1, 0, 65535, &p))
    return false;
  std::memcpy(host, h, n);
  host[n] = '\0';
  std::snprintf(port, sizeof port, "%ld", p);
  return true;
}

/// getaddrinfo of "HOST:PORT" for UDP (family: AF_UNSPEC, or the socket's); one line and 2 if
/// it fails, else 0 with *out to be freed with freeaddrinfo.
int resolve(const char* option, const char* text, int family, addrinfo** out) {
  char host[256], port[8];
  if (!split_address(text, host, port)) {
    std::fprintf(stderr, "imu_emulator: error: %s: expected HOST:PORT with PORT in 0..65535, got '%s'\n", option, text);
    return 2;
  }
  addrinfo hints{};
  hints.ai_family = family;
  hints.ai_socktype = SOCK_DGRAM;
  const int rc = getaddrinfo(host, port, &hints, out);
  if (rc != 0 || *out == nullptr) {
    std::fprintf(stderr, "imu_emulator: error: %s: cannot resolve '%s': %s\n", option, host,
                 rc == EAI_SYSTEM ? std::strerror(errno) : gai_strerror(rc));
    return 2;
  }
  return 0;
}

/// A UDP socket connected to --to (bound first to --bind when given), in *fd; 0 or 2 (one line).
int open_socket(const char* to, const char* bind_to, int* fd) {
  addrinfo* dst = nullptr;
  if (const int rc = resolve("--to", to, AF_UNSPEC, &dst)) return rc;
  addrinfo* src = nullptr;
  if (bind_to != nullptr) {
    if (const int rc = resolve("--bind", bind_to, dst->ai_family, &src)) {
      freeaddrinfo(dst);
      return rc;
    }
  }
  *fd = ::socket(dst->ai_family, SOCK_DGRAM, 0);
  const char* option = "--to";
  const char* text = to;
  int rc = 0;
  if (*fd < 0) {
    rc = -1;
  } else if (src != nullptr && ::bind(*fd, src->ai_addr, src->ai_addrlen) != 0) {
    option = "--bind";
    text = bind_to;
    rc = -1;
  } else if (::connect(*fd, dst->ai_addr, dst->ai_addrlen) != 0) {
    rc = -1;
  }
  const int err = errno;
  freeaddrinfo(dst);
  if (src != nullptr) freeaddrinfo(src);
  if (rc != 0) {
    std::fprintf(stderr, "imu_emulator: error: %s: cannot use %s: %s\n", option, text, std::strerror(err));
    if (*fd >= 0) ::close(*fd);
    return 2;
  }
  return 0;
}

/// Reads the whole schedule file into *buf (heap, before the stream) and checks its layout,
/// filling *datagrams (heap) and *n; 0, or one line naming the byte offset and 2.
int read_schedule(const char* path, unsigned char** buf, Datagram** datagrams, std::uint32_t* n) {
  std::FILE* in = std::fopen(path, "rb");
  struct stat st {};
  if (in == nullptr || ::fstat(::fileno(in), &st) != 0 || !S_ISREG(st.st_mode)) {
    std::fprintf(stderr, "imu_emulator: error: --schedule: cannot read '%s': %s\n", path,
                 in == nullptr ? std::strerror(errno) : "not a regular file");
    if (in != nullptr) std::fclose(in);
    return 2;
  }
  const std::size_t size = std::size_t(st.st_size);
  *buf = static_cast<unsigned char*>(std::malloc(size > 0 ? size : 1));
  const bool read_all = *buf != nullptr && std::fread(*buf, 1, size, in) == size;
  std::fclose(in);
  if (!read_all) return fail("--schedule: cannot read the whole file (out of memory or a read error)");
  const unsigned char* b = *buf;
  if (size < kHeaderSize) {
    std::fprintf(stderr, "imu_emulator: error: --schedule: truncated at byte %zu: the header needs %zu bytes\n", size,
                 kHeaderSize);
    return 2;
  }
  if (std::memcmp(b, kScheduleMagic, sizeof kScheduleMagic) != 0)
    return fail("--schedule: byte 0: not a sinssched1 file (the magic \"SINSSCH1\" expected)");
  if (u32(b + 12) != 0) {
    std::fprintf(stderr, "imu_emulator: error: --schedule: byte 12: reserved word %" PRIu32 ", expected 0\n", u32(b + 12));
    return 2;
  }
  *n = u32(b + 8);
  if (*n > (size - kHeaderSize) / (kEntryHeaderSize + 1)) {
    std::fprintf(stderr, "imu_emulator: error: --schedule: byte 8: %" PRIu32 " datagrams cannot fit in the file's %zu bytes\n",
                 *n, size);
    return 2;
  }
  *datagrams = static_cast<Datagram*>(std::malloc(sizeof(Datagram) * (*n > 0 ? *n : 1)));
  if (*datagrams == nullptr) return fail("--schedule: out of memory");
  std::size_t pos = kHeaderSize;
  for (std::uint32_t i = 0; i < *n; ++i) {
    if (size - pos < kEntryHeaderSize) {
      std::fprintf(stderr, "imu_emulator: error: --schedule: truncated at byte %zu: datagram %" PRIu32
                   "'s offset and length need %zu bytes, %zu left\n", pos, i, kEntryHeaderSize, size - pos);
      return 2;
    }
    const std::int64_t offset = i64(b + pos);
    const std::uint32_t len = u32(b + pos + 8);
    if (offset < -kMaxOffsetNs || offset > kMaxOffsetNs) {
      std::fprintf(stderr, "imu_emulator: error: --schedule: byte %zu: datagram %" PRIu32 "'s offset %" PRId64
                   " ns is out of range (|offset| <= 2^62)\n", pos, i, offset);
      return 2;
    }
    if (len < 1 || len > kMaxDatagram) {
      std::fprintf(stderr, "imu_emulator: error: --schedule: byte %zu: datagram %" PRIu32 "'s length %" PRIu32
                   ", expected 1..%" PRIu32 "\n", pos + 8, i, len, kMaxDatagram);
      return 2;
    }
    if (size - pos - kEntryHeaderSize < len) {
      std::fprintf(stderr, "imu_emulator: error: --schedule: truncated at byte %zu: datagram %" PRIu32 " has %" PRIu32
                   " bytes, %zu left\n", pos + kEntryHeaderSize, i, len, size - pos - kEntryHeaderSize);
      return 2;
    }
    (*datagrams)[i] = Datagram{offset, len, b + pos + kEntryHeaderSize};
    pos += kEntryHeaderSize + len;
  }
  if (pos != size) {
    std::fprintf(stderr, "imu_emulator: error: --schedule: byte %zu: %zu bytes after the last of the header's %" PRIu32
                 " datagrams\n", pos, size - pos, *n);
    return 2;
  }
  return 0;
}

/// Waits until `deadline` [ns, CLOCK_MONOTONIC]: an absolute sleep to `spin_ns` before it, then
/// the clock read until it is reached; returns that last reading (>= deadline).
std::int64_t wait_until(std::int64_t deadline, std::int64_t spin_ns) noexcept {
  std::int64_t now = monotonic_ns();
  const std::int64_t wake = deadline - spin_ns;
  if (now < wake) {
    timespec ts{};
    ts.tv_sec = time_t(wake / 1000000000);
    ts.tv_nsec = long(wake % 1000000000);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    now = monotonic_ns();
  }
  while (now < deadline) now = monotonic_ns();
  return now;
}

/// The per-datagram loop: no heap, no exceptions. Fills record[i] (24 bytes each) for every
/// datagram sent; returns how many, and in *failed_errno the errno that ended it early (0 if none).
std::uint32_t stream(int fd, const Datagram* d, std::uint32_t n, std::int64_t t0, std::int64_t spin_ns,
                     unsigned char* record, std::uint32_t* refused, int* failed_errno) noexcept {
  *refused = 0;
  *failed_errno = 0;
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::int64_t deadline = t0 + d[i].offset_ns;
    const std::int64_t sent = wait_until(deadline, spin_ns);
    ssize_t r;
    do {
      r = ::send(fd, d[i].data, d[i].length, 0);
    } while (r < 0 && errno == EINTR);
    const int err = r < 0 ? errno : 0;
    unsigned char* e = record + std::size_t(i) * kRecordEntrySize;
    put_i64(e, deadline);
    put_i64(e + 8, sent);
    put_u32(e + 16, std::uint32_t(err));
    put_u32(e + 20, 0);
    if (err == ECONNREFUSED) {
      ++*refused;
    } else if (err != 0) {
      *failed_errno = err;
      return i + 1;
    }
  }
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  const char* schedule = nullptr;
  const char* to = nullptr;
  const char* bind_to = nullptr;
  const char* record_path = nullptr;
  long fd_arg = -1, spin_us = 200, lead_us = 10000, fifo = 0;
  for (int i = 1; i < argc; ++i) {
    const char* a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    if (v == nullptr) {
      std::fprintf(stderr, "imu_emulator: error: %s: expected a value after it\n", a);
      return 2;
    }
    ++i;
    if (!std::strcmp(a, "--schedule")) schedule = v;
    else if (!std::strcmp(a, "--to")) to = v;
    else if (!std::strcmp(a, "--bind")) bind_to = v;
    else if (!std::strcmp(a, "--record")) record_path = v;
    else if (!std::strcmp(a, "--fd")) {
      if (!parse_long(v, 0, 1 << 20, &fd_arg)) return fail("--fd: expected a file descriptor (an integer >= 0)");
    } else if (!std::strcmp(a, "--spin-us")) {
      if (!parse_long(v, 0, 1000000, &spin_us)) return fail("--spin-us: expected an integer 0..1000000 [us]");
    } else if (!std::strcmp(a, "--lead-us")) {
      if (!parse_long(v, 0, 10000000, &lead_us)) return fail("--lead-us: expected an integer 0..10000000 [us]");
    } else if (!std::strcmp(a, "--fifo")) {
      if (!parse_long(v, sched_get_priority_min(SCHED_FIFO), sched_get_priority_max(SCHED_FIFO), &fifo)) {
        std::fprintf(stderr, "imu_emulator: error: --fifo: expected a priority %d..%d, got '%s'\n",
                     sched_get_priority_min(SCHED_FIFO), sched_get_priority_max(SCHED_FIFO), v);
        return 2;
      }
    } else {
      std::fprintf(stderr, "imu_emulator: error: %s: unknown option (see the header of imu_emulator.cpp)\n", a);
      return 2;
    }
  }
  if (schedule == nullptr) return fail("--schedule: required (the file of datagrams and their offsets)");
  if ((to == nullptr) == (fd_arg < 0)) return fail("--to: give one of --to HOST:PORT or --fd N");
  if (bind_to != nullptr && to == nullptr) return fail("--bind: applies with --to only");

  // Set-up (heap and checks allowed): the schedule, the record's file and memory, the socket.
  unsigned char* buf = nullptr;
  Datagram* datagrams = nullptr;
  std::uint32_t n = 0;
  if (const int rc = read_schedule(schedule, &buf, &datagrams, &n)) return rc;
  int fd = -1;
  if (to != nullptr) {
    if (const int rc = open_socket(to, bind_to, &fd)) return rc;
  } else {
    int type = 0;
    socklen_t len = sizeof type;
    sockaddr_storage peer{};
    socklen_t plen = sizeof peer;
    fd = int(fd_arg);
    if (::getsockopt(fd, SOL_SOCKET, SO_TYPE, &type, &len) != 0 || type != SOCK_DGRAM ||
        ::getpeername(fd, reinterpret_cast<sockaddr*>(&peer), &plen) != 0) {
      std::fprintf(stderr, "imu_emulator: error: --fd: %ld is not a connected datagram socket\n", fd_arg);
      return 2;
    }
  }
  if (fifo > 0) {
    sched_param sp{};
    sp.sched_priority = int(fifo);
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
      std::fprintf(stderr, "imu_emulator: error: --fifo: SCHED_FIFO priority %ld refused: %s (needs "
                   "CAP_SYS_NICE, which root has unless dropped, or an RLIMIT_RTPRIO >= %ld; or run without --fifo)\n", fifo, std::strerror(errno), fifo);
      return 2;
    }
  }
  const std::size_t record_size = kHeaderSize + std::size_t(n) * kRecordEntrySize;
  unsigned char* record = static_cast<unsigned char*>(std::malloc(record_size));
  if (record == nullptr) return fail("--record: out of memory for the record");
  std::memset(record, 0, record_size);  // touched now: no page fault of its own in the stream
  std::FILE* record_file = nullptr;  // opened last: nothing is written when a check above fails
  if (record_path != nullptr && (record_file = std::fopen(record_path, "wb")) == nullptr) {
    std::fprintf(stderr, "imu_emulator: error: --record: cannot write '%s': %s\n", record_path, std::strerror(errno));
    return 2;
  }
#if defined(__linux__)
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
#endif

  std::uint32_t refused = 0;
  int failed_errno = 0;
  const std::int64_t t0 = monotonic_ns() + std::int64_t(lead_us) * 1000;
  const std::uint32_t m = stream(fd, datagrams, n, t0, std::int64_t(spin_us) * 1000, record + kHeaderSize, &refused,
                                 &failed_errno);

  std::int64_t late_max = 0;
  for (std::uint32_t i = 0; i < m; ++i) {
    const unsigned char* e = record + kHeaderSize + std::size_t(i) * kRecordEntrySize;
    if (i64(e + 8) - i64(e) > late_max) late_max = i64(e + 8) - i64(e);
  }
  int rc = 0;
  if (record_file != nullptr) {
    std::memcpy(record, kRecordMagic, sizeof kRecordMagic);
    put_u32(record + 8, m);
    const std::size_t bytes = kHeaderSize + std::size_t(m) * kRecordEntrySize;
    if (std::fwrite(record, 1, bytes, record_file) != bytes || std::fclose(record_file) != 0) {
      std::fprintf(stderr, "imu_emulator: error: --record: writing '%s' failed: %s\n", record_path, std::strerror(errno));
      rc = 1;
    }
  }
  if (to != nullptr) ::close(fd);
  if (failed_errno != 0) {
    std::fprintf(stderr, "imu_emulator: error: --to: send of datagram %" PRIu32 " failed: %s (the stream stopped)\n",
                 m - 1, std::strerror(failed_errno));
    rc = 1;
  }
  std::printf("imu_emulator: %" PRIu32 " of %" PRIu32 " datagrams sent, %" PRIu32 " refused by the host, latest %.1f us "
              "after its deadline\n", m, n, refused, double(late_max) * 1e-3);
  std::free(record);
  std::free(datagrams);
  std::free(buf);
  return rc;
}
