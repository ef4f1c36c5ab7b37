"""Calibration fitting (against scipy's curve_fit, numpy.polyfit and known curves) and its CLI."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
from scipy import optimize

from gastro_description.calibration import Calibration
from gastro_description.rig import load_rig
from gastro_sensors.calibrate_cli import replace_calibrations
from gastro_sensors.calibration_fit import CalibrationFitError, choose_fit, fit_all, fit_family
from gastro_testing.processes import run_to_completion

RIG_FILE = Path(__file__).resolve().parents[2] / 'gastro_description' / 'config' / 'rig.yaml'
# Counts stay inside 16 bits over the whole course (48 700 at 0 mm, 2 900 at 18 mm).
TRUE_OFFSET_M, TRUE_GAIN, TRUE_AMBIENT = -0.005, 1.1, 300.0


def reflected_light_points(*, noise_counts: float = 0.0, seed: int = 3, points: int = 19):
    """(counts, displacement_m) of a sensor following counts = c2 + (c1 / (d - c0))^2."""
    displacement_m = np.linspace(0.0, 0.018, points)
    counts = TRUE_AMBIENT + (TRUE_GAIN / (displacement_m - TRUE_OFFSET_M)) ** 2
    counts = counts + np.random.default_rng(seed).normal(0.0, noise_counts, points)
    return np.round(counts), displacement_m


def assert_matches_true_curve(calibration: Calibration, *, tolerance_m: float) -> None:
    truth_m = np.linspace(0.0, 0.018, 50)
    counts = TRUE_AMBIENT + (TRUE_GAIN / (truth_m - TRUE_OFFSET_M)) ** 2
    fitted_m = [calibration.counts_to_displacement_m(c) for c in counts]
    np.testing.assert_allclose(fitted_m, truth_m, rtol=0, atol=tolerance_m)


def test_inverse_sqrt_recovers_the_curve_that_made_the_data() -> None:
    counts = TRUE_AMBIENT + (TRUE_GAIN / (np.linspace(0, 0.018, 12) - TRUE_OFFSET_M)) ** 2
    fit = fit_family(counts, np.linspace(0, 0.018, 12), 'inverse_sqrt')
    assert fit.calibration.coefficients == pytest.approx(
        (TRUE_OFFSET_M, TRUE_GAIN, TRUE_AMBIENT), rel=1e-6)
    assert fit.rmse_m < 1e-9


def test_levenberg_marquardt_agrees_with_bounded_curve_fit_on_noisy_data() -> None:
    counts, displacement_m = reflected_light_points(noise_counts=8.0)
    fit = fit_family(counts, displacement_m, 'inverse_sqrt')

    def model(c, offset, gain, ambient):
        return offset + gain / np.sqrt(c - ambient)
    reference, _ = optimize.curve_fit(
        model, counts, displacement_m, p0=(0.0, 1.0, 0.0), method='trf',
        bounds=([-0.1, 0.01, -5000.0], [0.1, 10.0, float(np.min(counts)) - 1e-6]))
    assert fit.calibration.coefficients == pytest.approx(tuple(reference), rel=1e-4)
    assert fit.rmse_m < 2e-5                      # 8-count noise ~ 20 um at the far end


def test_polynomial_fit_equals_numpy_polyfit() -> None:
    counts, displacement_m = reflected_light_points(noise_counts=3.0)
    for degree in (1, 2, 3):
        fit = fit_family(counts, displacement_m, f'polynomial{degree}')
        expected = np.polyfit(counts, displacement_m, degree)[::-1]
        np.testing.assert_allclose(fit.calibration.coefficients, expected, rtol=1e-7)


def test_comparison_picks_the_law_the_data_follow() -> None:
    counts, displacement_m = reflected_light_points(noise_counts=5.0)
    results, failures = fit_all(counts, displacement_m)
    assert failures == {}
    assert choose_fit(results).family == 'inverse_sqrt'
    # A sensor that really is quadratic over its range gets the quadratic, not the cubic.
    quadratic_counts = np.linspace(2000.0, 40000.0, 20)
    quadratic_m = 0.02 - 8e-7 * quadratic_counts + 8e-12 * quadratic_counts ** 2
    quadratic_m += np.random.default_rng(5).normal(0.0, 2e-6, quadratic_counts.size)
    results, _ = fit_all(quadratic_counts, quadratic_m)
    assert choose_fit(results).family == 'polynomial2'


def test_non_monotonic_fits_are_never_chosen() -> None:
    counts, displacement_m = reflected_light_points(noise_counts=5.0)
    results, _ = fit_all(counts, displacement_m, families=('polynomial2', 'polynomial1'))
    by_family = {result.family: result for result in results}
    assert not by_family['polynomial2'].monotonic       # folds back inside the range
    assert choose_fit(results).family == 'polynomial1'


@pytest.mark.parametrize('counts, displacement_m, match', [
    ([1, 2], [0.0, 0.001], 'at least 3 distinct'),
    ([1, 2, 3], [0.0, 0.001], 'one length'),
    ([1, 2, float('nan')], [0.0, 0.001, 0.002], 'finite'),
])
def test_bad_points_are_refused(counts, displacement_m, match) -> None:
    with pytest.raises(CalibrationFitError, match=match):
        fit_family(counts, displacement_m, 'inverse_sqrt')


def test_unknown_family_is_refused() -> None:
    counts, displacement_m = reflected_light_points()
    with pytest.raises(CalibrationFitError, match='unknown family'):
        fit_family(counts, displacement_m, 'spline')


def test_rig_text_update_touches_only_the_named_channel() -> None:
    text = RIG_FILE.read_text()
    new = Calibration('polynomial', (0.02, -1e-06, 1.5e-12))
    updated = replace_calibrations(text, {'ma1': new})
    changed = [(a, b) for a, b in zip(text.splitlines(), updated.splitlines()) if a != b]
    assert len(changed) == 2 and all('ma1' not in a for a, _ in changed)
    assert changed[0][1].strip() == 'model: "polynomial"'
    assert changed[1][1].strip() == 'coefficients: [0.02, -1.0e-06, 1.5e-12]'


# --- the installed executable -------------------------------------------------------------

def write_csv(path: Path, rows: list[dict]) -> Path:
    with path.open('w', newline='') as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    return path


def test_cli_fits_a_csv_and_writes_a_valid_rig_copy(tmp_path: Path) -> None:
    counts, displacement_m = reflected_light_points(noise_counts=4.0)
    rows = [{'channel': name, 'counts': c, 'displacement_mm': d * 1e3}
            for name in ('pa1', 'ta3') for c, d in zip(counts, displacement_m)]
    points = write_csv(tmp_path / 'points.csv', rows)
    rig_out = tmp_path / 'rig_calibrated.yaml'
    result = run_to_completion(['ros2', 'run', 'gastro_sensors', 'calibrate', '--csv',
                                str(points), '--rig-in', str(RIG_FILE), '--rig-out',
                                str(rig_out)])
    assert result.returncode == 0, result.stderr
    assert '* inverse_sqrt' in result.stdout and 'residual mm' in result.stdout
    assert 'pa1:\n  calibration:\n    model: "inverse_sqrt"' in result.stdout
    rig = load_rig(rig_out)
    original = load_rig(RIG_FILE)
    for name in ('pa1', 'ta3'):
        assert_matches_true_curve(rig.channel(name).calibration, tolerance_m=20e-6)
    assert rig.channel('ma1').calibration == original.channel('ma1').calibration
    assert '# Table 2. Channel order is the propagation order' in rig_out.read_text()


def test_cli_reports_a_bad_line_and_writes_nothing(tmp_path: Path) -> None:
    points = tmp_path / 'bad.csv'
    points.write_text('counts,displacement_mm\n30000,1.0\nlots,2.0\n')
    rig_out = tmp_path / 'out.yaml'
    result = run_to_completion(['ros2', 'run', 'gastro_sensors', 'calibrate', '--csv',
                                str(points), '--channel', 'pa1', '--rig-in', str(RIG_FILE),
                                '--rig-out', str(rig_out)])
    assert result.returncode == 2
    assert result.stderr.strip() == f"error: {points}:3: column 'counts' is not a number: 'lots'"
    assert not rig_out.exists()


def test_cli_fits_holds_recorded_in_a_bag(tmp_path: Path) -> None:
    from rclpy.serialization import serialize_message
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore
    from std_msgs.msg import UInt16
    typestore = get_typestore(Stores.ROS2_JAZZY)

    counts, displacement_m = reflected_light_points(points=8)
    bag = tmp_path / 'calibration_bag'
    holds = []
    rng = np.random.default_rng(11)
    with Writer(bag, version=9) as writer:
        connection = writer.add_connection('/gastro/ma2/raw_counts', 'std_msgs/msg/UInt16',
                                           typestore=typestore)
        other = writer.add_connection('/gastro/pa1/raw_counts', 'std_msgs/msg/UInt16',
                                      typestore=typestore)
        t_ns = 1_000_000_000
        for index, (hold_counts, hold_m) in enumerate(zip(counts, displacement_m)):
            start_s = index * 3.0
            for k in range(50):                         # 1 s of samples at 50 Hz per hold
                noisy = int(hold_counts + rng.normal(0.0, 3.0))
                stamp = t_ns + int((start_s + k * 0.02) * 1e9)
                writer.write(connection, stamp, serialize_message(UInt16(data=noisy)))
                writer.write(other, stamp, serialize_message(UInt16(data=123)))
            holds.append({'channel': 'ma2', 'start_s': start_s, 'end_s': start_s + 1.0,
                          'displacement_mm': hold_m * 1e3})
    steps = write_csv(tmp_path / 'steps.csv', holds)
    result = run_to_completion(['ros2', 'run', 'gastro_sensors', 'calibrate', '--bag', str(bag),
                                '--steps', str(steps), '--family', 'inverse_sqrt'])
    assert result.returncode == 0, result.stderr
    assert '== ma2: 8 points' in result.stdout
    assert 'pa1' not in result.stdout
    snippet = result.stdout.split('coefficients: [')[1].split(']')[0]
    fitted = Calibration('inverse_sqrt', tuple(float(value) for value in snippet.split(',')))
    # The three coefficients trade off against each other; what matters is the curve.
    assert_matches_true_curve(fitted, tolerance_m=20e-6)


def test_cli_names_a_hold_without_samples(tmp_path: Path) -> None:
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore
    bag = tmp_path / 'empty_bag'
    with Writer(bag, version=9) as writer:
        writer.add_connection('/gastro/ma2/raw_counts', 'std_msgs/msg/UInt16',
                              typestore=get_typestore(Stores.ROS2_JAZZY))
    steps = write_csv(tmp_path / 'steps.csv', [{'channel': 'ma2', 'start_s': 0.0, 'end_s': 1.0,
                                                'displacement_mm': 6.0}])
    result = run_to_completion(['ros2', 'run', 'gastro_sensors', 'calibrate', '--bag', str(bag),
                                '--steps', str(steps)])
    assert result.returncode == 2
    assert 'no ma2/raw_counts message between 0 s and 1 s' in result.stderr
