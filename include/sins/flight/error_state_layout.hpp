// sins/flight/error_state_layout.hpp — which error states the aided filter carries, fixed at compile
// time (docs/aided_navigation.md §1).
//
// The error state δx = x̂ − x (computed minus true; docs/aided_navigation.md §1), in this order, with its indices:
//   δR_B [m] (0..2), δV_B [m/s] (3..5), φ_B [rad] (6..8)       — the covariance analysis' order
//   δb_g,S [rad/s] (9..11), δb_a,S [m/s²] (12..14)              — gyro and accelerometer biases
//   δk_g, δk_a [-] (15..20)                                     — scale factors, if ScaleFactors
//   δM_g, δM_a [rad] (21..26, 27..32)                           — misalignments, if Misalignment: the
//       six off-diagonals of each triad's M (x̃ = (I + diag(k) + M)·x + …, sensor_params.hpp) in the
//       order (0,1), (0,2), (1,0), (1,2), (2,0), (2,1) of misalignment_row / misalignment_col there
//   δl_S [m] (last three)                                       — GNSS antenna lever arm, if LeverArm
// so the 15-state flight build has no member, index or matrix column of the options it leaves out.
// Misalignment comes with the scale factors (the diagonal and off-diagonals of one matrix I + K).
#pragma once

namespace sins {

template <bool ScaleFactors = false, bool LeverArm = false, bool Misalignment = false>
struct ErrorStateLayout {
  static_assert(!Misalignment || ScaleFactors, "the misalignment states come with the scale factors");
  static constexpr bool has_scale_factors = ScaleFactors;
  static constexpr bool has_misalignment = Misalignment;
  static constexpr bool has_lever_arm = LeverArm;
  static constexpr int nav = 9;  ///< δR, δV, φ
  static constexpr int position = 0, velocity = 3, attitude = 6;
  static constexpr int gyro_bias = 9, accel_bias = 12;
  static constexpr int gyro_scale = ScaleFactors ? 15 : -1;   ///< −1: not in this layout
  static constexpr int accel_scale = ScaleFactors ? 18 : -1;
  static constexpr int gyro_misalignment = Misalignment ? 21 : -1;
  static constexpr int accel_misalignment = Misalignment ? 27 : -1;
  static constexpr int lever_arm = LeverArm ? 15 + (ScaleFactors ? 6 : 0) + (Misalignment ? 12 : 0) : -1;
  static constexpr int size = 15 + (ScaleFactors ? 6 : 0) + (Misalignment ? 12 : 0) + (LeverArm ? 3 : 0);
  static constexpr int sensor = size - nav;  ///< states after the navigation block
};

using ErrorState15 = ErrorStateLayout<false, false>;  ///< nav + biases
using ErrorState21 = ErrorStateLayout<true, false>;   ///< + gyro/accelerometer scale factors
using ErrorState18 = ErrorStateLayout<false, true>;   ///< + antenna lever arm
using ErrorState24 = ErrorStateLayout<true, true>;    ///< + both
using ErrorState33 = ErrorStateLayout<true, false, true>;  ///< + scale factors and misalignments (calibration)
using ErrorState36 = ErrorStateLayout<true, true, true>;   ///< every option

}  // namespace sins
