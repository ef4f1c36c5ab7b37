"""``identify``'s output: the rig file it writes loads, and its derived pressure limit is safe."""

from __future__ import annotations

import numpy as np

from gastro_control.channel_model import ChannelModelParameters
from gastro_control.identify import (
    ChannelFit,
    Identification,
    derive_pressure_limit,
    write_rig_file,
)
from gastro_description.bellows import BellowsStatics
from gastro_description.rig import load_rig


def _fit(name: str, gain_mm_per_kpa: float) -> ChannelFit:
    params = ChannelModelParameters(gain_mm_per_kpa, 1.0, 0.02, 0.12, 0.0, 1.0, 0.0, 0.5)
    widths = {key: 0.0 for key in ('gain_mm_per_kpa', 'time_constant_s', 'dead_time_s', 'lag_s',
                                   'lag_product_s2', 'vacuum_gain', 'offset_mm', 'stiffening',
                                   'viscoelastic_ratio', 'viscoelastic_time_constant_s')}
    return ChannelFit(channel=name, params=params, half_width=widths, heldout_nrmse=0.01,
                      fit_nrmse=0.01, stiffening_supported=True, poor=False, reasons=(),
                      samples=1000, predicted_m=(), records=(), fit_samples=())


def _identification(rig, softness: dict[str, float]) -> Identification:
    fits = []
    for channel in rig.channels:
        k = rig.rispa.k_t_n_per_m * softness.get(channel.name, 1.0)
        fits.append(_fit(channel.name, channel.effective_area_m2 / k * 1e6))
    return Identification(tuple(fits), 0.2)


def test_a_softer_identified_rig_gets_a_lower_limit_that_is_safe(tmp_path):
    rig = load_rig()
    # pa2 identified 12 % softer than Table 3: today's 95 kPa would hold it, 20 % softer
    # still, past the interlock (the refusal the issue reports)
    identification = _identification(rig, {'pa2': 0.88, 'ma1': 0.95})
    limit = derive_pressure_limit(rig, identification)
    assert limit.after_pa < rig.limits.pressure_max_pa
    assert len([line for line in limit.lines if line.startswith(tuple(rig.channel_names))]) == 7
    assert any('sets the limit' in line and line.startswith('pa2') for line in limit.lines)
    written = load_rig(write_rig_file(rig, identification, tmp_path / 'identified.yaml'))
    assert written.limits.pressure_max_pa == limit.after_pa
    # independently: every channel, its identified k_t softened by the margin, held at the
    # written limit stays below the interlock
    statics = rig.bellows_statics()
    softer = 1.0 - rig.limits.stiffness_margin

    def furthest(pressure_pa: float) -> float:
        reached = []
        for channel, fit in zip(rig.channels, identification.fits):
            k = channel.effective_area_m2 / (fit.params.gain_mm_per_kpa * 1e-6)
            own = BellowsStatics(k, statics.stiffening, statics.area_slope, statics.min_m,
                                 statics.neutral_m, statics.max_m)
            reached.append(rig.course.neutral_m + float(own.displacement_from_neutral_m(
                pressure_pa, channel.effective_area_m2, stiffness_scale=softer)))
        return max(reached)

    assert furthest(written.limits.pressure_max_pa) < rig.limits.displacement_interlock_m
    # ... and it is lowered no further than the rounding step: 100 Pa more would pass it
    assert furthest(written.limits.pressure_max_pa + 100.0) > rig.limits.displacement_interlock_m


def test_a_stiffer_rig_keeps_the_rig_files_limit(tmp_path):
    rig = load_rig()
    identification = _identification(rig, {name: 1.1 for name in rig.channel_names})
    limit = derive_pressure_limit(rig, identification)
    assert limit.after_pa == rig.limits.pressure_max_pa and not limit.changed
    assert 'unchanged' in limit.lines[-1]
    written = load_rig(write_rig_file(rig, identification, tmp_path / 'identified.yaml'))
    assert written.limits.pressure_max_pa == rig.limits.pressure_max_pa
    assert np.isclose(written.rispa.k_t_n_per_m, 1.1 * rig.rispa.k_t_n_per_m, rtol=1e-5)


