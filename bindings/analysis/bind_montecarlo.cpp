// bindings/analysis/bind_montecarlo.cpp — the Monte Carlo engine (include/sins/analysis/monte_carlo.hpp).
// The Python-facing API (statistics, progress bar, executors) is python/sins/montecarlo.py;
// this file exposes the raw moments of a study or of an aligned chunk, and the exact merge.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <type_traits>
#include <vector>

#include "alignment_arg.hpp"
#include "aiding_arg.hpp"
#include "sins/analysis/aided_monte_carlo.hpp"
#include "bind_common.hpp"
#include "progress_arg.hpp"
#include "sins/analysis/monte_carlo.hpp"
#include "truth/truth_arg.hpp"

namespace sins_py {
namespace {

py::dict moments_out(const sins::ErrorMoments& m) {
  const auto n_out = py::ssize_t(m.n_out);
  array_d mean = new_array(n_out, m.components), m2 = new_array(n_out, m.components);
  std::copy(m.mean.begin(), m.mean.end(), mean.mutable_data());
  std::copy(m.m2.begin(), m.m2.end(), m2.mutable_data());
  py::dict d;
  d["count"] = m.count;
  d["mean"] = mean;
  d["m2"] = m2;
  return d;
}

sins::ErrorMoments moments_in(const py::handle& obj, const char* name) {
  py::dict d = py::reinterpret_borrow<py::dict>(obj);
  const std::string mean_name = std::string(name) + "['mean']";
  const array_d probe = require_float64(d["mean"], mean_name.c_str());
  if (probe.ndim() != 2) throw py::value_error(mean_name + ": expected shape (n_out, components)");
  array_d mean = checked(d["mean"], mean_name.c_str(), -1, probe.shape(1));
  array_d m2 = checked(d["m2"], (std::string(name) + "['m2']").c_str(), mean.shape(0), mean.shape(1));
  sins::ErrorMoments m(std::size_t(mean.shape(0)), int(mean.shape(1)));
  m.count = py::cast<std::uint64_t>(d["count"]);
  std::copy(mean.data(), mean.data() + mean.size(), m.mean.begin());
  std::copy(m2.data(), m2.data() + m2.size(), m.m2.begin());
  return m;
}

template <class S>
py::dict run(const sins::TruthTrajectory<double>& truth, const sins::ImuErrorParams<double>& imu,
             sins::TermMask mask, std::uint64_t runs, std::uint64_t seed, unsigned threads, std::size_t stride,
             std::size_t block_size, std::size_t first_block, std::size_t end_block, sins::ImuForm form, int coning,
             const sins::GravityModel<double>& gm, bool keep_runs, const py::object& progress,
             const sins::InitialErrorParams<double>& init, const sins::AlignmentConfig& alignment, sins::IsaPath isa,
             const py::object& after_realization, const py::object& aided_obj) {
  sins::MonteCarloConfig<S> cfg;
  cfg.isa = isa;
  cfg.init = init;
  cfg.alignment = alignment;
  cfg.imu = {imu.gyro.cast<S>(), imu.accel.cast<S>()};
  cfg.terms = mask;
  cfg.runs = runs;
  cfg.seed = seed;
  cfg.threads = threads;
  cfg.output_stride = stride;
  cfg.block_size = block_size;
  cfg.first_block = first_block;
  cfg.end_block = end_block;
  cfg.form = form;
  cfg.mechanization.coning_samples = coning;
  cfg.mechanization.gravity = gm;  // gravity in double (the navigation scalar); max_dt: its 1 s default
  const char* what = nullptr;
  const sins::Status v = sins::validate(truth, cfg, &what);
  if (!is_ok(v)) throw py::value_error(std::string(what) + ": " + sins::to_string(v));
  // The aided Monte Carlo is bound for double only (the dispatcher refuses float): its float
  // instantiation (the filter in float on the engine) doubled the module's compile for a mode the
  // aided replay does not offer either.
  const bool aided = !aided_obj.is_none();
  sins::AidingConfig<double> aiding;
  if constexpr (std::is_same<S, double>::value) {
    if (aided) aiding = aiding_arg<double>(aided_obj, truth, sins::masked(cfg.imu, mask));
  }
  const std::size_t n_out = sins::output_count(truth.size(), stride);
  const std::uint64_t run0 = std::uint64_t(cfg.first_block) * block_size;
  const std::uint64_t run1 = std::min<std::uint64_t>(runs, std::uint64_t(cfg.chunk_end()) * block_size);
  array_d curves;
  double* curves_ptr = nullptr;
  if (keep_runs) {  // the stated bound, refused before allocating (sins::max_curves_bytes)
    const std::uint64_t bytes = sins::curves_bytes(run1 - run0, truth.size(), stride);
    if (bytes > sins::max_curves_bytes)
      throw py::value_error("keep_runs: the curves of " + std::to_string(run1 - run0) + " runs x " +
                            std::to_string(n_out) + " output times would need " + std::to_string(bytes) +
                            " bytes, above the bound of " + std::to_string(sins::max_curves_bytes) +
                            " bytes (sins.max_curves_bytes); keep fewer runs or a coarser output_every");
    curves = array_d(std::vector<py::ssize_t>{py::ssize_t(run1 - run0), py::ssize_t(n_out), sins::error_components});
    curves_ptr = curves.mutable_data();
  }
  // Called from the calling thread (GIL re-acquired): Ctrl-C cancels cleanly and is re-raised
  // after the join; a user callback returning False cancels too.
  bool interrupted = false;
  const sins::ProgressFn fn = progress_arg(progress, &interrupted);
  // Tests only (tests/python/test_montecarlo.py): run_monte_carlo's RealizationHook, called in the
  // worker thread (GIL acquired) after realization r is recorded, so that a test can order events
  // (hold a realization until the progress callback has answered) without timing. None: no hook.
  sins::RealizationHook hook;
  if (!after_realization.is_none())
    hook = [&after_realization](std::uint64_t r) {
      py::gil_scoped_acquire gil;
      after_realization(r);  // an exception is a worker failure (run_monte_carlo's contract)
    };
  sins::MonteCarloOutput out;
  sins::Status s;
  {
    py::gil_scoped_release release;
    if constexpr (std::is_same<S, double>::value) {
      s = aided ? sins::run_aided_monte_carlo(truth, cfg, aiding, out, curves_ptr, fn, &what, hook)
                : sins::run_monte_carlo(truth, cfg, out, curves_ptr, fn, &what, hook);
    } else {
      s = sins::run_monte_carlo(truth, cfg, out, curves_ptr, fn, &what, hook);
    }
  }
  if (interrupted) throw py::error_already_set();
  if (s == sins::Status::cancelled) {
    py::dict d;
    d["cancelled"] = true;
    return d;
  }
  if (!is_ok(s)) throw py::value_error(std::string(what ? what : "monte_carlo") + ": " + sins::to_string(s));
  py::dict d = moments_out(out.moments);
  d["cancelled"] = false;
  d["first_run"] = out.first_run;
  d["isa"] = std::string(sins::to_string(out.isa));
  d["t"] = [&] {
    array_d t = new_array(py::ssize_t(n_out), -1);
    for (std::size_t j = 0; j < n_out; ++j) t.mutable_data()[j] = truth.t[j * stride];
    return t;
  }();
  if (keep_runs) d["curves"] = curves;
  if (aided) d["consistency"] = moments_out(out.consistency);
  return d;
}

}  // namespace

void bind_montecarlo(py::module_& m) {
  m.attr("error_components") = sins::error_components;
  m.attr("max_curves_bytes") = sins::max_curves_bytes;
  m.def("curves_bytes", &sins::curves_bytes, py::arg("runs"), py::arg("n_samples"), py::arg("stride"),
        "Bytes of the kept curves (keep_runs) of `runs` realizations over a truth of n_samples at output "
        "`stride` (2**64 - 1 on overflow); refused above max_curves_bytes.");
  m.def("term_names", [] {
    std::vector<std::string> names;
    for (int s = 0; s < 2; ++s)
      for (int k = 0; k < sins::term_kind_count; ++k)
        if (sins::is_sensor_term(s, sins::TermKind(k)))
          names.push_back(std::string(s == 0 ? "gyro" : "accel") + "." + sins::term_kind_names[k]);
    for (const char* k : sins::init_kind_names) names.push_back(std::string("init.") + k);
    return names;
  }, "All error-term names accepted by monte_carlo ('gyro.bias', ..., 'gyro.g_sensitivity', 'accel.bias', ...,\n"
     "'accel.quantization', 'init.attitude', 'init.velocity', 'init.position', 'init.azimuth').");

  m.def(
      "_monte_carlo_moments",
      [](const py::object& truth_obj, const sins::SensorErrorParams<double>& gyro,
         const sins::SensorErrorParams<double>& accel, const std::vector<std::string>& terms, std::uint64_t runs,
         std::uint64_t seed, unsigned threads, std::size_t stride, std::size_t block_size, std::size_t first_block,
         std::size_t end_block, const std::string& form, int coning, const std::string& gravity_model, const py::object& spin_obj,
         const std::string& scalar, bool keep_runs, const py::object& progress, const py::object& init_obj,
         const py::object& alignment_obj, const std::string& isa_name, const py::object& after_realization,
         const py::object& aided_obj) {
        sins::IsaPath isa = sins::IsaPath::automatic;
        if (!sins::isa_path_from_string(isa_name.c_str(), &isa))
          throw py::value_error("isa: must be 'auto', 'scalar', 'avx2' or 'avx512', got '" + isa_name + "'");
        sins::TermMask mask;
        for (const auto& t : terms)
          if (!is_ok(mask.add(t.c_str())))
            throw py::value_error("terms: unknown error term '" + t + "' (see sins.term_names())");
        if (runs < 2) throw py::value_error("runs: must be >= 2, got " + std::to_string(runs));
        if (form != "increments" && form != "rates") throw py::value_error("form: must be 'increments' or 'rates'");
        if (scalar != "double" && scalar != "float") throw py::value_error("scalar: must be 'double' or 'float'");
        const char* what = nullptr;
        if (!is_ok(gyro.validate(&what))) throw py::value_error(std::string("gyro.") + what + ": must be finite and >= 0");
        if (!is_ok(accel.validate(&what))) throw py::value_error(std::string("accel.") + what + ": must be finite and >= 0");
        const sins::GravityModel<double> gm = gravity_model_arg(gravity_model, spin_obj);
        const sins::TruthTrajectory<double> truth = truth_arg(truth_obj);
        const sins::ImuErrorParams<double> imu{gyro, accel};
        const auto f = form == "rates" ? sins::ImuForm::rates : sins::ImuForm::increments;
        const sins::InitialErrorParams<double> init = init_arg(init_obj);
        sins::TruthTrajectory<double> pad;  // outlives the run
        const sins::AlignmentConfig alignment = alignment_arg(alignment_obj, truth, gm, &pad);
        if (scalar == "float" && !aided_obj.is_none())
          throw py::value_error("scalar: the GNSS-aided Monte Carlo (gnss=) runs in double; got 'float'");
        if (scalar == "float")
          return run<float>(truth, imu, mask, runs, seed, threads, stride, block_size, first_block, end_block, f,
                            coning, gm, keep_runs, progress, init, alignment, isa, after_realization, aided_obj);
        return run<double>(truth, imu, mask, runs, seed, threads, stride, block_size, first_block, end_block, f,
                           coning, gm, keep_runs, progress, init, alignment, isa, after_realization, aided_obj);
      },
      py::arg("truth"), py::arg("gyro"), py::arg("accel"), py::arg("terms"), py::arg("runs"), py::arg("seed"),
      py::arg("threads") = 0, py::arg("output_stride") = 200, py::arg("block_size") = 4, py::arg("first_block") = 0,
      py::arg("end_block") = 0, py::arg("form") = "increments", py::arg("coning_samples") = 2, py::arg("gravity_model") = "central",
      py::arg("spin_axis_B") = py::none(), py::arg("scalar") = "double", py::arg("keep_runs") = false,
      py::arg("progress") = py::none(), py::arg("init") = py::none(), py::arg("alignment") = py::none(),
      py::arg("isa") = "auto", py::arg("_after_realization") = py::none(), py::arg("aided") = py::none(),
      "Low-level: run the realizations of blocks [first_block, end_block) and return their moments\n"
      "(count, mean, m2 of shape (n_out, 12): dR_B, dV_B, phi_B, phi_S), t (n_out,) and the\n"
      "instruction-set path that ran (isa). GIL released. Use sins.monte_carlo() instead.\n"
      "aided: None, or the dict sins.monte_carlo(gnss=...) builds: the GNSS-aided system\n"
      "(analysis/aided_monte_carlo.hpp), and the result has 'consistency' (count, mean, m2 of shape\n"
      "(n_out, 7): NEES nav/R/V/phi, NIS sum, NIS dof, fixes rejected).\n"
      "_after_realization: tests only, callable(r) run in the worker thread (GIL acquired) after\n"
      "realization r is recorded, to order events without timing; raising in it is a worker failure.");

  m.def(
      "isa_paths",
      [] {
        std::vector<std::string> p;
        for (auto i : {sins::IsaPath::scalar, sins::IsaPath::avx2, sins::IsaPath::avx512})
          if (sins::isa_supported(i)) p.push_back(sins::to_string(i));
        return p;
      },
      "The Monte Carlo instruction-set paths this CPU supports ('scalar', then 'avx2', 'avx512'); every\n"
      "path gives the same bits. monte_carlo(isa='auto') takes SINS_ISA if set, else the widest.");
  m.def(
      "_set_isa_feature_mask_for_testing", [](unsigned mask) { sins::set_isa_feature_mask_for_testing(mask); },
      py::arg("mask"),
      "Tests only: treat the lane features outside `mask` (1 = avx2, 2 = avx512) as absent; ~0 restores.");

  m.def(
      "_merge_moments_tree",
      [](const py::list& chunks) {
        const std::size_t n = chunks.size();
        if (n == 0) throw py::value_error("chunks: empty");
        std::vector<sins::ErrorMoments> ms;
        ms.reserve(n);
        for (std::size_t i = 0; i < n; ++i) ms.push_back(moments_in(chunks[i], ("chunks[" + std::to_string(i) + "]").c_str()));
        for (std::size_t i = 1; i < n; ++i)
          if (ms[i].n_out != ms[0].n_out || ms[i].components != ms[0].components)
            throw py::value_error("chunks: different numbers of output times or components");
        // Chunks are the nodes (L, c) of the canonical tree; above level L the tree over chunk
        // indices is the same tree, so reduce them with the same reducer.
        sins::TreeReducer red(0, n);
        for (std::size_t i = 0; i < n; ++i) red.add_leaf(i, std::move(ms[i]));
        return moments_out(red.root());
      },
      py::arg("chunks"),
      "Merge the moments of consecutive aligned chunks (each 2^L blocks, in order) exactly as the\n"
      "single-process tree does, so a cluster reproduces a laptop bit for bit.");
}

}  // namespace sins_py
