// sins/truth.hpp — umbrella header of the truth sources: the sampled truth trajectory with its
// exact IMU output, and the launch-vehicle model that generates it (site, atmosphere, pitch
// programme, attitude control, orbit elements), and a truth from the user's own sampled poses or
// waypoints (pose spline, truth_from_poses, waypoints). Simulation only: these allocate.
#pragma once

#include "sins/flight.hpp"
#include "sins/truth/truth_trajectory.hpp"
#include "sins/truth/launch_site.hpp"
#include "sins/truth/atmosphere.hpp"
#include "sins/truth/orbit.hpp"
#include "sins/truth/pitch_program.hpp"
#include "sins/truth/attitude_control.hpp"
#include "sins/truth/launch_vehicle.hpp"
#include "sins/truth/pose_spline.hpp"
#include "sins/truth/truth_from_poses.hpp"
#include "sins/truth/waypoints.hpp"
#include "sins/truth/stationary.hpp"
