"""The console's HTTP and WebSocket API (aiohttp's test client) against real nodes over DDS.

The console node runs in this process (its own rclpy Context, spun on a thread as ``main`` does);
the sequencer, controller and actuation (dry-run backend) run as a user starts them. What the
tests check: the allow-list refuses what is not on it, an absent node is reported as such with
its reason, a node's refusal reaches the client with the node's own words, and a done action
changes the node (e-stop latched as /diagnostics then says).
"""

from __future__ import annotations

import asyncio
import os
import signal
import socket
import threading
import time

import pytest
import rclpy
from aiohttp.test_utils import TestClient, TestServer
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter

from gastro_console.console_node import ConsoleNode
from gastro_console.security import TOKEN_HEADER
from gastro_console.web import make_app
from gastro_testing.processes import NodeProcess, isolated_ros_env, run_to_completion, wait_for

pytestmark = pytest.mark.ros
NS = ['--ros-args', '-r', '__ns:=/gastro']


class InProcessConsole:
    """A ConsoleNode on its own context and executor thread."""

    def __init__(self, env: dict[str, str]) -> None:
        self.context = Context()
        rclpy.init(context=self.context, domain_id=int(env['ROS_DOMAIN_ID']))
        self.node = ConsoleNode(context=self.context, namespace='/gastro',
                                parameter_overrides=[Parameter('service_timeout_s', value=5.0)])
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self) -> None:
        try:
            self.executor.spin()
        except Exception:  # noqa: BLE001 - shut down under it
            if self.context.ok():
                raise

    def close(self) -> None:
        self.executor.shutdown(timeout_sec=2.0)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self.thread.join(timeout=5.0)


@pytest.fixture
def env():
    return isolated_ros_env()


@pytest.fixture
def console(env):
    old = dict(os.environ)
    os.environ.update(env)
    instance = InProcessConsole(env)
    yield instance
    instance.close()
    os.environ.clear()
    os.environ.update(old)


async def _client(console: InProcessConsole) -> TestClient:
    """A client that acts as the console's page does: with the token it was given."""
    client = TestClient(TestServer(make_app(console.node.bridge, policy=console.node.policy),
                                   host='127.0.0.1', port=0),
                        headers={TOKEN_HEADER: console.node.policy.token})
    await client.start_server()
    return client


