"""The model core: W-M backlash, dead zone, integrator streaming and fidelity."""

from __future__ import annotations

import numpy as np
import pytest

from gear_sim_ros.analysis.summary import steady_state
from gear_sim_ros.errors import GearSimError, ParameterError
from gear_sim_ros.model.fractal import Roughness, ra_of_unscaled, wm_amplitudes, wm_frequencies
from gear_sim_ros.model.gear_pair import BACK, BOTH, DRIVE, NO_CONTACT, contact_code, dead_zone
from gear_sim_ros.model.integrator import Block, StreamingIntegrator, simulate
from gear_sim_ros.model.reference import reference_solution

SEPARATION = {"ra1": 1.6, "ra2": 1.6, "d1": 1.3, "d2": 1.7, "b0": 0.1, "zeta": 0.05}


def summary(params: dict[str, float], duration: float = 2500.0, settle: float = 1000.0):
    run = simulate(params, duration)
    fm = float(params.get("fm", 0.2))
    return steady_state(run.tau, run.p, run.mesh_force, run.backlash, fm, settle)


def test_rad_is_converged_and_cached() -> None:
    value = ra_of_unscaled(1.1, 1.5, 12)
    hits = ra_of_unscaled.cache_info().hits
    assert ra_of_unscaled(1.1, 1.5, 12) == value
    assert ra_of_unscaled.cache_info().hits == hits + 1, "RaD must be computed once, then cached"
    t = np.linspace(0.0, 8000 * np.pi, 2_000_001)
    z = np.sin(np.outer(t, wm_frequencies(1.5, 12))) @ wm_amplitudes(1.1, 1.5, 12)
    assert abs(np.mean(np.abs(z - z.mean())) - value) < 2e-3 * value


def test_scaled_roughness_has_the_requested_ra() -> None:
    rough = Roughness.from_params(3.2, 1.5, 0.0, 1.5, 1.5, 12, 1000.0)
    t = np.linspace(0.0, 4000 * np.pi, 1_000_001)
    z = rough.height(t, 0.85)
    assert np.mean(np.abs(z - z.mean())) == pytest.approx(3.2e-3, rel=5e-3)


def test_position_reading_has_the_requested_ra_and_repeats_every_revolution() -> None:
    rough = Roughness.from_params(3.2, 1.5, 1.6, 1.3, 1.5, 12, 1000.0, 1,
                                  argument="position", teeth=(17, 38))
    for gear, (z, ra) in enumerate(((17, 3.2), (38, 1.6))):
        own = rough.channels == gear            # unequal tooth counts: a set of terms each
        theta = np.linspace(0.0, 2 * np.pi * z, 400_001)[:-1]   # one revolution of the gear
        series = np.sin(np.outer(theta, rough.scales[own])) @ rough.coefficients[own]
        again = np.sin(np.outer(theta + 2 * np.pi * z, rough.scales[own])) @ rough.coefficients[own]
        np.testing.assert_allclose(again, series, atol=1e-9)
        assert np.mean(np.abs(series - series.mean())) == pytest.approx(ra * 1e-3, rel=5e-3)
    merged = Roughness.from_params(3.2, 1.5, 1.6, 1.3, 1.5, 12, 1000.0, 1,
                                   argument="position", teeth=(16, 16))
    assert merged.scales.shape == (12,) and not merged.channels.any()


def test_equal_dimensions_add_coherently() -> None:
    one = Roughness.from_params(1.6, 1.4, 0.0, 1.4, 1.5, 12, 1000.0)
    two = Roughness.from_params(1.6, 1.4, 1.6, 1.4, 1.5, 12, 1000.0)
    np.testing.assert_allclose(two.coefficients, 2 * one.coefficients)


