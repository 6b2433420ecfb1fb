"""Tests of sins.monte_carlo: determinism across threads, executors and a Dask cluster, the
statistics' definitions, and argument validation. The physics checks of the engine (eq. 12,
linearity, ideal mode) are in tests/cpp/analysis/test_monte_carlo.cpp; here a closed-form thrusting
truth keeps the runs short."""
import concurrent.futures as cf

import numpy as np
import pytest

import sins


def thrust_truth(duration=20.0, dt=0.005, w=0.01, f=20.0):
    """Free space (run with gravity off is not exposed, so the closed form is only a source of
    consistent arrays here): body spinning about z at w with specific force f along body x."""
    n = int(round(duration / dt)) + 1
    t = np.arange(n) * dt
    c, s = np.cos(w * t), np.sin(w * t)
    R0 = np.array([0.0, 6.4e6, 0.0])
    R = R0 + np.stack([f / w * (1 - c) / w, f / w * (t - s / w), 0 * t], axis=1)
    V = np.stack([f / w * s, f / w * (1 - c), 0 * t], axis=1)
    q = np.stack([np.cos(w * t / 2), 0 * t, 0 * t, np.sin(w * t / 2)], axis=1)
    omega = np.tile([0.0, 0.0, w], (n, 1))
    fS = np.tile([f, 0.0, 0.0], (n, 1))
    return dict(t=t, R_B=R, V_B=V, q_B_S=q, omega_S=omega, f_S=fS,
                dtheta_S=np.tile([0.0, 0.0, w * dt], (n - 1, 1)), dv_S=np.tile([f * dt, 0.0, 0.0], (n - 1, 1)))


def noisy_gyro():
    g = sins.SensorErrorParams()
    g.white_noise_density = np.full(3, 1e-4)
    g.rate_random_walk = np.full(3, 1e-6)
    g.bias_sigma = np.full(3, 1e-5)
    return g


TERMS = ("gyro.bias", "gyro.white_noise", "gyro.random_walk")


def same(a, b):
    return all(np.array_equal(a.as_dict()[k], b.as_dict()[k]) for k in a.as_dict())


def test_statistics_definitions_and_shapes():
    tr = thrust_truth()
    res = sins.monte_carlo(tr, gyro=noisy_gyro(), accel=sins.SensorErrorParams(), terms=TERMS, runs=9, seed=3,
                           keep_runs=True, progress=False)
    assert res.t.shape == (21,) and res.t[-1] == pytest.approx(20.0)
    assert res.runs_phi_B.shape == (9, 21, 3)
    # The moments reproduce the two-pass statistics of the stored curves.
    for key in ("R_B", "V_B", "phi_B", "phi_S"):
        c = getattr(res, f"runs_{key}")
        np.testing.assert_allclose(getattr(res, f"mean_{key}"), c.mean(axis=0), rtol=1e-12, atol=1e-300)
        np.testing.assert_allclose(getattr(res, f"rms_{key}"), np.sqrt((c**2).mean(axis=0)), rtol=1e-10, atol=1e-300)
        np.testing.assert_allclose(getattr(res, f"std_{key}"), c.std(axis=0, ddof=1), rtol=1e-9, atol=1e-300)
    np.testing.assert_allclose(res.rms3d_phi, np.sqrt((res.runs_phi_B**2).sum(axis=2).mean(axis=0)), rtol=1e-10)
    # The pooled per-axis RMS from its definition on the raw curves: √(mean over runs and axes).
    np.testing.assert_allclose(res.rms_phi, np.sqrt((res.runs_phi_B**2).mean(axis=(0, 2))), rtol=1e-10)
    d = res.as_dict()
    for k in ("t", "runs", "seed", "rms_R_B", "rms_V_B", "rms_phi_B"):
        assert k in d
    assert d["rms_R_B"].shape == (21, 3)


def test_bit_identical_for_threads_and_executors():
    tr = thrust_truth()
    kw = dict(gyro=noisy_gyro(), accel=sins.SensorErrorParams(), terms=TERMS, runs=37, seed=11, progress=False)
    ref = sins.monte_carlo(tr, threads=1, **kw)
    assert same(ref, sins.monte_carlo(tr, threads=2, **kw))
    assert same(ref, sins.monte_carlo(tr, threads=7, **kw))
    with cf.ThreadPoolExecutor(3) as ex:
        assert same(ref, sins.monte_carlo(tr, executor=ex, chunk_blocks=2, **kw))
        assert same(ref, sins.monte_carlo(tr, executor=ex, chunk_blocks=1, **kw))
    assert not same(ref, sins.monte_carlo(tr, threads=2, **{**kw, "seed": 12}))


