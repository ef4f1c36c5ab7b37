"""The analysis runs without ROS: rosbags, numpy, matplotlib and PyYAML only.

A lab scientist judges bags on a laptop without a ROS installation: ``pip install`` of
gastro_description, gastro_ros, gastro_control and gastro_bags, then ``gastro-analyze``. Here a
child Python gets only those four source trees on its path and an import hook that refuses
every ROS package (rclpy, the message packages, ament), then analyses a bag and writes its plots.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from gastro_bags.run_info import RunInfo
from gastro_description.rig import load_rig
from gastro_testing.synthetic_bags import SyntheticRun, channel_lags, write_synthetic_bag

SRC = Path(__file__).resolve().parents[2]
PURE_PACKAGES = ('gastro_description', 'gastro_ros', 'gastro_control', 'gastro_bags')

CHILD = r'''
import importlib.abc, json, sys

ROS = ('rclpy', 'rcl_interfaces', 'builtin_interfaces', 'std_msgs', 'sensor_msgs',
       'diagnostic_msgs', 'trajectory_msgs', 'rosgraph_msgs', 'std_srvs', 'ament_index_python',
       'rosidl_runtime_py', 'rosidl_parser', 'rpyutils', 'gastro_testing')


class NoRos(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in ROS:
            raise ImportError(f'{name} refused: the analysis must run without ROS')
        return None


sys.meta_path.insert(0, NoRos())
from gastro_bags.cli import main
code = main(sys.argv[1:])
print(json.dumps({'exit': code, 'ros': sorted(m for m in sys.modules
                                              if m.split('.')[0] in ROS)}), file=sys.stderr)
sys.exit(code)
'''


def test_gastro_analyze_runs_without_any_ros_package(tmp_path: Path) -> None:
    bag = tmp_path / 'run'
    write_synthetic_bag(bag, load_rig(), SyntheticRun(
        duration_s=30.0, rate_hz=10.0, preview_points=4, bias_m=(0.001,) * 7,
        run_info=RunInfo(controller='pd', reference='sinusoid')))
    env = {key: value for key, value in os.environ.items()
           if key not in ('PYTHONPATH', 'AMENT_PREFIX_PATH', 'COLCON_PREFIX_PATH')}
    env['PYTHONPATH'] = os.pathsep.join(str(SRC / name) for name in PURE_PACKAGES)
    env['MPLBACKEND'] = 'Agg'
    result = subprocess.run(
        [sys.executable, '-c', CHILD, str(bag), '--format', 'json', '--transient', '5',
         '--plots', str(tmp_path / 'out')],
        capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300)
    assert result.returncode == 0, result.stderr
    run = json.loads(result.stdout)['runs'][0]
    assert run['controller'] == 'pd'
    # the synthetic 1 mm bias, on every channel the wave reached (at 2 mm/s it reaches the
    # far ones after the run's 30 s: those have no window and no figures)
    rig = load_rig()
    lags = channel_lags(rig, SyntheticRun())
    reached = {c['channel'] for c in run['channels'] if c['window_s'] is not None}
    assert reached == {name for name, lag in lags.items() if lag + 5.0 < 30.0 - 0.2}, reached
    for channel in run['channels']:
        if channel['channel'] in reached:
            assert abs(channel['rmse_mm'] - 1.0) < 1e-3, channel
        else:
            assert channel['rmse_mm'] is None, channel
    report = json.loads(result.stderr.strip().splitlines()[-1])
    assert report == {'exit': 0, 'ros': []}
    assert any((tmp_path / 'out').rglob('*.png'))
