// bindings/analysis/bind_aided_replay.cpp — the aided replay loop (analysis/aided_replay.hpp) over
// numpy arrays, GIL released; the Python front end (sins.aided, python -m sins replay --gnss)
// validates the log and the GNSS file first and turns a stop into a message naming the fix's line.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "bind_common.hpp"
#include "log_arg.hpp"
#include "sins/analysis/aided_replay.hpp"
#include "sins/sins.hpp"

namespace sins_py {
namespace {

using array_i64 = py::array_t<std::int64_t, py::array::c_style>;
using array_i32 = py::array_t<std::int32_t, py::array::c_style>;

struct Args {
  LogArg log;
  std::string gravity;
  int coning;
  double max_dt;
  sins::ImuErrorParams<double> imu;
  sins::Vec3<double> sig_r, sig_v, sig_att, lever, sig_lever;
  std::vector<sins::GnssFix<double>> fixes;
  std::vector<double> out_s, out_e;
  int stride, max_rej;
  bool smooth;
  double chi2_scale;
};

template <class Layout>
py::dict run(const Args& A) {
  constexpr int ns = Layout::size;
  const LogArg& L = A.log;
  const py::ssize_t n = L.t.shape(0);
  sins::AidedReplayConfig<double> cfg;
  cfg.increments = L.increments;
  cfg.frame = sins::BaseFrame<double>::at_site(L.e0.position.lat, L.e0.position.lon, 0.0, L.t.data()[0]);
  cfg.C_S_I = L.q_S_I.toRotationMatrix();
  auto& mc = cfg.filter.mechanization;
  mc.coning_samples = L.increments ? A.coning : 1;
  mc.max_dt = A.max_dt;
  set_gravity(A.gravity, cfg.frame, &mc.gravity);
  cfg.filter.imu = A.imu;
  cfg.filter.sigma_position_B = A.sig_r;
  cfg.filter.sigma_velocity_B = A.sig_v;
  cfg.filter.sigma_attitude_B = A.sig_att;
  cfg.filter.lever_arm_S = A.lever;
  cfg.filter.sigma_lever_arm_S = A.sig_lever;
  for (double& g : cfg.filter.chi2_gate) g *= A.chi2_scale;
  cfg.output_stride = A.stride;
  cfg.max_consecutive_rejections = A.max_rej;
  cfg.outage_start = A.out_s.data();
  cfg.outage_end = A.out_e.data();
  cfg.n_outages = A.out_s.size();
  {
    const char* what = "";
    sins::ErrorStateFilterConfig<double> probe = cfg.filter;
    probe.frame.C_B_E0 = cfg.frame.C_B_E0;
    if (!is_ok(probe.validate(&what))) throw py::value_error(std::string("filter configuration: ") + what);
  }
  sins::NavState<double> x0;
  sins::base_from_earth(cfg.frame, L.e0, L.t.data()[0], &x0.R_B, &x0.V_B, &x0.q_B_S);
  const std::size_t m = A.fixes.size();
  const py::ssize_t R = py::ssize_t(sins::aided_replay_max_rows(L.increments, mc.coning_samples, std::size_t(n),
                                                                A.stride, m));
  auto v3 = [&]() { return new_array(R, 3); };
  array_d to = new_array(R, -1), Rb = v3(), Vb = v3(), q = new_array(R, 4), lat = new_array(R, -1),
          lon = new_array(R, -1), h = new_array(R, -1), vn = v3(), rpy = v3();
  array_d sR = v3(), srn = v3(), sV = v3(), sA = v3(), bg = v3(), ba = v3(), sbg = v3(), sba = v3(), la = v3(), sla = v3();
  array_d kg = v3(), ka = v3(), skg = v3(), ska = v3();
  array_d mg = new_array(R, 6), ma = new_array(R, 6), smg = new_array(R, 6), sma = new_array(R, 6);
  array_d Pl(std::vector<py::ssize_t>{ns, ns});
  std::fill(Pl.mutable_data(), Pl.mutable_data() + Pl.size(), 0.0);
  array_i64 idx(std::vector<py::ssize_t>{R});
  array_i32 upd(std::vector<py::ssize_t>{R});
  const py::ssize_t Rs = A.smooth ? R : 0;
  array_d Pp(std::vector<py::ssize_t>{Rs, ns, ns}), Phi(std::vector<py::ssize_t>{Rs, ns, ns}),
      Pn(std::vector<py::ssize_t>{Rs, ns, ns}), dx(std::vector<py::ssize_t>{Rs, ns});
  if (A.smooth) {  // the last row's step is never written: identity / P / zero
    std::fill(Pp.mutable_data(), Pp.mutable_data() + Pp.size(), 0.0);
    std::fill(Phi.mutable_data(), Phi.mutable_data() + Phi.size(), 0.0);
    std::fill(Pn.mutable_data(), Pn.mutable_data() + Pn.size(), 0.0);
    std::fill(dx.mutable_data(), dx.mutable_data() + dx.size(), 0.0);
  }
  sins::AidedReplayOutputs o;
  o.nav.t = to.mutable_data(), o.nav.R_B = Rb.mutable_data(), o.nav.V_B = Vb.mutable_data();
  o.nav.q_B_S = q.mutable_data(), o.nav.lat = lat.mutable_data(), o.nav.lon = lon.mutable_data();
  o.nav.height = h.mutable_data(), o.nav.v_ned = vn.mutable_data(), o.nav.rpy = rpy.mutable_data();
  o.sample_index = idx.mutable_data(), o.updated = upd.mutable_data();
  o.sigma_R_B = sR.mutable_data(), o.sigma_r_ned = srn.mutable_data(), o.sigma_V_B = sV.mutable_data();
  o.sigma_attitude_B = sA.mutable_data(), o.gyro_bias_S = bg.mutable_data(), o.accel_bias_S = ba.mutable_data();
  o.sigma_gyro_bias_S = sbg.mutable_data(), o.sigma_accel_bias_S = sba.mutable_data();
  o.lever_arm_S = la.mutable_data(), o.sigma_lever_arm_S = sla.mutable_data();
  o.gyro_scale_S = kg.mutable_data(), o.accel_scale_S = ka.mutable_data();
  o.sigma_gyro_scale_S = skg.mutable_data(), o.sigma_accel_scale_S = ska.mutable_data(), o.P_last = Pl.mutable_data();
  o.gyro_misalignment_S = mg.mutable_data(), o.accel_misalignment_S = ma.mutable_data();
  o.sigma_gyro_misalignment_S = smg.mutable_data(), o.sigma_accel_misalignment_S = sma.mutable_data();
  if (A.smooth) o.P_post = Pp.mutable_data(), o.Phi = Phi.mutable_data(), o.P_prior_next = Pn.mutable_data(), o.dx_next = dx.mutable_data();
  const py::ssize_t M = py::ssize_t(m);
  array_i32 outcome(std::vector<py::ssize_t>{M}), dim(std::vector<py::ssize_t>{M});
  array_d ta = new_array(M, -1), y = new_array(M, 6), sy = new_array(M, 6), nis = new_array(M, -1);
  std::fill(outcome.mutable_data(), outcome.mutable_data() + M, 0);
  std::fill(dim.mutable_data(), dim.mutable_data() + M, 0);
  std::fill(ta.mutable_data(), ta.mutable_data() + M, std::nan(""));  // not reached: no instant
  std::fill(y.mutable_data(), y.mutable_data() + 6 * M, 0.0);
  std::fill(sy.mutable_data(), sy.mutable_data() + 6 * M, 0.0);
  std::fill(nis.mutable_data(), nis.mutable_data() + M, 0.0);
  sins::AidedFixOutputs fo;
  fo.outcome = outcome.mutable_data(), fo.t_applied = ta.mutable_data(), fo.dim = dim.mutable_data();
  fo.y = y.mutable_data(), fo.sigma = sy.mutable_data(), fo.nis = nis.mutable_data();
  std::size_t rows = 0, failed_at = 0, failed_fix = 0, unused = 0;
  sins::Status s;
  {
    py::gil_scoped_release release;
    s = sins::aided_replay<double, Layout>(cfg, x0, L.t.data(), L.a.data(), L.b.data(), std::size_t(n),
                                           A.fixes.data(), m, o, fo, &rows, &failed_at, &failed_fix, &unused);
  }
  const py::ssize_t r = py::ssize_t(rows);
  auto cut = [&](const py::array& arr) { return arr[py::slice(0, r, 1)]; };
  py::dict d;
  d["status"] = std::string(sins::to_string(s));
  d["status_code"] = s;  // sins.Status
  d["ok"] = is_ok(s);
  d["failed_at"] = failed_at;
  d["failed_fix"] = failed_fix == std::numeric_limits<std::size_t>::max() ? py::int_(-1) : py::int_(failed_fix);
  d["unused_samples"] = unused;
  d["t"] = cut(to), d["R_B"] = cut(Rb), d["V_B"] = cut(Vb), d["q_B_S"] = cut(q), d["lat"] = cut(lat);
  d["lon"] = cut(lon), d["height"] = cut(h), d["v_ned"] = cut(vn), d["rpy"] = cut(rpy);
  d["sample_index"] = cut(idx), d["updated"] = cut(upd);
  d["sigma_R_B"] = cut(sR), d["sigma_r_ned"] = cut(srn), d["sigma_V_B"] = cut(sV), d["sigma_attitude_B"] = cut(sA);
  d["gyro_bias_S"] = cut(bg), d["accel_bias_S"] = cut(ba), d["sigma_gyro_bias_S"] = cut(sbg);
  d["sigma_accel_bias_S"] = cut(sba), d["lever_arm_S"] = cut(la), d["sigma_lever_arm_S"] = cut(sla);
  d["gyro_scale_S"] = cut(kg), d["accel_scale_S"] = cut(ka), d["sigma_gyro_scale_S"] = cut(skg);
  d["sigma_accel_scale_S"] = cut(ska), d["P_last"] = Pl;
  d["gyro_misalignment_S"] = cut(mg), d["accel_misalignment_S"] = cut(ma);
  d["sigma_gyro_misalignment_S"] = cut(smg), d["sigma_accel_misalignment_S"] = cut(sma);
  if (A.smooth) d["P_post"] = cut(Pp), d["Phi"] = cut(Phi), d["P_prior_next"] = cut(Pn), d["dx_next"] = cut(dx);
  d["fix_outcome"] = outcome, d["fix_t_applied"] = ta, d["fix_dim"] = dim, d["fix_y"] = y, d["fix_sigma"] = sy;
  d["fix_nis"] = nis;
  d["n_states"] = ns;
  write_frame(cfg.frame, &d);
  return d;
}

sins::Vec3<double> vec3_arg(const py::object& o, const char* name, bool nonneg) {
  array_d v = checked(o, name, 3, -1);
  const sins::Vec3<double> r = row3(v, 0);
  if (nonneg && !(r.array() >= 0.0).all()) throw py::value_error(std::string(name) + ": must be >= 0");
  return r;
}

}  // namespace

void bind_aided_replay(py::module_& m) {
  // ErrorStateFilterConfig::chi2_gate's defaults (the χ²_d quantile 1 − 1e-4, d = 1…6), for sins.aided's figure.
  py::tuple gate(6);
  const sins::ErrorStateFilterConfig<double> defaults{};
  for (std::size_t d = 0; d < 6; ++d) gate[d] = defaults.chi2_gate[d];
  m.attr("error_state_chi2_gate") = gate;
  m.def(
      "_aided_replay",
      [](const py::object& t_o, const py::object& a_o, const py::object& b_o, bool increments, double lat, double lon,
         double height, const py::object& v_o, const py::object& rpy_o, const py::object& mount_o,
         const std::string& gravity, int coning, double max_dt, const sins::ImuErrorParams<double>& imu,
         const py::object& sig_r, const py::object& sig_v, const py::object& sig_att, const py::object& lever,
         const py::object& sig_lever, bool estimate_lever_arm, const py::object& fix_t_o, const py::object& fix_r_o,
         const py::object& fix_sr_o, const py::object& fix_v_o, const py::object& fix_sv_o,
         const py::object& outages_o, int stride, int max_rej, bool smooth, double chi2_scale,
         bool estimate_scale_factors, bool estimate_misalignment) {
        Args A;
        A.log = log_arg(t_o, a_o, b_o, increments, lat, lon, height, v_o, rpy_o, mount_o, coning, max_dt);
        if (stride < 1) throw py::value_error("output_stride: must be >= 1");
        if (max_rej < 1) throw py::value_error("max_rejections: must be >= 1");
        if (!(chi2_scale > 0)) throw py::value_error("chi2_scale: must be > 0 (inf: gate off)");
        A.gravity = gravity, A.coning = coning, A.max_dt = max_dt, A.imu = imu;
        A.sig_r = vec3_arg(sig_r, "sigma_position", true), A.sig_v = vec3_arg(sig_v, "sigma_velocity", true);
        A.sig_att = vec3_arg(sig_att, "sigma_attitude", true), A.lever = vec3_arg(lever, "lever_arm", false);
        A.sig_lever = vec3_arg(sig_lever, "sigma_lever_arm", true);
        array_d ft = checked(fix_t_o, "fix_t", -1, -1);
        const py::ssize_t mf = ft.shape(0);
        array_d fr = checked(fix_r_o, "fix_r_E", mf, 3), fsr = checked(fix_sr_o, "fix_sigma_r_ned", mf, 3);
        const bool vel = !fix_v_o.is_none();
        array_d fv, fsv;
        if (vel) fv = checked(fix_v_o, "fix_v_E", mf, 3), fsv = checked(fix_sv_o, "fix_sigma_v_ned", mf, 3);
        A.fixes.resize(std::size_t(mf));
        for (py::ssize_t i = 0; i < mf; ++i) {
          sins::GnssFix<double>& f = A.fixes[std::size_t(i)];
          f.t = ft.data()[i];
          f.r_E = row3(fr, i), f.sigma_r_ned = row3(fsr, i);
          f.has_position = true;
          f.has_velocity = vel;
          if (vel) f.v_E = row3(fv, i), f.sigma_v_ned = row3(fsv, i);
          if (i > 0 && !(f.t > A.fixes[std::size_t(i - 1)].t))
            throw py::value_error("fix_t: must increase strictly (fix " + std::to_string(i) + ")");
          const char* what = "";
          if (!is_ok(f.validate(&what)))
            throw py::value_error("fix " + std::to_string(i) + ": field " + what + " is invalid");
        }
        array_d ou = checked(outages_o, "outages", -1, 2);
        for (py::ssize_t i = 0; i < ou.shape(0); ++i) {
          A.out_s.push_back(ou.data()[2 * i]);
          A.out_e.push_back(ou.data()[2 * i + 1]);
          if (!(ou.data()[2 * i] < ou.data()[2 * i + 1])) throw py::value_error("outages: each needs start < end");
        }
        A.stride = stride, A.max_rej = max_rej, A.smooth = smooth, A.chi2_scale = chi2_scale;
        // ErrorState24 (scale factors and lever arm) is not instantiated here: another filter in this TU's compile.
        if (estimate_lever_arm && estimate_scale_factors)
          throw py::value_error("estimate_scale_factors: not available together with the lever arm (no 24-state build)");
        if (estimate_lever_arm && estimate_misalignment)
          throw py::value_error("estimate_misalignment: not available together with the lever arm (no 36-state build)");
        if (estimate_misalignment) return run<sins::ErrorState33>(A);  // with the scale factors
        if (estimate_scale_factors) return run<sins::ErrorState21>(A);
        if (estimate_lever_arm) return run<sins::ErrorState18>(A);
        return run<sins::ErrorState15>(A);
      },
      py::arg("t"), py::arg("a"), py::arg("b"), py::arg("increments"), py::arg("lat"), py::arg("lon"),
      py::arg("height"), py::arg("v_ned"), py::arg("rpy"), py::arg("mount"), py::arg("gravity"),
      py::arg("coning_samples"), py::arg("max_dt"), py::arg("imu"), py::arg("sigma_position"),
      py::arg("sigma_velocity"), py::arg("sigma_attitude"), py::arg("lever_arm"), py::arg("sigma_lever_arm"),
      py::arg("estimate_lever_arm"), py::arg("fix_t"), py::arg("fix_r_E"), py::arg("fix_sigma_r_ned"),
      py::arg("fix_v_E"), py::arg("fix_sigma_v_ned"), py::arg("outages"), py::arg("output_stride"),
      py::arg("max_rejections"), py::arg("smooth"), py::arg("chi2_scale") = 1.0,
      py::arg("estimate_scale_factors") = false, py::arg("estimate_misalignment") = false,
      "Low-level aided replay (GIL released; analysis/aided_replay.hpp): the replay's log and initial state,\n"
      "the filter's IMU model (ImuErrorParams, SI), initial sigmas (B axes), lever arm (body axes) and GNSS fixes\n"
      "(t (m,) absolute [s], r_E, sigma_r_ned (m, 3), optional v_E, sigma_v_ned), outages (k, 2) [s];\n"
      "estimate_scale_factors: the 21-state layout (ErrorState21); estimate_misalignment: the 33-state one\n"
      "(ErrorState33: scale factors and misalignments). Returns a dict: status, ok, failed_at,\n"
      "failed_fix, the per-row / per-fix arrays written so far and P_last (n, n), the last row's covariance. Use\n"
      "sins.aided.aided_replay() instead.");
}

}  // namespace sins_py
