// bindings/truth/launch_arg.hpp — the launch-vehicle arguments and results shared with other
// bindings (defined in bind_trajectory.cpp): a LaunchVehicleParams argument, the solution as a
// dict, and the ValueError "<field>: <reason>" of a failed solve.
#pragma once

#include "bind_common.hpp"
#include "sins/truth/launch_vehicle.hpp"

namespace sins_py {

const sins::LaunchVehicleParams<double>& launch_params_arg(const py::handle& obj);
py::dict launch_solution_dict(const sins::LaunchVehicleSolution<double>& s);
[[noreturn]] void raise_launch_solution(const sins::LaunchVehicleSolution<double>& s);

}  // namespace sins_py
