// Consumer TU of the analysis group (tests/profile, issue 12 item 2): the umbrella only, every
// class template instantiated and every function template odr-used for float and double.
#include <type_traits>

#include "sins/analysis.hpp"

#define SINS_PROFILE_ANALYSIS(S)                                                               \
  template struct sins::AllanResult<S>;                                                        \
  template struct sins::IeeeCoefficients<S>;                                                   \
  template struct sins::CovarianceConfig<S>;                                                   \
  template struct sins::CovarianceResult<S>;                                                   \
  template struct sins::detail::ErrorStep<S>;                                                  \
  template class sins::detail::ErrorStepper<S>;                                                \
  template struct sins::detail::TermDynamics<S>;                                               \
  template struct sins::ErrorBudget<S>;                                                        \
  template class sins::detail::TermPropagator<S>;                                              \
  template struct sins::detail::BudgetFrame<S>;                                                \
  template struct sins::MonteCarloConfig<S>;                                                   \
  template class sins::RealizationKernel<S>;                                                    \
  template struct sins::GnssOutage<S>;                                                         \
  template struct sins::GnssErrorParams<S>;                                                    \
  template struct sins::GnssSimulation<S>;                                                    \
  template struct sins::AidingConfig<S>;                                                       \
  template struct sins::ClosedLoopConfig<S>;                                                   \
  template struct sins::TriadTolerances<S>;                                                    \
  template struct sins::TriadSolution<S>;                                                      \
  template class sins::TriadLeastSquares<S>;                                                   \
  template struct sins::TriadSolution<S, sins::triad_gyro_parameter_count>;                    \
  template class sins::TriadLeastSquares<S, sins::triad_gyro_parameter_count>;                 \
  template struct sins::TriadErrors<S>;

SINS_PROFILE_ANALYSIS(float)
SINS_PROFILE_ANALYSIS(double)
// The GNSS-aided Monte Carlo and replay and the closed-loop study are offered in double only (the
// bindings refuse scalar='float' for them; docs/float_flight.md): their kernels are instantiated
// here for double. Their float building blocks — ErrorStateFilter<float>, Mechanization<float>,
// AscentGuidance<float> — are the flight group's (consumer_flight.cpp), and ClosedLoopKernel<float>
// is run by tests/cpp/analysis/test_closed_loop.cpp.
template class sins::AidedRealizationKernel<double, sins::ErrorState15>;
template class sins::ClosedLoopKernel<double>;
// The aided covariance is double only (its truth is a TruthTrajectory<double>).
template struct sins::AidedCovarianceConfig<sins::ErrorState15>;
template struct sins::AidedCovarianceResult<15>;
template struct sins::AidedBudget<sins::ErrorState15>;
template struct sins::detail::AidedTruthModel<15>;

namespace {
template <class S>
int use_analysis_functions() {
  using namespace sins;
  using Pass = Status (*)(const S*, std::size_t, std::ptrdiff_t, S, const std::vector<std::size_t>&,
                          AllanResult<S>&, AllanInput, AllanNoise, double);
  using Vect = Status (*)(const std::vector<S>&, S, AllanResult<S>&, AllanInput, AllanNoise, double);
  using Ieee = IeeeCoefficients<S> (*)(const S*, const S*, std::size_t, const S*, S);
  using IeeeR = IeeeCoefficients<S> (*)(const AllanResult<S>&, S);
  using MaskS = SensorErrorParams<S> (*)(const SensorErrorParams<S>&, TermMask, int);
  using MaskI = ImuErrorParams<S> (*)(const ImuErrorParams<S>&, TermMask);
  (void)static_cast<Pass>(&allan_deviation<S>);
  (void)static_cast<Vect>(&allan_deviation<S>);
  (void)static_cast<Ieee>(&read_ieee_coefficients<S>);
  (void)static_cast<IeeeR>(&read_ieee_coefficients<S>);
  (void)static_cast<MaskS>(&masked<S>);
  (void)static_cast<MaskI>(&masked<S>);
  (void)&allan_clusters_for_taus<S>;
  (void)&allan_variance_quantization<S>;
  (void)&allan_variance_white<S>;
  (void)&allan_variance_flicker<S>;
  (void)&allan_variance_rate_random_walk<S>;
  (void)&allan_variance_rate_ramp<S>;
  (void)&allan_variance_gauss_markov<S>;
  (void)&detail::term_dynamics<S>;
  (void)&detail::fixed_input<S>;
  (void)&detail::has_fixed_part<S>;
  (void)&detail::validate_inputs<S>;
  (void)&detail::output_indices<S>;
  (void)&detail::prepare_result<S>;
  (void)&detail::record_output<S>;
  (void)&propagate_covariance<S>;
  (void)&error_budget<S>;
  (void)static_cast<Status (*)(const TruthTrajectory<double>&, const MonteCarloConfig<S>&, const char**)>(&validate<S>);
  (void)&run_monte_carlo<S>;
  (void)&gnss_antenna_truth<S>;
  (void)&simulate_gnss<S>;
  (void)&aided_covariance<ErrorState15>;
  (void)&aided_error_budget<ErrorState15>;
  (void)&detail::aided_single_term<ErrorState15>;
  (void)&detail::aided_truth_model<ErrorState15>;
  (void)&detail::aided_covariance_runs<ErrorState15>;
  (void)&triad_regressors<S>;
  (void)&triad_gyro_regressors<S>;
  (void)&six_position_closed_form<S>;
  (void)&rate_table_closed_form<S>;
  if constexpr (std::is_same<S, double>::value) {  // offered in double only (see above)
    (void)&run_aided_monte_carlo<S, ErrorState15>;
    (void)&detail::gain_schedule<S, ErrorState15>;
    // The replay with no filter option (ErrorState15) and with every one (ErrorState36): each
    // `if constexpr` arm of the replay and of its filter on the options, both ways, so every line the
    // binding's 15-, 18-, 21- and 33-state layouts compile. GCC's front end takes ≈ 20 s per filter
    // layout (docs/architecture.md, "CI time"): the 15 + 18 + 21 of before took 60 s of -fsyntax-only, these 41 s.
    (void)&aided_replay<S, ErrorState15>;
    (void)&aided_replay<S, ErrorState36>;
    (void)static_cast<Status (*)(const ClosedLoopConfig<S>&, const char**)>(&validate<S>);
    (void)&closed_loop_guidance<S>;
    (void)&run_closed_loop<S>;
  }
  return int(TermMask::all().empty());
}
}  // namespace

int sins_profile_analysis() { return use_analysis_functions<float>() + use_analysis_functions<double>(); }
