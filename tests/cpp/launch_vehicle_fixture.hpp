// tests/cpp/launch_vehicle_fixture.hpp — the default launch scenario, solved and generated once
// per test process (inline function statics are unique across translation units).
#pragma once

#include <catch2/catch.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>
#if defined(__unix__)
#include <unistd.h>
#endif

#include "sins/truth/launch_vehicle.hpp"

namespace sins_test {

struct DefaultLaunch {
  sins::LaunchVehicleParams<double> params;
  sins::LaunchVehicleSolution<double> solution;  ///< figures from the run at T0
  sins::TruthTrajectory<double> truth;           ///< T0 = 0.005 s, 100 001 samples
  sins::Status status{sins::Status::bad_parameter};
};

namespace detail {

// A cache of default_launch() shared by the test processes of one ctest run. ctest starts every
// test case as its own process, and the solve + run costs 0.5 s per process in the release build
// and 5.4 s under ASan + UBSan (0.33 s read from the file). ctest sets SINS_TEST_CACHE to a directory
// of the build tree that the build of the test executable empties (tests/CMakeLists.txt), so
// the file is never older than the code that wrote it; without the variable (the executable run
// by hand) every process computes its own. The file holds the computed values bit for bit
// (native byte order, written to a temporary name and renamed into place, so a reader sees a whole
// file or none); anything it does not recognise is recomputed.
constexpr std::uint64_t kCacheMagic = 0x31304c4453u;  // "SDL01", format version 1

// Every scalar of LaunchVehicleSolution but the two strings (empty when the status is ok, the only
// status cached), in declaration order: the read and the write walk the same list.
// The lists below must name every member: a member added to either struct fails here.
static_assert(sizeof(sins::LaunchVehicleSolution<double>) == 2 * sizeof(std::string) + 2 * 8 + 31 * sizeof(double),
              "LaunchVehicleSolution changed: update for_each_solution_scalar");
static_assert(sizeof(sins::TruthTrajectory<double>) == sizeof(double) + 9 * sizeof(std::vector<double>),
              "TruthTrajectory changed: update default_launch_io");

template <class F>
void for_each_solution_scalar(sins::LaunchVehicleSolution<double>& s, F&& f) {
  f(s.pitch_at_staging), f(s.steering_rate), f(s.payload_mass);
  auto& c = s.cutoff;
  f(c.radius), f(c.altitude), f(c.speed), f(c.circular_speed), f(c.flight_path_angle), f(c.specific_energy);
  f(c.semi_major_axis), f(c.eccentricity), f(c.inclination), f(c.periapsis_altitude), f(c.apoapsis_altitude);
  f(s.altitude_error), f(s.flight_path_angle), f(s.speed_error), f(s.integration_dt), f(s.liftoff_mass);
  f(s.liftoff_thrust_to_weight), f(s.stage1_propellant), f(s.stage2_propellant), f(s.separation_time);
  f(s.stage2_ignition_time), f(s.final_mass), f(s.min_mass), f(s.max_axial_load), f(s.max_axial_load_time);
  f(s.max_dynamic_pressure), f(s.max_dynamic_pressure_time), f(s.max_body_rate);
}

template <class T>
bool cache_io(std::FILE* file, bool write, std::vector<T>& v) {
  return (write ? std::fwrite(v.data(), sizeof(T), v.size(), file) : std::fread(v.data(), sizeof(T), v.size(), file)) ==
         v.size();
}

// Reads (write = false) or writes the cache; false on any short read/write or mismatch.
inline bool default_launch_io(std::FILE* file, bool write, DefaultLaunch& x) {
  std::uint64_t head[4] = {kCacheMagic, std::uint64_t(x.truth.size()), std::uint64_t(x.solution.iterations),
                           sizeof(DefaultLaunch)};
  if (write ? std::fwrite(head, sizeof head, 1, file) != 1 : std::fread(head, sizeof head, 1, file) != 1) return false;
  if (!write) {
    if (head[0] != kCacheMagic || head[3] != sizeof(DefaultLaunch) || head[1] < 2 || head[1] > 10000000) return false;
    x.truth.resize(std::size_t(head[1]));
    x.solution.iterations = int(head[2]);
  }
  bool ok = true;
  for_each_solution_scalar(x.solution, [&](double& v) {
    ok = ok && (write ? std::fwrite(&v, sizeof v, 1, file) : std::fread(&v, sizeof v, 1, file)) == 1;
  });
  auto& t = x.truth;
  ok = ok && (write ? std::fwrite(&t.dt, sizeof t.dt, 1, file) : std::fread(&t.dt, sizeof t.dt, 1, file)) == 1;
  ok = ok && cache_io(file, write, t.t) && cache_io(file, write, t.R_B) && cache_io(file, write, t.V_B) &&
       cache_io(file, write, t.q_B_S) && cache_io(file, write, t.omega_S) && cache_io(file, write, t.f_S) &&
       cache_io(file, write, t.euler) && cache_io(file, write, t.dtheta_S) && cache_io(file, write, t.dv_S);
  if (!write && ok) {
    char extra;
    ok = std::fread(&extra, 1, 1, file) == 0;  // nothing after the arrays
  }
  return ok;
}

inline DefaultLaunch compute_default_launch() {
  DefaultLaunch x;
  x.status = sins::launch_vehicle_truth(x.params, 0.005, &x.truth, &x.solution);
  return x;
}

inline DefaultLaunch cached_default_launch() {
  const char* dir = std::getenv("SINS_TEST_CACHE");
  if (dir == nullptr || *dir == 0) return compute_default_launch();
#ifdef SINS_NO_LANES
  const std::string path = std::string(dir) + "/default_launch_scalar.bin";  // per executable
#else
  const std::string path = std::string(dir) + "/default_launch_lanes.bin";
#endif
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    DefaultLaunch x;
    const bool ok = default_launch_io(f, false, x);
    std::fclose(f);
    if (ok) {
      x.solution.status = x.status = sins::Status::ok;
      return x;
    }
  }
  DefaultLaunch x = compute_default_launch();
  if (x.status != sins::Status::ok) return x;  // a failure is not cached: each process reports it
#if defined(__unix__)
  const std::string tmp = path + "." + std::to_string(long(getpid())) + ".tmp";  // one writer per name
#else
  const std::string tmp = path + "." + std::to_string(std::uintptr_t(&x)) + ".tmp";
#endif
  if (std::FILE* f = std::fopen(tmp.c_str(), "wb")) {
    const bool ok = default_launch_io(f, true, x);
    if (std::fclose(f) == 0 && ok)
      std::rename(tmp.c_str(), path.c_str());
    else
      std::remove(tmp.c_str());
  }
  return x;
}

}  // namespace detail

/// The default scenario at the default T0 = 0.005 s (solve + 100 001-sample run, ~0.5 s; shared
/// through detail::cached_default_launch's file by the processes of one ctest run).
inline const DefaultLaunch& default_launch() {
  static const DefaultLaunch d = detail::cached_default_launch();
  return d;
}

/// Event times of a solution (phase boundaries of the model), for skipping FD stencils.
inline std::array<double, 7> launch_events(const sins::LaunchVehicleParams<double>& p,
                                           const sins::LaunchVehicleSolution<double>& s) {
  const sins::detail::LaunchVehicleModel<double> model(p, s.pitch_at_staging, s.steering_rate, s.payload_mass);
  const auto& e = model.events();
  return {e[0], e[1], e[2], e[3], e[4], e[5], e[6]};  // (e[7] is the closed loop's coast end, +inf)
}

}  // namespace sins_test
