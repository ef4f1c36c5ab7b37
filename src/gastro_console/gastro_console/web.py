"""The console's web side (aiohttp): one page, its static files, a JSON API and a WebSocket.

Thin shell: it reads the bridge's model and forwards allow-listed actions; it never touches ROS
itself. Each WebSocket client has its own sender that sends, at the display rate, whatever that
client has not seen yet: a slow browser gets fewer, larger frames (and, more than ``window_s``
behind, a gap), and nothing it does makes the ROS side wait.

Every request passes :func:`_guard` first: its Host must name this console and its Origin (when
a browser sends one) must be the console's own or an allowed one, else 403; listening beyond
loopback, everything but the static files also needs the token (see
:mod:`gastro_console.security`). The page gets the token inside its HTML.

API:
  GET  /                  the page (the token in ``<meta name="gastro-token">``)
  GET  /api/layout        channels, segments, rig limits, the allow-list
  GET  /api/state         the status summary and which controls are available (and why not)
  POST /api/action        {"action": id, "value": ..., "confirm": nonce} with
                          ``Content-Type: application/json`` and ``X-Gastro-Token`` -> the reply
                          (see ActionReply); an action of CONFIRM_FIRST is answered first with
                          ``{"outcome": "confirm", "confirm": nonce, "ttl_s": ...}`` (202) and
                          done only when the same request comes back with that nonce in time
  GET  /ws                WebSocket: {"type": "layout"} once, then {"type": "frame"} at the
                          display rate; {"op": "action", "id": n, "token": ..., "action": ...,
                          "value": ..., "confirm": ...} is answered by {"type": "reply", "id": n,
                          ...} (a ``confirm`` outcome as over HTTP)
"""

from __future__ import annotations

import asyncio
import html
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any, Protocol

from aiohttp import WSMsgType, web

from gastro_console.actions import CONFIRM_FIRST, ActionRefused, ActionReply, resolve
from gastro_console.security import (
    MAX_BODY_BYTES,
    TOKEN_HEADER,
    TOKEN_QUERY,
    AccessPolicy,
    AccessRefused,
    BadJson,
    ConfirmationBook,
    is_json_content_type,
    parse_json_object,
)
from gastro_console.view import ClientCursor

__all__ = ['ConsoleBackend', 'SECURITY_HEADERS', 'STATIC_DIR', 'TOKEN_PLACEHOLDER', 'make_app',
           'serve']

STATIC_DIR = Path(__file__).resolve().parent / 'static'
CLIENTS = web.AppKey('clients', set)
HTTP_STATUS = {'done': 200, 'refused': 200, 'rejected': 403, 'absent': 503, 'timeout': 504,
               'confirm': 202}
TOKEN_PLACEHOLDER = '__GASTRO_TOKEN__'
#: no framing (a page that frames the console could trick a click), no sniffing, no Referer
#: (a URL that carries the token never leaves in one)
SECURITY_HEADERS = {
    'X-Frame-Options': 'DENY',
    'Content-Security-Policy': "frame-ancestors 'none'",
    'X-Content-Type-Options': 'nosniff',
    'Referrer-Policy': 'no-referrer',
}


class ConsoleBackend(Protocol):
    """What the web side needs (:class:`~gastro_console.ros_bridge.ConsoleBridge` has it)."""

    def layout(self) -> dict[str, object]: ...

    def frame(self, cursor: ClientCursor) -> dict[str, object]: ...

    def availability(self) -> dict[str, dict[str, object]]: ...

    async def perform(self, action_id: object, value: object = None) -> ActionReply: ...


def _reply_with_availability(reply: ActionReply, backend: ConsoleBackend) -> dict[str, object]:
    body = reply.as_dict()
    body['availability'] = backend.availability()
    return body


