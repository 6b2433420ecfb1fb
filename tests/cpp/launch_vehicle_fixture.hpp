// tests/cpp/launch_vehicle_fixture.hpp — the default launch scenario, solved and generated once
// per test process (inline function statics are unique across translation units).
#pragma once

#include <catch2/catch.hpp>

#include <array>
#include <cstddef>

#include "sins/truth/launch_vehicle.hpp"

namespace sins_test {

struct DefaultLaunch {
  sins::LaunchVehicleParams<double> params;
  sins::LaunchVehicleSolution<double> solution;  ///< figures from the run at T0
  sins::TruthTrajectory<double> truth;           ///< T0 = 0.005 s, 100 001 samples
  sins::Status status{sins::Status::bad_parameter};
};

/// The default scenario at the default T0 = 0.005 s (solve + 100 001-sample run, ~0.5 s).
inline const DefaultLaunch& default_launch() {
  static const DefaultLaunch d = [] {
    DefaultLaunch x;
    x.status = sins::launch_vehicle_truth(x.params, 0.005, &x.truth, &x.solution);
    return x;
  }();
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
