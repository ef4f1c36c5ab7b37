"""The ``foxglove`` node against a plain WebSocket client speaking the Foxglove protocol.

The client is aiohttp's WebSocket client with the subprotocol ``foxglove.sdk.v1``, decoding the
protocol by hand (JSON ops and the binary opcodes): it checks the contract topics are advertised
with ros2msg schemas, subscribes, deserializes the CDR it receives with rosbags (an independent
decoder), and calls the e-stop service (offered with ``services:=true``, the connection carrying
the token), which the real actuation node (dry-run backend) answers.
The graph: sim (realtime), sequencer, actuation, each started as a user does.
"""

from __future__ import annotations

import asyncio
import json
import re
import struct
import time

import aiohttp
import pytest
from rosbags.typesys import Stores, get_typestore

from gastro_console.foxglove_schema import (
    console_typestore,
    contract_topics,
    foxglove_services,
    store_name,
)
from gastro_testing.processes import NodeProcess, isolated_ros_env, wait_for

pytestmark = pytest.mark.ros
NS = ['--ros-args', '-r', '__ns:=/gastro']
CHANNELS = ('pa1', 'pa2', 'ma1', 'ma2', 'ta1', 'ta2', 'ta3')


def test_schema_services_cover_the_allow_list_and_round_trip():
    typestore = console_typestore()
    services = {s.name: s for s in foxglove_services('/gastro')}
    assert set(services) == {
        '/gastro/sequencer/start', '/gastro/sequencer/stop', '/gastro/sequencer/restart',
        '/gastro/controller/set_controller', '/gastro/recorder/record',
        '/gastro/recorder/acknowledge', '/gastro/actuation/emergency_stop',
        '/gastro/controller/reset_health'}
    estop = services['/gastro/actuation/emergency_stop']
    request_type = store_name('std_srvs/srv/SetBool_Request')
    for data, action in ((True, 'estop'), (False, 'estop_release')):
        payload = bytes(typestore.serialize_cdr(typestore.types[request_type](data=data),
                                                request_type))
        assert estop.action_for(typestore, payload) == (action, None)
    controller = services['/gastro/controller/set_controller']
    request_type = store_name('gastro_console/srv/SetController_Request')
    payload = bytes(typestore.serialize_cdr(typestore.types[request_type](controller='pd'),
                                            request_type))
    assert controller.action_for(typestore, payload) == ('controller', 'pd')
    response = typestore.deserialize_cdr(estop.response(typestore, False, 'no'),
                                         store_name('std_srvs/srv/SetBool_Response'))
    assert (response.success, response.message) == (False, 'no')


