"""The gearbox around the pair: the physical mapping, speed ramps, shafts, tacho, accelerometer."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import signal

from gear_sim_ros.errors import ParameterError
from gear_sim_ros.model.gearbox import Scale, equivalent_mass_kg
from gear_sim_ros.model.integrator import Block, StreamingIntegrator
from gear_sim_ros.model.schema import resolve
from gear_sim_ros.model.sensor import (
    Accelerometer,
    ChainDesign,
    model_response,
    noise,
    shaft_signals,
)

KS_RIG = {"configure_by": "physical"}   # the schema's physical defaults are that rig


def test_kahraman_singh_rig_has_its_equivalent_mass_and_natural_frequency() -> None:
    v = resolve(KS_RIG)
    assert equivalent_mass_kg(0.00115, 0.00115, 0.05, 0.05) == pytest.approx(0.23)
    assert float(v["natural_frequency_hz"]) == pytest.approx(
        math.sqrt(3.8e8 / 0.23) / (2 * math.pi))            # 6.47 kHz
    assert Scale.from_values(v).equivalent_mass_kg == pytest.approx(0.23)


@pytest.mark.parametrize("mode", ["dimensionless", "physical"])
def test_physical_and_dimensionless_round_trip(mode: str) -> None:
    for rpm, torque, ste in ((3000.0, 120.0, 5.0), (12000.0, 3800.0, 50.0)):
        v = resolve({"configure_by": mode, "input_speed_rpm": rpm, "input_torque_nm": torque,
                     "ste_amplitude_um": ste})
        scale = Scale.from_values(v)
        # The formulas of the mapping, written out once more here on purpose.
        w_n = 2 * math.pi * float(v["natural_frequency_hz"])
        assert v["omega_h"] == pytest.approx(16 * rpm * 2 * math.pi / 60 / w_n, rel=1e-12)
        assert v["fm"] == pytest.approx(torque / 0.05 / (3.8e8 * 1e-3), rel=1e-12)
        assert v["fah"] == pytest.approx(ste / 1000.0, rel=1e-12)
        back = resolve({"configure_by": mode, "omega_h": v["omega_h"], "fm": v["fm"],
                        "fah": v["fah"]})
        for name, want in (("input_speed_rpm", rpm), ("input_torque_nm", torque),
                           ("ste_amplitude_um", ste)):
            assert back[name] == pytest.approx(want, rel=1e-12)
        assert scale.speed_rpm(float(v["omega_h"])) == pytest.approx(rpm, rel=1e-12)


def test_paper_set_4_1_is_reachable_from_physical_inputs() -> None:
    """The KS rig at the speed, torque and STE that give Omega_h 0.85, F_m 0.2, F_ah 0.05
    integrates exactly as the paper's dimensionless set 4.1 on the same time grid."""
    f_n = float(resolve(KS_RIG)["natural_frequency_hz"])
    w_n = 2 * math.pi * f_n
    physical = {**KS_RIG, "input_speed_rpm": 0.85 * w_n / 16 * 60 / (2 * math.pi),
                "input_torque_nm": 0.2 * 3.8e8 * 1e-3 * 0.05, "ste_amplitude_um": 0.05 * 1000,
                "sample_rate_hz": 100_000.0}
    v = resolve(physical)
    assert (v["omega_h"], v["fm"], v["fah"]) == pytest.approx((0.85, 0.2, 0.05), rel=1e-12)
    paper = {"natural_frequency_hz": f_n, "sample_rate_hz": 100_000.0}   # set 4.1 otherwise
    a = StreamingIntegrator(physical, sensors=False).step(20000)
    b = StreamingIntegrator(paper, sensors=False).step(20000)
    np.testing.assert_allclose(a.p, b.p, rtol=0, atol=1e-12)
    assert np.ptp(a.p[5000:]) == pytest.approx(np.ptp(b.p[5000:]), rel=1e-12)


def _ramp_run(cuts: list[int], change_at: int, params: dict[str, float]) -> Block:
    integ = StreamingIntegrator({"ramp_s": 0.1, "tacho_ppr": 10})
    blocks, done = [], 0
    for n in cuts:
        if done == change_at:
            integ.set_params(params)
        blocks.append(integ.step(n))
        done += n
    return Block.concatenate(blocks)


