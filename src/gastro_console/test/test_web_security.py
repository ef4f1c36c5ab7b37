"""Who may act through the console: raw HTTP and WebSocket requests against the real ``console``
executable, with the real sequencer, controller and actuation (dry-run backend) behind it.

Every request a foreign page (or a rebinding DNS name) can make is tried with the actions that
matter (e-stop, its release, wave stop, controller := pd): a foreign Origin, a foreign Host,
``text/plain``, a form, no token, a wrong token, 100,000-deep JSON, an oversized body, a
release without its second step, a WebSocket upgrade from a foreign Origin. Each is refused with
its status and a short message (never a traceback), and the ROS side shows that nothing ran: the
actuation node logs every e-stop call and every release, and /diagnostics (heard by a node of
this test, not through the console) keeps saying the wave runs and the controller is the default.
Then the console's own page does the same actions and the same observers see each one, so the
observers can see what they are asked to rule out.
"""

from __future__ import annotations

import asyncio
import base64
import http.client
import json
import os
import re
import socket
import threading

import aiohttp
import pytest
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy

from gastro_console.security import MAX_BODY_BYTES, TOKEN_HEADER
from gastro_description.diagnostics import Status
from gastro_testing.processes import NodeProcess, isolated_ros_env, wait_for

pytestmark = pytest.mark.ros
NS = ['--ros-args', '-r', '__ns:=/gastro']
EVIL = 'http://evil.example'
ATTACKED = (('estop', None), ('estop_release', None), ('wave_stop', None), ('controller', 'pd'))
#: tried too, refused alike (no recorder in this graph to watch, and the wave is left running)
ALSO_TRIED = (('record_start', None), ('record_stop', None), ('wave_start', None),
              ('wave_restart', None))


