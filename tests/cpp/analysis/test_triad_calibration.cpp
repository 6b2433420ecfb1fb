// tests/cpp/analysis/test_triad_calibration.cpp — triad_calibration.hpp, float and double, at a
// laboratory's magnitudes (g = 9.806 m/s², Ω_E·sin 45°, Ω = 10°/s; biases 1e-3 m/s² and 1e-7 rad/s,
// scale factors and misalignments of 1e-4):
// - the 6-position least squares against formulas derived by hand for that plan (its normal
//   equations decouple into the up/down pairs): k and M equal the classic closed forms, and b is
//   the dwell-weighted mean of the three pairs' averages — on perturbed means, where the two
//   differ from the truth, so that the comparison is not truth against truth;
// - the same plan's covariance against its exact closed form for unit-weight rows, pair dwells
//   T_x, T_y, T_z: Var b_i = 1/(2ΣT), Var k_i = 1/(2g²T_i), Var M_ij = 1/(2g²T_j), all else zero;
// - exact recovery of injected errors from noise-free means (18-position accelerometers, ±Ω rate
//   table gyros with the Earth rate), and the ±Ω closed form on the same means;
// - the refusal of plans that cannot separate a parameter, naming the right index, outputs untouched;
// - weights: one segment of weight 2T is two of weight T (an identity of the normal equations).
// - the gyro's g-sensitivity G (TriadLeastSquares<S, 21>, θ[12 + 3i + j] = G_ij): the 21 regressors'
//   layout; exact recovery of b, k, M and G from noise-free 6- and 18-position + ±Ω means; the
//   6-position closed form G[:, j] = (ω̄(j up) − ω̄(j down) − A·(ω_e(j up) − ω_e(j down)))/(2g)
//   against the least squares (A = I + K + M known, as after a rate table; on perturbed means) and
//   that plan's exact covariance Var b_i = 1/(2ΣT), Var G_ij = 1/(2g²T_j); a rate table alone
//   refused with exactly the biases and the nine G_ij; a 21-accumulator solve without G is the
//   12-parameter solve.
// Tolerances: the normalised designs of these plans have orthogonal columns (κ = 1), so the errors
// are the data's rounding: |Δθ_c|·scale_c ≤ 64 ε·|x|max (scale_c = 1 for a bias, |x|max for a
// scale factor or misalignment), with ε the scalar's epsilon and 64 the allowance for a few dozen
// rotations and the SVD's sweeps. The static + ±Ω gyro plans' normalised designs are not orthogonal:
// there the bound is 64 ε·κ·|x|max, κ the condition number of the normalised design (computed in the
// test from its own regressors: consistent data perturbed by rounding δ move θ_n by ≤ κ·|δ|/s_min).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "sins/analysis/triad_calibration.hpp"