def test_mesh_phase_and_shaft_angles_stay_continuous_through_a_speed_ramp() -> None:
    run = _ramp_run([4000] * 3 + [2000] * 6, 4000, {"input_speed_rpm": 6000.0})
    fs, dts = 20000.0, 2 * math.pi * 1000.0 / 20000.0
    theta = run.mesh_cycles * 2 * math.pi + run.mesh_phase
    # The ramp: 0.1 s = 2000 samples from 3187.5 to 6000 rpm, linear in time.
    w0, w1 = 0.85, 0.85 * 6000.0 / 3187.5
    assert run.omega_h[3999] == pytest.approx(w0) and run.omega_h[6000] == pytest.approx(w1)
    np.testing.assert_allclose(np.diff(run.omega_h[4000:6001]), (w1 - w0) / 2000, rtol=1e-9)
    # theta is the exact integral of Omega_h: quadratic through the ramp.
    k = np.arange(4000, 6001)
    alpha = (w1 - w0) / (2000 * dts)
    expect = theta[4000] + w0 * (k - 4000) * dts + 0.5 * alpha * ((k - 4000) * dts) ** 2
    np.testing.assert_allclose(theta[4000:6001], expect, rtol=1e-12, atol=1e-9)
    assert np.all(np.diff(theta) > 0) and np.all(np.diff(theta, 2)[4001:5998] > 0)
    turns = np.unwrap(run.shaft1_angle_rad)
    np.testing.assert_allclose(turns - turns[0], (theta - theta[0]) / 16, atol=1e-9)
    np.testing.assert_allclose(run.shaft1_speed_rpm, run.omega_h / 0.85 * 3187.5, rtol=1e-12)
    assert fs == 20000.0