# --------------------------------------------------------------------------- measured figures
def _synthetic_run(seed: int, *, noise_m: float, step_m: float, dead_s: float, lag_s: float,
                   stiffness_scale: float, duration_s: float = 60.0,
                   force_sd_n: float = 0.0, force_time_s: float = 1.0):
    """A record of the identified model itself (the truth known exactly): the exciter's plan,
    normal noise and quantization on the unfiltered reading, as float32; with ``force_sd_n``,
    an Ornstein-Uhlenbeck force (exact AR(1)) on the bellows (first order, T = 1.2 s) too."""
    from gastro_control.channel_model import ModelGrid, SensorFilter, simulate_channel
    from gastro_control.excitation import ExcitationPlan
    from gastro_control.identify import ChannelRecord

    rig = load_rig()
    channel = rig.channel('ma1')
    plan = ExcitationPlan(settle_s=4.0, step_hold_s=4.0, chirp_start_hz=0.02, chirp_s=30.0,
                          prbs_s=10.0)
    dt = 0.005
    t = np.arange(0.0, min(duration_s, plan.duration_s(1)), dt)
    command = plan.command_pa(t, 0)
    k = rig.rispa.k_t_n_per_m * stiffness_scale
    truth = ChannelModelParameters(channel.effective_area_m2 / k * 1e6, 1.2, dead_s, lag_s,
                                   1e-7, 1.0, 0.0, 0.0)
    grid = ModelGrid(dt, rig.course.neutral_m, rig.course.max_m - rig.course.neutral_m,
                     SensorFilter(0.0, 2))
    clean = simulate_channel(truth, command, grid)
    rng = np.random.default_rng(seed)
    if force_sd_n > 0.0:
        from scipy import signal
        a = np.exp(-dt / force_time_s)
        force = signal.lfilter([force_sd_n * np.sqrt(1.0 - a * a)], [1.0, -a],
                               rng.standard_normal(clean.size),
                               zi=[a * force_sd_n * rng.standard_normal()])[0]
        keep = np.exp(-dt / 1.2)
        clean = clean + signal.lfilter([0.0, 1.0 - keep], [1.0, -keep], force / k)
    noisy = clean + noise_m * rng.standard_normal(clean.size)
    if step_m > 0.0:
        noisy = np.round(noisy / step_m) * step_m
    measured = noisy.astype(np.float32).astype(float)
    record = ChannelRecord('ma1', dt, command, measured)
    return rig, {'ma1': [record]}, float(np.std(measured - clean)), k


def test_measured_noise_quantization_and_dead_time_are_written(tmp_path):
    from gastro_control.identify import choose_sensor_chain, identify_records

    rig, records, true_noise, true_k = _synthetic_run(
        4, noise_m=3e-5, step_m=1e-5, dead_s=0.02, lag_s=0.12, stiffness_scale=0.9)
    chain = choose_sensor_chain(records)
    assert chain.basis == 'estimated' and chain.sensor.cutoff_hz == 0.0   # unfiltered: found
    identification = identify_records(rig, records, channels=['ma1'], sensor_chain=chain)
    written = load_rig(write_rig_file(rig, identification, tmp_path / 'identified.yaml'))
    model = written.channel('ma1').identified
    assert all(model.measured(key) for key in ('noise_sd_m', 'quantization_m'))
    assert not model.measured('tick_jitter_s')      # no stamps in this record: not measured
    assert abs(model.noise_sd_m / true_noise - 1.0) < 0.1
    assert abs(model.noise_sd_m - true_noise) <= model.half_width('noise_sd_m') * 1.5
    assert abs(model.quantization_m - 1e-5) < 1e-8
    assert abs(model.dead_time_s - 0.02) <= max(model.half_width('dead_time_s'), 0.004)
    assert model.half_width('dead_time_s') > 0.0
    assert abs(model.k_t_n_per_m / true_k - 1.0) < 0.02
    assert 'sensor chain (estimated)' in (tmp_path / 'identified.yaml').read_text()


def test_intervals_cover_the_truth_over_seeds():
    """Small multi-seed case of the envelope benchmark (src/gastro_sim/bench/
    identify_envelope.py): the truth inside the stated 95 % intervals, nearly always."""
    from gastro_control.identify import identify_records

    inside = []
    cases = [(11, 5e-6, 0.0, 0.0, 0.05, 0.7), (12, 1e-4, 2e-5, 0.03, 0.15, 1.3),
             (13, 4e-5, 1e-5, 0.01, 0.09, 1.0)]
    for seed, noise, step, dead, lag, scale in cases:
        rig, records, _, true_k = _synthetic_run(seed, noise_m=noise, step_m=step,
                                                 dead_s=dead, lag_s=lag,
                                                 stiffness_scale=scale)
        from gastro_control.channel_model import SensorFilter
        from gastro_control.identify import SensorChain
        chain = SensorChain(SensorFilter(0.0, 2), 'stated', 'none')
        fit = identify_records(rig, records, channels=['ma1'], sensor_chain=chain).fits[0]
        values, widths = fit.rig_values(rig.channel('ma1').effective_area_m2)
        truth = {'k_t_n_per_m': true_k, 'c_t_ns_per_m': 1.2 * true_k, 'dead_time_s': dead,
                 'lag_s': lag}
        for key, true_value in truth.items():
            inside.append(abs(values[key] - true_value) <= widths[key])
            # every interval says something: narrower than the value's scale
            assert widths[key] < max(abs(true_value), 0.03), (seed, key, widths[key])
    # 12 intervals at 95 %: at most one miss
    assert sum(inside) >= len(inside) - 1, inside


