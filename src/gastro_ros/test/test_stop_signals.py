"""A stop signal (Ctrl-C, SIGTERM) that lands inside a callback ends the node cleanly.

rclpy's own handler shut the context down from the signal and Python raised KeyboardInterrupt
in the callback then running: under the events executor that logged ``[FATAL] Exception in
'timers' callback`` and a traceback on Ctrl-C. Here a node's timer sends the signal to its own
process and then publishes, as a 200 Hz controller does when the signal lands mid-tick: the
publish must succeed (the context is still valid), nothing is logged as an exception, exit 0.
"""

from __future__ import annotations

import sys

import pytest

from gastro_testing.processes import isolated_ros_env, run_to_completion

RACER = '''
import os, signal, sys, time
import rclpy
from rclpy.node import Node
from std_msgs.msg import Empty
from gastro_ros.spin import spin_node, stop_requested

class Racer(Node):
    def __init__(self):
        super().__init__('racer')
        self.publisher = self.create_publisher(Empty, 'racer_out', 10)
        self.create_timer(0.01, self.tick)
        self.sent = False

    def tick(self):
        if self.sent:
            return
        self.sent = True
        os.kill(os.getpid(), signal.{name})
        # the stop is asked for (or, the defect, the context is gone): bounded, not timed
        deadline = time.monotonic() + 60.0
        while rclpy.ok(context=self.context) and not stop_requested():
            if time.monotonic() > deadline:
                raise SystemExit('neither a stop request nor a shutdown after the signal')
            time.sleep(0.001)
        self.publisher.publish(Empty())
        print('published after the signal', flush=True)

sys.exit(spin_node(Racer, sys.argv))
'''


@pytest.mark.parametrize('name', ['SIGINT', 'SIGTERM'])
def test_a_signal_inside_a_timer_callback_ends_the_node_cleanly(tmp_path, name) -> None:
    script = tmp_path / 'racer.py'
    script.write_text(RACER.replace('{name}', name))
    result = run_to_completion([sys.executable, str(script)], env=isolated_ros_env(),
                               timeout_s=120.0)
    output = result.stdout + result.stderr
    assert result.returncode == 0, output
    assert 'published after the signal' in result.stdout, output
    assert 'Exception in' not in output and 'Traceback' not in output, output
