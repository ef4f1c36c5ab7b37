"""The door of the Foxglove server: Host, Origin and token checked on the WebSocket upgrade
(aiohttp; no rclpy).

The Foxglove SDK's server has no hook on the upgrade request, so a page of any origin could
connect to it and call its services. It therefore never listens where a browser can reach it:
it serves TLS on a loopback port with a certificate made for this start only (self-signed,
thrown away at exit), which no browser trusts, and a page's script gets no chance to accept it.
The gate listens on the public ``host:port``, checks each upgrade with an
:class:`~gastro_console.security.AccessPolicy`, then opens one connection to the server for that
client (pinned to the certificate's SHA-256) and passes the frames both ways unchanged.
"""

from __future__ import annotations

import asyncio
import hashlib
import shutil
import ssl
import subprocess
import tempfile
import threading
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import aiohttp
from aiohttp import WSMsgType, web

from gastro_console.security import TOKEN_HEADER, TOKEN_QUERY, AccessPolicy, AccessRefused

__all__ = ['FoxgloveGate', 'GateError', 'InternalTls', 'MAX_CLIENT_MESSAGE_BYTES',
           'internal_tls']

#: what a Foxglove client sends is small (subscribe, a service call); 1 MiB is generous
MAX_CLIENT_MESSAGE_BYTES = 1024 * 1024
SECURITY_HEADERS = {'X-Frame-Options': 'DENY', 'Content-Security-Policy': "frame-ancestors 'none'"}


class GateError(RuntimeError):
    """The gate cannot start: no ``openssl`` for the certificate, or the address is taken."""


@dataclass(frozen=True)
class InternalTls:
    """A certificate and key (PEM) for 127.0.0.1, and the certificate's SHA-256 (DER)."""

    cert_pem: bytes
    key_pem: bytes
    sha256: bytes


def internal_tls(*, openssl: str | None = None) -> InternalTls:
    """A fresh self-signed P-256 certificate for IP 127.0.0.1.

    Valid ten years: the gate pins its SHA-256 and checks nothing else, so a run of days must
    not meet an expiry; it is made anew at every start and never written where it outlives it.
    """
    binary = openssl or shutil.which('openssl')
    if binary is None:
        raise GateError('the Foxglove gate needs the openssl command for its internal '
                        'certificate (apt-get install openssl)')
    with tempfile.TemporaryDirectory(prefix='gastro-foxglove-') as folder:
        key, cert = Path(folder) / 'key.pem', Path(folder) / 'cert.pem'
        result = subprocess.run(
            [binary, 'req', '-x509', '-newkey', 'ec', '-pkeyopt', 'ec_paramgen_curve:prime256v1',
             '-nodes', '-keyout', str(key), '-out', str(cert), '-days', '3650',
             '-subj', '/CN=gastro-foxglove-internal', '-addext', 'subjectAltName=IP:127.0.0.1'],
            capture_output=True, text=True, timeout=60, check=False)
        if result.returncode != 0:
            detail = (result.stderr.strip().splitlines() or ['no message'])[-1]
            raise GateError(f'openssl could not make the internal certificate: {detail}')
        cert_pem, key_pem = cert.read_bytes(), key.read_bytes()
    der = ssl.PEM_cert_to_DER_cert(cert_pem.decode('ascii'))
    return InternalTls(cert_pem=cert_pem, key_pem=key_pem, sha256=hashlib.sha256(der).digest())


def _local_address(request: web.Request) -> tuple[str, int]:
    transport = request.transport
    sockname = transport.get_extra_info('sockname') if transport is not None else None
    if not sockname:
        raise AccessRefused(403, 'cannot tell which address the request arrived on')
    return str(sockname[0]), int(sockname[1])


