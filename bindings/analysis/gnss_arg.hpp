// bindings/analysis/gnss_arg.hpp — the GNSS error model and schedule (analysis/gnss_simulation.hpp,
// GnssErrorParams) from Python: the keyword arguments of sins._core.simulate_gnss, or a dict with
// the same keys (the Monte Carlo's gnss=). Every check raises ValueError/TypeError naming the key.
#pragma once

#include <pybind11/pybind11.h>

#include <string>
#include <vector>

#include "alignment_arg.hpp"
#include "bind_common.hpp"
#include "sins/analysis/gnss_simulation.hpp"

namespace sins_py {

/// GnssErrorParams from simulate_gnss's arguments (first_fix_t None: t_first); outage names into *names.
inline sins::GnssErrorParams<double> gnss_params(double rate_hz, const py::handle& first_o, const py::handle& srw,
                                                 const py::handle& svw, const py::handle& srg, const py::handle& tau,
                                                 double latency, const py::handle& lever, bool with_position,
                                                 bool with_velocity, bool report_model_sigma, const py::handle& rep_r,
                                                 const py::handle& rep_v, const py::handle& outages, double t_first,
                                                 std::vector<std::string>* names, const std::string& prefix = "") {
  sins::GnssErrorParams<double> p;
  p.rate_hz = rate_hz;
  p.first_fix_t = first_o.is_none() ? t_first : py::cast<double>(first_o);
  p.sigma_r_white_ned = vec3_field(srw, prefix + "sigma_r_white_ned");
  p.sigma_v_white_ned = vec3_field(svw, prefix + "sigma_v_white_ned");
  p.sigma_r_gm_ned = vec3_field(srg, prefix + "sigma_r_gm_ned");
  p.tau_r_gm = vec3_field(tau, prefix + "tau_r_gm");
  p.latency = latency;
  p.lever_arm_S = vec3_field(lever, prefix + "lever_arm_S");
  p.with_position = with_position, p.with_velocity = with_velocity;
  p.report_model_sigma = report_model_sigma;
  p.reported_sigma_r_ned = vec3_field(rep_r, prefix + "reported_sigma_r_ned");
  p.reported_sigma_v_ned = vec3_field(rep_v, prefix + "reported_sigma_v_ned");
  for (const py::handle& w : outages) {
    const py::sequence s = py::reinterpret_borrow<py::sequence>(w);
    if (s.size() != 2 && s.size() != 3)
      throw py::value_error(prefix + "outages: each window is (start, end) or (start, end, name)");
    const std::string nm = s.size() == 3 ? s[2].cast<std::string>() : std::string();
    const char* what = "";
    if (!is_ok(p.add_outage(s[0].cast<double>(), s[1].cast<double>(), nm.c_str(), &what)))
      throw py::value_error(prefix + std::string(what));
    if (names) names->push_back(nm);
  }
  return p;
}

/// GnssErrorParams from a dict of simulate_gnss's keyword names (absent keys: its defaults);
/// an unknown key is refused. Messages start with `prefix` (e.g. "gnss.").
inline sins::GnssErrorParams<double> gnss_params_from_dict(const py::handle& obj, double t_first,
                                                           const std::string& prefix) {
  if (!py::isinstance<py::dict>(obj)) throw py::type_error(prefix + ": expected a dict of simulate_gnss's keywords");
  const py::dict d = py::reinterpret_borrow<py::dict>(obj);
  static const char* const keys[] = {"rate_hz", "first_fix_t", "sigma_r_white_ned", "sigma_v_white_ned",
                                     "sigma_r_gm_ned", "tau_r_gm", "latency", "lever_arm_S", "with_position",
                                     "with_velocity", "report_model_sigma", "reported_sigma_r_ned",
                                     "reported_sigma_v_ned", "outages"};
  for (auto item : d) {
    const std::string k = py::cast<std::string>(py::str(item.first));
    bool known = false;
    for (const char* key : keys) known = known || k == key;
    if (!known) throw py::value_error(prefix + ": unknown key '" + k + "' (the keywords of sins._core.simulate_gnss)");
  }
  auto get = [&](const char* k, py::object dflt) { return d.contains(k) ? py::reinterpret_borrow<py::object>(d[k]) : dflt; };
  auto num = [&](const char* k, double dflt) {
    const py::object o = get(k, py::float_(dflt));
    if (!(py::isinstance<py::float_>(o) || py::isinstance<py::int_>(o)) || py::isinstance<py::bool_>(o))
      throw py::type_error(prefix + "." + k + ": expected a number");
    return py::cast<double>(o);
  };
  auto flag = [&](const char* k, bool dflt) {
    const py::object o = get(k, py::bool_(dflt));
    if (!py::isinstance<py::bool_>(o)) throw py::type_error(prefix + "." + k + ": expected True or False");
    return py::cast<bool>(o);
  };
  return gnss_params(num("rate_hz", 1.0), get("first_fix_t", py::none()), get("sigma_r_white_ned", py::float_(0.0)),
                     get("sigma_v_white_ned", py::float_(0.0)), get("sigma_r_gm_ned", py::float_(0.0)),
                     get("tau_r_gm", py::float_(100.0)), num("latency", 0.0), get("lever_arm_S", py::float_(0.0)),
                     flag("with_position", true), flag("with_velocity", true), flag("report_model_sigma", true),
                     get("reported_sigma_r_ned", py::float_(1.0)), get("reported_sigma_v_ned", py::float_(1.0)),
                     get("outages", py::list()), t_first, nullptr, prefix + ".");
}

}  // namespace sins_py