def test_a_ramp_cut_into_other_blocks_is_the_same_run() -> None:
    a = _ramp_run([4000] * 4, 4000, {"input_speed_rpm": 6000.0, "input_torque_nm": 2000.0})
    b = _ramp_run([1000] * 4 + [1500, 1500, 3000, 6000], 4000,
                  {"input_speed_rpm": 6000.0, "input_torque_nm": 2000.0})
    for name in ("p", "velocity", "mesh_phase", "tacho_v", "acceleration", "accel_time_s"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


@pytest.mark.parametrize("ramp", [False, True])
def test_tacho_edges_fall_on_the_first_sample_after_each_crossing(ramp: bool) -> None:
    ppr, fs = 10, 20000.0
    run = _ramp_run([8000, 8000], 8000 if ramp else -1, {"input_speed_rpm": 6000.0})
    theta = run.mesh_cycles * 2 * math.pi + run.mesh_phase    # exact at every sample
    rising = np.flatnonzero((run.tacho_v[1:] > 2.5) & (run.tacho_v[:-1] < 2.5)) + 1
    assert rising.size > 20
    # Pulse j is where the input shaft has turned j / ppr revolutions: theta = 2 pi 16 j/ppr.
    pulse = np.floor(theta / (2 * math.pi * 16 / ppr))
    first_after = np.flatnonzero(np.diff(pulse) > 0) + 1
    np.testing.assert_array_equal(rising, first_after)
    # And at constant speed the edge times are the crossings rounded up to the sample grid.
    if not ramp:
        f_pulse = 3187.5 / 60 * ppr
        want = np.ceil(np.arange(1, rising.size + 1) / f_pulse * fs - 1e-9).astype(int)
        np.testing.assert_array_equal(rising, want)
    assert set(np.unique(run.tacho_v)) == {0.0, 5.0}
    # High for the first half of each pulse period of the input shaft (10 per revolution).
    ph = np.array([0.0, 0.049, 0.05, 0.099]) * 16 * 2 * np.pi   # within the first mesh cycles
    cyc = np.floor(ph / (2 * np.pi))
    levels = np.empty(4)
    shaft_signals(ph - 2 * np.pi * cyc, cyc, 16, 16, 10, 1, np.empty(4), np.empty(4), levels)
    np.testing.assert_array_equal(levels, [5.0, 5.0, 0.0, 0.0])


def _chain(**extra: float) -> Accelerometer:
    v = resolve({"accel_noise_density": 0.0, **extra})
    return Accelerometer(v, fine_rate_hz=4 * 51200.0)


def test_accelerometer_frequency_response_matches_its_model() -> None:
    """A sine sweep of mesh force through the chain, measured at the accelerometer's own
    samples, against H(j w) of the continuous model (casing mode, mount, anti-alias)."""
    chain = _chain()
    design = ChainDesign.from_params(resolve({}))
    fine_rate, fa = 4 * 51200.0, 51200.0
    freqs = np.array([100.0, 500.0, 1500.0, 2500.0, 4000.0, 8000.0, 12000.0, 16000.0,
                      20000.0, 22000.0])
    t = np.arange(1, 4 * 51200 * 2 + 1) / fine_rate            # 2 s of fine grid
    amp = 1000.0
    force = amp * np.sum([np.sin(2 * np.pi * f * t + 0.3 * i) for i, f in enumerate(freqs)],
                         axis=0)
    out, first = [], None
    for lo in range(0, t.size, 4096):                            # streamed in blocks
        k0, a = chain.process(force[lo:lo + 4096], lo + 1)
        first = k0 if first is None else first
        out.append(a)
    a = np.concatenate(out)
    ta = (first + np.arange(a.size)) / fa
    keep = ta > 0.5                                              # past the start transient
    basis = np.column_stack([fn(2 * np.pi * f * ta[keep] + 0.3 * i) for i, f in enumerate(freqs)
                             for fn in (np.sin, np.cos)])
    coef, *_ = np.linalg.lstsq(basis, a[keep], rcond=None)
    measured = (coef[0::2] + 1j * coef[1::2]) / amp
    # What the chain realises on its fine grid: the measured response is that, up to the
    # interpolation onto the accelerometer's samples.
    _, digital = signal.sosfreqz(chain.sos, worN=freqs, fs=fine_rate)
    digital = 0.05 * digital
    np.testing.assert_allclose(np.abs(measured), np.abs(digital), rtol=0.01)
    np.testing.assert_allclose(np.angle(measured / digital), 0.0, atol=np.radians(2))
    # And that is the continuous model H(j w) to within 4 % up to 16 kHz (the bilinear
    # transform's frequency warping grows towards the low-pass cut-off: docs).
    model = model_response(design, 0.05, freqs)
    band = freqs <= 16000.0
    np.testing.assert_allclose(np.abs(digital[band]), np.abs(model[band]), rtol=0.04)
    np.testing.assert_allclose(np.angle(digital[band] / model[band]), 0.0, atol=np.radians(4))
    # The casing mode is a resonance: far more response at 2.5 kHz than at 100 Hz.
    assert np.abs(model[3]) > 50 * np.abs(model[0])


def test_noise_is_seeded_block_independent_and_of_the_given_density() -> None:
    density, fa = 0.01, 51200.0
    sigma = density * math.sqrt(fa / 2)
    whole = noise(7, 0, 50000)
    cut = np.concatenate([noise(7, 0, 12345), noise(7, 12345, 30000), noise(7, 42345, 7655)])
    np.testing.assert_array_equal(whole, cut)
    assert not np.array_equal(whole, noise(8, 0, 50000))
    chain = _chain(accel_noise_density=density, casing_gain_m_s2_per_n=0.0)
    _, a = chain.process(np.zeros(4 * 50000), 1)
    assert np.std(a) == pytest.approx(sigma, rel=0.03)


def test_same_seed_gives_the_same_signal_however_the_run_is_cut() -> None:
    def run(cut: int, seed: int) -> np.ndarray:
        integ = StreamingIntegrator({"noise_seed": seed, "accel_noise_density": 0.1})
        return np.concatenate([integ.step(cut).acceleration for _ in range(12000 // cut)])

    a, b = run(400, 3), run(3000, 3)
    np.testing.assert_array_equal(a[:b.size], b[:a.size])
    assert not np.array_equal(run(400, 4), a)


def test_adc_quantises_and_clips_to_its_range() -> None:
    chain = _chain(accel_adc_bits=8, accel_adc_range_v=1.0, accel_sensitivity_mv_per_g=100.0)
    a = np.array([-1000.0, -3.0, 0.004, 12.3, 1000.0])
    q = chain._adc(a)
    lsb = 2.0 / 256 / (0.1 / 9.80665)                 # m/s^2 per code
    np.testing.assert_allclose(q / lsb, np.round(q / lsb), atol=1e-9)
    assert q[0] == pytest.approx(-128 * lsb) and q[-1] == pytest.approx(127 * lsb)
    assert abs(q[3] - 12.3) <= lsb / 2


def test_physical_signals_are_the_model_in_units() -> None:
    blk = StreamingIntegrator({"teeth2": 32, "base_radius2_m": 0.1}).step(4000)
    np.testing.assert_allclose(blk.dte_um, 1000.0 * (blk.p + 0.05 * np.cos(blk.mesh_phase)))
    np.testing.assert_allclose(blk.mesh_force_n, 3.8e8 * 1e-3 * blk.mesh_force)
    np.testing.assert_allclose(blk.shaft2_speed_rpm, blk.shaft1_speed_rpm / 2)
    assert blk.acceleration.size == pytest.approx(4000 / 20000 * 51200, abs=4)
    assert np.all(np.diff(blk.accel_time_s) == pytest.approx(1 / 51200))


@pytest.mark.parametrize("values, words", [
    ({"input_speed_rpm": 90000.0}, ["input_speed_rpm", "omega_h", "outside its allowed range"]),
    ({"input_torque_nm": -5.0}, ["input_torque_nm", "out of range"]),
    ({"teeth1": 20}, ["inconsistent geometry", "base_radius1_m", "teeth1"]),
    ({"omega_h": 0.5, "input_speed_rpm": 3000.0}, ["disagree"]),
    ({"accel_lowpass_hz": 30000.0}, ["accel_lowpass_hz", "half of accel_rate_hz"]),
    ({"configure_by": "physical", "natural_frequency_hz": 1000.0}, ["derived"]),
])
def test_impossible_gearboxes_are_refused_naming_what_is_wrong(values: dict, words: list) -> None:
    with pytest.raises(ParameterError) as err:
        StreamingIntegrator(values)
    for w in words:
        assert w in str(err.value)