def noisy_accel():
    a = sins.SensorErrorParams()
    a.bias_sigma = np.full(3, 0.06)
    a.white_noise_density = np.full(3, 1e-3)
    a.rate_random_walk = np.full(3, 1e-4)
    return a


PAPER_TERMS = TERMS + ("accel.bias", "accel.white_noise", "accel.random_walk")


LANE_PATHS = ("avx2", "avx512")


@pytest.mark.parametrize("isa", LANE_PATHS)
@pytest.mark.parametrize("scalar", ["double", "float"])
def test_every_isa_path_gives_the_scalar_kernels_bits(scalar, isa):
    """Moments and keep_runs curves of each lane path (W realizations per SIMD instruction) equal the
    scalar kernel's bit for bit: all six paper terms, each alone, 1 and 2 threads, an executor.
    One test per lane path: a path this CPU lacks is a visible skip naming it (conftest.py counts
    it, and fails the session on any skip outside its allowlist), never a pass that compared the
    scalar kernel with itself."""
    if isa not in sins._core.isa_paths():
        pytest.skip(f"lane ISA path {isa}: not supported by this CPU (sins._core.isa_paths() = "
                    f"{sins._core.isa_paths()}), its bits are not checked here")
    tr = thrust_truth(duration=4.0)
    for terms in (PAPER_TERMS,) + tuple((t,) for t in PAPER_TERMS):
        kw = dict(gyro=noisy_gyro(), accel=noisy_accel(), terms=terms, runs=11, seed=5, progress=False,
                  keep_runs=True, scalar=scalar)
        ref = sins.monte_carlo(tr, threads=1, isa="scalar", **kw)
        assert ref.isa == "scalar"
        for threads in (1, 2):
            res = sins.monte_carlo(tr, threads=threads, isa=isa, **kw)
            assert res.isa == isa  # the lane path ran, not a fallback to the scalar kernel
            assert same(ref, res), (terms, isa, threads)
            assert np.array_equal(ref.curves, res.curves)
        with cf.ThreadPoolExecutor(2) as ex:
            res = sins.monte_carlo(tr, executor=ex, chunk_blocks=1, isa=isa, **kw)
            assert res.isa == isa and same(ref, res)


def test_isa_argument_is_validated_and_unsupported_paths_are_refused():
    tr = thrust_truth(duration=2.0)
    kw = dict(gyro=noisy_gyro(), accel=sins.SensorErrorParams(), terms=TERMS, runs=4, progress=False)
    with pytest.raises(ValueError, match="isa"):
        sins.monte_carlo(tr, isa="sse9", **kw)
    with pytest.raises(TypeError, match="isa"):
        sins.monte_carlo(tr, isa=2, **kw)
    assert sins.monte_carlo(tr, isa="auto", **kw).isa in sins._core.isa_paths()
    sins._core._set_isa_feature_mask_for_testing(0)  # as on a CPU without AVX2 / AVX-512
    try:
        for isa in ("avx2", "avx512"):
            with pytest.raises(ValueError, match=f"isa \\({isa} not supported by this CPU\\)"):
                sins.monte_carlo(tr, isa=isa, **kw)
        assert sins._core.isa_paths() == ["scalar"]
        assert sins.monte_carlo(tr, isa="scalar", **kw).isa == "scalar"
    finally:
        sins._core._set_isa_feature_mask_for_testing(0xFFFFFFFF)


def test_rate_form_runs_the_scalar_kernel_and_says_so():
    tr = thrust_truth(duration=2.0)
    res = sins.monte_carlo(tr, gyro=noisy_gyro(), accel=sins.SensorErrorParams(), terms=TERMS, runs=4,
                           progress=False, form="rates", coning_samples=1)
    assert res.isa == "scalar"


