"""The console's web side (aiohttp): one page, its static files, a JSON API and a WebSocket.

Thin shell: it reads the bridge's model and forwards allow-listed actions; it never touches ROS
itself. Each WebSocket client has its own sender that sends, at the display rate, whatever that
client has not seen yet: a slow browser gets fewer, larger frames (and, more than ``window_s``
behind, a gap), and nothing it does makes the ROS side wait.

API:
  GET  /                  the page
  GET  /api/layout        channels, segments, rig limits, the allow-list
  GET  /api/state         the status summary and which controls are available (and why not)
  POST /api/action        {"action": id, "value": ...} -> the reply (see ActionReply)
  GET  /ws                WebSocket: {"type": "layout"} once, then {"type": "frame"} at the
                          display rate; {"op": "action", "id": n, "action": ..., "value": ...}
                          is answered by {"type": "reply", "id": n, ...}
"""

from __future__ import annotations

import asyncio
import json
from pathlib import Path
from typing import Any, Protocol

from aiohttp import WSMsgType, web

from gastro_console.actions import ActionReply
from gastro_console.view import ClientCursor

__all__ = ['ConsoleBackend', 'STATIC_DIR', 'make_app', 'serve']

STATIC_DIR = Path(__file__).resolve().parent / 'static'
CLIENTS = web.AppKey('clients', set)
HTTP_STATUS = {'done': 200, 'refused': 200, 'rejected': 403, 'absent': 503, 'timeout': 504}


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


def make_app(backend: ConsoleBackend, *, display_hz: float = 30.0) -> web.Application:
    app = web.Application()
    period_s = 1.0 / display_hz
    clients: set[web.WebSocketResponse] = set()
    app[CLIENTS] = clients

    async def index(request: web.Request) -> web.StreamResponse:
        return web.FileResponse(STATIC_DIR / 'index.html',
                                headers={'Cache-Control': 'no-cache'})

    async def layout(request: web.Request) -> web.Response:
        return web.json_response(backend.layout())

    async def state(request: web.Request) -> web.Response:
        frame = backend.frame(ClientCursor())
        return web.json_response({'summary': frame['summary'],
                                  'availability': backend.availability()})

    async def action(request: web.Request) -> web.Response:
        try:
            body = await request.json()
        except (json.JSONDecodeError, UnicodeDecodeError):
            body = None
        if not isinstance(body, dict):
            return web.json_response(
                {'outcome': 'rejected', 'success': False,
                 'message': 'body must be a JSON object {"action": ..., "value": ...}'},
                status=400)
        reply = await backend.perform(body.get('action'), body.get('value'))
        return web.json_response(_reply_with_availability(reply, backend),
                                 status=HTTP_STATUS.get(reply.outcome, 200))

    async def websocket(request: web.Request) -> web.WebSocketResponse:
        ws = web.WebSocketResponse(heartbeat=10.0)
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
            reply = await backend.perform(message.get('action'), message.get('value'))
            body = _reply_with_availability(reply, backend)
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
                    decoded = json.loads(message.data)
                except json.JSONDecodeError:
                    decoded = None
                if not isinstance(decoded, dict) or decoded.get('op') != 'action':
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
    """Serve until ``stopped`` is set; ``on_ready(url)`` once the socket is bound."""
    runner = web.AppRunner(app, handle_signals=False)
    await runner.setup()
    site = web.TCPSite(runner, host, port)
    await site.start()
    bound = runner.addresses[0]
    url = f'http://{host if ":" not in host else f"[{host}]"}:{bound[1]}/'
    if on_ready is not None:
        on_ready(url)
    try:
        await stopped.wait()
    finally:
        await runner.cleanup()