async def _wait_until(predicate, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if await predicate():
            return True
        await asyncio.sleep(0.1)
    return await predicate()


def test_refusals_and_absent_nodes_without_a_graph(console):
    async def body():
        client = await _client(console)
        try:
            page = await client.get('/')
            assert page.status == 200
            html = await page.text()
            assert 'does not replace the' in html and 'hardware e-stop' in html
            assert (await client.get('/static/vendor/uPlot.LICENSE')).status == 200
            assert (await client.get('/static/vendor/uPlot.iife.min.js')).status == 200

            response = await client.post('/api/action', json={'action': 'estop'})
            reply = await response.json()
            assert response.status == 503 and reply['outcome'] == 'absent'
            assert reply['message'] == 'node /gastro/actuation is not running'
            assert reply['availability']['estop'] == {
                'available': False, 'reason': 'node /gastro/actuation is not running'}

            for body_json, fragment in (({'action': 'publish_pressure_cmd'}, 'not an allowed'),
                                        ({'action': 'controller', 'value': '../x'}, 'identifier'),
                                        ({'action': 'wave_start', 'value': 1}, 'takes no value')):
                response = await client.post('/api/action', json=body_json)
                reply = await response.json()
                assert response.status == 403 and reply['outcome'] == 'rejected', reply
                assert fragment in reply['message']
            response = await client.post('/api/action', data=b'not json',
                                         headers={'Content-Type': 'application/json'})
            assert response.status == 400

            layout = await (await client.get('/api/layout')).json()
            assert layout['channels'] == ['pa1', 'pa2', 'ma1', 'ma2', 'ta1', 'ta2', 'ta3']
            assert {a['id'] for a in layout['actions']} >= {'estop', 'controller'}

            ws = await client.ws_connect('/ws')
            assert (await ws.receive_json(timeout=10))['type'] == 'layout'
            frame = await ws.receive_json(timeout=10)
            assert frame['type'] == 'frame' and 'summary' in frame
            await ws.send_json({'op': 'action', 'id': 7, 'action': 'record_start',
                                'token': console.node.policy.token})
            while True:
                message = await ws.receive_json(timeout=10)
                if message['type'] == 'reply':
                    break
            assert message['id'] == 7 and message['outcome'] == 'absent'
            # the release's second step over the WebSocket: a nonce first, then the call
            token = console.node.policy.token
            await ws.send_json({'op': 'action', 'id': 8, 'action': 'estop_release',
                                'token': token})
            while (message := await ws.receive_json(timeout=10))['type'] != 'reply':
                pass
            assert (message['id'], message['outcome']) == (8, 'confirm'), message
            await ws.send_json({'op': 'action', 'id': 9, 'action': 'estop_release',
                                'token': token, 'confirm': message['confirm']})
            while (message := await ws.receive_json(timeout=10))['type'] != 'reply':
                pass
            assert (message['id'], message['outcome']) == (9, 'absent'), message
            await ws.send_json({'op': 'publish', 'topic': '/gastro/pa1/pressure_cmd'})
            while (message := await ws.receive_json(timeout=10))['type'] != 'error':
                pass
            await ws.close()
        finally:
            await client.close()
    asyncio.run(body())


def test_real_nodes_reply_refuse_and_latch(console, env, tmp_path):
    nodes = [
        NodeProcess('gastro_sequencer', 'sequencer', *NS, env=env,
                    log_path=tmp_path / 'sequencer.log'),
        NodeProcess('gastro_control', 'controller', *NS, '-p', 'trigger:=timer',
                    '-p', 'rate_hz:=20.0', env=env, log_path=tmp_path / 'controller.log'),
        NodeProcess('gastro_actuation', 'actuation', *NS, '-p', 'backend:=dry_run',
                    env=env, log_path=tmp_path / 'actuation.log'),
    ]

    async def body():
        client = await _client(console)
        try:
            wanted = ('wave_stop', 'controller', 'estop', 'estop_release')
            seen: dict = {}

            async def all_available() -> bool:
                state = await (await client.get('/api/state')).json()
                seen.update({a: state['availability'][a] for a in wanted})
                return all(seen[a]['available'] for a in wanted)
            # on failure: why each control was unavailable, and each node's last lines (a
            # list's repr is cut short by pytest)
            assert await _wait_until(all_available, 60.0), '\n'.join(
                [f'{a}: {seen.get(a)}' for a in wanted]
                + [line for n in nodes for line in n.output().splitlines()[-15:]])
            state = await (await client.get('/api/state')).json()
            assert state['availability']['record_start'] == {
                'available': False, 'reason': 'node /gastro/recorder is not running'}

            async def act(action, value=None):
                response = await client.post('/api/action',
                                             json={'action': action, 'value': value})
                return response.status, await response.json()

            status, reply = await act('wave_stop')
            assert (status, reply['outcome']) == (200, 'done'), reply
            status, reply = await act('wave_stop')
            assert reply['outcome'] == 'refused' and reply['message'] == 'already stopped'
            status, reply = await act('controller', 'pd')
            assert reply['outcome'] == 'done' and reply['message'] == 'controller := pd'
            status, reply = await act('controller', 'bogus')
            assert reply['outcome'] == 'refused' and 'must be one of' in reply['message'], reply

            status, reply = await act('estop')
            assert reply['outcome'] == 'done' and reply['message'] == 'emergency stop latched'

            async def latched() -> bool:
                summary = (await (await client.get('/api/state')).json())['summary']
                return summary['estop']['latched'] and any(
                    a['category'] == 'e-stop' for a in summary['alarms'])
            assert await _wait_until(latched, 10.0)
            status, reply = await act('estop_release')
            assert (status, reply['outcome']) == (202, 'confirm'), reply   # the second step
            response = await client.post('/api/action', json={'action': 'estop_release',
                                                              'confirm': reply['confirm']})
            status, reply = response.status, await response.json()
            assert reply['outcome'] == 'done' and reply['message'].startswith('released')

            async def controller_is_pd() -> bool:
                summary = (await (await client.get('/api/state')).json())['summary']
                return summary['controller']['active'] == 'pd'
            assert await _wait_until(controller_is_pd, 10.0)

            ws = await client.ws_connect('/ws')
            await ws.receive_json(timeout=10)
            seen_reference = False
            deadline = time.monotonic() + 15.0
            while not seen_reference and time.monotonic() < deadline:
                frame = await ws.receive_json(timeout=10)
                values = frame['lines'].get('pa1/reference', ())
                seen_reference = any(v is not None for v in values)
            assert seen_reference, 'no reference line reached the WebSocket'
            await ws.close()
        finally:
            await client.close()

    for node in nodes:
        node.start()
    try:
        asyncio.run(body())
    finally:
        for node in nodes:
            node.stop()


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM])
def test_console_process_stops_cleanly_on_a_signal(env, tmp_path, signum):
    console = NodeProcess('gastro_console', 'console', *NS, '-p', 'port:=0', env=env,
                          log_path=tmp_path / 'console.log').start()
    try:
        assert wait_for(lambda: 'console: serving http://127.0.0.1:' in console.output(),
                        timeout_s=60.0), console.output()
    finally:
        code = console.stop(signum, timeout_s=15.0)
    assert code == 0, console.output()


