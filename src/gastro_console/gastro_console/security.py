"""Who may read the console and who may act through it (pure: no rclpy, no aiohttp).

A browser lets any page it shows send a form or a ``fetch`` to ``http://127.0.0.1:8080`` and
open a WebSocket to it; binding to loopback does not stop that, since the attacking page runs in
the operator's own browser. What stops it here:

* **Host** (:meth:`AccessPolicy.check_host`): the request must name an address this console
  serves (the socket's own address, the loopback names when the socket is loopback, the
  machine's own host names) or one of the ``allowed_origins``. A page that rebinds its own DNS
  name to 127.0.0.1 still sends its own name: refused.
* **Origin** (:meth:`AccessPolicy.check_origin`): a browser names the page a request comes from;
  it must be the console's own origin (``http://`` + the checked Host) or an allowed origin. A
  request with no Origin is not from a page's script (curl, a Python client); it still needs
  the token to act.
* **Token** (:meth:`AccessPolicy.token_matches`): one per start, served inside the console page
  (a foreign page cannot read another origin's response) and sent back with every action in a
  header or the message, never in a cookie alone (a cookie is also sent to other ports of the
  same host, so it proves nothing about the page). Compared in constant time.
* **JSON** (:func:`parse_json_object`): a size cap and a nesting-depth scan before ``json`` is
  asked to parse, so a deep or huge body is a 400 with a sentence, not a RecursionError.
* **Second step** (:class:`ConfirmationBook`): an action that needs one is first answered with a
  short-lived, single-use nonce that the second request must echo.

Time is passed in (``now_s``, any monotonic clock): the shells use a monotonic clock, not the
node's, since a paused sim clock must not keep a confirmation alive.
"""

from __future__ import annotations

import hmac
import ipaddress
import json
import secrets
from collections.abc import Iterable
from dataclasses import dataclass, field
from urllib.parse import urlsplit

__all__ = [
    'AccessPolicy', 'AccessRefused', 'BadJson', 'CONFIRM_TTL_S', 'ConfirmationBook',
    'DEFAULT_PORTS', 'MAX_BODY_BYTES', 'MAX_JSON_DEPTH', 'OriginError', 'TOKEN_HEADER',
    'TOKEN_QUERY', 'authority', 'is_json_content_type', 'operator_address',
    'is_loopback_host', 'json_too_deep', 'new_token', 'normalize_origin', 'parse_json_object',
]

#: an action is a few dozen bytes; 64 KiB is generous and keeps a flood cheap
MAX_BODY_BYTES = 64 * 1024
#: an action is one level deep; 32 leaves room and stays far below Python's recursion limit
MAX_JSON_DEPTH = 32
#: how long a second step may take: long enough to read a dialog, short enough that a nonce
#: left behind is worthless by the time anything else could find it
CONFIRM_TTL_S = 10.0
#: where a client presents the token: a header (HTTP actions) or the query (page, WebSocket)
TOKEN_HEADER = 'X-Gastro-Token'
TOKEN_QUERY = 'token'
DEFAULT_PORTS = {'http': 80, 'https': 443, 'ws': 80, 'wss': 443}
LOOPBACK_NAMES = ('localhost', '127.0.0.1', '[::1]')


class AccessRefused(Exception):
    """A request is refused before anything runs; ``status`` is its HTTP status."""

    def __init__(self, status: int, message: str) -> None:
        super().__init__(message)
        self.status = status


class BadJson(AccessRefused):
    """A body is not a small, shallow JSON object (400)."""


class OriginError(ValueError):
    """An entry of ``allowed_origins`` is not an origin (``scheme://host[:port]``)."""


def new_token() -> str:
    """A fresh per-start token (256 random bits, URL-safe)."""
    return secrets.token_urlsafe(32)


def authority(host: str, port: int) -> str:
    """``host:port`` as a Host header carries it (IPv6 in brackets), lower case."""
    host = host.lower()
    if ':' in host and not host.startswith('['):
        host = f'[{host}]'
    return f'{host}:{port}'


def _host_header_authority(host_header: str, default_port: int = 80) -> str | None:
    """A Host header as ``host:port`` (the scheme's default port added), or None if malformed."""
    value = host_header.strip().lower()
    if not value or any(c in value for c in '/?#@ \t'):
        return None
    if value.startswith('['):
        end = value.find(']')
        if end < 0:
            return None
        name, rest = value[:end + 1], value[end + 1:]
    else:
        name, colon, port_text = value.partition(':')
        rest = colon + port_text
    if not name:
        return None
    if not rest:
        return f'{name}:{default_port}'
    if not rest.startswith(':') or not rest[1:].isdigit():
        return None
    return f'{name}:{int(rest[1:])}'


