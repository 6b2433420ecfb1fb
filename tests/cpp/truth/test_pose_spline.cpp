// pose_spline.hpp: the not-a-knot quintic interpolant (exactness, continuity, sample
// reproduction, float and double), the quaternion double cover, and bad input naming the row.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <type_traits>
#include <vector>

#include "sins/truth/pose_spline.hpp"
#include "sins/truth/truth_from_poses.hpp"
#include "test_tolerances.hpp"

using sins::FitDiagnostic;
using sins::Status;

namespace {
using V1 = Eigen::Matrix<double, 1, 1>;
// An arbitrary quintic and its derivatives (closed form).
double quintic(double x, int d) {
  const double c[6] = {1.0, 2.0, -3.0, 0.5, -0.2, 0.1};
  double s = 0.0;
  for (int k = d; k <= 5; ++k) {
    double f = 1.0;
    for (int j = k - d + 1; j <= k; ++j) f *= j;
    s += c[k] * f * std::pow(x, k - d);
  }
  return s;
}
}  // namespace

TEST_CASE("the not-a-knot quintic spline reproduces a quintic exactly, derivatives included", "[pose_spline]") {
  // A degree-5 polynomial is its own not-a-knot quintic interpolant, on any (uneven) grid.
  std::vector<double> t;
  std::vector<V1> y;
  for (int i = 0; i < 12; ++i) {
    t.push_back(0.3 * i + 0.05 * std::sin(i));
    y.push_back(V1(quintic(t.back(), 0)));
  }
  sins::PiecewiseQuintic<double, 1> c;
  FitDiagnostic d;
  REQUIRE(sins::fit_interpolating_quintic<double, 1>(t, y, &c, &d, "y") == Status::ok);
  double err[4] = {0, 0, 0, 0};
  for (double x = 0.0; x <= t.back(); x += 0.007)
    for (int k = 0; k < 4; ++k) err[k] = std::max(err[k], std::abs(c.derivative(c.piece(x), x, k)[0] - quintic(x, k)));
  INFO("max errors: value " << err[0] << ", 1st " << err[1] << ", 2nd " << err[2] << ", 3rd " << err[3]);
  // |y| ≤ ~20 on [0, 3.3]: a few hundred ulps of the values, amplified by 1/h per derivative (h ≈ 0.3).
  CHECK(err[0] < 1e-12);
  CHECK(err[1] < 1e-11);
  CHECK(err[2] < 1e-10);
  CHECK(err[3] < 1e-9);
}

TEMPLATE_TEST_CASE("the spline is C4 at the knots, C5 at the not-a-knots, and passes through the samples",
                   "[pose_spline]", float, double) {
  using S = TestType;
  using V3 = sins::Vec3<S>;
  // Earth-centred samples of a wobbling climb (|R| ≈ 6.4e6 m, 10 Hz), in float and double.
  std::vector<S> t;
  std::vector<V3> R;
  for (int i = 0; i < 40; ++i) {
    const double ti = 0.1 * i;
    t.push_back(S(ti));
    R.push_back(V3(S(100.0 * ti + 3.0 * std::sin(2.0 * ti)), S(6.4e6 + 50.0 * ti * ti), S(20.0 * std::cos(1.3 * ti))));
  }
  sins::PiecewiseQuintic<S, 3> c;
  FitDiagnostic d;
  REQUIRE(sins::fit_interpolating_quintic<S, 3>(t, R, &c, &d, "R_B") == Status::ok);
  // Samples: both ends of every piece give R_i (the right end of piece i−1 is not its Taylor origin).
  S dev = S(0);
  for (std::size_t i = 0; i + 1 < t.size(); ++i) {
    dev = std::max(dev, (c.derivative(i, t[i], 0) - R[i]).norm());
    dev = std::max(dev, (c.derivative(i, t[i + 1], 0) - R[i + 1]).norm());
  }
  // Round-off of the stored position itself: the coordinates are rounded to ε·|R| (6.4e6 m), the
  // spline adds a few roundings of the same size: 8 ulps of |R|.
  const S scale_R = S(6.4e6);
  INFO("sample reproduction " << dev << " m");
  CHECK(dev <= sins_test::ulps(S(8)) * scale_R);
  // Continuity of the derivatives 1…4 at every interior knot (left piece at its right end vs
  // right piece at its origin), relative to each derivative's scale (max over the curve).
  for (int k = 1; k <= 5; ++k) {
    S scale = S(0), jump = S(0), jump_nak = S(0);
    for (std::size_t i = 1; i + 1 < t.size(); ++i) {
      const V3 left = c.derivative(i - 1, t[i], k), right = c.derivative(i, t[i], k);
      scale = std::max(scale, right.norm());
      const bool not_a_knot = i == 1 || i == 2 || i + 3 == t.size() || i + 2 == t.size();
      (not_a_knot ? jump_nak : jump) = std::max(not_a_knot ? jump_nak : jump, (left - right).norm());
    }
    INFO("derivative " << k << ": jump " << jump << " (not-a-knots " << jump_nak << "), scale " << scale);
    // Round-off bound: the spline is solved relative to R_0, so its coefficients carry ε·D with D
    // the distance travelled (≤ 1e3 m here), and the k-th derivative divides by h^k (h = 0.1 s):
    // 1e3 ulps of D/h^k (the collocation system's condition number is O(10), ×6 terms, margin).
    const S roundoff = sins_test::ulps(S(1e3)) * S(1e3) / std::pow(S(0.1), S(k));
    CHECK(jump_nak <= roundoff);
    if (k <= 4)
      CHECK(jump <= roundoff);
    else if (std::is_same<S, double>::value)  // the 5th derivative does jump at the knots (≈ h·|R⁽⁶⁾| ≈ 10)
      CHECK(jump > S(100) * roundoff);
  }
}