def test_dask_local_cluster_matches_laptop():
    distributed = pytest.importorskip("distributed")
    tr = thrust_truth(10.0)
    kw = dict(gyro=noisy_gyro(), accel=sins.SensorErrorParams(), terms=TERMS, runs=24, seed=5, progress=False)
    ref = sins.monte_carlo(tr, threads=2, **kw)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            res = sins.monte_carlo(tr, executor=client.get_executor(), chunk_blocks=1, **kw)
    assert same(ref, res)


def test_cancel_returns_none_cleanly(monkeypatch):
    # Deterministic, as the C++ test "Monte Carlo cancellation: deterministic contract", here through
    # the binding and sins.monte_carlo: the worker holds realization 0 in the binding's test hook
    # (_after_realization, called before the realization counts as done) until the progress callback
    # has answered False twice; the first False is stored before the second call is made, so the
    # worker must see it and stop at the next realization, whatever the machine's speed.
    import threading

    tr = thrust_truth(2.0)
    answered = threading.Event()
    calls, ran = [], []

    def callback(done, total):
        calls.append((done, total))
        if len(calls) >= 2:
            answered.set()
        return False

    def hold(r):
        ran.append(r)
        if r == 0:
            # A hang guard only: a callback that is never called fails the run ("worker (exception)").
            assert answered.wait(60.0), "the progress callback was not called while realization 0 was held"

    engine = sins._core._monte_carlo_moments
    monkeypatch.setattr(sins._core, "_monte_carlo_moments", lambda *a, **k: engine(*a, _after_realization=hold, **k))
    res = sins.monte_carlo(tr, gyro=noisy_gyro(), accel=sins.SensorErrorParams(), terms=TERMS, runs=40, seed=1,
                           threads=1, isa="scalar", progress=False, callback=callback)
    assert res is None
    assert ran == [0]  # stopped at the next realization
    assert calls[:2] == [(0, 40), (0, 40)] and calls[-1] == (1, 40)  # the final call: 1 done, then stopped


def test_after_realization_hook_order_and_failure():
    # The binding's test hook, as its docstring states: called once per realization, in the worker,
    # after the realization is recorded; an exception raised in it is a worker failure (run_monte_carlo's contract:
    # ValueError naming "worker (exception)"), never a silent partial result.
    tr = thrust_truth(2.0)
    kw = dict(gyro=noisy_gyro(), accel=sins.SensorErrorParams(), terms=TERMS, runs=6, seed=3, threads=1,
              isa="scalar", progress=False)
    seen: list[int] = []
    engine = sins._core._monte_carlo_moments

    def run(hook, monkeypatch_ctx):
        monkeypatch_ctx.setattr(sins._core, "_monte_carlo_moments",
                                lambda *a, **k: engine(*a, _after_realization=hook, **k))
        return sins.monte_carlo(tr, **kw)

    with pytest.MonkeyPatch.context() as mp:
        res = run(seen.append, mp)
    assert res is not None and seen == list(range(6))  # each realization once; one thread: in order
    assert same(sins.monte_carlo(tr, **kw), res)  # the hook changes nothing of the result

    def boom(r):
        if r == 2:
            raise RuntimeError("hook failed")

    with pytest.MonkeyPatch.context() as mp, pytest.raises(ValueError, match=r"worker \(exception\)"):
        run(boom, mp)


def test_late_cancel_keeps_the_complete_result():
    # A False that comes when every realization has finished cancels nothing (the engine's
    # contract): the callback below answers False exactly then, which always happens (final call).
    tr = thrust_truth(5.0)
    kw = dict(gyro=noisy_gyro(), accel=sins.SensorErrorParams(), terms=TERMS, runs=13, seed=4, progress=False)
    ref = sins.monte_carlo(tr, threads=2, **kw)
    calls = []

    def late(done, total):
        calls.append((done, total))
        return done < total

    assert same(ref, sins.monte_carlo(tr, threads=2, callback=late, **kw))
    assert calls[-1] == (13, 13)
    calls.clear()
    with cf.ThreadPoolExecutor(2) as ex:
        assert same(ref, sins.monte_carlo(tr, executor=ex, chunk_blocks=1, callback=late, **kw))
    assert calls[-1] == (13, 13)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)  # progress never goes back


class _NeverRuns(cf.Executor):
    """An executor whose tasks never start: cancellation must not wait for them."""

    def __init__(self):
        self.futures = []

    def submit(self, fn, *args, **kwargs):
        f = cf.Future()
        self.futures.append(f)
        return f