def normalize_origin(origin: str) -> str:
    """``scheme://host:port`` (lower case, default port made explicit); :class:`OriginError`
    if ``origin`` is not a bare origin."""
    try:
        parts = urlsplit(origin.strip())
        port = parts.port
    except ValueError as exc:
        raise OriginError(f'{origin!r} is not an origin ({exc})') from None
    scheme = parts.scheme.lower()
    if scheme not in ('http', 'https') or not parts.hostname:
        raise OriginError(f'{origin!r} is not an origin: expected http://host[:port] or '
                          'https://host[:port]')
    if parts.path not in ('', '/') or parts.query or parts.fragment or parts.username:
        raise OriginError(f'{origin!r} is not an origin: no path, query or user part')
    return f'{scheme}://{authority(parts.hostname, port or DEFAULT_PORTS[scheme])}'


def _unmapped(ip: str) -> str:
    """An IPv4-mapped IPv6 address (``::ffff:127.0.0.1``, a socket bound to ``::``) as IPv4."""
    try:
        address = ipaddress.ip_address(ip)
    except ValueError:
        return ip
    mapped = getattr(address, 'ipv4_mapped', None)
    return str(mapped) if mapped is not None else ip


def is_loopback_host(host: str) -> bool:
    """True when binding ``host`` serves this machine only (127.0.0.0/8, ::1, 'localhost')."""
    if host.lower() == 'localhost':
        return True
    try:
        return ipaddress.ip_address(host.strip('[]')).is_loopback
    except ValueError:
        return False


def operator_address(bind_host: str, machine_name: str) -> str:
    """The address an operator opens for a server bound to ``bind_host``: the machine's name
    for a wildcard bind (0.0.0.0 or ::, not an address to open), IPv6 in brackets."""
    host = machine_name if bind_host in ('0.0.0.0', '::', '') else bind_host
    return f'[{host}]' if ':' in host and not host.startswith('[') else host


def is_json_content_type(content_type: str | None) -> bool:
    """``application/json`` (parameters such as ``charset`` allowed): what no form and no
    preflight-free ``fetch`` can send."""
    if not content_type:
        return False
    return content_type.split(';', 1)[0].strip().lower() == 'application/json'


@dataclass(frozen=True)
class AccessPolicy:
    """What one console accepts; ``token`` is this start's, ``hostnames`` the machine's own."""

    token: str
    #: origins (normalized) allowed besides the console's own; their hosts are allowed as Host
    allowed_origins: frozenset[str] = frozenset()
    #: names this machine goes by (``socket.gethostname()``, its FQDN), any port served
    hostnames: tuple[str, ...] = ()
    #: listening beyond loopback: reading (page, state, WebSocket) needs the token too
    token_for_reads: bool = False

    @classmethod
    def create(cls, *, token: str | None = None, allowed_origins: Iterable[str] = (),
               hostnames: Iterable[str] = (), token_for_reads: bool = False) -> AccessPolicy:
        """A policy with a new token unless one is given; :class:`OriginError` names a bad
        entry of ``allowed_origins``."""
        return cls(token=token or new_token(),
                   allowed_origins=frozenset(normalize_origin(o) for o in allowed_origins),
                   hostnames=tuple(h.lower() for h in hostnames if h),
                   token_for_reads=token_for_reads)

    def served_authorities(self, local_ip: str, local_port: int) -> frozenset[str]:
        """Every ``host:port`` a request arriving on ``local_ip:local_port`` may name."""
        local_ip = _unmapped(local_ip)
        names = {authority(local_ip, local_port)}
        if is_loopback_host(local_ip):
            names.update(f'{n}:{local_port}' for n in LOOPBACK_NAMES)
        names.update(authority(h, local_port) for h in self.hostnames)
        names.update(o.split('://', 1)[1] for o in self.allowed_origins)
        return frozenset(names)

    def check_host(self, host_header: str | None, local_ip: str, local_port: int) -> str:
        """The request's authority (``host:port``) if it names this console, else
        :class:`AccessRefused` (403)."""
        if not host_header:
            raise AccessRefused(403, 'request has no Host header')
        named = _host_header_authority(host_header)
        if named is None or named not in self.served_authorities(local_ip, local_port):
            raise AccessRefused(403, f'Host {host_header!r} is not an address this console '
                                'serves (add its origin to allowed_origins if it is)')
        return named

    def check_origin(self, origin: str | None, checked_authority: str) -> None:
        """Refuse (403) an Origin other than the console's own or an allowed one; no Origin
        (not a page's script) passes."""
        if origin is None:
            return
        try:
            normalized = normalize_origin(origin)
        except OriginError:
            raise AccessRefused(403, f'Origin {origin!r} is not allowed') from None
        if normalized == f'http://{checked_authority}' or normalized in self.allowed_origins:
            return
        raise AccessRefused(403, f'Origin {origin!r} is not allowed (only the console\'s own '
                            'page and allowed_origins may use it)')

    def token_matches(self, presented: object) -> bool:
        """Constant-time comparison with this start's token."""
        if not isinstance(presented, str) or not presented:
            return False
        return hmac.compare_digest(presented.encode('utf-8', 'surrogatepass'),
                                   self.token.encode('utf-8'))

    def check_token(self, presented: object) -> None:
        """401 when no token came, 403 when a wrong one did."""
        if presented is None or presented == '':
            raise AccessRefused(401, 'this request needs the console token (the console page '
                                'sends it; see the start-up line)')
        if not self.token_matches(presented):
            raise AccessRefused(403, 'wrong console token (it changes at every start: reload '
                                'the page)')


