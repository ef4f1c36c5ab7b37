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
