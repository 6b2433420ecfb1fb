// sins/sins.hpp — umbrella header: the whole library.
//
// NOTATION (used in every name):
//   B   base frame, Earth-centred and inertial, axes frozen at lift-off (x down-range along the
//       launch azimuth, y up along the launch site's radius, z = x × y);
//   S   body frame (x the longitudinal axis / nose, y and z transverse); the IMU axes nominally;
//   q_B_S  unit Hamilton quaternion taking body vectors to base, r_B = q_B_S ∘ r_S ∘ q̃_B_S;
//   R_B, V_B  position from the Earth's centre and inertial velocity, base components;
//   omega_S, f_S  absolute angular rate and specific (apparent) force, body components;
//   dtheta_S, dv_S  their integrals over one IMU sample.
// Units are SI (m, s, rad, m/s², rad/s) everywhere; datasheet units only through units.hpp.
#pragma once

#include "sins/config.hpp"
#include "sins/constants.hpp"
#include "sins/status.hpp"
#include "sins/types.hpp"
#include "sins/quaternion.hpp"
#include "sins/euler.hpp"
#include "sins/gravity.hpp"
#include "sins/launch_site.hpp"
#include "sins/nav_state.hpp"
#include "sins/truth.hpp"
#include "sins/coning_sculling.hpp"
#include "sins/mechanization.hpp"
#include "sins/units.hpp"
#include "sins/random.hpp"
#include "sins/sensor_params.hpp"
#include "sins/sensor_model.hpp"
#include "sins/sensor_presets.hpp"
#include "sins/allan.hpp"
#include "sins/atmosphere.hpp"
#include "sins/orbit.hpp"
#include "sins/pitch_program.hpp"
#include "sins/attitude_control.hpp"
#include "sins/launch_vehicle.hpp"
#include "sins/error_terms.hpp"
#include "sins/statistics.hpp"
#include "sins/monte_carlo.hpp"
#include "sins/covariance.hpp"
#include "sins/error_budget.hpp"
