"""Who may connect to the Foxglove server, and what it lets them do: the real ``foxglove``
executable (and the real actuation node, dry-run backend, to see that nothing was called).

Read-only by default: no services are advertised and a service call names nothing, so the
actuation node logs no e-stop. Every upgrade is checked: a foreign Origin or Host is refused
(403) before the Foxglove server sees it; with ``services:=true`` an upgrade without the token is
refused (401, wrong one 403). The SDK's own server is reached only through the gate: plain
``ws://`` to it fails, and so does ``wss://`` for a client that checks certificates (a browser).
"""

from __future__ import annotations

import asyncio
import base64
import json
import os
import re
import socket
import ssl
import struct

import aiohttp
import pytest

from gastro_console.foxglove_schema import console_typestore, store_name
from gastro_testing.processes import NodeProcess, isolated_ros_env, wait_for

pytestmark = pytest.mark.ros
NS = ['--ros-args', '-r', '__ns:=/gastro']
PROTOCOL = 'foxglove.sdk.v1'


def upgrade_status(port: int, *, origin: str | None = None, host: str | None = None,
                   path: str = '/') -> int:
    """The status of a Foxglove WebSocket handshake sent on a bare socket (101 = upgraded)."""
    key = base64.b64encode(os.urandom(16)).decode('ascii')
    lines = [f'GET {path} HTTP/1.1', f'Host: {host or f"127.0.0.1:{port}"}',
             'Upgrade: websocket', 'Connection: Upgrade', f'Sec-WebSocket-Key: {key}',
             'Sec-WebSocket-Version: 13', f'Sec-WebSocket-Protocol: {PROTOCOL}']
    if origin is not None:
        lines.append(f'Origin: {origin}')
    with socket.create_connection(('127.0.0.1', port), timeout=30.0) as sock:
        sock.sendall(('\r\n'.join(lines) + '\r\n\r\n').encode('ascii'))
        head = b''
        while b'\r\n' not in head:
            chunk = sock.recv(4096)
            if not chunk:
                break
            head += chunk
    return int(head.split(b' ', 2)[1])


def _serving(process: NodeProcess, pattern: str) -> re.Match:
    found: list[re.Match] = []

    def bound() -> bool:
        match = re.search(pattern, process.output())
        if match:
            found.append(match)
        return bool(match) or not process.running()
    assert wait_for(bound, timeout_s=60.0) and found, process.output()
    return found[0]


def test_read_only_by_default_and_the_server_only_behind_the_gate(tmp_path):
    env = isolated_ros_env()
    foxglove = NodeProcess('gastro_console', 'foxglove', *NS, '-p', 'port:=0', env=env,
                           log_path=tmp_path / 'foxglove.log')
    actuation = NodeProcess('gastro_actuation', 'actuation', *NS, '-p', 'backend:=dry_run',
                            env=env, log_path=tmp_path / 'actuation.log')
    types = console_typestore()
    request_type = store_name('std_srvs/srv/SetBool_Request')
    estop_payload = bytes(types.serialize_cdr(types.types[request_type](data=True),
                                              request_type))

    async def body(port: int, internal_port: int) -> None:
        async with aiohttp.ClientSession() as session:
            async with session.ws_connect(f'ws://127.0.0.1:{port}/', protocols=[PROTOCOL]) as ws:
                assert ws.protocol == PROTOCOL
                info = json.loads((await ws.receive(timeout=20.0)).data)
                assert info['op'] == 'serverInfo' and info['capabilities'] == [], info
                # a call of every id a service could have: none exists, none reaches a node
                encoding = b'cdr'
                for service_id in range(1, 16):
                    await ws.send_bytes(struct.pack('<BIII', 0x02, service_id, service_id,
                                                    len(encoding)) + encoding + estop_payload)
                failures = 0
                while failures < 15:
                    message = await ws.receive(timeout=20.0)
                    if message.type == aiohttp.WSMsgType.TEXT:
                        op = json.loads(message.data)
                        assert op['op'] != 'advertiseServices' or not op['services'], op
                        failures += op['op'] in ('serviceCallFailure', 'status')
            # the SDK's server itself: not plain WebSocket, and not TLS a browser would trust
            with pytest.raises(aiohttp.ClientError):
                await session.ws_connect(f'ws://127.0.0.1:{internal_port}/',
                                         protocols=[PROTOCOL], timeout=aiohttp.ClientWSTimeout(
                                             ws_receive=10.0, ws_close=10.0))
            with pytest.raises(aiohttp.ClientConnectorCertificateError):
                await session.ws_connect(f'wss://127.0.0.1:{internal_port}/',
                                         protocols=[PROTOCOL], ssl=ssl.create_default_context())

    try:
        actuation.start()
        foxglove.start()
        match = _serving(foxglove, r'foxglove: serving ws://127\.0\.0\.1:(\d+) \(read-only')
        port = int(match.group(1))
        internal = int(re.search(r'internal server wss://127\.0\.0\.1:(\d+)',
                                 foxglove.output()).group(1))
        assert wait_for(lambda: 'dry_run' in actuation.output(), timeout_s=60.0), \
            actuation.output()
        for origin, host in (('http://evil.example', None), ('null', None),
                             (f'http://127.0.0.1:{port + 1}', None),
                             (f'http://evil.example:{port}', f'evil.example:{port}'),
                             (None, f'evil.example:{port}')):
            assert upgrade_status(port, origin=origin, host=host) == 403, (origin, host)
        assert upgrade_status(port, origin=f'http://127.0.0.1:{port}') == 101
        asyncio.run(body(port, internal))
        assert 'emergency stop' not in actuation.output(), actuation.output()
        assert 'refused a connection' in foxglove.output()
        assert foxglove.running() and actuation.running()
    finally:
        for node in (foxglove, actuation):
            node.stop()


def test_services_need_the_token_and_an_allowed_origin(tmp_path):
    env = isolated_ros_env()
    lab = 'https://foxglove.lab.example'
    foxglove = NodeProcess('gastro_console', 'foxglove', *NS, '-p', 'port:=0',
                           '-p', 'services:=true', '-p', f'allowed_origins:=["{lab}"]',
                           env=env, log_path=tmp_path / 'foxglove.log')
    try:
        foxglove.start()
        match = _serving(foxglove, r'foxglove: serving ws://127\.0\.0\.1:(\d+)/\?token=(\S+) '
                                   r'\(services on: every connection needs the token\)')
        port, token = int(match.group(1)), match.group(2)
        assert upgrade_status(port) == 401
        assert upgrade_status(port, path='/?token=' + token[:-1]) == 403
        assert upgrade_status(port, path=f'/?token={token}', origin='http://evil.example') == 403
        assert upgrade_status(port, path=f'/?token={token}', host=f'evil.example:{port}') == 403
        assert upgrade_status(port, path=f'/?token={token}') == 101
        assert upgrade_status(port, path=f'/?token={token}', origin=lab) == 101
        assert upgrade_status(port, origin=lab) == 401     # an allowed origin needs it too
    finally:
        foxglove.stop()