def test_foxglove_protocol_client_sees_topics_cdr_and_estop(tmp_path):
    env = isolated_ros_env()
    foxglove = NodeProcess('gastro_console', 'foxglove', *NS, '-p', 'port:=0',
                           '-p', 'services:=true', env=env, log_path=tmp_path / 'foxglove.log')
    graph = [NodeProcess('gastro_sim', 'sim', *NS, '-p', 'mode:=realtime', env=env,
                         log_path=tmp_path / 'sim.log'),
             NodeProcess('gastro_sequencer', 'sequencer', *NS, env=env,
                         log_path=tmp_path / 'sequencer.log'),
             NodeProcess('gastro_actuation', 'actuation', *NS, '-p', 'backend:=dry_run',
                         env=env, log_path=tmp_path / 'actuation.log')]
    typestore = get_typestore(Stores.ROS2_JAZZY)
    service_types = console_typestore()

    async def body(url: str) -> None:
        async with aiohttp.ClientSession() as session:
            with pytest.raises(aiohttp.WSServerHandshakeError):
                await session.ws_connect(url, protocols=['foxglove.websocket.v1'])
            async with session.ws_connect(url, protocols=['foxglove.sdk.v1']) as ws:
                assert ws.protocol == 'foxglove.sdk.v1'
                channels: dict[int, dict] = {}
                services: dict[str, dict] = {}
                info = None
                deadline = time.monotonic() + 20.0
                while (info is None or len(channels) < 25 or len(services) < 6) and \
                        time.monotonic() < deadline:
                    message = await ws.receive(timeout=20.0)
                    if message.type != aiohttp.WSMsgType.TEXT:
                        continue
                    op = json.loads(message.data)
                    if op['op'] == 'serverInfo':
                        info = op
                    elif op['op'] == 'advertise':
                        channels.update({c['id']: c for c in op['channels']})
                    elif op['op'] == 'advertiseServices':
                        services.update({s['name']: s for s in op['services']})
                assert info is not None
                assert 'services' in info['capabilities']
                assert 'clientPublish' not in info['capabilities']
                topics = {c['topic']: c for c in channels.values()}
                expected = contract_topics('/gastro', CHANNELS)
                assert set(topics) == {spec.topic for spec in expected}
                for spec in expected:
                    channel = topics[spec.topic]
                    assert (channel['encoding'], channel['schemaEncoding'],
                            channel['schemaName']) == ('cdr', 'ros2msg', spec.msgtype)
                assert 'float32 range' in topics['/gastro/pa1/displacement']['schema']

                wanted = ['/gastro/pa1/displacement', '/gastro/reference', '/diagnostics']
                await ws.send_str(json.dumps({'op': 'subscribe', 'subscriptions': [
                    {'id': k, 'channelId': topics[t]['id']} for k, t in enumerate(wanted)]}))
                received: dict[str, object] = {}
                deadline = time.monotonic() + 60.0
                while len(received) < len(wanted) and time.monotonic() < deadline:
                    message = await ws.receive(timeout=60.0)
                    if message.type != aiohttp.WSMsgType.BINARY or message.data[0] != 0x01:
                        continue
                    subscription_id, _ = struct.unpack_from('<IQ', message.data, 1)
                    topic = wanted[subscription_id]
                    received[topic] = typestore.deserialize_cdr(
                        message.data[13:], topics[topic]['schemaName'])
                assert set(received) == set(wanted), f'heard only {sorted(received)}'
                assert 0.0 <= received['/gastro/pa1/displacement'].range <= 0.018
                assert list(received['/gastro/reference'].joint_names) == list(CHANNELS)

                estop = services['/gastro/actuation/emergency_stop']
                assert estop['type'] == 'std_srvs/srv/SetBool'
                assert estop['request']['encoding'] == 'cdr'

                async def call(data: bool, call_id: int) -> object:
                    request_type = store_name('std_srvs/srv/SetBool_Request')
                    payload = bytes(service_types.serialize_cdr(
                        service_types.types[request_type](data=data), request_type))
                    encoding = b'cdr'
                    await ws.send_bytes(struct.pack('<BIII', 0x02, estop['id'], call_id,
                                                    len(encoding)) + encoding + payload)
                    deadline = time.monotonic() + 30.0
                    while time.monotonic() < deadline:
                        message = await ws.receive(timeout=30.0)
                        if message.type == aiohttp.WSMsgType.TEXT:
                            op = json.loads(message.data)
                            assert op['op'] != 'serviceCallFailure', op
                            continue
                        if message.data[0] != 0x03:
                            continue
                        _, got_call, length = struct.unpack_from('<III', message.data, 1)
                        if got_call != call_id:
                            continue
                        return service_types.deserialize_cdr(
                            message.data[13 + length:],
                            store_name('std_srvs/srv/SetBool_Response'))
                    raise AssertionError('no service response')

                # the actuation node must be seen first (presence is looked at once a second)
                for attempt in range(30):
                    response = await call(True, 100 + attempt)
                    if not response.message.startswith('absent'):
                        break
                    await asyncio.sleep(1.0)
                assert (response.success, response.message) == (True, 'emergency stop latched')
                # releasing takes a second call from the same client within the time
                response = await call(False, 200)
                assert not response.success and response.message.startswith('confirm'), response
                assert 'released' not in graph[2].output()
                response = await call(False, 201)
                assert response.success and response.message.startswith('released')

    try:
        foxglove.start()
        for node in graph:
            node.start()
        address: list[str] = []

        def bound() -> bool:
            found = re.search(r'foxglove: serving (ws://\S+)', foxglove.output())
            if found:
                address.append(found.group(1))
            return bool(found) or not foxglove.running()
        assert wait_for(bound, timeout_s=60.0) and address, foxglove.output()
        asyncio.run(body(address[0]))
        assert 'emergency stop latched' in graph[2].output()
    finally:
        for node in [foxglove, *graph]:
            node.stop()