def json_too_deep(text: str, max_depth: int) -> bool:
    """True when ``text`` nests arrays/objects deeper than ``max_depth`` (brackets inside
    strings do not count). Linear, no recursion, stops at the first excess."""
    depth = 0
    in_string = False
    escaped = False
    for char in text:
        if in_string:
            if escaped:
                escaped = False
            elif char == '\\':
                escaped = True
            elif char == '"':
                in_string = False
        elif char == '"':
            in_string = True
        elif char in '[{':
            depth += 1
            if depth > max_depth:
                return True
        elif char in ']}':
            depth -= 1
    return False


def parse_json_object(raw: bytes | str, *, max_bytes: int = MAX_BODY_BYTES,
                      max_depth: int = MAX_JSON_DEPTH) -> dict[str, object]:
    """``raw`` as a JSON object, or :class:`BadJson` (400) saying why not."""
    size = len(raw.encode('utf-8') if isinstance(raw, str) else raw)
    if size > max_bytes:
        raise BadJson(400, f'body of {size} bytes is larger than the {max_bytes} allowed')
    try:
        text = raw if isinstance(raw, str) else raw.decode('utf-8')
    except UnicodeDecodeError:
        raise BadJson(400, 'body is not UTF-8 text') from None
    if json_too_deep(text, max_depth):
        raise BadJson(400, f'JSON nested deeper than {max_depth} levels')
    try:
        value = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as exc:
        raise BadJson(400, f'body is not JSON ({exc.__class__.__name__})') from None
    if not isinstance(value, dict):
        raise BadJson(400, 'body must be a JSON object {"action": ..., "value": ...}')
    return value


@dataclass
class ConfirmationBook:
    """Single-use nonces for actions that need a second, deliberate request.

    :meth:`issue` hands out a nonce for one action, valid ``ttl_s``; :meth:`redeem` accepts it
    once, for that action, before it expires. At most ``capacity`` are outstanding (the oldest
    is forgotten first), so asking repeatedly cannot grow memory.
    """

    ttl_s: float = CONFIRM_TTL_S
    capacity: int = 16
    _pending: dict[str, tuple[str, float]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.ttl_s > 0.0 or self.capacity < 1:
            raise ValueError(f'ConfirmationBook: ttl_s must be > 0 and capacity >= 1, got '
                             f'{self.ttl_s!r}, {self.capacity!r}')

    def issue(self, action_id: str, now_s: float) -> str:
        self._forget_expired(now_s)
        while len(self._pending) >= self.capacity:
            self._pending.pop(next(iter(self._pending)))
        nonce = secrets.token_urlsafe(16)
        self._pending[nonce] = (action_id, now_s + self.ttl_s)
        return nonce

    def redeem(self, action_id: str, nonce: object, now_s: float) -> bool:
        """True once for a live nonce issued for ``action_id``; it is spent either way."""
        self._forget_expired(now_s)
        if not isinstance(nonce, str):
            return False
        for known in list(self._pending):
            if hmac.compare_digest(known.encode(), nonce.encode('utf-8', 'surrogatepass')):
                issued_for, _ = self._pending.pop(known)
                return issued_for == action_id
        return False

    def _forget_expired(self, now_s: float) -> None:
        for nonce, (_, expires_s) in list(self._pending.items()):
            if now_s >= expires_s:
                del self._pending[nonce]
