// sins/flight.hpp — umbrella header of the flight core: what an on-board navigation computer
// links. Every header below is allocation-free, exception-free and thread-free on its per-step
// path (tests/nomalloc proves the no-heap part); templated on the scalar.
#pragma once

#include "sins/flight/config.hpp"
#include "sins/flight/constants.hpp"
#include "sins/flight/status.hpp"
#include "sins/flight/types.hpp"
#include "sins/flight/lanes.hpp"
#include "sins/flight/quaternion.hpp"
#include "sins/flight/euler.hpp"
#include "sins/flight/gravity.hpp"
#include "sins/flight/nav_state.hpp"
#include "sins/flight/coning_sculling.hpp"
#include "sins/flight/mechanization.hpp"
#include "sins/flight/wgs84.hpp"
#include "sins/flight/geodetic.hpp"
#include "sins/flight/earth_frames.hpp"
#include "sins/flight/alignment.hpp"
#include "sins/flight/sensor_params.hpp"
#include "sins/flight/gnss_fix.hpp"
#include "sins/flight/error_state_layout.hpp"
#include "sins/flight/error_state_filter.hpp"
#include "sins/flight/ascent_guidance.hpp"
