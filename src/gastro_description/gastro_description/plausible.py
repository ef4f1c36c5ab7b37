"""Plausible ranges of every physical value in rig.yaml, in its unit: a unit slip is an error.

Pure module. The rig file is SI throughout, yet a value copied from a datasheet or a paper comes
in its unit there: 95 (kPa) for ``pressure_max_pa``, 100 (ms) for ``command_timeout_s``. Each
is a valid number that passes every sign and order check and would give a rig 1000 times off
(95 Pa: no force; a 100 s watchdog). :data:`PLAUSIBLE_RANGES` holds, for every float key of the
file (``*`` stands for a segment or channel name), the range a real rig's value lies in and the
units the value is likely to have been written in by mistake; :func:`plausibility_problem`
names the slip ("95.0 Pa: did you mean kPa (95000 Pa)?").

How wide: each range spans what any rig of this kind (a soft pneumatic stomach simulator with
ITV-class regulators, 3/2-way valves and VCNL4040 sensors) can have, with room on both sides,
and is narrower than a factor 1000 wherever a factor 1000 slip is likely (kPa/Pa, ms/s, mm/m),
so that slip always lands outside. A value outside is refused (false-alarm rate: nil for the
values a rig of this kind can have; a genuinely unusual rig widens its entry here, with its
reason). The rig loader refuses a value a listed slip explains at once, and one outside its
range without such an explanation after its own checks (their messages are more specific:
a ratio outside [0, 1) is told so). Not ranged: the calibration coefficients (their units
depend on the model; the calibration is fitted and checked by ``calibrate``), the identified
section's 95 % half-widths and held-out NRMSE (fit statistics, whatever the fit gave, >= 0
checked by the loader).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from fnmatch import fnmatchcase

__all__ = ['PLAUSIBLE_RANGES', 'PlausibleRange', 'has_likely_slip', 'plausibility_problem',
           'plausible_range']


@dataclass(frozen=True)
class PlausibleRange:
    """Where a value of one key lies on any rig of this kind, in ``unit`` (SI)."""

    low: float
    high: float
    #: the SI unit the key is written in ('' for a ratio)
    unit: str
    #: (unit, its size in ``unit``): what the value may have been written in by mistake, the
    #: likeliest first (the first that makes the value plausible is named)
    slips: tuple[tuple[str, float], ...] = ()
    #: where the range comes from
    why: str = ''

    def __post_init__(self) -> None:
        if not self.low < self.high:
            raise ValueError(f'a plausible range needs low < high, got {self.low}..{self.high}')

    def contains(self, value: float) -> bool:
        return self.low <= value <= self.high

    def likely_slips(self, value: float) -> tuple[tuple[str, float], ...]:
        """(unit, the value converted from it) for each slip that makes ``value`` plausible."""
        return tuple((unit, value * size) for unit, size in self.slips
                     if self.contains(value * size))


# Slips by quantity: the units values of that quantity are usually quoted in.
_PA = (('kPa', 1e3), ('MPa', 1e6), ('bar', 1e5))
_S = (('ms', 1e-3),)
_M = (('mm', 1e-3), ('um', 1e-6))
_M_SMALL = (('um', 1e-6), ('mm', 1e-3))


def _r(low: float, high: float, unit: str, slips: tuple[tuple[str, float], ...] = (),
       why: str = '') -> PlausibleRange:
    return PlausibleRange(low, high, unit, slips, why)


#: every float key of rig.yaml (dotted, under ``rig``) -> its plausible range
PLAUSIBLE_RANGES: Mapping[str, PlausibleRange] = {
    'lumen_volume_m3': _r(1e-5, 1e-2, 'm^3', (('ml', 1e-6), ('l', 1e-3)),
                          'a stomach model: 10 ml .. 10 l'),
    'rispa_spacing_m': _r(1e-3, 0.1, 'm', _M, '1 mm .. 10 cm between RiSPAs'),
    'course.min_m': _r(-0.01, 0.05, 'm', _M, 'the calibrated zero is near full vacuum'),
    'course.neutral_m': _r(0.0, 0.1, 'm', _M, 'within a bellows course'),
    'course.max_m': _r(1e-3, 0.1, 'm', _M, 'a bellows course: 1 mm .. 10 cm'),
    'rispa.mass_kg': _r(1e-5, 0.1, 'kg', (('g', 1e-3),), '10 mg .. 100 g per RiSPA'),
    'rispa.k_t_n_per_m': _r(10.0, 1e5, 'N/m', (('N/mm', 1e3),),
                            'soft silicone bellows: 0.01 .. 100 N/mm'),
    'rispa.k_theta_nm_per_rad': _r(1e-6, 0.1, 'N.m/rad', (('N.mm/rad', 1e-3),),
                                   'Table 3 quotes N.mm/rad'),
    'rispa.c_t_ns_per_m': _r(10.0, 1e5, 'N.s/m', (('N.s/mm', 1e3),), 'Table 3 quotes N.s/mm'),
    'rispa.c_theta_nms_per_rad': _r(1e-6, 0.1, 'N.m.s/rad', (('N.mm.s/rad', 1e-3),),
                                    'Table 3 quotes N.mm.s/rad'),
    'segments.*.rispa_positions_m': _r(0.0, 0.5, 'm', _M, 'along an antrum of < 50 cm'),
    'segments.*.central_curve_m': _r(5e-3, 0.5, 'm', _M, 'a segment: 5 mm .. 50 cm'),
    'segments.*.average_diameter_m': _r(5e-3, 0.5, 'm', _M, 'a segment: 5 mm .. 50 cm'),
    'channels.*.effective_area_m2': _r(1e-6, 1e-3, 'm^2', (('mm^2', 1e-6), ('cm^2', 1e-4)),
                                       'a bellows of 1 mm^2 .. 10 cm^2 (36 mm across)'),
    'channels.*.identified.k_t_n_per_m': _r(10.0, 1e5, 'N/m', (('N/mm', 1e3),),
                                            'as rispa.k_t_n_per_m'),
    'channels.*.identified.c_t_ns_per_m': _r(10.0, 1e5, 'N.s/m', (('N.s/mm', 1e3),),
                                             'as rispa.c_t_ns_per_m'),
    'channels.*.identified.stiffening': _r(0.0, 10.0, '', (), 'as bellows.stiffening'),
    'channels.*.identified.vacuum_gain': _r(0.01, 100.0, '', (),
                                            'the vacuum line against the pressure line'),
    'channels.*.identified.dead_time_s': _r(0.0, 1.0, 's', _S, 'a pneumatic dead time < 1 s'),
    'channels.*.identified.lag_s': _r(0.0, 5.0, 's', _S, 'a pneumatic lag < 5 s'),
    'channels.*.identified.lag_product_s2': _r(0.0, 5.0, 's^2', (('ms^2', 1e-6),),
                                               'the product of two lags < 5 s each'),
    'channels.*.identified.offset_m': _r(-0.01, 0.01, 'm', _M,
                                         'a rest position within 10 mm of neutral_m'),
    'channels.*.identified.viscoelastic_ratio': _r(0.0, 10.0, '', (),
                                                   'a Maxwell branch against k_t'),
    'channels.*.identified.viscoelastic_time_constant_s': _r(1e-3, 1e3, 's', (),
                                                             'relaxation in 1 ms .. 17 min'),
    'channels.*.identified.noise_sd_m': _r(0.0, 1e-3, 'm', _M_SMALL, 'sensor noise < 1 mm sd'),
    'channels.*.identified.quantization_m': _r(0.0, 1e-3, 'm', _M_SMALL, 'a step < 1 mm'),
    'channels.*.identified.tick_jitter_s': _r(0.0, 0.5, 's', _S, 'loop jitter < 0.5 s'),
    'channels.*.identified.disturbance_force_sd_n': _r(
        0.0, 50.0, 'N', (('mN', 1e-3),), 'a random force on a bellows < 50 N sd (4x what holds '
        'a Table 3 bellows 18 mm out)'),
    'channels.*.identified.disturbance_time_s': _r(1e-3, 100.0, 's', _S,
                                                   'a correlation time of 1 ms .. 100 s'),
    'channels.*.force_sensor.full_scale_v': _r(0.256, 6.144, 'V', (('mV', 1e-3),),
                                               "the ADS1115's ranges: 0.256 .. 6.144 V"),
    'channels.*.force_sensor.newtons_per_volt': _r(0.05, 500.0, 'N/V', (('N/mV', 1e3),),
                                                   'a bridge amplifier or stretchable sensor '
                                                   'spanning 0.1 .. 1000 N over its volts'),
    'channels.*.force_sensor.zero_v': _r(-6.144, 6.144, 'V', (('mV', 1e-3),),
                                         "within the ADS1115's widest range"),
    'hardware.vcnl4040.led_current_a': _r(0.05, 0.2, 'A', (('mA', 1e-3),),
                                          'VCNL4040 LED_I: 50 .. 200 mA'),
    'hardware.vcnl4040.field_of_view_rad': _r(0.01, math.pi, 'rad', (('deg', math.pi / 180.0),),
                                              'a cone of 0.6 .. 180 deg'),
    'hardware.pwm_frequency_hz': _r(24.0, 1526.0, 'Hz', (('kHz', 1e3),),
                                    'PCA9685: 24 .. 1526 Hz (datasheet, 25 MHz oscillator)'),
    'pneumatics.output_full_scale_v': _r(1.0, 30.0, 'V', (('mV', 1e-3),),
                                         'a regulator command input: 0-5 V or 0-10 V'),
    'pneumatics.pressure_full_scale_pa': _r(1e4, 1e6, 'Pa', _PA,
                                            'ITV-class regulators: 0.1 .. 0.9 MPa'),
    'pneumatics.vacuum_full_scale_pa': _r(-101325.0, -1e4, 'Pa', _PA,
                                          'gauge vacuum, no lower than -1 atm'),
    'pneumatics.pressure_regulator_min_pa': _r(100.0, 2e4, 'Pa', _PA,
                                               "a pressure regulator's lower end: 0.1 .. 20 kPa"),
    'pneumatics.vacuum_regulator_min_pa': _r(-2e4, -100.0, 'Pa', _PA,
                                             "a vacuum regulator's lower end: -20 .. -0.1 kPa"),
    'pneumatics.solenoid_switch_time_s': _r(1e-3, 0.5, 's', _S,
                                            'a small 3/2-way valve: 1 ms .. 0.5 s'),
    'bellows.stiffening': _r(0.0, 10.0, '', (), 'spring rate rise toward max_m: < 10x'),
    'bellows.area_slope': _r(0.0, 1.0, '', (), 'a fraction of the area'),
    'limits.pressure_max_pa': _r(1e4, 1e6, 'Pa', _PA,
                                 'a soft bellows limit: 10 kPa .. 1 MPa'),
    'limits.vacuum_min_pa': _r(-101325.0, -1e3, 'Pa', _PA, 'gauge vacuum, no lower than -1 atm'),
    'limits.displacement_interlock_m': _r(1e-3, 0.1, 'm', _M, 'within a bellows course'),
    'limits.command_timeout_s': _r(5e-3, 1.0, 's', _S,
                                   'one tick at 200 Hz .. 1 s: a lost controller must not hold '
                                   'its last command for most of the bellows time constant '
                                   '(c_t/k_t = 1.5 s)'),
    'limits.measurement_max_age_s': _r(1e-3, 1.0, 's', _S,
                                       'a few sensor sweeps (10 ms each): 1 ms .. 1 s'),
    'limits.reading_margin_m': _r(1e-5, 0.01, 'm', _M, 'beyond noise, within a course'),
    'limits.stiffness_margin': _r(0.0, 1.0, '', (), 'a fraction of k_t'),
    'limits.motion_check.expected_fraction': _r(0.0, 1.0, '', (), 'a fraction'),
    'limits.motion_check.tolerance_m': _r(1e-5, 1e-2, 'm', _M, '10 um .. 10 mm'),
    'limits.motion_check.stuck_time_s': _r(0.01, 60.0, 's', _S, 'a few sweeps .. a minute'),
    'limits.motion_check.false_vents_per_day': _r(1e-6, 10.0, '', (),
                                                  'a design rate per channel and day'),
    'limits.motion_check.readings_per_s': _r(1.0, 10000.0, 'Hz', (('kHz', 1e3),),
                                             'a sensor rate: 1 Hz .. 10 kHz'),
    'limits.motion_check.unidentified_spread': _r(0.0, 1.0, '', (), 'a fraction of k_t, c_t'),
    'limits.motion_check.unidentified_delay_s': _r(1e-3, 2.0, 's', _S,
                                                   'dead time + lag: 1 ms .. 2 s'),
    'health.unmeasured_noise_m': _r(1e-6, 1e-3, 'm', _M_SMALL,
                                    'an assumed sensor noise: 1 um .. 1 mm sd'),
    'health.raw_noise_m': _r(1e-7, 1e-3, 'm', _M_SMALL, 'one reading: 0.1 um .. 1 mm sd'),
    'health.model_force_uncertainty': _r(0.0, 2.0, '', (), 'a relative error'),
    'health.area_uncertainty': _r(0.0, 2.0, '', (), 'a relative error'),
    'health.lag_uncertainty_s': _r(0.0, 5.0, 's', _S, 'a spread of the pneumatic lag'),
    'health.unmodelled_force_n': _r(0.0, 10.0, 'N', (('mN', 1e-3),),
                                    'friction and neighbours: < 10 N per bellows'),
    'health.pressure_time_constant_s': _r(1e-3, 5.0, 's', _S, 'regulator + fill: 1 ms .. 5 s'),
    'health.window_s': _r(0.01, 60.0, 's', _S, 'a few sweeps .. a minute'),
    'health.threshold_sigma': _r(1.0, 20.0, '', (), 'a threshold in standard deviations'),
    'health.no_response_fraction': _r(0.0, 1.0, '', (), 'a fraction'),
    # the admittance laws' virtual dynamics: a design choice, ranged on what a ring can do
    # (a bellows pushes a few N; its course is 18 mm; its own k_t is 650 N/m, c_t 1000 N.s/m)
    'admittance.force_threshold_n': _r(0.01, 50.0, 'N', (('mN', 1e-3),),
                                       'a RiSPA pushes at most ~10 N: 10 mN .. 50 N'),
    'admittance.engage_fraction': _r(0.0, 1.0, '', (), 'a share of the threshold'),
    'admittance.stiffness_n_per_m': _r(1.0, 1e5, 'N/m', (('N/mm', 1e3),),
                                       '1 N/m .. 100 N/mm of yield (k_t = 650 N/m)'),
    'admittance.damping_ns_per_m': _r(20.0, 2e5, 'N.s/m', (('N.s/mm', 1e3),),
                                      '20 N.s/m .. 200 N.s/mm (c_t = 1000 N.s/m)'),
    'admittance.mass_kg': _r(0.5, 2e4, 'kg', (('g', 1e-3),),
                             'a virtual mass: 0.5 kg .. 20 t (M / B sets the smoothing)'),
    'admittance.max_yield_m': _r(1e-4, 0.018, 'm', _M, '0.1 mm .. the 18 mm course'),
}


def plausible_range(key: str) -> PlausibleRange | None:
    """The range of dotted ``key`` (under ``rig``, e.g. ``channels.pa1.effective_area_m2``)."""
    entry = PLAUSIBLE_RANGES.get(key)
    if entry is not None:
        return entry
    for pattern, entry in PLAUSIBLE_RANGES.items():
        if '*' in pattern and fnmatchcase(key, pattern):
            return entry
    return None


def has_likely_slip(key: str, value: float) -> bool:
    """Whether ``value`` of ``key`` is implausible and a unit slip makes it plausible."""
    entry = plausible_range(key)
    return entry is not None and not entry.contains(value) and bool(entry.likely_slips(value))


def plausibility_problem(key: str, value: float) -> str:
    """'' when ``value`` of ``key`` is plausible (or the key has no range), else one line:
    ``95.0 Pa: did you mean kPa (95000 Pa)? (plausible: 10000 .. 1e+06 Pa)``."""
    entry = plausible_range(key)
    if entry is None or entry.contains(value):
        return ''
    unit = f' {entry.unit}' if entry.unit else ''
    plausible = f'(plausible: {entry.low:g} .. {entry.high:g}{unit}: {entry.why})'
    slips = entry.likely_slips(value)
    if not slips:
        return f'{value!r}{unit} is not plausible {plausible}'
    name, converted = slips[0]
    return f'{value!r}{unit}: did you mean {name} ({converted:g}{unit})? {plausible}'