def test_executor_path_honours_the_callback():
    # Deterministic: no chunk can finish, so the first progress call (done = 0) is made while all
    # work remains; its False must return None and cancel every chunk not started.
    tr = thrust_truth(2.0)
    ex = _NeverRuns()
    calls = []
    res = sins.monte_carlo(tr, gyro=noisy_gyro(), accel=sins.SensorErrorParams(), terms=TERMS, runs=40, seed=1,
                           progress=False, executor=ex, chunk_blocks=2,
                           callback=lambda d, n: calls.append((d, n)) or False)
    assert res is None
    assert calls == [(0, 40)]
    assert len(ex.futures) == 5 and all(f.cancelled() for f in ex.futures)


def test_validation_errors_name_the_argument():
    tr = thrust_truth(2.0)
    g, a = noisy_gyro(), sins.SensorErrorParams()
    with pytest.raises(ValueError, match="runs"):
        sins.monte_carlo(tr, gyro=g, accel=a, terms=TERMS, runs=1, progress=False)
    with pytest.raises(TypeError, match="runs"):
        sins.monte_carlo(tr, gyro=g, accel=a, terms=TERMS, runs=2.5, progress=False)
    with pytest.raises(ValueError, match="terms: unknown error term 'gyro.wobble'"):
        sins.monte_carlo(tr, gyro=g, accel=a, terms=("gyro.wobble",), progress=False)
    with pytest.raises(ValueError, match="output_every"):
        sins.monte_carlo(tr, gyro=g, accel=a, terms=TERMS, output_every=0.0123, progress=False)
    bad = dict(tr)
    bad["dv_S"] = bad["dv_S"][:-1]
    with pytest.raises(ValueError, match=r"truth\['dv_S'\]"):
        sins.monte_carlo(bad, gyro=g, accel=a, terms=TERMS, progress=False)
    bad = dict(tr)
    bad["R_B"] = bad["R_B"].astype(np.float32)
    with pytest.raises(TypeError, match=r"truth\['R_B'\]"):
        sins.monte_carlo(bad, gyro=g, accel=a, terms=TERMS, progress=False)
    bad = dict(tr)
    bad["f_S"] = bad["f_S"].copy()
    bad["f_S"][3, 0] = np.inf
    with pytest.raises(ValueError, match=r"truth\['f_S'\]: contains a non-finite"):
        sins.monte_carlo(bad, gyro=g, accel=a, terms=TERMS, progress=False)
    missing = {k: v for k, v in tr.items() if k != "q_B_S"}
    with pytest.raises(ValueError, match="q_B_S"):
        sins.monte_carlo(missing, gyro=g, accel=a, terms=TERMS, progress=False)


def test_negative_or_nan_sigma_is_refused_with_its_name():
    g = sins.SensorErrorParams()
    with pytest.raises(ValueError, match="bias_sigma"):
        g.bias_sigma = np.array([-1e-6, 0.0, 0.0])
    with pytest.raises(ValueError, match="white_noise_density"):
        g.white_noise_density = np.array([np.nan, 0.0, 0.0])
    # The executor path rebuilds parameters from plain dicts: validated the same way.
    with pytest.raises(ValueError, match="rate_random_walk"):
        sins.sensors.params_from_state({"rate_random_walk": np.array([0.0, -1.0, 0.0])})


def test_cli_writes_documented_npz(tmp_path):
    """python -m sins montecarlo on the default scenario at a coarse T0 (fast), two terms."""
    from sins.__main__ import main

    out = tmp_path / "mc.npz"
    assert main(["montecarlo", "--terms", "gyro.bias,accel.bias", "--runs", "4", "--seed", "3", "--dt", "0.05",
                 "--output-every", "10", "--out", str(out)]) == 0
    d = np.load(out)
    n_out = d["t"].shape[0]
    assert n_out == 51 and d["t"][-1] == pytest.approx(500.0)
    for key in ("rms_R_B", "rms_V_B", "rms_phi_B", "std_R_B", "mean_phi_S"):
        assert d[key].shape == (n_out, 3) and np.all(np.isfinite(d[key]))
    assert int(d["runs"]) == 4 and int(d["seed"]) == 3 and str(d["terms"]) == "gyro.bias,accel.bias"
    assert d["rms_R_B"][-1].max() > 100.0  # accelerometer bias: kilometres after 500 s
