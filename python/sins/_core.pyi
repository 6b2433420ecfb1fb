"""
sins C++ core: strapdown inertial navigation simulation and error analysis
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['AllanResult', 'BaseFrame', 'ErrorTerm', 'ImuErrorParams', 'LaunchVehicleParams', 'NormalStream', 'PoseSpline', 'SensorErrorModel', 'SensorErrorParams', 'SensorId', 'Status', 'accel_ce1940', 'accel_tactical_mems', 'allan_deviation', 'allan_edf', 'allan_log_clusters', 'allan_octave_clusters', 'allan_variance_flicker', 'allan_variance_gauss_markov', 'allan_variance_quantization', 'allan_variance_rate_ramp', 'allan_variance_rate_random_walk', 'allan_variance_white', 'arcmin', 'arcsec', 'atmosphere_state', 'attitude_error_B', 'bias_instability_from_gauss_markov_sigma', 'chi2_cdf', 'chi2_quantile', 'chi2_sf', 'closed_loop_record_names', 'closed_loop_record_width', 'constants', 'corrupt', 'curves_bytes', 'deg', 'deg_per_hour', 'deg_per_hour_per_sqrt_hour', 'deg_per_hour_per_sqrt_hz', 'deg_per_s', 'deg_per_s_per_sqrt_hz', 'deg_per_sqrt_hour', 'ecef_from_geodetic', 'ecef_from_ned_matrix', 'error_components', 'error_state_chi2_gate', 'euler_from_quat', 'g_units', 'gauss_markov_sigma_from_bias_instability', 'geodetic_from_ecef', 'gravity_B', 'gravity_gradient_B', 'gyro_oius1000mm', 'gyro_tactical_mems', 'ieee_quantization_coefficient', 'imu_oius1000mm_ce1940', 'imu_tactical_mems', 'injection_element_names', 'injection_elements', 'injection_jacobian', 'integrate_increments', 'integrate_rates', 'isa_paths', 'launch_vehicle_truth', 'm_per_s2_per_sqrt_hour', 'm_per_s_per_sqrt_hour', 'max_curves_bytes', 'micro_g', 'micro_g_per_sqrt_hour', 'micro_g_per_sqrt_hz', 'milli_g', 'mrad', 'normal_quantile', 'orbit_elements', 'pad_imu_truth', 'paper_params', 'paper_sigma_star', 'percent', 'ppm', 'quantization_step', 'quat_from_euler', 'quat_from_rotation_vector', 'quat_from_rpy', 'rate_random_walk_from_paper', 'read_ieee_coefficients', 'rotation_vector_from_quat', 'rpy_from_quat', 'rsw_from_B', 'simulate_gnss', 'solve_launch', 'static_alignment', 'stationary_specific_force_ned', 'term_names', 'to_arcsec', 'to_deg', 'to_deg_per_hour', 'to_deg_per_hour_per_sqrt_hour', 'to_deg_per_s', 'to_deg_per_sqrt_hour', 'to_m_per_s_per_sqrt_hour', 'to_micro_g', 'to_micro_g_per_sqrt_hour', 'to_micro_g_per_sqrt_hz', 'to_milli_g', 'to_percent', 'to_ppm', 'triad_design', 'triad_least_squares', 'triad_rate_table_closed_form', 'triad_six_position_closed_form', 'truth_from_poses', 'truth_from_spline', 'waypoint_spline', 'wgs84', 'white_noise_density_from_sigma', 'white_noise_sigma']
class Status:
    """
    Status returned by every per-step call (ok = success).
    
    Members:
    
      ok
    
      non_finite_input
    
      bad_time_step
    
      time_not_increasing
    
      degenerate_quaternion
    
      non_finite_result
    
      bad_parameter
    
      size_mismatch
    
      cancelled
    
      worker_failed
    
      too_large
    
      measurement_rejected
    
      out_of_sequence
    
      not_positive_definite
    """
    __members__: typing.ClassVar[dict[str, Status]]
    bad_parameter: typing.ClassVar[Status]
    bad_time_step: typing.ClassVar[Status]
    cancelled: typing.ClassVar[Status]
    degenerate_quaternion: typing.ClassVar[Status]
    measurement_rejected: typing.ClassVar[Status]
    non_finite_input: typing.ClassVar[Status]
    non_finite_result: typing.ClassVar[Status]
    not_positive_definite: typing.ClassVar[Status]
    ok: typing.ClassVar[Status]
    out_of_sequence: typing.ClassVar[Status]
    size_mismatch: typing.ClassVar[Status]
    time_not_increasing: typing.ClassVar[Status]
    too_large: typing.ClassVar[Status]
    worker_failed: typing.ClassVar[Status]
    @typing.overload
    def __eq__(self, other: Status) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: Status) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class SensorId:
    """
    Sensor triad of a random stream key (random.hpp).
    
    Members:
    
      gyro
    
      accel
    
      initial
    
      gnss
    """
    __members__: typing.ClassVar[dict[str, SensorId]]
    accel: typing.ClassVar[SensorId]
    gnss: typing.ClassVar[SensorId]
    gyro: typing.ClassVar[SensorId]
    initial: typing.ClassVar[SensorId]
    @typing.overload
    def __eq__(self, other: SensorId) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: SensorId) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class ErrorTerm:
    """
    Error term of a random stream key (random.hpp).
    
    Members:
    
      bias
    
      white_noise
    
      random_walk
    
      gauss_markov
    
      scale_factor
    
      misalignment
    
      g_sensitivity
    
      init_attitude
    
      init_velocity
    
      init_position
    
      init_azimuth
    
      gnss_position_white
    
      gnss_velocity_white
    
      gnss_position_gm
    """
    __members__: typing.ClassVar[dict[str, ErrorTerm]]
    bias: typing.ClassVar[ErrorTerm]
    g_sensitivity: typing.ClassVar[ErrorTerm]
    gauss_markov: typing.ClassVar[ErrorTerm]
    gnss_position_gm: typing.ClassVar[ErrorTerm]
    gnss_position_white: typing.ClassVar[ErrorTerm]
    gnss_velocity_white: typing.ClassVar[ErrorTerm]
    init_attitude: typing.ClassVar[ErrorTerm]
    init_azimuth: typing.ClassVar[ErrorTerm]
    init_position: typing.ClassVar[ErrorTerm]
    init_velocity: typing.ClassVar[ErrorTerm]
    misalignment: typing.ClassVar[ErrorTerm]
    random_walk: typing.ClassVar[ErrorTerm]
    scale_factor: typing.ClassVar[ErrorTerm]
    white_noise: typing.ClassVar[ErrorTerm]
    @typing.overload
    def __eq__(self, other: ErrorTerm) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: ErrorTerm) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class SensorErrorParams:
    """
    Error parameters of one sensor triad, SI units (sensor_params.hpp; seed paper eq. 1-10, IEEE Std 952).
    
    "unit" below is rad/s for a gyro and m/s^2 for an accelerometer. Vector fields are numpy arrays of
    shape (3,) (one value per sensitive axis); assigning a scalar sets the three axes. Every term is
    off when its value is zero. Build them in datasheet units with ``sins.sensor_params``.
    
    Attributes
    ----------
    bias_sigma : (3,) ndarray
        Turn-on bias sigma_S [unit], drawn once per run (eq. 9).
    white_noise_density : (3,) ndarray
        White-noise density N [unit*sqrt(s)] (angle / velocity random walk); per sample
        sigma_WN = N / sqrt(T0).
    rate_random_walk : (3,) ndarray
        Rate random walk K [unit/sqrt(s)]; increment K*sqrt(T0) per sample (paper sigma* = K/sqrt(T0)).
    bias_instability_sigma : (3,) ndarray
        sigma_b of the first-order Gauss-Markov bias instability [unit].
    bias_instability_time : float
        Its correlation time T_c [s] (> 0).
    quantization : (3,) ndarray
        Quantiser step q of the increment output [unit*s] (IEEE Q = q/sqrt(12)); 0 = off.
    range : float
        Saturation |output| <= range [unit]; 0 = none.
    scale_factor : (3,) ndarray
        Fixed relative scale-factor error k [-] (paper 1e-2*K).
    misalignment : (3, 3) ndarray
        Fixed misalignment M [rad], zero diagonal.
    scale_factor_sigma : (3,) ndarray
        Sigma of the per-run scale-factor error [-].
    misalignment_sigma : float
        Sigma of each per-run off-diagonal misalignment [rad].
    g_sensitivity : (3, 3) ndarray
        Gyro only: fixed g-sensitivity G, rate error G f [rad/s per m/s^2] (f the true specific force
        in the sensor frame; G_ii axial, G_ij cross-axis). Must be zero for an accelerometer.
    g_sensitivity_sigma : float
        Gyro only: sigma of each of G's 9 elements drawn per run [rad/s per m/s^2].
    """
    __hash__: typing.ClassVar[None] = None
    def __copy__(self) -> SensorErrorParams:
        ...
    def __deepcopy__(self, arg0: dict) -> SensorErrorParams:
        ...
    def __eq__(self, arg0: SensorErrorParams) -> bool:
        ...
    def __getstate__(self) -> dict:
        ...
    @typing.overload
    def __init__(self) -> None:
        """
        All terms off.
        """
    @typing.overload
    def __init__(self, **kwargs) -> None:
        """
        SensorErrorParams(**fields): SI values by field name (see the class docstring).
        """
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def copy(self) -> SensorErrorParams:
        ...
    def to_dict(self) -> dict:
        """
        Fields as a dict of floats / numpy arrays (SI).
        """
    def validate(self) -> None:
        """
        Full validation (SensorErrorParams::validate); raises ValueError naming the field.
        """
    @property
    def bias_instability_sigma(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (3,) Gauss-Markov sigma_b [unit].
        """
    @bias_instability_sigma.setter
    def bias_instability_sigma(self, arg1: typing.Any) -> None:
        ...
    @property
    def bias_instability_time(self) -> float:
        """
        Gauss-Markov correlation time T_c [s].
        """
    @bias_instability_time.setter
    def bias_instability_time(self, arg1: typing.Any) -> None:
        ...
    @property
    def bias_sigma(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (3,) turn-on bias sigma_S [unit].
        """
    @bias_sigma.setter
    def bias_sigma(self, arg1: typing.Any) -> None:
        ...
    @property
    def g_sensitivity(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (3, 3) fixed g-sensitivity G [rad/s per m/s^2] (gyro only).
        """
    @g_sensitivity.setter
    def g_sensitivity(self, arg1: typing.Any) -> None:
        ...
    @property
    def g_sensitivity_sigma(self) -> float:
        """
        Per-run sigma of each element of G [rad/s per m/s^2] (gyro only).
        """
    @g_sensitivity_sigma.setter
    def g_sensitivity_sigma(self, arg1: typing.Any) -> None:
        ...
    @property
    def misalignment(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (3, 3) fixed misalignment [rad], zero diagonal.
        """
    @misalignment.setter
    def misalignment(self, arg1: typing.Any) -> None:
        ...
    @property
    def misalignment_sigma(self) -> float:
        """
        Per-run misalignment sigma [rad].
        """
    @misalignment_sigma.setter
    def misalignment_sigma(self, arg1: typing.Any) -> None:
        ...
    @property
    def quantization(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (3,) quantiser step q [unit*s].
        """
    @quantization.setter
    def quantization(self, arg1: typing.Any) -> None:
        ...
    @property
    def range(self) -> float:
        """
        Measurement range [unit], 0 = none.
        """
    @range.setter
    def range(self, arg1: typing.Any) -> None:
        ...
    @property
    def rate_random_walk(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (3,) rate random walk K [unit/sqrt(s)].
        """
    @rate_random_walk.setter
    def rate_random_walk(self, arg1: typing.Any) -> None:
        ...
    @property
    def scale_factor(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (3,) fixed scale-factor error [-].
        """
    @scale_factor.setter
    def scale_factor(self, arg1: typing.Any) -> None:
        ...
    @property
    def scale_factor_sigma(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (3,) per-run scale-factor sigma [-].
        """
    @scale_factor_sigma.setter
    def scale_factor_sigma(self, arg1: typing.Any) -> None:
        ...
    @property
    def white_noise_density(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (3,) white-noise density N [unit*sqrt(s)].
        """
    @white_noise_density.setter
    def white_noise_density(self, arg1: typing.Any) -> None:
        ...
class ImuErrorParams:
    """
    Gyro triad (rad/s) and accelerometer triad (m/s^2).
    """
    accel: SensorErrorParams
    gyro: SensorErrorParams
    @typing.overload
    def __init__(self) -> None:
        ...
    @typing.overload
    def __init__(self, gyro: SensorErrorParams, accel: SensorErrorParams) -> None:
        ...
class NormalStream:
    """
    Reproducible stream of N(0, 1) numbers keyed by (seed, realization, sensor, term) (random.hpp):
    Philox4x32-10 counter-based bits and a 256-layer ziggurat with our own tables and exp/log, so the
    numbers are the same on every platform, standard library and thread count.
    """
    def __init__(self, seed: typing.Any, realization: typing.Any, sensor: typing.Any, term: ErrorTerm) -> None:
        ...
    def fill(self, n: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        The next n normals, shape (n,) float64 (same as n calls of next()).
        """
    def next(self) -> float:
        """
        The next normal.
        """
    @property
    def position(self) -> int:
        """
        Normals delivered so far.
        """
class SensorErrorModel:
    """
    The error model of one sensor triad for one realization (sensor_model.hpp).
    
    Per sample k (period T0 = dt), rate form
        x~_k = (I + diag(k) + M) x_k + G f_k + b_S + eps_RW[k] + b_GM[k] + (N/sqrt(T0)) w_k,
    increment form
        dx~_k = (I + diag(k) + M) dx_k + G dv_k + T0 (b_S + eps_RW[k] + b_GM[k]) + N sqrt(T0) w_k,
    then saturation and quantisation (residual carried). G f is a gyro's g-sensitivity (f, dv the true
    specific force / its increment, passed as the second argument). See docs/sensor_model.md.
    """
    @typing.overload
    def __init__(self) -> None:
        ...
    @typing.overload
    def __init__(self, params: SensorErrorParams, dt: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    def configure(self, params: SensorErrorParams, dt: typing.SupportsFloat | typing.SupportsIndex) -> None:
        """
        Validate and adopt params at sample period dt [s]; ValueError names the bad field.
        """
    def corrupt_increment(self, dx: typing.Any, dv: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        One sample, increment form: (3,) true increment [unit*s] -> measured; dv (3,) the true
        specific-force increment [m/s] for the gyro's g-sensitivity G*dv (None: no G term).
        """
    def corrupt_increments(self, dx: typing.Any, dv: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        (N, 3) true increments -> (N, 3) measured, continuing the current run; dv (N, 3) the true
        specific-force increments for the gyro's g-sensitivity (None: no G term).
        """
    def corrupt_rate(self, x: typing.Any, f: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        One sample, rate form: (3,) true rate [unit] -> measured; f (3,) the true specific force
        [m/s^2] for the gyro's g-sensitivity G*f (None: no G term).
        """
    def corrupt_rates(self, x: typing.Any, f: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
        """
        (N, 3) true rates -> (N, 3) measured, continuing the current run; f (N, 3) the true specific
        force for the gyro's g-sensitivity (None: no G term).
        """
    def is_zero(self) -> bool:
        """
        True when no term is on (output = input).
        """
    def start_run(self, seed: typing.Any, realization: typing.Any, sensor: typing.Any) -> None:
        """
        Start realization `realization` of study `seed` for `sensor` ('gyro' | 'accel').
        """
    @property
    def dt(self) -> float:
        ...
    @property
    def g_sensitivity(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def gauss_markov_state(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def misalignment(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def params(self) -> SensorErrorParams:
        ...
    @property
    def quantization_residual(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def random_walk_state(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def samples(self) -> int:
        ...
    @property
    def scale_factor(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def sensor_matrix(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def turn_on_bias(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
class AllanResult:
    """
    Overlapping Allan deviation of a record (allan.hpp). Unpacks as ``taus, adev, adev_ci``.
    
    Attributes
    ----------
    tau, taus : (M,) ndarray
        Averaging times [s].
    adev : (M,) or (M, k) ndarray
        Allan deviation [unit] (per column for an (N, k) input).
    avar : (M,) or (M, k) ndarray
        Allan variance [unit^2].
    ci_low, ci_high : like adev
        Confidence interval of adev at level ``confidence`` (chi-square with the EDF).
    adev_ci : (M, 2) or (M, k, 2) ndarray
        ci_low and ci_high stacked on the last axis.
    edf : (M,) ndarray
        Equivalent degrees of freedom (NIST SP 1065 Table 5) for the chosen noise type.
    n_terms : (M,) ndarray
        Number of second differences averaged, n - 2m + 1.
    m : (M,) int64 ndarray
        Cluster sizes, tau = m*dt.
    confidence : float
    """
    def __iter__(self) -> collections.abc.Iterator:
        ...
    def __repr__(self) -> str:
        ...
    @property
    def adev(self) -> numpy.ndarray:
        ...
    @property
    def adev_ci(self) -> numpy.ndarray:
        ...
    @property
    def avar(self) -> numpy.ndarray:
        ...
    @property
    def ci_high(self) -> numpy.ndarray:
        ...
    @property
    def ci_low(self) -> numpy.ndarray:
        ...
    @property
    def confidence(self) -> float:
        ...
    @property
    def edf(self) -> numpy.ndarray:
        ...
    @property
    def m(self) -> numpy.ndarray:
        ...
    @property
    def n_terms(self) -> numpy.ndarray:
        ...
    @property
    def tau(self) -> numpy.ndarray:
        ...
    @property
    def taus(self) -> numpy.ndarray:
        ...
class LaunchVehicleParams:
    """
    Scenario parameters of the launch-vehicle truth model (C++ sins::LaunchVehicleParams<double>).
    
    Defaults are the seed paper's scenario: a light two-stage vehicle (~65 t at lift-off) from
    latitude 45 deg, azimuth 90 deg, cutoff at 500 s on a 360 km circular orbit, US76 drag, central
    gravity. Attributes are the C++ fields with '.' written '_' (site_latitude, stage1_thrust,
    control_damping, ...), all SI (rad, m, s, kg, N). ``fields()`` lists them with their units;
    ``to_dict()`` returns them all. Keyword arguments of the constructor set fields by name.
    """
    @staticmethod
    def fields() -> dict:
        """
        {field name: description with unit} of every parameter.
        """
    def __init__(self, **kwargs) -> None:
        """
        LaunchVehicleParams(**fields): defaults overridden by the given fields (TypeError on an unknown name).
        """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        """
        All parameters as a dict (vectors as (3,) float64 arrays).
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first invalid field (the C++ configuration-time validation).
        """
    @property
    def atmosphere_model(self) -> typing.Any:
        """
        'us_standard_1976' (default), 'exponential' or 'none' (drag off)
        """
    @atmosphere_model.setter
    def atmosphere_model(self, arg1: typing.Any) -> None:
        ...
    @property
    def atmosphere_scale_height(self) -> typing.Any:
        """
        H of the exponential model [m]
        """
    @atmosphere_scale_height.setter
    def atmosphere_scale_height(self, arg1: typing.Any) -> None:
        ...
    @property
    def atmosphere_surface_density(self) -> typing.Any:
        """
        rho0 of the exponential model [kg/m^3]
        """
    @atmosphere_surface_density.setter
    def atmosphere_surface_density(self, arg1: typing.Any) -> None:
        ...
    @property
    def coast(self) -> typing.Any:
        """
        separation to stage-2 ignition [s]
        """
    @coast.setter
    def coast(self, arg1: typing.Any) -> None:
        ...
    @property
    def coning_frequency(self) -> typing.Any:
        """
        coning vibration frequency [Hz]
        """
    @coning_frequency.setter
    def coning_frequency(self, arg1: typing.Any) -> None:
        ...
    @property
    def coning_rate_amplitude(self) -> typing.Any:
        """
        optional coning vibration amplitude [rad/s] (0 = off)
        """
    @coning_rate_amplitude.setter
    def coning_rate_amplitude(self, arg1: typing.Any) -> None:
        ...
    @property
    def control_actuator_time_constant(self) -> typing.Any:
        """
        actuator lag tau [s] (0 = ideal)
        """
    @control_actuator_time_constant.setter
    def control_actuator_time_constant(self, arg1: typing.Any) -> None:
        ...
    @property
    def control_damping(self) -> typing.Any:
        """
        attitude loop damping per body axis [-]
        """
    @control_damping.setter
    def control_damping(self, arg1: typing.Any) -> None:
        ...
    @property
    def control_natural_frequency(self) -> typing.Any:
        """
        attitude loop omega_n per body axis (x, y, z) [rad/s]
        """
    @control_natural_frequency.setter
    def control_natural_frequency(self, arg1: typing.Any) -> None:
        ...
    @property
    def cutoff_time(self) -> typing.Any:
        """
        t_f, stage-2 cutoff = end of the trajectory [s]
        """
    @cutoff_time.setter
    def cutoff_time(self, arg1: typing.Any) -> None:
        ...
    @property
    def drag_coefficient(self) -> typing.Any:
        """
        C_D [-]
        """
    @drag_coefficient.setter
    def drag_coefficient(self, arg1: typing.Any) -> None:
        ...
    @property
    def gravity_model(self) -> typing.Any:
        """
        'central' (default), 'j2' or 'wgs84'; the spin axis comes from the site (the SINS must use the same)
        """
    @gravity_model.setter
    def gravity_model(self, arg1: typing.Any) -> None:
        ...
    @property
    def max_iterations(self) -> typing.Any:
        """
        Newton iterations of the targeting
        """
    @max_iterations.setter
    def max_iterations(self, arg1: typing.Any) -> None:
        ...
    @property
    def payload_guess(self) -> typing.Any:
        """
        initial guess of the payload mass [kg]
        """
    @payload_guess.setter
    def payload_guess(self, arg1: typing.Any) -> None:
        ...
    @property
    def pitch_guess(self) -> typing.Any:
        """
        initial guess of the pitch at staging [rad]
        """
    @pitch_guess.setter
    def pitch_guess(self, arg1: typing.Any) -> None:
        ...
    @property
    def reference_area(self) -> typing.Any:
        """
        drag reference area A [m^2]
        """
    @reference_area.setter
    def reference_area(self, arg1: typing.Any) -> None:
        ...
    @property
    def site_altitude(self) -> typing.Any:
        """
        pad height above R_E [m]
        """
    @site_altitude.setter
    def site_altitude(self, arg1: typing.Any) -> None:
        ...
    @property
    def site_azimuth(self) -> typing.Any:
        """
        launch azimuth A from north, clockwise [rad]
        """
    @site_azimuth.setter
    def site_azimuth(self, arg1: typing.Any) -> None:
        ...
    @property
    def site_geodetic(self) -> typing.Any:
        """
        False: the paper's spherical site (geocentric latitude, up = radius, height above R_E); True: a WGS 84 site (geodetic latitude, up = ellipsoid normal, height above the ellipsoid)
        """
    @site_geodetic.setter
    def site_geodetic(self, arg1: typing.Any) -> None:
        ...
    @property
    def site_latitude(self) -> typing.Any:
        """
        geocentric launch latitude phi [rad] (geocentric; geodetic when site_geodetic), |phi| <= pi/2
        """
    @site_latitude.setter
    def site_latitude(self, arg1: typing.Any) -> None:
        ...
    @property
    def site_longitude(self) -> typing.Any:
        """
        launch longitude lambda [rad], east positive (geodetic sites)
        """
    @site_longitude.setter
    def site_longitude(self, arg1: typing.Any) -> None:
        ...
    @property
    def solve_dt(self) -> typing.Any:
        """
        integration step of the targeting runs [s]
        """
    @solve_dt.setter
    def solve_dt(self, arg1: typing.Any) -> None:
        ...
    @property
    def stage1_cutoff(self) -> typing.Any:
        """
        t_1, end of stage-1 full thrust and of the pitch-over [s]
        """
    @stage1_cutoff.setter
    def stage1_cutoff(self, arg1: typing.Any) -> None:
        ...
    @property
    def stage1_dry_mass(self) -> typing.Any:
        """
        dry mass [kg]
        """
    @stage1_dry_mass.setter
    def stage1_dry_mass(self, arg1: typing.Any) -> None:
        ...
    @property
    def stage1_isp(self) -> typing.Any:
        """
        specific impulse I_sp [s]
        """
    @stage1_isp.setter
    def stage1_isp(self, arg1: typing.Any) -> None:
        ...
    @property
    def stage1_radius_of_gyration(self) -> typing.Any:
        """
        radii of gyration (x, y, z) of the stack [m], J = m diag(k^2)
        """
    @stage1_radius_of_gyration.setter
    def stage1_radius_of_gyration(self, arg1: typing.Any) -> None:
        ...
    @property
    def stage1_tail_off(self) -> typing.Any:
        """
        stage-1 thrust decay duration [s] (separation at its end)
        """
    @stage1_tail_off.setter
    def stage1_tail_off(self, arg1: typing.Any) -> None:
        ...
    @property
    def stage1_thrust(self) -> typing.Any:
        """
        thrust T [N]
        """
    @stage1_thrust.setter
    def stage1_thrust(self, arg1: typing.Any) -> None:
        ...
    @property
    def stage1_thrust_torque_arm(self) -> typing.Any:
        """
        thrust-line moment arm d_S [m], disturbance torque T d_S
        """
    @stage1_thrust_torque_arm.setter
    def stage1_thrust_torque_arm(self, arg1: typing.Any) -> None:
        ...
    @property
    def stage2_dry_mass(self) -> typing.Any:
        """
        dry mass [kg]
        """
    @stage2_dry_mass.setter
    def stage2_dry_mass(self, arg1: typing.Any) -> None:
        ...
    @property
    def stage2_isp(self) -> typing.Any:
        """
        specific impulse I_sp [s]
        """
    @stage2_isp.setter
    def stage2_isp(self, arg1: typing.Any) -> None:
        ...
    @property
    def stage2_radius_of_gyration(self) -> typing.Any:
        """
        radii of gyration (x, y, z) of the stack [m], J = m diag(k^2)
        """
    @stage2_radius_of_gyration.setter
    def stage2_radius_of_gyration(self, arg1: typing.Any) -> None:
        ...
    @property
    def stage2_thrust(self) -> typing.Any:
        """
        thrust T [N]
        """
    @stage2_thrust.setter
    def stage2_thrust(self, arg1: typing.Any) -> None:
        ...
    @property
    def stage2_thrust_rise(self) -> typing.Any:
        """
        stage-2 thrust build-up duration [s]
        """
    @stage2_thrust_rise.setter
    def stage2_thrust_rise(self, arg1: typing.Any) -> None:
        ...
    @property
    def stage2_thrust_torque_arm(self) -> typing.Any:
        """
        thrust-line moment arm d_S [m], disturbance torque T d_S
        """
    @stage2_thrust_torque_arm.setter
    def stage2_thrust_torque_arm(self, arg1: typing.Any) -> None:
        ...
    @property
    def steering_rate_guess(self) -> typing.Any:
        """
        initial guess of the linear-tangent rate b [1/s]
        """
    @steering_rate_guess.setter
    def steering_rate_guess(self, arg1: typing.Any) -> None:
        ...
    @property
    def substeps(self) -> typing.Any:
        """
        RK4 steps per output sample
        """
    @substeps.setter
    def substeps(self, arg1: typing.Any) -> None:
        ...
    @property
    def target_altitude(self) -> typing.Any:
        """
        insertion (perigee) altitude above R_E [m]; a circular orbit when target_apogee_altitude = 0
        """
    @target_altitude.setter
    def target_altitude(self, arg1: typing.Any) -> None:
        ...
    @property
    def target_apogee_altitude(self) -> typing.Any:
        """
        apogee altitude above R_E [m] of an elliptic target inserted at perigee (0 = circular)
        """
    @target_apogee_altitude.setter
    def target_apogee_altitude(self, arg1: typing.Any) -> None:
        ...
    @property
    def vertical_rise_end(self) -> typing.Any:
        """
        t_v, end of the vertical rise [s]
        """
    @vertical_rise_end.setter
    def vertical_rise_end(self, arg1: typing.Any) -> None:
        ...
class BaseFrame:
    """
    Inertial base frame B of an Earth-referenced run (earth_frames.hpp): equal at its epoch to the site's (x along the azimuth, y up along the geodetic normal, z = x cross y) frame; C_B_E(t) = C_B_E0 Rz(Omega (t - epoch)).
    """
    @staticmethod
    def at_site(lat: typing.SupportsFloat | typing.SupportsIndex, lon: typing.SupportsFloat | typing.SupportsIndex, azimuth: typing.SupportsFloat | typing.SupportsIndex = 0.0, epoch: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> BaseFrame:
        """
        B of a site at geodetic lat, lon [rad], azimuth [rad] from north, epoch [s].
        """
    def R_B_from_ecef(self, r_E: typing.Any, t: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        R_B (N, 3) of ECEF positions r_E (N, 3) at times t (N,) or scalar [s].
        """
    def base_from_earth(self, lat: typing.Any, lon: typing.Any, height: typing.Any, v_ned: typing.Any, rpy: typing.Any, t: typing.Any) -> dict:
        """
        Inertial state dict R_B, V_B (N, 3), q_B_S (N, 4) of Earth-referenced states: geodetic lat, lon [rad], height [m] (N,), NED velocity v_ned (N, 3) [m/s] relative to the Earth, roll/pitch/yaw (N, 3) [rad], at times t [s]. V_B = C_B_E (C_E_N v_ned + Omega x r_E).
        """
    def earth_from_base(self, R_B: typing.Any, V_B: typing.Any, q_B_S: typing.Any, t: typing.Any) -> dict:
        """
        Earth-referenced states (dict lat, lon [rad], height [m] (N,), v_ned, rpy (N, 3)) of inertial states R_B, V_B (N, 3), q_B_S (N, 4) at times t [s] (inverse of base_from_earth).
        """
    def ecef_from_R_B(self, R_B: typing.Any, t: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
        """
        ECEF r_E (N, 3) of base positions R_B (N, 3) at times t [s].
        """
    def spin_axis_B(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Earth's spin axis in B (3,), unit.
        """
    @property
    def C_B_E0(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def epoch(self) -> float:
        ...
class PoseSpline:
    """
    Smooth interpolant of a pose history (C++ sins::PoseSpline<double>, truth/pose_spline.hpp): the
    not-a-knot quintic spline through R_B (C4) and the normalised quintic spline through the
    sign-aligned quaternions q_B_S (C4 on SO(3)); omega_S is its exact derivative
    2 Im(conj(p) p')/|p|^2. Build with PoseSpline.fit(t, R_B, q_B_S) or waypoint_spline(...).
    """
    @staticmethod
    def fit(t: typing.Any, R_B: typing.Any, q_B_S: typing.Any) -> PoseSpline:
        """
        Fit through t (n,) [s] strictly increasing, R_B (n, 3) [m] Earth-centred base frame, q_B_S (n, 4) (w, x, y, z), n >= 6. ValueError '<field>: row <i>: <reason>' on bad input.
        """
    def evaluate(self, t: typing.Any) -> dict:
        """
        dict R_B, V_B, A_B (N, 3) [m, m/s, m/s^2] (position and its exact derivatives), q_B_S (N, 4), omega_S (N, 3) [rad/s] at times t (N,) inside [begin_time, end_time].
        """
    @property
    def begin_time(self) -> float:
        """
        first sample time [s]
        """
    @property
    def end_time(self) -> float:
        """
        last sample time [s]
        """
    @property
    def sample_times(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        the position curve's sample (knot) times [s]
        """
def _aided_covariance(truth: typing.Any, gyro: SensorErrorParams, accel: SensorErrorParams, terms: collections.abc.Sequence[str], init: typing.Any, aided: typing.Any, output_stride: typing.SupportsInt | typing.SupportsIndex = 200, coning_samples: typing.SupportsInt | typing.SupportsIndex = 2, gravity_model: str = 'central', spin_axis_B: typing.Any = None, budget: bool = False) -> dict:
    """
    Low-level (GIL released): the aided covariance of the 15-state filter along the truth (truth model: the
    sensors masked by terms, init's sigma of the init terms on, the GNSS of `aided`; filter model: `aided`, the
    dict sins.aiding.aiding_config builds). Returns t (n,), P_filter and P_true (n, 15, 15) in the layout
    dR_B, dV_B, phi_B, gyro bias, accel bias; fixes_applied; with budget also terms (names) and contribution
    (one (n, 15, 15) per term). Use sins.aided_covariance() instead.
    """
def _aided_replay(t: typing.Any, a: typing.Any, b: typing.Any, increments: bool, lat: typing.SupportsFloat | typing.SupportsIndex, lon: typing.SupportsFloat | typing.SupportsIndex, height: typing.SupportsFloat | typing.SupportsIndex, v_ned: typing.Any, rpy: typing.Any, mount: typing.Any, gravity: str, coning_samples: typing.SupportsInt | typing.SupportsIndex, max_dt: typing.SupportsFloat | typing.SupportsIndex, imu: ImuErrorParams, sigma_position: typing.Any, sigma_velocity: typing.Any, sigma_attitude: typing.Any, lever_arm: typing.Any, sigma_lever_arm: typing.Any, estimate_lever_arm: bool, fix_t: typing.Any, fix_r_E: typing.Any, fix_sigma_r_ned: typing.Any, fix_v_E: typing.Any, fix_sigma_v_ned: typing.Any, outages: typing.Any, output_stride: typing.SupportsInt | typing.SupportsIndex, max_rejections: typing.SupportsInt | typing.SupportsIndex, smooth: bool, chi2_scale: typing.SupportsFloat | typing.SupportsIndex = 1.0, estimate_scale_factors: bool = False, estimate_misalignment: bool = False) -> dict:
    """
    Low-level aided replay (GIL released; analysis/aided_replay.hpp): the replay's log and initial state,
    the filter's IMU model (ImuErrorParams, SI), initial sigmas (B axes), lever arm (body axes) and GNSS fixes
    (t (m,) absolute [s], r_E, sigma_r_ned (m, 3), optional v_E, sigma_v_ned), outages (k, 2) [s];
    estimate_scale_factors: the 21-state layout (ErrorState21); estimate_misalignment: the 33-state one
    (ErrorState33: scale factors and misalignments). Returns a dict: status, ok, failed_at,
    failed_fix, the per-row / per-fix arrays written so far and P_last (n, n), the last row's covariance. Use
    sins.aided.aided_replay() instead.
    """
def _closed_loop(params: typing.Any, dt: typing.SupportsFloat | typing.SupportsIndex, gyro: SensorErrorParams, accel: SensorErrorParams, terms: collections.abc.Sequence[str], init: typing.Any = None, dispersions: typing.Any = None, runs: typing.SupportsInt | typing.SupportsIndex = 30, seed: typing.SupportsInt | typing.SupportsIndex = 1, threads: typing.SupportsInt | typing.SupportsIndex = 0, block_size: typing.SupportsInt | typing.SupportsIndex = 4, first_block: typing.SupportsInt | typing.SupportsIndex = 0, end_block: typing.SupportsInt | typing.SupportsIndex = 0, coning_samples: typing.SupportsInt | typing.SupportsIndex = 2, substeps: typing.SupportsInt | typing.SupportsIndex = 1, reserve_time: typing.SupportsFloat | typing.SupportsIndex = 10.0, guidance_cycle: typing.SupportsFloat | typing.SupportsIndex = 1.0, terminal_time: typing.SupportsFloat | typing.SupportsIndex = 2.0, predictor_steps: typing.SupportsInt | typing.SupportsIndex = 40, iterations: typing.SupportsInt | typing.SupportsIndex = 1, guide_on_truth: bool = False, trajectory_every: typing.SupportsFloat | typing.SupportsIndex = 0.0, node_reference_B: typing.Any = None, progress: typing.Any = None) -> dict:
    """
    Low-level: the closed-loop ascent study (analysis/closed_loop.hpp): solve the open-loop launch,
    check the nominal closed loop, run the realizations of blocks [first_block, end_block) and return
    records (runs, closed_loop_record_width), trajectories (runs, n, 2: altitude [m], speed [m/s]),
    nominal (closed_loop_record_width,) and nominal_trajectory (n, 2) of the nominal run, the records'
    moments (count, mean, m2) and the open-loop solution. GIL released. Use
    sins.closed_loop.run_closed_loop() instead.
    """
def _covariance(truth: typing.Any, gyro: typing.Any, accel: typing.Any, terms: collections.abc.Sequence[str], output_stride: typing.SupportsInt | typing.SupportsIndex = 200, budget: bool = False, gravity_gradient: bool = True, gravity_model: str = 'central', spin_axis_B: typing.Any = None, store_covariance: bool = False, scalar: str = 'double', init: typing.Any = None, alignment: typing.Any = None) -> dict:
    """
    Low-level linear covariance analysis (GIL released). budget=False: the joint propagation of
    all the terms (dict t, index, sigma_/mean_ R_B, V_B, phi_B of shape (n_out, 3), covariance
    (n_out, 9, 9) or None); budget=True: dict terms, contributions (one such dict per term),
    total (RSS). Use sins.covariance() / sins.error_budget() instead.
    """
def _merge_moments_tree(chunks: list) -> dict:
    """
    Merge the moments of consecutive aligned chunks (each 2^L blocks, in order) exactly as the
    single-process tree does, so a cluster reproduces a laptop bit for bit.
    """
def _monte_carlo_moments(truth: typing.Any, gyro: SensorErrorParams, accel: SensorErrorParams, terms: collections.abc.Sequence[str], runs: typing.SupportsInt | typing.SupportsIndex, seed: typing.SupportsInt | typing.SupportsIndex, threads: typing.SupportsInt | typing.SupportsIndex = 0, output_stride: typing.SupportsInt | typing.SupportsIndex = 200, block_size: typing.SupportsInt | typing.SupportsIndex = 4, first_block: typing.SupportsInt | typing.SupportsIndex = 0, end_block: typing.SupportsInt | typing.SupportsIndex = 0, form: str = 'increments', coning_samples: typing.SupportsInt | typing.SupportsIndex = 2, gravity_model: str = 'central', spin_axis_B: typing.Any = None, scalar: str = 'double', keep_runs: bool = False, progress: typing.Any = None, init: typing.Any = None, alignment: typing.Any = None, isa: str = 'auto', _after_realization: typing.Any = None, aided: typing.Any = None) -> dict:
    """
    Low-level: run the realizations of blocks [first_block, end_block) and return their moments
    (count, mean, m2 of shape (n_out, 12): dR_B, dV_B, phi_B, phi_S), t (n_out,) and the
    instruction-set path that ran (isa). GIL released. Use sins.monte_carlo() instead.
    aided: None, or the dict sins.monte_carlo(gnss=...) builds: the GNSS-aided system
    (analysis/aided_monte_carlo.hpp), and the result has 'consistency' (count, mean, m2 of shape
    (n_out, 7): NEES nav/R/V/phi, NIS sum, NIS dof, fixes rejected).
    _after_realization: tests only, callable(r) run in the worker thread (GIL acquired) after
    realization r is recorded, to order events without timing; raising in it is a worker failure.
    """
def _replay(t: typing.Any, a: typing.Any, b: typing.Any, increments: bool, lat: typing.SupportsFloat | typing.SupportsIndex, lon: typing.SupportsFloat | typing.SupportsIndex, height: typing.SupportsFloat | typing.SupportsIndex, v_ned: typing.Any, rpy: typing.Any, mount: typing.Any = None, gravity: str = 'wgs84', coning_samples: typing.SupportsInt | typing.SupportsIndex = 1, max_dt: typing.SupportsFloat | typing.SupportsIndex = 1.0, scalar: str = 'double', convert: bool = True) -> dict:
    """
    Low-level replay (GIL released): t (n,) [s]; a, b (n, 3) increments (dtheta [rad], dv [m/s]) or rates
    (gyro [rad/s], accel [m/s^2]) in IMU axes; initial geodetic lat, lon [rad], height [m], v_ned (3,) [m/s],
    rpy (3,) [rad] at t[0]; mount q_S_I (4,) IMU -> body. Returns t, R_B, V_B, q_B_S and (convert) lat, lon,
    height, v_ned, rpy on the output rows (analysis/replay.hpp). Use sins.replay() instead.
    """
def _set_isa_feature_mask_for_testing(mask: typing.SupportsInt | typing.SupportsIndex) -> None:
    """
    Tests only: treat the lane features outside `mask` (1 = avx2, 2 = avx512) as absent; ~0 restores.
    """
def accel_ce1940(dt: typing.SupportsFloat | typing.SupportsIndex = 0.005) -> SensorErrorParams:
    """
    Accelerometer CE1940, seed paper Table 1: sigma_S = 0.06 m/s^2, sigma_WN = 0.0283 m/s^2 per sample of dt, sigma* = 1.5e-4 (eq. 10).
    """
def accel_tactical_mems() -> SensorErrorParams:
    """
    Illustrative tactical-grade MEMS accelerometer: bias 1000 ug, VRW 0.03 m/s/sqrt(h), B 20 ug (T_c 300 s), ARW 5 ug/sqrt(h), range 16 g, SF 300 ppm, misalignment 180 arcsec, LSB 1e-5 m/s.
    """
def allan_deviation(x: typing.Any, dt: typing.SupportsFloat | typing.SupportsIndex, taus: typing.Any = None, *, input: str = 'rate', noise: str = 'white_fm', confidence: typing.SupportsFloat | typing.SupportsIndex = 0.6826894921370859) -> AllanResult:
    """
    Overlapping Allan deviation (IEEE Std 952 Annex C; NIST SP 1065 eq. 14), O(N) per tau.
    
    Parameters
    ----------
    x : (N,) or (N, k) float64 ndarray
        Rate samples [unit] (input="rate") or increments [unit*s] (input="increment"), period dt.
    dt : float
        Sample period [s].
    taus : array of float, optional
        Averaging times [s], rounded to the nearest cluster m = round(tau/dt) in [1, (N-1)/2] and
        deduplicated. Default: octave spacing m = 1, 2, 4, ...
    input : {'rate', 'increment'}
    noise : str
        Power-law type used for the EDF of the confidence interval: 'white_pm' ('quantization'),
        'flicker_pm', 'white_fm' ('white', 'arw', 'vrw'), 'flicker_fm' ('bias_instability'),
        'random_walk_fm' ('rate_random_walk').
    confidence : float
        Two-sided level of the interval (default 0.683, "1 sigma").
    
    Returns
    -------
    AllanResult
        Unpacks as ``taus, adev, adev_ci``; also has avar, edf, n_terms, m.
    """
def allan_edf(n_phase: typing.SupportsInt | typing.SupportsIndex, m: typing.SupportsInt | typing.SupportsIndex, noise: str = 'white_fm') -> float:
    """
    Equivalent degrees of freedom of the overlapping Allan variance (NIST SP 1065 Table 5); n_phase = N + 1.
    """
def allan_log_clusters(n: typing.SupportsInt | typing.SupportsIndex, per_decade: typing.SupportsInt | typing.SupportsIndex) -> list[int]:
    """
    Log-spaced cluster sizes, per_decade per decade, <= (n-1)/2.
    """
def allan_octave_clusters(n: typing.SupportsInt | typing.SupportsIndex) -> list[int]:
    """
    Cluster sizes 1, 2, 4, ... <= (n-1)/2.
    """
def allan_variance_flicker(B: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], tau: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    (2 ln2 / pi) B^2.
    """
def allan_variance_gauss_markov(sigma_b: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], Tc: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], tau: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    First-order Gauss-Markov (IEEE Std 952 C.1.5).
    """
def allan_variance_quantization(Q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], tau: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    3 Q^2 / tau^2.
    """
def allan_variance_rate_ramp(R: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], tau: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    R^2 tau^2 / 2.
    """
def allan_variance_rate_random_walk(K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], tau: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    K^2 tau / 3.
    """
def allan_variance_white(N: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], tau: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    N^2 / tau.
    """
def arcmin(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    arcmin -> rad.
    """
def arcsec(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    arcsec -> rad.
    """
def atmosphere_state(h: typing.Any, model: str = 'us_standard_1976', surface_density: typing.SupportsFloat | typing.SupportsIndex = 1.225, scale_height: typing.SupportsFloat | typing.SupportsIndex = 7200.0) -> dict:
    """
    Atmosphere at geometric altitudes h [m] (any shape): dict density [kg/m^3], pressure [Pa], temperature [K], speed_of_sound [m/s]. model: 'us_standard_1976' (US76 to 86 km, isothermal above), 'exponential' (rho0 exp(-h/H)) or 'none'.
    """
def attitude_error_B(q_true: typing.Any, q_hat: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    Small rotation phi_B [rad] from computed to true attitude: C_hat = (I - [phi_B x]) C, phi_B = log(q_true * conj(q_hat)).
    """
def bias_instability_from_gauss_markov_sigma(sigma_b: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    B = sigma_b/1.0760 (inverse of gauss_markov_sigma_from_bias_instability).
    """
def chi2_cdf(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], nu: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    Chi-square CDF P(chi2_nu <= x) (NaN for NaN x or nu <= 0).
    """
def chi2_quantile(p: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], nu: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    Chi-square quantile: x with P(chi2_nu <= x) = p (p in (0, 1), nu > 0 real; NaN otherwise).
    """
def chi2_sf(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], nu: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    Chi-square survival function P(chi2_nu > x), accurate in the upper tail.
    """
def closed_loop_record_names() -> list[str]:
    """
    Names of the columns of _closed_loop's records (analysis/closed_loop.hpp ClosedLoopRecord):
    true.<element> (the true orbit's injection elements, injection_element_names), nav_minus_true.<element>,
    cutoff_time [s], propellant_margin [kg], nav.dR_B.x..z [m], nav.dV_B.x..z [m/s] at the record time,
    burnout (0/1), stalled_cycles, record_time [s], and the realization's drawn vehicle dispersions:
    vehicle.thrust.stage1/2, vehicle.isp.stage1/2 [relative], vehicle.payload_mass [kg],
    vehicle.liftoff_attitude.x..z [rad, rotation vector in B].
    """
def corrupt(truth: typing.Any, params: SensorErrorParams, dt: typing.SupportsFloat | typing.SupportsIndex, seed: typing.Any = 0, realization: typing.Any = 0, sensor: typing.Any = 'gyro', form: str = 'increment', specific_force: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
    """
    Corrupt a truth array with one realization of a sensor triad's errors.
    
    Parameters
    ----------
    truth : (N, 3) float64 ndarray
        True increments [unit*s] (form="increment") or rates [unit] (form="rate") per sample.
    params : SensorErrorParams
        SI parameters (see sins.sensor_params for datasheet units).
    dt : float
        Sample period T0 [s].
    seed, realization : int
        Master seed and realization index of the random streams.
    sensor : {'gyro', 'accel'} or SensorId
        Which stream family (the same seed gives independent gyro and accel errors).
    form : {'increment', 'rate'}
    specific_force : (N, 3) float64 ndarray, optional
        The true specific force of the same samples (increments [m/s] or rates [m/s^2], as `form`),
        for a gyro's g-sensitivity G*f; required when params has a g-sensitivity.
    
    Returns
    -------
    (N, 3) float64 ndarray
        Measured increments or rates.
    """
def curves_bytes(runs: typing.SupportsInt | typing.SupportsIndex, n_samples: typing.SupportsInt | typing.SupportsIndex, stride: typing.SupportsInt | typing.SupportsIndex) -> int:
    """
    Bytes of the kept curves (keep_runs) of `runs` realizations over a truth of n_samples at output `stride` (2**64 - 1 on overflow); refused above max_curves_bytes.
    """
def deg(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    deg -> rad.
    """
def deg_per_hour(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    deg/h -> rad/s.
    """
def deg_per_hour_per_sqrt_hour(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    Rate random walk (deg/h)/sqrt(h) -> rad/s/sqrt(s).
    """
def deg_per_hour_per_sqrt_hz(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    Angle random walk (deg/h)/sqrt(Hz) -> rad/sqrt(s).
    """
def deg_per_s(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    deg/s -> rad/s.
    """
def deg_per_s_per_sqrt_hz(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    Angle random walk (deg/s)/sqrt(Hz) -> rad/sqrt(s).
    """
def deg_per_sqrt_hour(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    Angle random walk deg/sqrt(h) -> rad/sqrt(s).
    """
def ecef_from_geodetic(lat: typing.Any, lon: typing.Any, height: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    ECEF position r_E (N, 3) [m] of geodetic lat, lon (N,) [rad] and height (N,) [m] on WGS 84.
    """
def ecef_from_ned_matrix(lat: typing.Any, lon: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    C_E_N (N, 3, 3): NED -> ECEF at geodetic lat, lon (N,) [rad].
    """
def euler_from_quat(q_B_S: typing.Any) -> tuple[float, float, float]:
    """
    (pitch, yaw, roll) [rad] from q_B_S; at gimbal lock roll = 0.
    """
def g_units(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    g -> m/s^2 (g0 = 9.80665).
    """
def gauss_markov_sigma_from_bias_instability(B: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    sigma_b = 1.0760*B: the Gauss-Markov whose Allan peak is 0.664*B (units.hpp convention).
    """
def geodetic_from_ecef(r_E: typing.Any) -> dict:
    """
    Geodetic coordinates of ECEF positions r_E (N, 3) [m]: dict lat, lon [rad], height [m] (N,) (Bowring, two passes).
    """
def gravity_B(R_B: typing.Any, gravity_model: str = 'central', spin_axis_B: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
    """
    Gravitational acceleration g_B [m/s^2], shape (N, 3), at positions R_B (N, 3) [m]; gravity_model 'central', 'j2' or 'wgs84' (J2 + the normal-ellipsoid J4, J6, J8); j2/wgs84 need spin_axis_B (3,) (no default).
    """
def gravity_gradient_B(R_B: typing.Any, gravity_model: str = 'central', spin_axis_B: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
    """
    Gravity gradient dg/dR [1/s^2], shape (N, 3, 3), of the named model at R_B (N, 3) [m] (covariance analysis).
    """
def gyro_oius1000mm(dt: typing.SupportsFloat | typing.SupportsIndex = 0.005) -> SensorErrorParams:
    """
    Gyro OIUS1000MM (FOG), seed paper Table 1: sigma_S = 2.5e-6 rad/s, sigma_WN = 8.2e-6 rad/s per sample of dt, sigma* = 7.5e-3 deg/h (eq. 10). dt [s] is the sample period the table refers to.
    """
def gyro_tactical_mems() -> SensorErrorParams:
    """
    Illustrative tactical-grade MEMS gyro (IEEE form): bias 10 deg/h, ARW 0.1 deg/sqrt(h), B 1 deg/h (T_c 300 s), RRW 2 deg/h/sqrt(h), range 400 deg/s, SF 300 ppm, misalignment 180 arcsec, LSB 0.02 arcsec.
    """
def ieee_quantization_coefficient(q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    IEEE quantisation coefficient Q = q/sqrt(12) of a quantiser step q.
    """
def imu_oius1000mm_ce1940(dt: typing.SupportsFloat | typing.SupportsIndex = 0.005) -> ImuErrorParams:
    """
    ImuErrorParams of the seed paper's Table 1 sensors.
    """
def imu_tactical_mems() -> ImuErrorParams:
    """
    ImuErrorParams of the tactical MEMS presets.
    """
def injection_element_names() -> list:
    """
    Names of the injection elements in the order of injection_jacobian's rows: a [m], e [-], i, raan, u [rad], h_perigee, h_apogee [m], e_x, e_y, eq_k, eq_h, eq_p, eq_q [-], eq_L [rad].
    """
def injection_elements(R_B: typing.Any, V_B: typing.Any, spin_axis_B: typing.Any, node_reference_B: typing.Any) -> dict:
    """
    Injection elements of R_B [m], V_B [m/s] ((3,) or (N, 3)); spin_axis_B, node_reference_B (3,) unit and orthogonal define the equator and the origin of raan. dict name -> float or (N,) (injection_element_names).
    """
def injection_jacobian(R_B: typing.Any, V_B: typing.Any, spin_axis_B: typing.Any, node_reference_B: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    Exact Jacobian (14, 6) of injection_elements with respect to (R_B [m], V_B [m/s]) at one state; rows in injection_element_names order. Rows of e, h_perigee, h_apogee are non-finite at e = 0.
    """
def integrate_increments(dtheta_S: typing.Any, dv_S: typing.Any, dt: typing.SupportsFloat | typing.SupportsIndex, q0_B_S: typing.Any, V0_B: typing.Any, R0_B: typing.Any, t0: typing.SupportsFloat | typing.SupportsIndex = 0.0, coning_samples: typing.SupportsInt | typing.SupportsIndex = 2, gravity: bool = True, gravity_model: str = 'central', spin_axis_B: typing.Any = None, scalar: str = 'double') -> dict:
    """
    Run the increment-form SINS over whole arrays (GIL released).
    
        dtheta_S, dv_S : (N, 3) float64, angle [rad] and velocity [m/s] increments per sample; N a multiple of coning_samples.
        coning_samples : 1..4, subsamples per update (Ignagni coning + sculling); M = N / coning_samples + 1.
    
        dt : float, sample period T0 [s], 0 < dt <= 1 (MechanizationConfig::max_dt).
        q0_B_S : (4,) float64, initial attitude (w, x, y, z), unit.
        V0_B, R0_B : (3,) float64, initial inertial velocity [m/s] and position [m].
        t0 : float, initial time [s].
        gravity : bool, central gravity on (default) or g = 0.
        gravity_model : 'central' (default), 'j2' or 'wgs84'; j2/wgs84 need spin_axis_B (3,), no default.
        scalar : 'double' (default) or 'float': the flight build, float IMU samples and per-sample
                 arithmetic (coning/sculling sums) with a double navigation state (docs/float_flight.md).
    
        Returns
        -------
        dict with t (M,), q_B_S (M, 4) (w, x, y, z), V_B (M, 3), R_B (M, 3); row 0 is the initial state.
    
        Raises
        ------
        TypeError for non-float64 arrays; ValueError naming the argument for wrong shapes, non-finite
        values, dt <= 0, a non-unit quaternion, or a failing step (no partial output).
    """
def integrate_rates(omega_S: typing.Any, f_S: typing.Any, dt: typing.SupportsFloat | typing.SupportsIndex, q0_B_S: typing.Any, V0_B: typing.Any, R0_B: typing.Any, t0: typing.SupportsFloat | typing.SupportsIndex = 0.0, gravity: bool = True, gravity_model: str = 'central', spin_axis_B: typing.Any = None, scalar: str = 'double') -> dict:
    """
    Run the rate-form SINS (seed eq. 11, RK4, |q| renormalised after each step) over whole arrays.
    
        omega_S, f_S : (N, 3) float64, body rate [rad/s] and specific force [m/s^2] at the N sample times; M = N.
    
        dt : float, sample period T0 [s], 0 < dt <= 1 (MechanizationConfig::max_dt).
        q0_B_S : (4,) float64, initial attitude (w, x, y, z), unit.
        V0_B, R0_B : (3,) float64, initial inertial velocity [m/s] and position [m].
        t0 : float, initial time [s].
        gravity : bool, central gravity on (default) or g = 0.
        gravity_model : 'central' (default), 'j2' or 'wgs84'; j2/wgs84 need spin_axis_B (3,), no default.
        scalar : 'double' (default) or 'float': the flight build, float IMU samples and per-sample
                 arithmetic (coning/sculling sums) with a double navigation state (docs/float_flight.md).
    
        Returns
        -------
        dict with t (M,), q_B_S (M, 4) (w, x, y, z), V_B (M, 3), R_B (M, 3); row 0 is the initial state.
    
        Raises
        ------
        TypeError for non-float64 arrays; ValueError naming the argument for wrong shapes, non-finite
        values, dt <= 0, a non-unit quaternion, or a failing step (no partial output).
    """
def isa_paths() -> list[str]:
    """
    The Monte Carlo instruction-set paths this CPU supports ('scalar', then 'avx2', 'avx512'); every
    path gives the same bits. monte_carlo(isa='auto') takes SINS_ISA if set, else the widest.
    """
def launch_vehicle_truth(params: typing.Any, dt: typing.SupportsFloat | typing.SupportsIndex = 0.005) -> dict:
    """
    Solve the scenario and generate its truth trajectory sampled every dt (GIL released).
    
    Parameters
    ----------
    params : LaunchVehicleParams
    dt : float
        Sample period T0 [s]; cutoff_time / dt must be an integer (default 0.005: 100 001 samples).
    
    Returns
    -------
    dict with t (n,) [s], dt [s], R_B, V_B (n, 3) [m, m/s], q_B_S (n, 4) (w, x, y, z),
    omega_S (n, 3) [rad/s], f_S (n, 3) [m/s^2] (specific force), euler (n, 3) (pitch, yaw, roll)
    [rad], dtheta_S, dv_S (n-1, 3) [rad, m/s] exact integrals of omega_S, f_S over each sample, and
    solution (dict, see solve_launch; its figures come from this run).
    
    Raises
    ------
    ValueError "<field>: <reason>" (bad parameter, unreachable orbit, dt not dividing cutoff_time).
    """
def m_per_s2_per_sqrt_hour(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    Acceleration random walk (m/s^2)/sqrt(h) -> m/s^2/sqrt(s).
    """
def m_per_s_per_sqrt_hour(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    Velocity random walk m/s/sqrt(h) -> m/s/sqrt(s).
    """
def micro_g(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    ug -> m/s^2.
    """
def micro_g_per_sqrt_hour(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    Acceleration random walk ug/sqrt(h) -> m/s^2/sqrt(s).
    """
def micro_g_per_sqrt_hz(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    Velocity random walk ug/sqrt(Hz) -> m/s/sqrt(s).
    """
def milli_g(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    mg -> m/s^2.
    """
def mrad(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    mrad -> rad.
    """
def normal_quantile(p: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    Standard normal quantile (+-inf at 0 and 1, NaN outside [0, 1]).
    """
def orbit_elements(R_B: typing.Any, V_B: typing.Any, spin_axis_B: typing.Any) -> dict:
    """
    Osculating two-body elements of (R_B (3,) [m], V_B (3,) [m/s]); spin_axis_B (3,) defines the equator. dict radius, altitude [m], speed, circular_speed [m/s], flight_path_angle, inclination [rad], semi_major_axis, periapsis_altitude, apoapsis_altitude [m], eccentricity, specific_energy [m^2/s^2].
    """
def pad_imu_truth(params: typing.Any) -> dict:
    """
    IMU truth on the pad before lift-off: dict q_B_S (4,), omega_S (3,) = C_S_B Omega_E [rad/s], f_S (3,) = C_S_B (Omega x (Omega x R) - g(R)) [m/s^2].
    """
def paper_params(sigma_s: typing.Any, sigma_wn: typing.Any, sigma_star: typing.Any, dt: typing.SupportsFloat | typing.SupportsIndex) -> SensorErrorParams:
    """
    The seed paper's parametrisation (eq. 9, 10) at sample period dt.
    
    Parameters
    ----------
    sigma_s : float or (3,) array
        Turn-on bias sigma_S [unit].
    sigma_wn : float or (3,) array
        White-sequence sigma per sample of period dt [unit]; stored as N = sigma_wn*sqrt(dt).
    sigma_star : float or (3,) array
        sigma* of eq. (10), eps(t) = eps(t - dt) + dt*sigma**N(0,1) [unit/s]; stored as K = sigma**sqrt(dt).
    dt : float
        Sample period T0 [s].
    """
def paper_sigma_star(K: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], dt: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    sigma* = K/sqrt(T0) of eq. (10).
    """
def percent(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    % -> relative.
    """
def ppm(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    ppm -> relative.
    """
def quantization_step(Q: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    Quantiser step q = sqrt(12)*Q.
    """
def quat_from_euler(pitch: typing.SupportsFloat | typing.SupportsIndex, yaw: typing.SupportsFloat | typing.SupportsIndex, roll: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
    """
    q_B_S (4,) from pitch, yaw, roll [rad]; sequence base->body z(pitch), y(yaw), x(roll).
    """
def quat_from_rotation_vector(phi: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    exp map: rotation vector phi (3,) [rad] -> unit quaternion (4,) (w, x, y, z); Taylor branch below 1e-2 rad.
    """
def quat_from_rpy(rpy: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    q_N_S (N, 4) (w, x, y, z) of roll, pitch, yaw (N, 3) [rad] (z-y-x, NED -> body).
    """
def rate_random_walk_from_paper(sigma_star: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], dt: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    K = sigma* sqrt(T0) from the paper's eq. (10) sigma*.
    """
def read_ieee_coefficients(tau: typing.Any, adev: typing.Any, edf: typing.Any = None, min_edf: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> dict:
    """
    Read the IEEE Std 952 coefficients off one Allan curve (allan.hpp).
    
    Returns a dict with Q [unit*s] (sigma at sqrt(3) s of the -1 line), N [unit*sqrt(s)] (sigma at 1 s
    of the -1/2 line), K [unit/sqrt(s)] (sigma at 3 s of the +1/2 line), R [unit/s] (+1 line at
    sqrt(2) s) from a non-negative weighted least-squares fit of the five power laws, B [unit] = the
    flat extremum / 0.664 (NaN if none) at tau_B [s], and avar_coefficients (the fitted c0..c4 of
    sigma^2 = c0/tau^2 + c1/tau + c2 + c3*tau + c4*tau^2). With edf, points are weighted by it and
    those with edf < min_edf are ignored.
    """
def rotation_vector_from_quat(q: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    log map: unit quaternion (4,) (w, x, y, z) -> rotation vector (3,) [rad], |phi| <= pi.
    """
def rpy_from_quat(q_N_S: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    roll, pitch, yaw (N, 3) [rad] of q_N_S (N, 4); at gimbal lock roll = 0.
    """
def rsw_from_B(R_B: typing.Any, V_B: typing.Any) -> numpy.typing.NDArray[numpy.float64]:
    """
    Rows: radial, along-track, cross-track unit vectors in base components, so that dX_RSW = M @ dX_B.
    """
def simulate_gnss(truth: typing.Any, base: BaseFrame, rate_hz: typing.SupportsFloat | typing.SupportsIndex = 1.0, first_fix_t: typing.Any = None, sigma_r_white_ned: typing.Any = 0.0, sigma_v_white_ned: typing.Any = 0.0, sigma_r_gm_ned: typing.Any = 0.0, tau_r_gm: typing.Any = 100.0, latency: typing.SupportsFloat | typing.SupportsIndex = 0.0, lever_arm_S: typing.Any = 0.0, with_position: bool = True, with_velocity: bool = True, report_model_sigma: bool = True, reported_sigma_r_ned: typing.Any = 1.0, reported_sigma_v_ned: typing.Any = 1.0, outages: typing.Any = [], seed: typing.SupportsInt | typing.SupportsIndex = 0, realization: typing.SupportsInt | typing.SupportsIndex = 0) -> dict:
    """
    GNSS fixes simulated from a truth (analysis/gnss_simulation.hpp, docs/gnss_simulation.md): the truth
    dict (t, R_B, V_B, q_B_S, omega_S, f_S, dtheta_S, dv_S) in the BaseFrame `base`; fix rate [Hz], first fix
    time (default the truth's first), white position/velocity sigma and Gauss-Markov position sigma per N, E, D
    [m, m/s] (a number or three), its correlation time [s], latency [s], antenna lever arm (body axes) [m],
    outage windows (start, end[, name]) [s]; counter-based streams (seed, realization: SensorId.gnss).
    Returns dict t (time of validity), t_arrival, index, r_E, v_E, sigma_r_ned, sigma_v_ned, error_r_ned,
    error_v_ned (n, 3), scheduled, removed (per outage).
    """
def solve_launch(params: typing.Any) -> dict:
    """
    Solve the steering (pitch at staging, linear-tangent rate) and the payload so that the vehicle
    is on the target orbit at cutoff, circular or at perigee of an elliptic one (target_apogee_altitude)
    (Newton on coarse truth runs; GIL released).
    
    Returns
    -------
    dict: the solved parameters, the cutoff orbit (orbit_*), the residuals altitude_error [m],
    flight_path_angle [rad], speed_error [m/s], and the run's figures (liftoff_mass [kg],
    max_axial_load [m/s^2], max_dynamic_pressure [Pa], separation_time [s], ...).
    
    Raises
    ------
    ValueError "<field>: <reason>" for an invalid parameter or an unreachable target orbit.
    """
def static_alignment(f_S: typing.Any, omega_S: typing.Any, lat: typing.SupportsFloat | typing.SupportsIndex, lon: typing.SupportsFloat | typing.SupportsIndex, height: typing.SupportsFloat | typing.SupportsIndex, yaw: typing.Any = None) -> dict:
    """
    Static alignment from the window means f_S [m/s^2], omega_S [rad/s] (3,) at geodetic lat, lon [rad], height [m]: dict rpy (3,) [rad] (levelling; yaw given or gyrocompassed), accel_bias_vertical [m/s^2], gyro_bias_S (3,) [rad/s], yaw_from_gyrocompass (flight/alignment.hpp states what is observable).
    """
def stationary_specific_force_ned(lat: typing.SupportsFloat | typing.SupportsIndex, lon: typing.SupportsFloat | typing.SupportsIndex, height: typing.SupportsFloat | typing.SupportsIndex, gravity_model: str = 'wgs84') -> numpy.typing.NDArray[numpy.float64]:
    """
    Specific force (3,) [m/s^2] in NED of a body at rest at a geodetic point: C_N_E (Omega x (Omega x r_E) - g(r_E)) with the named gravity model.
    """
def term_names() -> list[str]:
    """
    All error-term names accepted by monte_carlo ('gyro.bias', ..., 'gyro.g_sensitivity', 'accel.bias', ...,
    'accel.quantization', 'init.attitude', 'init.velocity', 'init.position', 'init.azimuth').
    """
def to_arcsec(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    rad -> arcsec.
    """
def to_deg(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    rad -> deg.
    """
def to_deg_per_hour(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    rad/s -> deg/h.
    """
def to_deg_per_hour_per_sqrt_hour(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    rad/s/sqrt(s) -> (deg/h)/sqrt(h).
    """
def to_deg_per_s(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    rad/s -> deg/s.
    """
def to_deg_per_sqrt_hour(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    rad/sqrt(s) -> deg/sqrt(h).
    """
def to_m_per_s_per_sqrt_hour(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    m/s/sqrt(s) -> m/s/sqrt(h).
    """
def to_micro_g(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    m/s^2 -> ug.
    """
def to_micro_g_per_sqrt_hour(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    m/s^2/sqrt(s) -> ug/sqrt(h).
    """
def to_micro_g_per_sqrt_hz(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    m/s/sqrt(s) -> ug/sqrt(Hz).
    """
def to_milli_g(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    m/s^2 -> mg.
    """
def to_percent(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    relative -> %.
    """
def to_ppm(x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    relative -> ppm.
    """
def triad_design(x_means: typing.Any, f_means: typing.Any = None) -> numpy.typing.NDArray[numpy.float64]:
    """
    (3P, 12) regressors of the triad model for the (P, 3) mean inputs (rows p-major, axis-minor); (3P, 21) with the (P, 3) mean specific forces f_means (the gyro's G·f̄ columns).
    """
def triad_least_squares(x_means: typing.Any, y_means: typing.Any, weights: typing.Any, mask: typing.Any, f_means: typing.Any = None) -> dict:
    """
    Weighted least squares of one triad's 12 error parameters (triad_calibration.hpp), or of a gyro's
    21 with its g-sensitivity G (f_means given), segment by segment into a Givens-updated triangular
    factor, with the observability check.
    
    Parameters
    ----------
    x_means, y_means : (P, 3) float64 ndarray
        Nominal mean input and measured mean of each segment [unit].
    weights : (P,) float64 ndarray
        Segment weights > 0 (the dwell times [s]).
    mask : (12,) or (21,) bool array
        The parameters estimated (PARAMETER_NAMES order; 21 with f_means: the 12, then G_ij
        row-major); the others are taken as zero.
    f_means : (P, 3) float64 ndarray, optional
        The nominal mean specific force of each segment [m/s²] (the regressors of G, θ[12 + 3i + j] =
        G_ij [rad/s per m/s²]); None: the 12-parameter model.
    
    Returns
    -------
    dict
        status ('ok' or 'unobservable'), parameter (first unobservable index or -1), unobservable
        ((n,) bool), rank (of the column-normalised design), theta (n,), covariance (n, n) the
        unscaled (HᵀWH)⁻¹ on the estimated block, residual_sum (Σ w·|ȳ − x̄ − Hθ|²), n = 12 or 21.
        theta, covariance and residual_sum are zero unless status is 'ok'.
    """
def triad_rate_table_closed_form(means: typing.Any, rate: typing.SupportsFloat | typing.SupportsIndex, earth_rate_up: typing.SupportsFloat | typing.SupportsIndex) -> tuple:
    """
    Classic ±Ω estimates (bias (3,), scale_factor (3,), misalignment (3, 3)) from the (6, 3) gyro means.
    """
def triad_six_position_closed_form(means: typing.Any, g: typing.SupportsFloat | typing.SupportsIndex) -> tuple:
    """
    Classic 6-position estimates (bias (3,), scale_factor (3,), misalignment (3, 3)) from the (6, 3) means.
    """
def truth_from_poses(t: typing.Any, R_B: typing.Any, q_B_S: typing.Any, imu_rate: typing.SupportsFloat | typing.SupportsIndex, gravity: str = 'central', spin_axis_B: typing.Any = None) -> dict:
    """
    PoseSpline.fit then truth_from_spline in one call (the C++ sins::truth_from_poses).
    """
def truth_from_spline(spline: PoseSpline, imu_rate: typing.SupportsFloat | typing.SupportsIndex, gravity: str = 'central', spin_axis_B: typing.Any = None) -> dict:
    """
    Error-free IMU output of a PoseSpline sampled at imu_rate [Hz] from its first time
    (truth/truth_from_poses.hpp): the dict of launch_vehicle_truth (t, dt, R_B, V_B, q_B_S, omega_S,
    f_S, euler, dtheta_S, dv_S) plus gravity_model and spin_axis_B. f_S = C_S_B (A_B - g(R_B));
    dtheta_S, dv_S are the integrals of omega_S, f_S over each sample (8-point Gauss-Legendre on
    every polynomial piece). GIL released.
    """
def waypoint_spline(t: typing.Any, R_B: typing.Any, q_B_S: typing.Any = None, gravity: str = 'central', spin_axis_B: typing.Any = None, earth_rate_B: typing.Any = None, attitude_rate: typing.SupportsFloat | typing.SupportsIndex = 100.0, min_speed: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> PoseSpline:
    """
    PoseSpline through timed waypoints (truth/waypoints.hpp): the spline of degree min(5, n - 1)
    through R_B (n >= 2); attitude q_B_S given, or (None) derived at attitude_rate [Hz]: body x along
    the Earth-relative velocity V_B - earth_rate_B x R_B, z along minus the specific force normal to
    it (coordinated turn, forward-right-down body axes). min_speed [m/s]: least speed for it.
    """
def white_noise_density_from_sigma(sigma_wn: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], dt: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    N = sigma_WN*sqrt(T0) [unit*sqrt(s)] from the per-sample sigma.
    """
def white_noise_sigma(N: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], dt: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> typing.Any:
    """
    sigma_WN = N/sqrt(T0) per sample.
    """
__version__: str = '0.1.0'
closed_loop_record_width: int = 47
constants: dict = {'mu': 398600441800000.0, 'earth_radius': 6378137.0, 'j2': 0.00108262668, 'earth_rate': 7.292115e-05, 'g0': 9.80665}
error_components: int = 12
error_state_chi2_gate: tuple = (15.136705226623606, 18.420680743952584, 21.107513466160444, 23.512742444991076, 25.74483195905612, 27.85634123601417)
max_curves_bytes: int = 4294967296
wgs84: dict = {'a': 6378137.0, 'f': 0.0033528106647474805, 'b': 6356752.314245179, 'e2': 0.0066943799901413165, 'gm': 398600441800000.0, 'omega': 7.292115e-05, 'gamma_equator': 9.7803253359, 'gamma_pole': 9.8321849378, 'j4': -2.370911200531754e-06, 'j6': 6.083464988808721e-09, 'j8': -1.4268108791881287e-11}