def _refusal(status: int, message: str, action_id: object = None) -> web.Response:
    """A refusal before anything ran, in the replies' shape (the page shows ``message``)."""
    return web.json_response({'action': action_id if isinstance(action_id, str) else None,
                              'outcome': 'rejected', 'success': False, 'message': message},
                             status=status, headers=SECURITY_HEADERS)


def _local_address(request: web.Request) -> tuple[str, int]:
    """The address and port the request arrived on (what its Host must name)."""
    transport = request.transport
    sockname = transport.get_extra_info('sockname') if transport is not None else None
    if not sockname:
        raise AccessRefused(403, 'cannot tell which address the request arrived on')
    return str(sockname[0]), int(sockname[1])


def make_app(backend: ConsoleBackend, *, policy: AccessPolicy, display_hz: float = 30.0,
             confirm_ttl_s: float | None = None,
             monotonic: Callable[[], float] = time.monotonic,
             on_refused: Callable[[str], None] | None = None) -> web.Application:
    """The console app; ``policy`` says who may read and act (its token goes into the page).

    ``monotonic`` times the confirmations (a paused sim clock must not keep one alive);
    ``on_refused(line)`` hears each request refused by the Host, Origin or token check.
    """
    confirmations = ConfirmationBook() if confirm_ttl_s is None else \
        ConfirmationBook(ttl_s=confirm_ttl_s)
    page = (STATIC_DIR / 'index.html').read_text(encoding='utf-8').replace(
        TOKEN_PLACEHOLDER, html.escape(policy.token, quote=True))
    if policy.token not in page:
        raise RuntimeError(f'{STATIC_DIR / "index.html"} has no {TOKEN_PLACEHOLDER}: the page '
                           'could not act')

    @web.middleware
    async def _guard(request: web.Request, handler: Any) -> web.StreamResponse:
        try:
            local_ip, local_port = _local_address(request)
            named = policy.check_host(request.headers.get('Host'), local_ip, local_port)
            policy.check_origin(request.headers.get('Origin'), named)
            if policy.token_for_reads and not request.path.startswith('/static/'):
                policy.check_token(request.headers.get(TOKEN_HEADER)
                                   or request.query.get(TOKEN_QUERY))
        except AccessRefused as exc:
            if on_refused is not None:
                on_refused(f'{request.method} {request.path} from {request.remote}: {exc}')
            return _refusal(exc.status, str(exc))
        response = await handler(request)
        if not response.prepared:   # a WebSocket has sent its headers already
            response.headers.update(SECURITY_HEADERS)
        return response

    app = web.Application(middlewares=[_guard], client_max_size=MAX_BODY_BYTES)
    period_s = 1.0 / display_hz
    clients: set[web.WebSocketResponse] = set()
    app[CLIENTS] = clients

    async def act(body: dict[str, object], presented_token: object) -> tuple[int, dict]:
        """Token, second step, then the backend: (HTTP status, reply body)."""
        action_id, value = body.get('action'), body.get('value')
        try:
            policy.check_token(presented_token)
        except AccessRefused as exc:
            if on_refused is not None:
                on_refused(f'action {action_id!r}: {exc}')
            return exc.status, {'action': action_id if isinstance(action_id, str) else None,
                                'outcome': 'rejected', 'success': False, 'message': str(exc)}
        if isinstance(action_id, str) and action_id in CONFIRM_FIRST:
            try:
                resolve(action_id, value)
            except ActionRefused as exc:
                reply = ActionReply(action_id, 'rejected', str(exc))
                return 403, _reply_with_availability(reply, backend)
            nonce = body.get('confirm')
            if nonce is None:
                ttl_s = confirmations.ttl_s
                return 202, {'action': action_id, 'outcome': 'confirm', 'success': False,
                             'confirm': confirmations.issue(action_id, monotonic()),
                             'ttl_s': ttl_s,
                             'message': f'{action_id}: send it again with this "confirm" '
                                        f'within {ttl_s:g} s to do it'}
            if not confirmations.redeem(action_id, nonce, monotonic()):
                reply = ActionReply(action_id, 'rejected', 'confirmation unknown, used or '
                                    'expired: ask again')
                return 403, _reply_with_availability(reply, backend)
        reply = await backend.perform(action_id, value)
        return HTTP_STATUS.get(reply.outcome, 200), _reply_with_availability(reply, backend)

    async def index(request: web.Request) -> web.StreamResponse:
        return web.Response(text=page, content_type='text/html',
                            headers={'Cache-Control': 'no-store'})

    async def layout(request: web.Request) -> web.Response:
        return web.json_response(backend.layout())

    async def state(request: web.Request) -> web.Response:
        frame = backend.frame(ClientCursor())
        return web.json_response({'summary': frame['summary'],
                                  'availability': backend.availability()})

    async def action(request: web.Request) -> web.Response:
        # a form or a preflight-free fetch cannot send application/json: refused before reading
        if not is_json_content_type(request.headers.get('Content-Type')):
            return _refusal(415, 'actions need Content-Type: application/json')
        try:
            raw = await request.read()
        except web.HTTPRequestEntityTooLarge:
            return _refusal(400, f'body larger than the {MAX_BODY_BYTES} bytes allowed')
        try:
            body = parse_json_object(raw)
        except BadJson as exc:
            return _refusal(exc.status, str(exc))
        status, reply = await act(body, request.headers.get(TOKEN_HEADER))
        return web.json_response(reply, status=status)

    async def websocket(request: web.Request) -> web.WebSocketResponse:
        ws = web.WebSocketResponse(heartbeat=10.0, max_msg_size=MAX_BODY_BYTES)
        await ws.prepare(request)
        clients.add(ws)
        cursor = ClientCursor()
        await ws.send_json(backend.layout())

        async def sender() -> None:
            while not ws.closed:
                # awaits the socket: a slow client is sent less often, never makes ROS wait
                await ws.send_json(backend.frame(cursor))
                await asyncio.sleep(period_s)

        async def answer(message: dict[str, Any]) -> None:
            _, body = await act(message, message.get('token'))
            body.update(type='reply', id=message.get('id'))
            if not ws.closed:
                await ws.send_json(body)

        task = asyncio.create_task(sender())
        pending: set[asyncio.Task[None]] = set()
        try:
            async for message in ws:
                if message.type != WSMsgType.TEXT:
                    continue
                try:
                    decoded = parse_json_object(message.data)
                except BadJson as exc:
                    await ws.send_json({'type': 'error', 'message': str(exc)})
                    continue
                if decoded.get('op') != 'action':
                    await ws.send_json({'type': 'error',
                                        'message': 'expected {"op": "action", ...}'})
                    continue
                job = asyncio.create_task(answer(decoded))
                pending.add(job)
                job.add_done_callback(pending.discard)
        finally:
            task.cancel()
            for job in pending:
                job.cancel()
            clients.discard(ws)
        return ws

    async def close_clients(app: web.Application) -> None:
        for ws in list(clients):
            await ws.close()

    app.on_shutdown.append(close_clients)
    app.router.add_get('/', index)
    app.router.add_get('/api/layout', layout)
    app.router.add_get('/api/state', state)
    app.router.add_post('/api/action', action)
    app.router.add_get('/ws', websocket)
    app.router.add_static('/static/', STATIC_DIR)
    return app


async def serve(app: web.Application, *, host: str, port: int,
                stopped: asyncio.Event, on_ready: Any = None) -> None:
    """Serve until ``stopped`` is set; ``on_ready(url, port)`` once the socket is bound."""
    runner = web.AppRunner(app, handle_signals=False)
    await runner.setup()
    site = web.TCPSite(runner, host, port)
    await site.start()
    bound = runner.addresses[0]
    url = f'http://{host if ":" not in host else f"[{host}]"}:{bound[1]}/'
    if on_ready is not None:
        on_ready(url, int(bound[1]))
    try:
        await stopped.wait()
    finally:
        await runner.cleanup()