def test_a_misspelt_console_parameter_is_one_line(env, tmp_path):
    # the console used to start with an unknown -p or params-file key and ignore it
    params = tmp_path / 'console.yaml'
    params.write_text('/**/console:\n  ros__parameters:\n    prot: 8081\n')
    result = run_to_completion(['ros2', 'run', 'gastro_console', 'console', *NS,
                                '--params-file', str(params)], env=env, timeout_s=60.0)
    assert result.returncode == 2, result.stdout + result.stderr
    assert 'prot' in result.stderr and "'port'" in result.stderr, result.stderr
    assert 'Traceback' not in result.stderr


def test_a_port_in_use_is_one_line(env, tmp_path):
    with socket.socket() as taken:
        taken.bind(('127.0.0.1', 0))
        taken.listen()
        port = taken.getsockname()[1]
        result = run_to_completion(['ros2', 'run', 'gastro_console', 'console', *NS, '-p',
                                    f'port:={port}'], env=env, timeout_s=60.0)
    assert result.returncode == 2, result.stdout + result.stderr
    assert f'error: cannot serve on 127.0.0.1:{port}' in result.stderr
    bad = run_to_completion(['ros2', 'run', 'gastro_console', 'console', *NS, '-p',
                             'port:=70000'], env=env, timeout_s=60.0)
    assert bad.returncode == 2 and '-p port:=70000: must be in 0 .. 65535' in bad.stderr, \
        bad.stderr


def test_the_contact_force_reaches_the_websocket_live(console, env, tmp_path):
    # the sensors node on the register-level fakes, ma1 with a force sensor on a fake ADS1115
    # whose bridge volts follow a control file: <ch>/contact_force over DDS -> the console's
    # bridge -> the WebSocket frames the page plots (static/console.js 'contact-plot')
    import json
    from pathlib import Path

    import yaml

    from gastro_description.rig import default_rig_file
    document = yaml.safe_load(Path(default_rig_file()).read_text())
    document['/**']['ros__parameters']['rig']['channels']['ma1']['force_sensor'] = {
        'adc_address': 72, 'positive': 'ain0', 'negative': 'gnd', 'full_scale_v': 4.096,
        'rate_sps': 860, 'newtons_per_volt': 2.0, 'zero_v': 0.5}
    rig_file = tmp_path / 'rig_with_force.yaml'
    rig_file.write_text(yaml.safe_dump(document))
    control = tmp_path / 'bus.json'
    control.write_text(json.dumps({'force_n': {'ma1': 1.25}}))
    sensors = NodeProcess('gastro_sensors', 'sensors', *NS, '-p', f'rig_file:={rig_file}',
                          '-p', 'rate_hz:=50.0', '-p', f'bus:=fake:control_file={control}',
                          env=env, log_path=tmp_path / 'sensors.log')

    async def body():
        client = await _client(console)
        try:
            layout = await (await client.get('/api/layout')).json()
            assert 'ma1' in layout['channels']
            ws = await client.ws_connect('/ws')
            assert (await ws.receive_json(timeout=10))['type'] == 'layout'

            async def latest_contact(wanted: float, timeout_s: float) -> dict:
                deadline = time.monotonic() + timeout_s
                frame = {}
                while time.monotonic() < deadline:
                    frame = await ws.receive_json(timeout=10)
                    values = [v for v in frame.get('lines', {}).get('ma1/contact', ())
                              if v is not None]
                    if values and abs(values[-1] - wanted) <= 1e-3:
                        return frame
                raise AssertionError(f'ma1/contact never read {wanted} N: '
                                     f'{frame.get("lines", {}).get("ma1/contact")}; '
                                     f'{sensors.output()[-2000:]}')
            frame = await latest_contact(1.25, 60.0)
            # a channel without a force sensor (nor an estimator running) draws nothing
            assert all(v is None for v in frame['lines'].get('pa1/contact', ()))
            # live: the console follows the force as it changes
            control.write_text(json.dumps({'force_n': {'ma1': 0.5}}))
            await latest_contact(0.5, 30.0)
            await ws.close()
        finally:
            await client.close()

    sensors.start()
    try:
        asyncio.run(body())
    finally:
        sensors.stop()