def test_dead_zone_is_eq4_for_nonnegative_backlash() -> None:
    p = np.linspace(-2, 2, 401)
    expect = np.where(p > 0.5, p - 0.5, np.where(p < -0.5, p + 0.5, 0.0))
    for model in (0, 1, 2):
        np.testing.assert_array_equal(dead_zone(p, 0.5, model), expect)
    np.testing.assert_array_equal(contact_code([1.0, 0.0, -1.0], 0.5),
                                  [DRIVE, NO_CONTACT, BACK])


def test_negative_backlash_treatments() -> None:
    p = np.array([-1.0, 0.0, 0.1, 1.0])
    b = -0.2
    # Both flanks closed in the overlap: the two unilateral springs add to 2p.
    np.testing.assert_allclose(dead_zone(p, b, 0), [-1.0 + b, 0.0, 0.2, 1.0 - b])
    assert contact_code(0.0, b, 0) == BOTH
    np.testing.assert_allclose(dead_zone(p, b, 1), [-1.0, 0.0, 0.1, 1.0])
    np.testing.assert_allclose(dead_zone(p, b, 2), [-1.0 + b, 0.0 - b, 0.1 - b, 1.0 - b])


def test_blocks_end_to_end_equal_one_long_run() -> None:
    params = dict(SEPARATION)
    whole = StreamingIntegrator(params).step(5000)
    integ = StreamingIntegrator(params)
    parts = [integ.step(n) for n in (1, 999, 1234, 2766)]
    joined = Block.concatenate(parts)
    for name in ("tau", "p", "velocity", "mesh_force", "backlash"):
        np.testing.assert_array_equal(getattr(joined, name), getattr(whole, name))
    assert joined.events == whole.events > 0


def test_parameter_change_takes_effect_from_next_sample_without_jump() -> None:
    integ = StreamingIntegrator()
    first = integ.step(2000)
    state = integ.state.copy()
    integ.set_params({"ra1": 3.2, "zeta": 0.05})
    second = integ.step(500)
    # The next sample is the state the first block ended on: no reset, no jump.
    assert second.p[0] == state[0] and second.velocity[0] == state[1]
    # From then on it is exactly a run of the new parameters from that state.
    fresh = StreamingIntegrator({"ra1": 3.2, "zeta": 0.05}, state=state)
    fresh.sample_index = 2000
    np.testing.assert_array_equal(fresh.step(500).p, second.p)
    assert not np.array_equal(StreamingIntegrator().step(2500).p[2000:], second.p)
    assert first.sample0 == 0 and second.sample0 == 2000


def test_rejected_update_keeps_previous_values() -> None:
    integ = StreamingIntegrator()
    with pytest.raises(ParameterError):
        integ.set_params({"zeta": 0.05, "ra1": float("nan")})
    assert integ.params["zeta"] == 0.1
    with pytest.raises(GearSimError, match="sample_rate_hz"):
        integ.set_params({"sample_rate_hz": 1000.0})


def test_non_finite_state_is_reported_not_emitted() -> None:
    integ = StreamingIntegrator(state=np.array([np.inf, 0.0, 0.0]))
    block = integ.step(10)
    assert not block.finite and len(block) == 1


def test_agrees_with_dop853_in_drive_side_contact() -> None:
    run = simulate({}, 250.0)
    ref = reference_solution({}, run.tau, (run.p[0], run.velocity[0]))
    assert run.events == 0
    assert np.max(np.abs(ref[0] - run.p)) < 1e-6


@pytest.mark.parametrize("params", [dict(SEPARATION, wm_argument="time"),
                                    dict(SEPARATION, zeta=0.01, wm_argument="position")])
def test_agrees_with_dop853_with_tooth_separation_and_back_contact(params: dict) -> None:
    run = simulate(params, 250.0)
    ref = reference_solution(params, run.tau, (run.p[0], run.velocity[0]))
    code = contact_code(run.p, run.backlash)
    assert np.any(code == NO_CONTACT) and np.any(code == BACK)
    assert np.max(np.abs(ref[0] - run.p)) < 1e-5