def test_the_sensor_chain_comes_from_the_run_when_it_says(tmp_path):
    import json

    import yaml

    from gastro_control.channel_model import SensorFilter
    from gastro_control.identify import choose_sensor_chain, read_sensor_chain

    def bag(name: str, chain: dict) -> str:
        directory = tmp_path / name
        directory.mkdir()
        info = {'controller': 'pd', 'sensor_chain': chain}
        (directory / 'metadata.yaml').write_text(yaml.safe_dump({'rosbag2_bagfile_information': {
            'custom_data': {'gastro.run_info': json.dumps(info)}}}), encoding='utf-8')
        return str(directory)

    recorded = bag('recorded', {'filter_cutoff_hz': 0.0, 'filter_order': 2, 'rate_hz': 100.0,
                                'node': '/gastro/sensors', 'source': 'sensors node parameters'})
    chain = read_sensor_chain([recorded])
    assert chain is not None and chain[0] == SensorFilter(0.0, 2)
    assert 'recorded in the run' in chain[1] and '100 Hz' in chain[1]
    unknown = bag('unknown', {'source': 'not recorded', 'reason': 'no sensors node'})
    assert read_sensor_chain([unknown]) is None
    assert read_sensor_chain([recorded, unknown]) is None
    # nothing recorded and nothing at rest to estimate from: the assumption is named
    from gastro_control.identify import ChannelRecord
    moving = {'ma1': [ChannelRecord('ma1', 0.005, np.ones(500), np.full(500, 0.006))]}
    assumed = choose_sensor_chain(moving)
    assert assumed.basis == 'assumed' and 'ASSUMED' in assumed.describe()
    stated = choose_sensor_chain(moving, stated=SensorFilter(20.0, 4), recorded=chain)
    assert stated.basis == 'stated' and stated.sensor == SensorFilter(20.0, 4)
    assert choose_sensor_chain(moving, recorded=chain).basis == 'recorded'


def test_a_random_force_is_identified_and_written_with_the_model(tmp_path):
    """A slow random force on the bellows: the whitened fit still finds the model and the dead
    time inside their intervals, and the force's sd and time lie inside theirs."""
    from gastro_control.channel_model import SensorFilter
    from gastro_control.identify import SensorChain, identify_records

    rig, records, _, true_k = _synthetic_run(21, noise_m=2e-5, step_m=0.0, dead_s=0.02,
                                             lag_s=0.1, stiffness_scale=1.0, duration_s=90.0,
                                             force_sd_n=0.4, force_time_s=0.8)
    chain = SensorChain(SensorFilter(0.0, 2), 'stated', 'none')
    identification = identify_records(rig, records, channels=['ma1'], sensor_chain=chain)
    written = load_rig(write_rig_file(rig, identification, tmp_path / 'identified.yaml'))
    model = written.channel('ma1').identified
    truth = {'k_t_n_per_m': true_k, 'c_t_ns_per_m': 1.2 * true_k, 'dead_time_s': 0.02,
             'lag_s': 0.1, 'disturbance_force_sd_n': 0.4, 'disturbance_time_s': 0.8}
    for key, true_value in truth.items():
        assert abs(getattr(model, key) - true_value) <= model.half_width(key), (
            key, getattr(model, key), model.half_width(key), true_value)
    # the stiffness, damping and the force's size are pinned (the timing, under a force whose
    # motion is 15 % of the record's, is not: its intervals say so, +-50-75 ms here)
    for key in ('k_t_n_per_m', 'c_t_ns_per_m', 'disturbance_force_sd_n'):
        assert model.half_width(key) < 0.4 * truth[key], key


def test_the_spectral_interval_is_the_exact_covariance_of_a_correlated_residual():
    """The intervals' parametric sandwich against the exact one: least squares of two slow
    regressors under an AR(1) residual (the exact sampled OU process), cov = B J^T Sigma J B
    with Sigma_ij = s^2 phi^|i - j| built as a matrix, not from a spectrum."""
    from gastro_control.identify import _spectral_half_widths

    dt, n, sd, tau = 0.005, 3000, 0.3, 0.8
    t = np.arange(n) * dt
    jac = np.column_stack([np.sin(2 * np.pi * 0.1 * t), 1.0 - np.exp(-t / 2.0)])
    phi = np.exp(-dt / tau)
    lag = np.abs(np.subtract.outer(np.arange(n), np.arange(n)))
    sigma = sd ** 2 * phi ** lag
    bread = np.linalg.inv(jac.T @ jac)
    exact = 1.959963984540054 * np.sqrt(np.diag(bread @ jac.T @ sigma @ jac @ bread))

    def psd(f):
        # the sampled AR(1)'s two-sided spectrum, per Hz
        return sd ** 2 * (1 - phi ** 2) * dt / np.abs(1 - phi * np.exp(-2j * np.pi * f * dt)) ** 2

    got = _spectral_half_widths(jac, [(0, n, psd)], dt)
    assert np.allclose(got, exact, rtol=0.02), (got, exact)
    # white noise gives the plain s^2 (J^T J)^-1
    white = _spectral_half_widths(jac, [(0, n, lambda f: np.full(f.shape, sd ** 2 * dt))], dt)
    assert np.allclose(white, 1.959963984540054 * sd * np.sqrt(np.diag(bread)), rtol=1e-6)
    # a part with no spectrum adds nothing
    assert np.all(_spectral_half_widths(jac, [(0, n, None)], dt) == 0.0)