class DiagnosticsLog:
    """Every value of the statuses of interest heard on /diagnostics, by a node of this test."""

    def __init__(self, domain_id: int) -> None:
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node('security_probe', context=self.context)
        self.lock = threading.Lock()
        #: (status name, key, value) in the order heard
        self.heard: list[tuple[str, str, str]] = []
        self.node.create_subscription(
            DiagnosticArray, '/diagnostics', self._on_diagnostics,
            QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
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

    def _on_diagnostics(self, message: DiagnosticArray) -> None:
        with self.lock:
            self.heard.extend((status.name, pair.key, pair.value)
                              for status in message.status for pair in status.values)

    def mark(self) -> int:
        with self.lock:
            return len(self.heard)

    def values(self, name: str, key: str, since: int = 0) -> list[str]:
        """The values heard from ``since`` (a :meth:`mark`) on, in order."""
        with self.lock:
            return [v for n, k, v in self.heard[since:] if (n, k) == (name, key)]

    def last(self, name: str, key: str) -> str | None:
        values = self.values(name, key)
        return values[-1] if values else None

    def close(self) -> None:
        self.executor.shutdown(timeout_sec=2.0)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
        self.thread.join(timeout=5.0)


def http_request(port: int, method: str, path: str, *, body: bytes | None = None,
                 host: str | None = None, headers: dict[str, str] | None = None,
                 ) -> tuple[int, bytes]:
    """One raw request; ``host`` replaces the Host header (http.client would set its own)."""
    connection = http.client.HTTPConnection('127.0.0.1', port, timeout=30.0)
    try:
        connection.putrequest(method, path, skip_host=True, skip_accept_encoding=True)
        connection.putheader('Host', host or f'127.0.0.1:{port}')
        for key, value in (headers or {}).items():
            connection.putheader(key, value)
        if body is not None:
            connection.putheader('Content-Length', str(len(body)))
        connection.endheaders(body)
        response = connection.getresponse()
        return response.status, response.read()
    finally:
        connection.close()


def websocket_upgrade_status(port: int, *, origin: str | None, host: str | None = None,
                             path: str = '/ws') -> int:
    """The status line of a WebSocket handshake sent on a bare socket (101 = upgraded)."""
    key = base64.b64encode(os.urandom(16)).decode('ascii')
    lines = [f'GET {path} HTTP/1.1', f'Host: {host or f"127.0.0.1:{port}"}',
             'Upgrade: websocket', 'Connection: Upgrade', f'Sec-WebSocket-Key: {key}',
             'Sec-WebSocket-Version: 13']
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


def page_token(port: int) -> str:
    status, page = http_request(port, 'GET', '/')
    assert status == 200, page[:300]
    found = re.search(rb'<meta name="gastro-token" content="([A-Za-z0-9_-]{20,})">', page)
    assert found, 'the page carries no token'
    return found.group(1).decode('ascii')


def action_body(action: str, value: str | None) -> bytes:
    return json.dumps({'action': action, 'value': value}).encode()


def no_traceback(body: bytes) -> bool:
    return b'Traceback' not in body and b'RecursionError' not in body and len(body) < 1000


def test_foreign_requests_are_refused_and_nothing_runs(tmp_path):
    env = isolated_ros_env()
    console = NodeProcess('gastro_console', 'console', *NS, '-p', 'port:=0', env=env,
                          log_path=tmp_path / 'console.log')
    actuation = NodeProcess('gastro_actuation', 'actuation', *NS, '-p', 'backend:=dry_run',
                            env=env, log_path=tmp_path / 'actuation.log')
    graph = [actuation,
             NodeProcess('gastro_sequencer', 'sequencer', *NS, env=env,
                         log_path=tmp_path / 'sequencer.log'),
             NodeProcess('gastro_control', 'controller', *NS, '-p', 'trigger:=timer',
                         '-p', 'rate_hz:=20.0', env=env, log_path=tmp_path / 'controller.log')]
    diagnostics = DiagnosticsLog(int(env['ROS_DOMAIN_ID']))
    try:
        for node in [console, *graph]:
            node.start()
        found: list[int] = []

        def serving() -> bool:
            match = re.search(r'console: serving http://127\.0\.0\.1:(\d+)/', console.output())
            if match:
                found.append(int(match.group(1)))
            return bool(match) or not console.running()
        assert wait_for(serving, timeout_s=60.0) and found, console.output()
        port = found[0]
        assert 'actions need the token' in console.output()

        def logs() -> str:
            return '\n'.join(f'--- {n.command[3]}\n{n.output()[-1500:]}'
                             for n in [console, *graph])

        def all_available() -> bool:
            status, body = http_request(port, 'GET', '/api/state')
            availability = json.loads(body)['availability']
            return status == 200 and all(availability[a]['available'] for a, _ in ATTACKED)
        assert wait_for(all_available, timeout_s=60.0, poll_s=0.2), logs()

        def heard_running() -> bool:
            return (diagnostics.last(Status.SEQUENCER, 'state') == 'running'
                    and diagnostics.last(Status.CONTROLLER, 'controller') == 'fh_sdre')
        assert wait_for(heard_running, timeout_s=30.0, poll_s=0.1), diagnostics.heard[-20:]
        before_attacks = diagnostics.mark()

        token = page_token(port)
        own = f'http://127.0.0.1:{port}'
        good = {'Content-Type': 'application/json', TOKEN_HEADER: token, 'Origin': own}
        refused: list[tuple[str, int, bytes]] = []

        def attack(what: str, expected: int, *, body: bytes, headers: dict[str, str],
                   host: str | None = None) -> None:
            status, reply = http_request(port, 'POST', '/api/action', body=body,
                                         headers=headers, host=host)
            refused.append((what, status, reply))
            assert status == expected, (what, status, reply)
            assert no_traceback(reply), (what, reply)

        for action, value in ATTACKED + ALSO_TRIED:
            body = action_body(action, value)
            # the foreign page's own requests (no custom header without a preflight, no token)
            for content_type in ('application/x-www-form-urlencoded', 'text/plain;charset=UTF-8',
                                 'multipart/form-data; boundary=x'):
                attack(f'{content_type} from evil', 403, body=body,
                       headers={'Origin': EVIL, 'Content-Type': content_type})
                # the same without an Origin (a client that sends none): refused for its type
                attack(f'{content_type}, no Origin', 415, body=body,
                       headers={'Content-Type': content_type})
            attack('form from evil', 403, body=f'action={action}'.encode(), headers={
                'Origin': EVIL, 'Content-Type': 'application/x-www-form-urlencoded'})
            # each check alone: everything else as the own page sends it
            attack('foreign Origin', 403, body=body, headers={**good, 'Origin': EVIL})
            attack('null Origin', 403, body=body, headers={**good, 'Origin': 'null'})
            attack('foreign port Origin', 403, body=body,
                   headers={**good, 'Origin': f'http://127.0.0.1:{port + 1}'})
            attack('foreign Host (DNS rebinding)', 403, body=body,
                   headers={**good, 'Origin': f'http://evil.example:{port}'},
                   host=f'evil.example:{port}')
            attack('foreign Host, no Origin', 403, body=body, headers={
                'Content-Type': 'application/json', TOKEN_HEADER: token},
                host=f'evil.example:{port}')
            attack('text/plain with the token', 415, body=body,
                   headers={**good, 'Content-Type': 'text/plain'})
            attack('no token', 401, body=body,
                   headers={'Content-Type': 'application/json', 'Origin': own})
            attack('wrong token', 403, body=body, headers={**good, TOKEN_HEADER: token[:-1] + (
                'A' if token[-1] != 'A' else 'B')})
        def deep(levels: int) -> bytes:
            return b'{"action": ' + b'[' * levels + b']' * levels + b'}'
        attack('100,000-deep JSON', 400, body=deep(100_000), headers=good)   # 200 kB: too large
        attack('30,000-deep JSON', 400, body=deep(30_000), headers=good)     # 60 kB: too deep
        attack('oversized body', 400, body=b'{"action": "estop", "pad": "' +
               b'x' * MAX_BODY_BYTES + b'"}', headers=good)
        attack('not JSON', 400, body=b'{"action": "estop"', headers=good)
        messages = [reply for _, _, reply in refused[-4:]]
        assert b'larger than' in messages[0] and b'deeper than' in messages[1], messages
        assert b'larger than' in messages[2] and b'not JSON' in messages[3], messages

        # the release's second step is not skipped: a first request only gets a nonce
        status, reply = http_request(port, 'POST', '/api/action',
                                     body=action_body('estop_release', None), headers=good)
        first = json.loads(reply)
        assert (status, first['outcome']) == (202, 'confirm') and first['confirm'], first
        status, reply = http_request(port, 'POST', '/api/action', body=json.dumps(
            {'action': 'estop_release', 'confirm': first['confirm'] + 'x'}).encode(),
            headers=good)
        assert status == 403 and b'confirmation unknown' in reply, reply

        # WebSocket: the upgrade is refused for a foreign Origin or Host; on an accepted one,
        # an action without the token is refused
        assert websocket_upgrade_status(port, origin=EVIL) == 403
        assert websocket_upgrade_status(port, origin='null') == 403
        assert websocket_upgrade_status(port, origin=f'http://evil.example:{port}',
                                        host=f'evil.example:{port}') == 403
        assert websocket_upgrade_status(port, origin=own) == 101
        asyncio.run(_websocket_action_without_token(port, own))

        # nothing ran: every e-stop call and release is logged by the actuation node, and the
        # wave and the controller stay as they were
        after_attacks = diagnostics.mark()
        # a publication after them (both nodes publish at least once a second)
        assert wait_for(lambda: diagnostics.values(Status.SEQUENCER, 'state', after_attacks) and
                        diagnostics.values(Status.CONTROLLER, 'controller', after_attacks),
                        timeout_s=10.0, poll_s=0.1)
        assert 'emergency stop latched' not in actuation.output(), actuation.output()
        assert 'released' not in actuation.output(), actuation.output()
        assert set(diagnostics.values(Status.SEQUENCER, 'state', before_attacks)) == {'running'}
        assert set(diagnostics.values(Status.CONTROLLER, 'controller', before_attacks)) == {
            'fh_sdre'}

        # the own page's requests do it, and the same observers see each one
        for action, value in ATTACKED:
            status, reply = http_request(port, 'POST', '/api/action',
                                         body=action_body(action, value), headers=good)
            result = json.loads(reply)
            if result['outcome'] == 'confirm':
                status, reply = http_request(port, 'POST', '/api/action', body=json.dumps(
                    {'action': action, 'confirm': result['confirm']}).encode(), headers=good)
                result = json.loads(reply)
            assert (status, result['outcome']) == (200, 'done'), (action, result)
        assert wait_for(lambda: 'released' in actuation.output(), timeout_s=10.0)
        assert 'emergency stop latched' in actuation.output()
        assert wait_for(lambda: diagnostics.last(Status.SEQUENCER, 'state') == 'stopped' and
                        diagnostics.last(Status.CONTROLLER, 'controller') == 'pd',
                        timeout_s=10.0, poll_s=0.1), diagnostics.heard[-20:]
        assert 'console: refused POST /api/action' in console.output()   # the operator hears
        assert all(node.running() for node in [console, *graph]), logs()
    finally:
        diagnostics.close()
        for node in [console, *graph]:
            node.stop()


async def _websocket_action_without_token(port: int, own: str) -> None:
    async with aiohttp.ClientSession() as session:
        async with session.ws_connect(f'http://127.0.0.1:{port}/ws', origin=own) as ws:
            assert (await ws.receive_json(timeout=10))['type'] == 'layout'
            for number, (action, value) in enumerate(ATTACKED):
                await ws.send_json({'op': 'action', 'id': number, 'action': action,
                                    'value': value})
                while (message := await ws.receive_json(timeout=10))['type'] != 'reply':
                    pass
                assert (message['id'], message['outcome']) == (number, 'rejected'), message
                assert 'needs the console token' in message['message']
            await ws.send_str('[' * 30_000)
            while (message := await ws.receive_json(timeout=10))['type'] != 'error':
                pass
            assert 'deeper than' in message['message']
            # larger than a message may be: the socket is closed (1009 "message too big")
            await ws.send_str('[' * 100_000)
            while (closing := await ws.receive(timeout=10)).type == aiohttp.WSMsgType.TEXT:
                pass
            assert closing.type == aiohttp.WSMsgType.CLOSE and closing.data == 1009, closing


def test_beyond_loopback_every_request_needs_the_token(tmp_path):
    """Bound to 0.0.0.0, reads need the token too, and the start-up line gives the URL with it.

    Reached here through 127.0.0.1 only (this test sends nothing to another address).
    """
    env = isolated_ros_env()
    console = NodeProcess('gastro_console', 'console', *NS, '-p', 'port:=0',
                          '-p', 'host:=0.0.0.0', env=env, log_path=tmp_path / 'console.log')
    try:
        console.start()
        found: list[re.Match] = []

        def serving() -> bool:
            match = re.search(r'console: serving http://0\.0\.0\.0:(\d+)/ beyond 127\.0\.0\.1: '
                              r'every request needs the token; open (http://\S+/\?token=(\S+))',
                              console.output())
            if match:
                found.append(match)
            return bool(match) or not console.running()
        assert wait_for(serving, timeout_s=60.0) and found, console.output()
        port, token = int(found[0].group(1)), found[0].group(3)
        for path in ('/', '/api/state', '/api/layout'):
            status, body = http_request(port, 'GET', path)
            assert status == 401 and no_traceback(body), (path, status, body)
            status, _ = http_request(port, 'GET', f'{path}?token=wrong')
            assert status == 403, path
            status, _ = http_request(port, 'GET', f'{path}?token={token}')
            assert status == 200, path
        assert websocket_upgrade_status(port, origin=None) == 401
        assert websocket_upgrade_status(port, origin=None, path=f'/ws?token={token}') == 101
        status, page = http_request(port, 'GET', f'/?token={token}')
        assert f'content="{token}"'.encode() in page
        # the static files are the same for everyone (the page must load them)
        assert http_request(port, 'GET', '/static/console.js')[0] == 200
    finally:
        console.stop()