TEST_CASE("Gauss-Legendre with 8 nodes integrates degree 15 exactly and not degree 16", "[pose_spline]") {
  const sins::GaussLegendre<8> gl;
  double wsum = 0.0;
  for (std::size_t j = 0; j < 8; ++j) wsum += gl.w[j];
  CHECK(wsum == Approx(2.0).epsilon(1e-15));
  for (int k = 0; k <= 16; ++k) {
    double s = 0.0;
    for (std::size_t j = 0; j < 8; ++j) s += gl.w[j] * std::pow(gl.x[j], k);
    const double exact = k % 2 ? 0.0 : 2.0 / (k + 1);  // ∫_{-1}^{1} x^k dx
    INFO("k = " << k << ": " << s << " vs " << exact);
    if (k <= 15)
      CHECK(std::abs(s - exact) < 1e-15);
    else  // error of the 8-point rule on x^16: 2^17·(8!)^4·16!/(17·(16!)^3) = 4.7e-5
      CHECK(std::abs(s - exact) > 1e-6);
  }
}

TEST_CASE("quaternion samples: double cover handled, non-unit and too sparse refused with the row", "[pose_spline]") {
  using Qd = sins::Quat<double>;
  using Vd = sins::Vec3<double>;
  std::vector<double> t;
  std::vector<Vd> R;
  std::vector<Qd> q;
  for (int i = 0; i < 10; ++i) {
    t.push_back(0.1 * i);
    R.push_back(Vd(0.0, 6.4e6 + i, 0.0));
    q.push_back(Qd(Eigen::AngleAxisd(0.2 * i, Vd(1, 2, 3).normalized())));
  }
  sins::PoseSpline<double> ref, flipped;
  FitDiagnostic d;
  REQUIRE(sins::fit_pose_spline(t, R, q, &ref, &d) == Status::ok);
  auto q2 = q;
  for (std::size_t i = 1; i < q2.size(); i += 2) q2[i].coeffs() *= -1.0;  // same rotations, every other sign flipped
  REQUIRE(sins::fit_pose_spline(t, R, q2, &flipped, &d) == Status::ok);
  double dmax = 0.0;
  for (double x = 0.0; x <= 0.9; x += 0.01) {
    const auto a = ref.evaluate(x), b = flipped.evaluate(x);
    dmax = std::max(dmax, (a.omega_S - b.omega_S).norm() + (a.q_B_S.coeffs() - b.q_B_S.coeffs()).norm());
  }
  CHECK(dmax < 1e-14);  // the flips are undone exactly: the same spline to round-off

  struct Bad {
    const char* what;
    std::size_t row;
    const char* field;
    Status status;
  };
  auto expect = [&](const std::vector<double>& tt, const std::vector<Vd>& RR, const std::vector<Qd>& qq, Bad b) {
    sins::PoseSpline<double> s = ref;
    FitDiagnostic dd;
    const Status st = sins::fit_pose_spline(tt, RR, qq, &s, &dd);
    INFO(b.what << ": status " << sins::to_string(st) << ", row " << dd.row << ", field " << dd.field << ": "
                << dd.message);
    CHECK(st == b.status);
    CHECK(dd.row == b.row);
    CHECK(std::strcmp(dd.field, b.field) == 0);
    CHECK(s.position.knots == ref.position.knots);  // output untouched
  };
  {
    auto tt = t;
    tt[4] = tt[3];
    expect(tt, R, q, {"duplicate time", 4, "t", Status::time_not_increasing});
    tt[4] = tt[3] - 0.01;
    expect(tt, R, q, {"unsorted time", 4, "t", Status::time_not_increasing});
    tt = t;
    tt[6] = std::numeric_limits<double>::quiet_NaN();
    expect(tt, R, q, {"NaN time", 6, "t", Status::non_finite_input});
  }
  {
    auto RR = R;
    RR[7].y() = std::numeric_limits<double>::quiet_NaN();
    expect(t, RR, q, {"NaN position", 7, "R_B", Status::non_finite_input});
    RR = R;
    RR[2] = Vd(10.0, 0.0, 0.0);
    expect(t, RR, q, {"local (not Earth-centred) position", 2, "R_B", Status::bad_parameter});
  }
  {
    auto qq = q;
    qq[5].coeffs() *= 1.001;
    expect(t, R, qq, {"non-unit quaternion", 5, "q_B_S", Status::degenerate_quaternion});
    qq = q;
    qq[3].x() = std::numeric_limits<double>::quiet_NaN();
    expect(t, R, qq, {"NaN quaternion", 3, "q_B_S", Status::non_finite_input});
    qq = q;
    qq[6] = qq[5] * Qd(Eigen::AngleAxisd(1.7, Vd::UnitZ()));  // 97° from row 5
    expect(t, R, qq, {"too sparse", 6, "q_B_S", Status::bad_parameter});
  }
  {
    const std::vector<double> tt(t.begin(), t.begin() + 5);
    const std::vector<Vd> RR(R.begin(), R.begin() + 5);
    const std::vector<Qd> qq(q.begin(), q.begin() + 5);
    expect(tt, RR, qq, {"too few samples", FitDiagnostic::npos, "t", Status::size_mismatch});
  }
}
