"""Admittance in the node graph, short: the bench's graph comparison (its own code,
``src/gastro_sim/bench/admittance_contact.py --graph --force sensor``) on the regular gelatin.

Two lockstep runs through ``scripts/launch.sh`` (recorder, sim, sequencer, controller, each its
own process over DDS): FH-SDRE alone, then ``admittance_fh_sdre``, the rig file giving every
channel a force sensor (the sim node publishes ``<ch>/contact_force`` from its ADS1115 codes, as
the sensors node does). The figures come from the recorded bags read back by gastro_bags'
analysis. 5 s of the established wave: ma1 presses on the gelatin from about 1 s on (up to
2.5 N with the law alone). What can fail: a controller that never hears the force (the sim not
publishing it, a topic or stamp mismatch, a stale check that drops it), an admittance that does
not yield, a bag without the force; each leaves the admittance run's mean force where the law
alone puts it.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from gastro_bags.bagdata import load_bag
from gastro_description.rig import load_rig
from gastro_testing.processes import isolated_ros_env, run_to_completion

pytestmark = pytest.mark.ros
ROOT = Path(__file__).resolve().parents[3]
BENCH = ROOT / 'src' / 'gastro_sim' / 'bench' / 'admittance_contact.py'


def _bench():
    spec = importlib.util.spec_from_file_location('admittance_contact_bench', BENCH)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_admittance_lowers_the_contact_force_in_the_graph(tmp_path) -> None:
    bench = _bench()
    env = isolated_ros_env()
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    outputs = []

    def run(command: list[str]) -> None:
        # a bound against a hang only (lockstep at load 20 runs ~0.05x real time)
        result = run_to_completion(command, env=env, timeout_s=1200.0)
        outputs.append(result.stdout + result.stderr)
        assert result.returncode == 0, outputs[-1][-3000:]

    rig_file = bench.force_sensor_rig_file(None, tmp_path)
    rig = load_rig(rig_file)
    assert all(channel.force_sensor is not None for channel in rig.channels)
    alone, shaped, channels = bench.graph_compare(
        rig, str(rig_file), 'gelatin_regular', 'fh_sdre', tmp_path, duration_s=5.0, skip_s=0.0,
        force='sensor', run=run)
    assert 'ma1' in channels, channels
    mean_alone, above_alone, _ = alone
    mean_shaped, above_shaped, _ = shaped
    # the law alone squeezes the gelatin past the threshold, so the comparison means something
    assert above_alone > 1.0 and mean_alone > 0.4, (alone, outputs)
    # the admittance yields: the goal on the mean force and the time above
    assert mean_shaped <= 0.6 * mean_alone, (alone, shaped)
    assert above_shaped <= 0.6 * above_alone, (alone, shaped)
    # the force the controller was fed is the sample's push: in each bag the recorded
    # <ch>/contact_force matches the simulator's truth (sim/contact_force) at the same stamps
    # to within half an ADS1115 code
    sensor = rig.channel('ma1').force_sensor
    half_code_n = sensor.full_scale_v / 32768 / 2 * sensor.newtons_per_volt
    for name in ('fh_sdre', 'admittance_fh_sdre'):
        bag = tmp_path / f'gelatin_regular_{name}_sensor_bag'
        data = load_bag(bag, channels=rig.channel_names)
        truth = bench.true_contact_force(bag, data.namespace, rig.channel_names)['ma1']
        measured = data.contact_force['ma1']
        common, mine, theirs = np.intersect1d(np.round(measured.stamps_s * 1e6),
                                              np.round(truth.stamps_s * 1e6),
                                              return_indices=True)    # the same stamps, to 1 us
        assert common.size > 0.9 * truth.stamps_s.size, (common.size, truth.stamps_s.size)
        assert truth.values[theirs].max() > 0.4
        assert np.max(np.abs(measured.values[mine] - truth.values[theirs])) <= half_code_n * 1.01