namespace triad_test {

using M3 = Eigen::Matrix3d;
using V3 = Eigen::Vector3d;

constexpr double kG = 9.806;                        // [m/s²]
constexpr double kEarthUp = 7.292115e-5 * 0.70710678118654752;  // Ω_E·sin 45° [rad/s]
constexpr double kRate = 0.17453292519943295;      // 10°/s [rad/s]

// The C_N_S of six_position (docs/calibration.md §1): columns (S_x, S_y, S_z) in NED.
inline M3 six_position_C(int p) {
  const V3 N(1, 0, 0), E(0, 1, 0), D(0, 0, 1);
  M3 C;
  switch (p) {
    case 0: C << -D, E, N; break;
    case 1: C << D, E, -N; break;
    case 2: C << N, -D, E; break;
    case 3: C << N, D, -E; break;
    case 4: C << N, -E, -D; break;
    default: C << N, E, D; break;
  }
  return C;
}

inline M3 rot_down(double psi) {  // rotation about D by psi
  M3 R;
  R << std::cos(psi), -std::sin(psi), 0, std::sin(psi), std::cos(psi), 0, 0, 0, 1;
  return R;
}

// The injected errors (θ order): biases b0 [unit], scale factors and misalignments ~1e-4.
inline Eigen::Matrix<double, 12, 1> injected(double b0) {
  Eigen::Matrix<double, 12, 1> t;
  t << 1.0 * b0, -0.7 * b0, 0.4 * b0, 1.2e-4, -0.8e-4, 0.5e-4, 1e-4, -2e-4, 0.7e-4, 1.5e-4, -0.6e-4, 0.9e-4;
  return t;
}

inline V3 measure(const Eigen::Matrix<double, 12, 1>& t, const V3& x) {
  const sins::TriadErrors<double> e = sins::TriadErrors<double>::from_theta(t);
  return (M3::Identity() + e.scale_factor.asDiagonal().toDenseMatrix() + e.misalignment) * x + e.bias;
}

template <class S>
Eigen::Matrix<S, 3, 1> cast3(const V3& v) {
  return v.cast<S>();
}

template <class S>
S eps() {
  return Eigen::NumTraits<S>::epsilon();
}

// A deterministic perturbation of ~1e-4 [unit] (a stand-in for noise in the means).
inline V3 perturbation(int p) {
  return 1e-4 * V3(std::sin(1.3 * p + 0.2), std::cos(2.1 * p + 0.5), std::sin(0.7 * p + 1.1));
}


TEST_CASE("Regressors and θ packing follow PARAMETER_NAMES", "[triad_calibration]") {
  const Eigen::Matrix<double, 3, 12> H = sins::triad_regressors<double>(V3(2, 3, 5));
  Eigen::Matrix<double, 3, 12> want;
  //        b_x b_y b_z k_x k_y k_z Mxy Mxz Myx Myz Mzx Mzy
  want << 1, 0, 0, 2, 0, 0, 3, 5, 0, 0, 0, 0,  //
      0, 1, 0, 0, 3, 0, 0, 0, 2, 5, 0, 0,      //
      0, 0, 1, 0, 0, 5, 0, 0, 0, 0, 2, 3;
  CHECK(H == want);
  const Eigen::Matrix<double, 12, 1> t = injected(1e-3);
  const sins::TriadErrors<double> e = sins::TriadErrors<double>::from_theta(t);
  CHECK(e.misalignment(0, 1) == t(6));
  CHECK(e.misalignment(0, 2) == t(7));
  CHECK(e.misalignment(1, 0) == t(8));
  CHECK(e.misalignment(1, 2) == t(9));
  CHECK(e.misalignment(2, 0) == t(10));
  CHECK(e.misalignment(2, 1) == t(11));
  CHECK(e.misalignment.diagonal().isZero(0));
  CHECK(e.theta() == t);
}

// ---- the gyro's g-sensitivity (21 parameters) -------------------------------------------------------

constexpr double kEarth = 7.292115e-5;                   // Ω_E [rad/s]
constexpr double kCosL = 0.70710678118654752, kSinL = 0.70710678118654752;  // L = 45°

using Theta21 = Eigen::Matrix<double, 21, 1>;

// The injected gyro errors: b ~1e-7 rad/s, k and M ~1e-4, G ~5e-7 rad/s per m/s² (≈ 1 °/h/g).
inline Theta21 injected_gyro() {
  Theta21 t;
  t.head<12>() = injected(1e-7);
  t.tail<9>() << 5e-7, -2e-7, 1e-7, 3e-7, -6e-7, -1.5e-7, 0.8e-7, 2.5e-7, 4e-7;
  return t;
}

// ω̃ = (I + diag(k) + M)·ω + G·f + b, the model written out (G_ij = θ[12 + 3i + j]).
inline V3 measure_gyro(const Theta21& t, const V3& w, const V3& f) {
  M3 G;
  G << t(12), t(13), t(14), t(15), t(16), t(17), t(18), t(19), t(20);
  return measure(t.head<12>(), w) + G * f;
}

// A gyro segment's nominal means: static at C_N_S (ω_S = C_S_N·ω_ie_N, f_S = C_S_N·f_N), or on the
// table with axis j up turning ±Ω over whole turns (the horizontal Earth rate averages out: ω̄ =
// (±Ω + Ω_E sin L)·e_j; f_N is along the table axis: f̄ = g·e_j).
struct GyroSegment {
  V3 w, f;
  double T;
};
inline GyroSegment static_segment(const M3& C, double T) {
  const V3 w_N(kEarth * kCosL, 0, -kEarth * kSinL), f_N(0, 0, -kG);
  return {C.transpose() * w_N, C.transpose() * f_N, T};
}
inline GyroSegment table_segment(int j, double sign, double T) {
  GyroSegment s{V3::Zero(), V3::Zero(), T};
  s.w(j) = sign * kRate + kEarthUp;
  s.f(j) = kG;
  return s;
}

// The ±Ω rate table (axes x, y, z; one whole turn each way) and the 6- or 18-position tumble.
inline void add_table(std::vector<GyroSegment>& plan) {
  const double Tturn = 2 * 3.14159265358979323846 / kRate;
  for (int j = 0; j < 3; ++j)
    for (double sgn : {1.0, -1.0}) plan.push_back(table_segment(j, sgn, Tturn));
}
inline std::vector<GyroSegment> tumble_plus_table(int azimuths, double T) {
  std::vector<GyroSegment> plan;
  for (int p = 0; p < 6; ++p)
    for (int a = 0; a < azimuths; ++a) plan.push_back(static_segment(rot_down(2.0943951023931955 * a) * six_position_C(p), T));
  add_table(plan);
  return plan;
}

// κ of the column-normalised weighted design W^½H (the tolerance's condition number), from the
// regressors (their layout is checked by hand in the test below).
inline double condition_number(const std::vector<GyroSegment>& plan) {
  Eigen::MatrixXd H(3 * plan.size(), 21);
  for (std::size_t p = 0; p < plan.size(); ++p)
    H.middleRows(3 * static_cast<Eigen::Index>(p), 3) = std::sqrt(plan[p].T) * sins::triad_gyro_regressors<double>(plan[p].w, plan[p].f);
  for (int c = 0; c < 21; ++c) H.col(c).normalize();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(H);
  return svd.singularValues()(0) / svd.singularValues()(20);
}

TEST_CASE("The gyro's 21 regressors: the 12, then G·f̄ row-major", "[triad_calibration]") {
  const Eigen::Matrix<double, 3, 21> H = sins::triad_gyro_regressors<double>(V3(2, 3, 5), V3(7, 11, 13));
  Eigen::Matrix<double, 3, 21> want;
  //        b_x b_y b_z k_x k_y k_z Mxy Mxz Myx Myz Mzx Mzy Gxx Gxy Gxz Gyx Gyy Gyz Gzx Gzy Gzz
  want << 1, 0, 0, 2, 0, 0, 3, 5, 0, 0, 0, 0, 7, 11, 13, 0, 0, 0, 0, 0, 0,  //
      0, 1, 0, 0, 3, 0, 0, 0, 2, 5, 0, 0, 0, 0, 0, 7, 11, 13, 0, 0, 0,      //
      0, 0, 1, 0, 0, 5, 0, 0, 0, 0, 2, 3, 0, 0, 0, 0, 0, 0, 7, 11, 13;
  CHECK(H == want);
  CHECK(sins::triad_g_sensitivity_index(1, 2) == 17);
  const Theta21 t = injected_gyro();
  const sins::TriadErrors<double> e = sins::TriadErrors<double>::from_theta(t);
  CHECK(e.g_sensitivity(0, 0) == t(12));
  CHECK(e.g_sensitivity(0, 2) == t(14));
  CHECK(e.g_sensitivity(2, 1) == t(19));
  CHECK(e.misalignment(1, 2) == t(9));
  CHECK(e.gyro_theta() == t);
  CHECK(e.theta() == t.head<12>());
  CHECK(sins::TriadErrors<double>::from_theta(Eigen::Matrix<double, 12, 1>(t.head<12>())).g_sensitivity.isZero(0));
  CHECK(sins::triad_all_gyro_parameters == (sins::triad_all_parameters | sins::triad_g_sensitivity_mask));
  CHECK(sins::GyroTriadLeastSquares<double>::all_parameters == sins::triad_all_gyro_parameters);
  CHECK(sins::TriadLeastSquares<double>::all_parameters == sins::triad_all_parameters);
}

TEMPLATE_TEST_CASE("Gyro g-sensitivity: 6- and 18-position + ±Ω noise-free means give back b, k, M and G",
                   "[triad_calibration]", float, double) {
  using S = TestType;
  const Theta21 truth = injected_gyro();
  const int azimuths = GENERATE(1, 3);
  const std::vector<GyroSegment> plan = tumble_plus_table(azimuths, 60.0);
  sins::GyroTriadLeastSquares<S> ls;
  std::vector<V3> means;
  for (const GyroSegment& sg : plan) {
    means.push_back(cast3<S>(measure_gyro(truth, sg.w, sg.f)).template cast<double>());
    REQUIRE(ls.add(cast3<S>(sg.w), cast3<S>(sg.f), cast3<S>(means.back()), S(sg.T)) == sins::Status::ok);
  }
  CHECK(std::abs(double(ls.max_force_norm()) - kG) <= 4 * double(eps<S>()) * kG);
  sins::TriadSolution<S, 21> sol;
  const sins::TriadSolveResult r = ls.solve(sins::triad_all_gyro_parameters, sol);
  REQUIRE(r.ok());
  CHECK(r.rank == 21);
  const double kappa = condition_number(plan);
  INFO("azimuths " << azimuths << ", κ = " << kappa);
  CHECK(kappa < 1e4);  // the plan separates all 21 (κ of the normalised design: ~10² here)
  const double e = double(eps<S>()), xmax = kRate + kEarthUp;
  const double tol = 64 * e * kappa * xmax;  // on θ_c·scale_c, see the header
  for (int c = 0; c < 21; ++c) {
    const double scale = c < 3 ? 1.0 : (c < 12 ? xmax : kG);
    INFO("parameter " << c);
    CHECK(std::abs(double(sol.theta(c)) - truth(c)) * scale <= tol);
  }
  if (std::is_same<S, double>::value) {  // the bound is far below every injected value (not vacuous)
    CHECK(tol / kG < 1e-3 * truth.tail<9>().cwiseAbs().minCoeff());
  }

  // The 6-position closed form with A = I + K + M from the least squares (the rate table's part):
  // G[:, j] = (ω̄(j up) − ω̄(j down) − A·(ω_e(j up) − ω_e(j down)))/(2g), on the azimuth-0 positions.
  const sins::TriadErrors<double> est = sins::TriadErrors<double>::from_theta(Theta21(sol.theta.template cast<double>()));
  const M3 A = M3::Identity() + est.scale_factor.asDiagonal().toDenseMatrix() + est.misalignment;
  for (int j = 0; j < 3; ++j) {
    const int up = 2 * j * azimuths, down = (2 * j + 1) * azimuths;
    const V3 Gj = (means[up] - means[down] - A * (plan[up].w - plan[down].w)) / (2 * kG);
    for (int i = 0; i < 3; ++i) {
      INFO("G[" << i << ", " << j << "]");
      // both equal the truth to their rounding: the closed form's is that of a difference of means
      // of size |x|max·ε over 2g, the least squares' the tol above
      CHECK(std::abs(Gj(i) - double(sol.theta(12 + 3 * i + j))) * kG <= tol + 4 * e * xmax);
      CHECK(std::abs(Gj(i) - truth(12 + 3 * i + j)) * kG <= tol + 4 * e * xmax);
    }
  }
}

TEMPLATE_TEST_CASE("Gyro g-sensitivity, 6-position with A known: the least squares is the closed form, its covariance exact",
                   "[triad_calibration]", float, double) {
  using S = TestType;
  // After a rate table, A = I + K + M is known: the nominal mean input is x̄ = A·ω_e and only b and G
  // are estimated from the six positions. The normal equations decouple into the up/down pairs as for
  // the accelerometer (the G_ij column is ±g in pair j, zero elsewhere; the bias column is ones).
  const Theta21 truth = injected_gyro();
  const sins::TriadErrors<double> te = sins::TriadErrors<double>::from_theta(truth);
  const M3 A = M3::Identity() + te.scale_factor.asDiagonal().toDenseMatrix() + te.misalignment;
  const double T[3] = {60.0, 30.0, 90.0};  // dwell of the x, y, z up/down pairs [s]
  sins::GyroTriadLeastSquares<S> ls;
  V3 means[6], w_e[6], x[6];
  for (int p = 0; p < 6; ++p) {
    const GyroSegment sg = static_segment(six_position_C(p), T[p / 2]);
    w_e[p] = sg.w;
    x[p] = cast3<S>(A * sg.w).template cast<double>();
    // perturbed by ~1e-8 rad/s (a stand-in for noise; G·g ~ 5e-6 rad/s)
    means[p] = cast3<S>(measure_gyro(truth, sg.w, sg.f) + 1e-4 * perturbation(p)).template cast<double>();
    REQUIRE(ls.add(cast3<S>(x[p]), cast3<S>(sg.f), cast3<S>(means[p]), S(T[p / 2])) == sins::Status::ok);
  }
  sins::TriadSolution<S, 21> sol;
  const sins::TriadMask mask = sins::triad_bias_mask | sins::triad_g_sensitivity_mask;
  const sins::TriadSolveResult r = ls.solve(mask, sol);
  REQUIRE(r.ok());
  CHECK(r.rank == 12);
  const double e = double(eps<S>()), xmax = kG;  // the rows' largest entry: f = ±g
  // κ = 1 (orthogonal normalised columns): the data's rounding, 64ε·|ω̄|max per parameter's scale
  const double tol = 64 * e * kEarth;
  for (int j = 0; j < 3; ++j) {
    // the closed form, written out: G[:, j] = (ω̄(j up) − ω̄(j down) − A·(ω_e(j up) − ω_e(j down)))/(2g)
    const V3 Gj = (means[2 * j] - means[2 * j + 1] - A * (w_e[2 * j] - w_e[2 * j + 1])) / (2 * kG);
    for (int i = 0; i < 3; ++i) {
      INFO("G[" << i << ", " << j << "]");
      CHECK(std::abs(double(sol.theta(12 + 3 * i + j)) - Gj(i)) * kG <= tol);
    }
  }
  for (int i = 0; i < 3; ++i) {
    // b_i: the pairs' averages of ω̄ − x̄ weighted by their dwell
    double b = 0, wsum = 0;
    for (int j = 0; j < 3; ++j) {
      b += T[j] * ((means[2 * j](i) - x[2 * j](i)) + (means[2 * j + 1](i) - x[2 * j + 1](i))) / 2;
      wsum += T[j];
    }
    CHECK(std::abs(double(sol.theta(i)) - b / wsum) <= tol);
    CHECK(std::abs(double(sol.theta(3 + i))) == 0.0);  // not estimated: zero
  }
  // not vacuous: the perturbations (x up 0.20e-8, x down 1.0e-8 rad/s on x) move G[x, x] off the truth
  // by 0.8e-8/(2g), i.e. 4e-9 on the scale G·g, seven times float's tol and ≫ double's
  CHECK(std::abs(double(sol.theta(12)) - truth(12)) * kG > 3e-9);
  (void)xmax;

  // Covariance for unit-weight rows: b_i = Σ_j T_j·(r_j↑ + r_j↓)/(2ΣT) → 1/(2ΣT); G_ij = (r_j↑ − r_j↓)/(2g)
  // → (1/T_j + 1/T_j)/(4g²) = 1/(2g²T_j); all covariances zero (a pair's sum and difference are
  // uncorrelated, the axes' rows independent). For white noise of density N: σ²(G_ij) = N²/(2g²T_j),
  // and with equal dwells T, σ(G) = N/(g√(2T)), σ(b) = N/√(6T).
  const Eigen::Matrix<double, 21, 21> got = sol.covariance.template cast<double>();
  Eigen::Matrix<double, 21, 21> want = Eigen::Matrix<double, 21, 21>::Zero();
  for (int i = 0; i < 3; ++i) {
    want(i, i) = 1 / (2 * (T[0] + T[1] + T[2]));
    for (int j = 0; j < 3; ++j) want(12 + 3 * i + j, 12 + 3 * i + j) = 1 / (2 * kG * kG * T[j]);
  }
  for (int a = 0; a < 21; ++a)
    for (int b = 0; b < 21; ++b) {
      const bool in = (mask >> a & 1u) && (mask >> b & 1u);
      if (!in) {
        CHECK(got(a, b) == 0.0);  // outside the estimated block: zero
        continue;
      }
      const double scale = std::sqrt(want(a, a) * want(b, b));
      CHECK(std::abs(got(a, b) - want(a, b)) <= 64 * e * scale);
    }
}

TEMPLATE_TEST_CASE("Gyro g-sensitivity: a rate table alone is refused naming the biases and the nine G_ij",
                   "[triad_calibration]", float, double) {
  using S = TestType;
  const Theta21 truth = injected_gyro();
  sins::TriadSolution<S, 21> sol;
  sol.theta.setConstant(S(7));
  const double Tturn = 2 * 3.14159265358979323846 / kRate;
  SECTION("one orientation (z up, ±Ω): f̄ = g·e_z throughout") {
    // G_ix, G_iy see f_x = f_y = 0 (dead); G_iz sees the constant g, the bias column times g (null).
    sins::GyroTriadLeastSquares<S> ls;
    for (double sgn : {1.0, -1.0}) {
      const GyroSegment sg = table_segment(2, sgn, Tturn);
      REQUIRE(ls.add(cast3<S>(sg.w), cast3<S>(sg.f), cast3<S>(measure_gyro(truth, sg.w, sg.f)), S(sg.T)) ==
              sins::Status::ok);
    }
    // what the table can give about z: b, k_z, M_xz, M_yz; then the same with G
    const sins::TriadMask base = sins::triad_bias_mask | (1u << 5) | (1u << 7) | (1u << 9);
    sins::TriadSolution<S, 21> ok;
    REQUIRE(ls.solve(base, ok).ok());
    const sins::TriadSolveResult r = ls.solve(base | sins::triad_g_sensitivity_mask, sol);
    CHECK(r.status == sins::TriadStatus::unobservable);
    CHECK(r.parameter == 0);  // bias[x] (with G[x, z])
    CHECK(r.unobservable == (sins::triad_bias_mask | sins::triad_g_sensitivity_mask));
  }
  SECTION("three orientations (x, y, z up, ±Ω): Σ_j G_ij·g is the bias column") {
    sins::GyroTriadLeastSquares<S> ls;
    std::vector<GyroSegment> plan;
    add_table(plan);
    for (const GyroSegment& sg : plan)
      REQUIRE(ls.add(cast3<S>(sg.w), cast3<S>(sg.f), cast3<S>(measure_gyro(truth, sg.w, sg.f)), S(sg.T)) ==
              sins::Status::ok);
    sins::TriadSolution<S, 21> ok;
    REQUIRE(ls.solve(sins::triad_all_parameters, ok).ok());  // the 12 as before
    const sins::TriadSolveResult r = ls.solve(sins::triad_all_gyro_parameters, sol);
    CHECK(r.status == sins::TriadStatus::unobservable);
    CHECK(r.rank == 18);  // one null vector per axis: (b_i, G_ix, G_iy, G_iz) ∝ (g, −1, −1, −1)
    CHECK(r.unobservable == (sins::triad_bias_mask | sins::triad_g_sensitivity_mask));
    // ... and the G columns alone (b, k, M not estimated) are separable: the three pairs' f̄ differ
    REQUIRE(ls.solve(sins::triad_g_sensitivity_mask, ok).ok());
  }
  SECTION("bad input to the 21-path") {
    sins::GyroTriadLeastSquares<S> ls;
    const Eigen::Matrix<S, 3, 1> z = Eigen::Matrix<S, 3, 1>::Zero();
    CHECK(ls.add(z, Eigen::Matrix<S, 3, 1>::Constant(std::numeric_limits<S>::infinity()), z, S(1)) ==
          sins::Status::non_finite_input);
    CHECK(ls.add(z, z, z, S(-1)) == sins::Status::bad_parameter);
    CHECK(ls.segments() == 0);
    CHECK(ls.max_force_norm() == S(0));
    CHECK(ls.solve(sins::triad_all_gyro_parameters, sol).status == sins::TriadStatus::no_segments);
    REQUIRE(ls.add(z, z, z, S(1)) == sins::Status::ok);
    CHECK(ls.solve(sins::triad_all_gyro_parameters << 1, sol).status == sins::TriadStatus::no_parameters);
  }
  CHECK((sol.theta.array() == S(7)).all());
}

TEMPLATE_TEST_CASE("A 21-parameter accumulator asked for the 12 gives the 12-parameter solve", "[triad_calibration]",
                   float, double) {
  using S = TestType;
  const Theta21 truth = injected_gyro();
  sins::TriadLeastSquares<S> twelve;
  sins::GyroTriadLeastSquares<S> gyro;
  int p = 0;
  for (const GyroSegment& sg : tumble_plus_table(1, 60.0)) {
    const Eigen::Matrix<S, 3, 1> y = cast3<S>(measure_gyro(truth, sg.w, sg.f) + 1e-4 * perturbation(p++));
    REQUIRE(twelve.add(cast3<S>(sg.w), y, S(sg.T)) == sins::Status::ok);
    REQUIRE(gyro.add(cast3<S>(sg.w), cast3<S>(sg.f), y, S(sg.T)) == sins::Status::ok);
  }
  sins::TriadSolution<S> a;
  sins::TriadSolution<S, 21> b;
  REQUIRE(twelve.solve(sins::triad_all_parameters, a).ok());
  REQUIRE(gyro.solve(sins::triad_all_parameters, b).ok());
  const double e = double(eps<S>()), xmax = kRate + kEarthUp;
  for (int c = 0; c < 12; ++c) {
    const double scale = c < 3 ? 1.0 : xmax;
    INFO("parameter " << c);
    // the same rotations on the first 12 columns (the G columns are zero-weight bystanders of R's rows
    // but take part in the rotations of the f rows): equal to the 12-solve's rounding, κ·64ε·|x|max
    CHECK(std::abs(double(a.theta(c) - b.theta(c))) * scale <= 64 * e * condition_number(tumble_plus_table(1, 60.0)) * xmax);
    // the SVDs of the 12 columns alone and with nine zero columns beside them: the covariance is
    // V·Σ⁻²·Vᵀ, whose rounding is ~ε·κ² relative
    const double kappa = condition_number(tumble_plus_table(1, 60.0));
    CHECK(std::abs(double(a.covariance(c, c) - b.covariance(c, c))) <= 64 * e * kappa * kappa * double(a.covariance(c, c)));
  }
  CHECK(b.theta.template tail<9>().isZero(0));
}

TEMPLATE_TEST_CASE("6-position: the least squares is the pairs' closed form, its covariance exact",
                   "[triad_calibration]", float, double) {
  using S = TestType;
  const Eigen::Matrix<double, 12, 1> truth = injected(1e-3);
  const double T[3] = {60.0, 30.0, 90.0};  // dwell of the x, y, z up/down pairs [s]
  const V3 f_N(0, 0, -kG);
  sins::TriadLeastSquares<S> ls;
  V3 means[6];
  Eigen::Matrix<S, 3, 1> means_s[6];
  for (int p = 0; p < 6; ++p) {
    const V3 x = six_position_C(p).transpose() * f_N;
    means[p] = measure(truth, x) + perturbation(p);
    means_s[p] = cast3<S>(means[p]);
    means[p] = means_s[p].template cast<double>();  // the formulas below see the same rounded data
    REQUIRE(ls.add(cast3<S>(x), means_s[p], S(T[p / 2])) == sins::Status::ok);
  }
  sins::TriadSolution<S> sol;
  const sins::TriadSolveResult r = ls.solve(sins::triad_all_parameters, sol);
  REQUIRE(r.ok());
  CHECK(r.rank == 12);
  CHECK(r.parameter == -1);

  const double tol_b = 64 * double(eps<S>()) * kG, tol_k = 64 * double(eps<S>());
  sins::TriadErrors<S> cf;
  REQUIRE(sins::six_position_closed_form<S>(means_s, S(kG), cf) == sins::Status::ok);
  for (int i = 0; i < 3; ++i) {
    const double up = means[2 * i](i), down = means[2 * i + 1](i);
    // the classic formulas, written out here: k_i = (f_up − f_down − 2g)/(2g)
    const double k = (up - down - 2 * kG) / (2 * kG);
    CHECK(std::abs(double(sol.theta(3 + i)) - k) <= tol_k);
    CHECK(std::abs(double(cf.scale_factor(i)) - k) <= tol_k);
    CHECK(std::abs(double(cf.bias(i)) - (up + down) / 2) <= tol_b);
    // b_i: the pairs' averages weighted by their dwell (the x_i = 0 rows of the other pairs see b_i ± M_ij·g)
    double b = 0, wsum = 0;
    for (int j = 0; j < 3; ++j) {
      b += T[j] * (means[2 * j](i) + means[2 * j + 1](i)) / 2;
      wsum += T[j];
    }
    CHECK(std::abs(double(sol.theta(i)) - b / wsum) <= tol_b);
  }
  for (int c = 0; c < 6; ++c) {
    const int i = sins::misalignment_row(c), j = sins::misalignment_col(c);
    const double M = (means[2 * j](i) - means[2 * j + 1](i)) / (2 * kG);  // (f_i(j up) − f_i(j down))/(2g)
    CHECK(std::abs(double(sol.theta(6 + c)) - M) <= tol_k);
    CHECK(std::abs(double(cf.misalignment(i, j)) - M) <= tol_k);
  }
  // The perturbations make the estimates differ from the truth (the comparison above is not vacuous).
  CHECK(std::abs(double(sol.theta(0)) - truth(0)) > 1e-6);

  // Covariance for unit-weight rows (Var of a row of weight w: 1/w). b_i = Σ_j T_j·(r_j↑ + r_j↓)/(2ΣT):
  // Σ_j T_j²·(2/T_j)/(4(ΣT)²) = 1/(2ΣT); k_i = (r_i↑ − r_i↓)/(2g): 1/(2g²T_i); M_ij likewise with
  // T_j; all covariances zero (sum and difference of a pair are uncorrelated; axes' rows independent).
  Eigen::Matrix<double, 12, 12> want = Eigen::Matrix<double, 12, 12>::Zero();
  for (int i = 0; i < 3; ++i) {
    want(i, i) = 1 / (2 * (T[0] + T[1] + T[2]));
    want(3 + i, 3 + i) = 1 / (2 * kG * kG * T[i]);
  }
  for (int c = 0; c < 6; ++c) want(6 + c, 6 + c) = 1 / (2 * kG * kG * T[sins::misalignment_col(c)]);
  const Eigen::Matrix<double, 12, 12> got = sol.covariance.template cast<double>();
  for (int a = 0; a < 12; ++a)
    for (int b = 0; b < 12; ++b) {
      // relative to the diagonal's scale sqrt(want_aa·want_bb): off-diagonals must vanish to rounding
      const double scale = std::sqrt(want(a, a) * want(b, b));
      CHECK(std::abs(got(a, b) - want(a, b)) <= 64 * double(eps<S>()) * scale);
    }
  // The weighted residual sum: recomputed from θ̂ on the rounded data.
  double rss = 0;
  for (int p = 0; p < 6; ++p) {
    const V3 x = six_position_C(p).transpose() * f_N;
    const V3 res = means[p] - x - sins::triad_regressors<double>(x) * sol.theta.template cast<double>();
    rss += T[p / 2] * res.squaredNorm();
  }
  CHECK(std::abs(double(sol.residual_sum) - rss) <= 1e-3 * rss + 64 * double(eps<S>()) * kG * kG * 360);
  CHECK(rss > 0);
}

TEMPLATE_TEST_CASE("18-position accelerometers: noise-free means give back the injected errors",
                   "[triad_calibration]", float, double) {
  using S = TestType;
  const Eigen::Matrix<double, 12, 1> truth = injected(1e-3);
  // the library's f_N at 45° is vertical to 5e-9 g; a 1e-6 tilt here exercises the horizontal
  // part that the three azimuths turn through 0°, 120°, 240°
  const V3 f_N(1e-5, -2e-5, -kG);
  sins::TriadLeastSquares<S> ls;
  for (int a = 0; a < 3; ++a)
    for (int p = 0; p < 6; ++p) {
      const V3 x = (rot_down(2.0943951023931955 * a) * six_position_C(p)).transpose() * f_N;
      REQUIRE(ls.add(cast3<S>(x), cast3<S>(measure(truth, x)), S(20)) == sins::Status::ok);
    }
  CHECK(ls.segments() == 18);
  CHECK(ls.weight_sum() == S(360));
  sins::TriadSolution<S> sol;
  REQUIRE(ls.solve(sins::triad_all_parameters, sol).ok());
  const double e = double(eps<S>());
  for (int c = 0; c < 12; ++c) {
    const double scale = c < 3 ? 1.0 : kG;
    INFO("parameter " << c);
    CHECK(std::abs(double(sol.theta(c)) - truth(c)) * scale <= 64 * e * kG);
  }
  // noise-free: the residual is the data's rounding only
  CHECK(double(sol.residual_sum) <= 360 * 3 * (64 * e * kG) * (64 * e * kG));
}

TEMPLATE_TEST_CASE("±Ω rate table with the Earth rate: recovery, and the closed form agrees", "[triad_calibration]",
                   float, double) {
  using S = TestType;
  const Eigen::Matrix<double, 12, 1> truth = injected(1e-7);
  const double Tturn = 2 * 3.14159265358979323846 / kRate;  // one whole turn [s]
  sins::TriadLeastSquares<S> ls;
  Eigen::Matrix<S, 3, 1> means[6];
  for (int j = 0; j < 3; ++j)
    for (int sgn = 0; sgn < 2; ++sgn) {
      // axis j up on the table: over whole turns only the Earth rate along the axis stays
      V3 x = V3::Zero();
      x(j) = (sgn == 0 ? kRate : -kRate) + kEarthUp;
      means[2 * j + sgn] = cast3<S>(measure(truth, x));
      REQUIRE(ls.add(cast3<S>(x), means[2 * j + sgn], S(Tturn)) == sins::Status::ok);
    }
  sins::TriadSolution<S> sol;
  REQUIRE(ls.solve(sins::triad_all_parameters, sol).ok());
  sins::TriadErrors<S> cf;
  REQUIRE(sins::rate_table_closed_form<S>(means, S(kRate), S(kEarthUp), cf) == sins::Status::ok);
  const Eigen::Matrix<S, 12, 1> cft = cf.theta();
  const double e = double(eps<S>()), xmax = kRate + kEarthUp;
  for (int c = 0; c < 12; ++c) {
    const double scale = c < 3 ? 1.0 : xmax;
    INFO("parameter " << c);
    CHECK(std::abs(double(sol.theta(c)) - truth(c)) * scale <= 64 * e * xmax);
    CHECK(std::abs(double(cft(c)) - truth(c)) * scale <= 64 * e * xmax);
  }
  // The Earth-rate term matters: without it the closed-form bias is off by (1 + k)·w ≫ tolerance.
  sins::TriadErrors<S> no_earth;
  REQUIRE(sins::rate_table_closed_form<S>(means, S(kRate), S(0), no_earth) == sins::Status::ok);
  CHECK(std::abs(double(no_earth.bias(0)) - truth(0)) > 0.5 * kEarthUp);
}

TEMPLATE_TEST_CASE("A plan that cannot separate a parameter is refused naming it, outputs untouched",
                   "[triad_calibration]", float, double) {
  using S = TestType;
  const Eigen::Matrix<double, 12, 1> truth = injected(1e-3);
  const V3 f_N(0, 0, -kG);
  sins::TriadSolution<S> sol;
  sol.theta.setConstant(S(7));
  sol.covariance.setConstant(S(7));
  sol.residual_sum = S(7);

  SECTION("up positions only: each axis' bias, scale factor and misalignments are one column too many") {
    sins::TriadLeastSquares<S> ls;
    for (int p : {0, 2, 4}) {
      const V3 x = six_position_C(p).transpose() * f_N;
      REQUIRE(ls.add(cast3<S>(x), cast3<S>(measure(truth, x)), S(10)) == sins::Status::ok);
    }
    const sins::TriadSolveResult r = ls.solve(sins::triad_all_parameters, sol);
    CHECK(r.status == sins::TriadStatus::unobservable);
    CHECK(r.parameter == 0);                        // bias[x]
    CHECK(r.unobservable == sins::triad_all_parameters);  // 4 unknowns in 3 rows, for every axis
    CHECK(r.rank == 9);
    // ... while bias and scale factor alone are separable from these three positions
    sins::TriadSolution<S> ok;
    REQUIRE(ls.solve(sins::triad_bias_mask | sins::triad_scale_factor_mask, ok).ok());
  }
  SECTION("no position excites z: scale_factor[z], misalignment[x,z], misalignment[y,z] are dead columns") {
    sins::TriadLeastSquares<S> ls;
    for (int p : {0, 1, 2, 3}) {
      const V3 x = six_position_C(p).transpose() * f_N;
      REQUIRE(ls.add(cast3<S>(x), cast3<S>(measure(truth, x)), S(10)) == sins::Status::ok);
    }
    const auto mask = static_cast<std::uint16_t>(sins::triad_scale_factor_mask | sins::triad_misalignment_mask);
    const sins::TriadSolveResult r = ls.solve(mask, sol);
    CHECK(r.status == sins::TriadStatus::unobservable);
    CHECK(r.parameter == 5);  // scale_factor[z]
    CHECK(r.unobservable == ((1u << 5) | (1u << 7) | (1u << 9)));
  }
  SECTION("nothing accumulated, nothing asked") {
    sins::TriadLeastSquares<S> ls;
    CHECK(ls.solve(sins::triad_all_parameters, sol).status == sins::TriadStatus::no_segments);
    REQUIRE(ls.add(Eigen::Matrix<S, 3, 1>(S(0), S(0), S(-9.8f)), Eigen::Matrix<S, 3, 1>::Zero(), S(1)) ==
            sins::Status::ok);
    CHECK(ls.solve(0, sol).status == sins::TriadStatus::no_parameters);
    CHECK(ls.solve(0x1000, sol).status == sins::TriadStatus::no_parameters);
    // bad segments leave the accumulator unchanged
    const Eigen::Matrix<S, 12, 12> R = ls.r_factor();
    CHECK(ls.add(Eigen::Matrix<S, 3, 1>::Zero(), Eigen::Matrix<S, 3, 1>::Zero(), S(0)) == sins::Status::bad_parameter);
    CHECK(ls.add(Eigen::Matrix<S, 3, 1>::Constant(std::numeric_limits<S>::quiet_NaN()), Eigen::Matrix<S, 3, 1>::Zero(),
                 S(1)) == sins::Status::non_finite_input);
    CHECK(ls.r_factor() == R);
    CHECK(ls.segments() == 1);
  }
  CHECK((sol.theta.array() == S(7)).all());
  CHECK((sol.covariance.array() == S(7)).all());
  CHECK(sol.residual_sum == S(7));
}

TEMPLATE_TEST_CASE("Weights: one segment of weight 2T is two of weight T", "[triad_calibration]", float, double) {
  using S = TestType;
  const Eigen::Matrix<double, 12, 1> truth = injected(1e-3);
  const V3 f_N(0, 0, -kG);
  sins::TriadLeastSquares<S> once, twice;
  for (int p = 0; p < 6; ++p) {
    const V3 x = six_position_C(p).transpose() * f_N;
    const Eigen::Matrix<S, 3, 1> y = cast3<S>(measure(truth, x) + perturbation(p));
    const S T = S(10 + 5 * p);
    REQUIRE(once.add(cast3<S>(x), y, p == 3 ? S(2) * T : T) == sins::Status::ok);
    REQUIRE(twice.add(cast3<S>(x), y, T) == sins::Status::ok);
    if (p == 3) REQUIRE(twice.add(cast3<S>(x), y, T) == sins::Status::ok);
  }
  sins::TriadSolution<S> a, b, c;
  REQUIRE(once.solve(sins::triad_all_parameters, a).ok());
  REQUIRE(twice.solve(sins::triad_all_parameters, b).ok());
  const double e = double(eps<S>());
  for (int k = 0; k < 12; ++k) {
    const double scale = k < 3 ? 1.0 : kG;
    CHECK(std::abs(double(a.theta(k) - b.theta(k))) * scale <= 64 * e * kG);
    CHECK(std::abs(double(a.covariance(k, k) - b.covariance(k, k))) <= 64 * e * double(a.covariance(k, k)));
  }
  CHECK(std::abs(double(a.residual_sum - b.residual_sum)) <= 1e-3 * double(a.residual_sum));
  // ... and the weight is not ignored: weight T once differs from 2T
  sins::TriadLeastSquares<S> plain;
  for (int p = 0; p < 6; ++p) {
    const V3 x = six_position_C(p).transpose() * f_N;
    REQUIRE(plain.add(cast3<S>(x), cast3<S>(measure(truth, x) + perturbation(p)), S(10 + 5 * p)) == sins::Status::ok);
  }
  REQUIRE(plain.solve(sins::triad_all_parameters, c).ok());
  CHECK(std::abs(double(c.covariance(0, 0) - a.covariance(0, 0))) > 0.05 * double(a.covariance(0, 0)));
}

TEST_CASE("The docs/calibration.md §11 snippet compiles and runs", "[triad_calibration]") {
  constexpr int P = 6;
  const double N = 2e-3;  // white noise density [m/s/√s]
  Eigen::Vector3d x_bar[P], y_bar[P];
  double T[P];
  for (int p = 0; p < P; ++p) {
    x_bar[p] = six_position_C(p).transpose() * V3(0, 0, -kG);
    y_bar[p] = measure(injected(1e-3), x_bar[p]);
    T[p] = 60;
  }
  bool solved = false;
  // ---- the snippet, as in the docs ----
  sins::TriadLeastSquares<double> ls;
  for (int p = 0; p < P; ++p)                        // x̄_p, ȳ_p: Eigen::Vector3d; T_p: dwell [s]
    if (ls.add(x_bar[p], y_bar[p], T[p]) != sins::Status::ok) { /* NaN or T_p <= 0: segment ignored */ }
  sins::TriadSolution<double> sol;
  const sins::TriadSolveResult r = ls.solve(sins::triad_all_parameters, sol);
  if (r.status == sins::TriadStatus::unobservable) {
    // r.parameter: the first index (PARAMETER_NAMES order) the plan cannot separate; sol untouched
  } else if (r.ok()) {
    const auto e = sins::TriadErrors<double>::from_theta(sol.theta);  // bias, scale_factor, misalignment
    const Eigen::Matrix<double, 12, 12> P_theta = N * N * sol.covariance;  // white noise of density N
    // ---- end of the snippet ----
    solved = true;
    CHECK(std::abs(e.bias(0) - 1e-3) <= 64 * Eigen::NumTraits<double>::epsilon() * kG);
    CHECK(std::abs(P_theta(0, 0) - N * N / (6 * 60)) <= 1e-12 * N * N / (6 * 60));  // σ_b² = N²/(6T)
  }
  CHECK(solved);
}

}  // namespace triad_test

template class sins::TriadLeastSquares<float>;
template class sins::TriadLeastSquares<double>;
template class sins::TriadLeastSquares<float, 21>;
template class sins::TriadLeastSquares<double, 21>;
template struct sins::TriadErrors<float>;
template struct sins::TriadErrors<double>;