class FoxgloveGate:
    """Serves ``host:port`` on a thread of its own; each accepted client is relayed to
    ``wss://127.0.0.1:<upstream_port>`` (the certificate ``upstream_sha256``).

    ``token_required``: the upgrade must carry the token (``?token=`` or the header).
    """

    def __init__(self, *, policy: AccessPolicy, host: str, port: int, upstream_port: int,
                 upstream_sha256: bytes, token_required: bool,
                 on_refused: Callable[[str], None] | None = None) -> None:
        self.policy = policy
        self.host = host
        self.token_required = token_required
        self._upstream = f'wss://127.0.0.1:{upstream_port}/'
        self._fingerprint = aiohttp.Fingerprint(upstream_sha256)
        self._on_refused = on_refused
        self._loop = asyncio.new_event_loop()
        self._stopped: asyncio.Event | None = None
        self._ready = threading.Event()
        self._failure: BaseException | None = None
        self.port = 0
        self._thread = threading.Thread(target=self._run, args=(host, port), name='gate',
                                        daemon=True)

    def start(self, timeout_s: float = 30.0) -> int:
        """Bind and serve; the bound port, or :class:`GateError`."""
        self._thread.start()
        if not self._ready.wait(timeout_s):
            raise GateError(f'the gate did not start within {timeout_s:g} s')
        if self._failure is not None:
            raise GateError(f'cannot serve on {self.host}:{self.port or "?"}: '
                            f'{getattr(self._failure, "strerror", None) or self._failure}')
        return self.port

    def stop(self) -> None:
        if self._stopped is not None and not self._loop.is_closed():
            try:
                self._loop.call_soon_threadsafe(self._stopped.set)
            except RuntimeError:
                pass
        if self._thread.is_alive():
            self._thread.join(timeout=10.0)

    # -- the loop's thread ------------------------------------------------------------------
    def _run(self, host: str, port: int) -> None:
        asyncio.set_event_loop(self._loop)
        try:
            self._loop.run_until_complete(self._serve(host, port))
        except BaseException as exc:  # noqa: BLE001 - reported to start()
            self._failure = exc
            self._ready.set()
        finally:
            self._loop.close()

    async def _serve(self, host: str, port: int) -> None:
        self._stopped = asyncio.Event()
        app = web.Application()
        app.router.add_get('/{tail:.*}', self._relay)
        runner = web.AppRunner(app, handle_signals=False, access_log=None)
        await runner.setup()
        try:
            site = web.TCPSite(runner, host, port)
            await site.start()
            self.port = int(runner.addresses[0][1])
            self._ready.set()
            await self._stopped.wait()
        finally:
            await runner.cleanup()

    def _check(self, request: web.Request) -> None:
        local_ip, local_port = _local_address(request)
        named = self.policy.check_host(request.headers.get('Host'), local_ip, local_port)
        self.policy.check_origin(request.headers.get('Origin'), named)
        if self.token_required:
            self.policy.check_token(request.query.get(TOKEN_QUERY)
                                    or request.headers.get(TOKEN_HEADER))

    async def _relay(self, request: web.Request) -> web.StreamResponse:
        try:
            self._check(request)
        except AccessRefused as exc:
            if self._on_refused is not None:
                self._on_refused(f'{request.remote}: {exc}')
            return web.Response(status=exc.status, text=f'{exc}\n', headers=SECURITY_HEADERS)
        probe = web.WebSocketResponse()
        if not probe.can_prepare(request).ok:
            return web.Response(status=400, text='a Foxglove WebSocket client connects here '
                                '(subprotocol foxglove.sdk.v1)\n', headers=SECURITY_HEADERS)
        requested = [p.strip() for p in request.headers.get('Sec-WebSocket-Protocol', '').split(',')
                     if p.strip()]
        session = aiohttp.ClientSession()
        try:
            try:
                upstream = await session.ws_connect(
                    self._upstream, protocols=requested, ssl=self._fingerprint,
                    max_msg_size=0, autoping=True)
            except aiohttp.WSServerHandshakeError as exc:
                # the server's own refusal (e.g. a subprotocol it does not speak), passed on
                return web.Response(status=exc.status, text=f'{exc.message}\n',
                                    headers=SECURITY_HEADERS)
            async with upstream:
                downstream = web.WebSocketResponse(
                    protocols=(upstream.protocol,) if upstream.protocol else (),
                    max_msg_size=MAX_CLIENT_MESSAGE_BYTES, heartbeat=20.0)
                await downstream.prepare(request)
                await self._pump(downstream, upstream)
                return downstream
        finally:
            await session.close()

    @staticmethod
    async def _pump(downstream: web.WebSocketResponse,
                    upstream: aiohttp.ClientWebSocketResponse) -> None:
        async def forward(source, sink) -> None:
            async for message in source:
                if message.type == WSMsgType.TEXT:
                    await sink.send_str(message.data)
                elif message.type == WSMsgType.BINARY:
                    await sink.send_bytes(message.data)
                else:
                    break
        tasks = [asyncio.ensure_future(forward(downstream, upstream)),
                 asyncio.ensure_future(forward(upstream, downstream))]
        try:
            await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
        finally:
            for task in tasks:
                task.cancel()
            await asyncio.gather(*tasks, return_exceptions=True)
            await downstream.close()
            await upstream.close()