def test_b0_shifts_only_the_mean() -> None:
    base = {"ra1": 0.8, "ra2": 0.8, "d1": 1.5, "d2": 1.5}
    runs = [summary({**base, "b0": b0}) for b0 in (0.0, 0.5, 1.0)]
    for r, b0 in zip(runs, (0.0, 0.5, 1.0), strict=True):
        assert r.p_mean == pytest.approx(runs[0].p_mean + b0, abs=2e-3)
        assert r.p_peak_to_peak == pytest.approx(runs[0].p_peak_to_peak, rel=0.03)


def test_amplitude_grows_with_roughness() -> None:
    ptp = [summary({"ra1": ra, "ra2": ra}).p_peak_to_peak for ra in (0.8, 3.2, 12.5)]
    assert ptp[0] < ptp[1] < ptp[2]


def test_amplitude_grows_with_stiffness_variation() -> None:
    base = {"b0": 0.1, "ra1": 1.6, "ra2": 0.8, "d1": 1.2, "d2": 1.8}
    ptp = [summary({**base, "epsilon": e}).p_peak_to_peak for e in (0.0, 0.1, 0.2)]
    assert ptp[0] < ptp[1] < ptp[2]


def test_damping_turns_multilateral_into_unilateral_shock() -> None:
    base = {"b0": 0.1, "ra1": 1.6, "ra2": 1.6, "d1": 1.3, "d2": 1.7}
    light = summary({**base, "zeta": 0.01})
    heavy = summary({**base, "zeta": 0.10})
    assert light.backside_contact_fraction > 0.0 and light.p_min < -0.1
    assert heavy.backside_contact_fraction == 0.0 and heavy.p_min > 0.0


# The six values MODEL.md prints: set 4.1 (Ra1 = Ra2) and set 4.5 (zeta), peak-to-peak of p.
PUBLISHED = {("4.1", 0.8): 0.3532, ("4.1", 3.2): 0.3683, ("4.1", 12.5): 0.4272,
             ("4.5", 0.01): 1.4625, ("4.5", 0.05): 1.1587, ("4.5", 0.10): 0.3622}
SET_FIXED = {"4.1": {"b0": 0.0, "epsilon": 0.1, "zeta": 0.1, "d1": 1.1, "d2": 1.1},
             "4.5": {"b0": 0.1, "epsilon": 0.1, "ra1": 1.6, "ra2": 1.6, "d1": 1.3, "d2": 1.7}}


def _published_error(extra: dict[str, object]) -> float:
    errs = []
    for (key, value), pub in PUBLISHED.items():
        params = dict(SET_FIXED[key], **extra)
        params.update({"ra1": value, "ra2": value} if key == "4.1" else {"zeta": value})
        r = simulate(params, 3000.0)
        s = steady_state(r.tau, r.p, r.mesh_force, r.backlash, 0.2, 1000.0, 0)
        errs.append(abs(s.p_peak_to_peak - pub) / pub)
    return float(np.mean(errs))


def test_default_reading_of_the_wm_sum_is_the_one_the_published_values_support() -> None:
    from gear_sim_ros.model.schema import defaults

    assert defaults()["wm_first_k"] == 1
    assert _published_error({}) < 0.05
    assert _published_error({"wm_first_k": 0}) > 0.10   # Eq. 5 as printed, still selectable


def test_unnormalised_series_height_makes_amplitude_rise_with_d() -> None:
    def p2p(d: float, scaling: str) -> float:
        r = simulate({"b0": 0.0, "ra1": 1.6, "ra2": 1.6, "d1": d, "d2": d,
                      "wm_scaling": scaling}, 3000.0)
        return steady_state(r.tau, r.p, r.mesh_force, r.backlash, 0.2, 1000.0, 0).p_peak_to_peak

    raw = [p2p(d, "ra") for d in (1.1, 1.5, 1.9)]
    assert raw[0] < raw[1] < raw[2]
    calibrated = [p2p(d, "ra_over_rad") for d in (1.1, 1.9)]
    assert calibrated[1] <= calibrated[0] * 1.01  # Eq. 7 holds Ra: no rise with D
