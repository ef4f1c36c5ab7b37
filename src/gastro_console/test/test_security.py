"""The pure security core: Host and Origin allow-lists, the token, JSON limits, confirmations."""

from __future__ import annotations

import json

import pytest

from gastro_console.security import (
    MAX_BODY_BYTES,
    MAX_JSON_DEPTH,
    AccessPolicy,
    AccessRefused,
    BadJson,
    ConfirmationBook,
    OriginError,
    is_json_content_type,
    is_loopback_host,
    json_too_deep,
    normalize_origin,
    parse_json_object,
)

TOKEN = 'a' * 43


def refused(call, *args) -> int:
    with pytest.raises(AccessRefused) as caught:
        call(*args)
    return caught.value.status


def test_host_must_name_the_served_address():
    policy = AccessPolicy.create(token=TOKEN)
    for host in ('127.0.0.1:8080', 'localhost:8080', 'LOCALHOST:8080', '[::1]:8080'):
        assert policy.check_host(host, '127.0.0.1', 8080)
    for host in ('evil.example:8080', 'evil.example', '127.0.0.1:8081', '127.0.0.1',
                 '127.0.0.1:8080@evil', '', '127.0.0.1:80x', 'localhost.evil.example:8080'):
        assert refused(policy.check_host, host, '127.0.0.1', 8080) == 403, host
    assert refused(policy.check_host, None, '127.0.0.1', 8080) == 403
    # beyond loopback: the address it arrived on and the machine's own names, not 'localhost'
    wide = AccessPolicy.create(token=TOKEN, hostnames=('RigBoard',), token_for_reads=True)
    assert wide.check_host('192.0.2.7:8080', '192.0.2.7', 8080) == '192.0.2.7:8080'
    assert wide.check_host('rigboard:8080', '192.0.2.7', 8080) == 'rigboard:8080'
    assert refused(wide.check_host, 'localhost:8080', '192.0.2.7', 8080) == 403
    # bound to '::', an IPv4 client arrives on a mapped address
    assert policy.check_host('127.0.0.1:8080', '::ffff:127.0.0.1', 8080) == '127.0.0.1:8080'
    assert policy.check_host('localhost:8080', '::ffff:127.0.0.1', 8080) == 'localhost:8080'


def test_origin_must_be_the_console_or_an_allowed_one():
    policy = AccessPolicy.create(token=TOKEN, allowed_origins=['https://Proxy.Lab:443'])
    policy.check_origin('http://127.0.0.1:8080', '127.0.0.1:8080')
    policy.check_origin('https://proxy.lab', '127.0.0.1:8080')
    policy.check_origin(None, '127.0.0.1:8080')       # not a page's script: the token decides
    for origin in ('http://evil.example', 'http://127.0.0.1:8081', 'https://127.0.0.1:8080',
                   'null', 'file://', 'http://localhost:8080', ''):
        assert refused(policy.check_origin, origin, '127.0.0.1:8080') == 403, origin
    # an allowed origin's host may be named as Host (the proxy forwards it)
    assert policy.check_host('proxy.lab:443', '127.0.0.1', 8080) == 'proxy.lab:443'


def test_allowed_origins_must_be_bare_origins():
    assert normalize_origin('HTTP://Lab-PC') == 'http://lab-pc:80'
    assert normalize_origin('http://[::1]:9000') == 'http://[::1]:9000'
    for bad in ('lab-pc:8080', 'ftp://lab-pc', 'http://lab-pc/path', 'http://u@lab-pc',
                'http://lab-pc:99999', 'http://'):
        with pytest.raises(OriginError):
            AccessPolicy.create(token=TOKEN, allowed_origins=[bad])


def test_token_is_fresh_per_start_and_compared_whole():
    first, second = AccessPolicy.create(), AccessPolicy.create()
    assert first.token != second.token and len(first.token) >= 43
    assert first.token_matches(first.token)
    for wrong in (second.token, first.token[:-1], first.token + 'x', '', None, 7, 'ä'):
        assert not first.token_matches(wrong)
    assert refused(first.check_token, None) == 401
    assert refused(first.check_token, '') == 401
    assert refused(first.check_token, second.token) == 403
    first.check_token(first.token)


def test_only_application_json_is_an_action():
    assert is_json_content_type('application/json')
    assert is_json_content_type('Application/JSON; charset=utf-8')
    for content_type in (None, '', 'text/plain', 'application/x-www-form-urlencoded',
                         'multipart/form-data; boundary=x', 'application/json-seq',
                         'text/plain; application/json'):
        assert not is_json_content_type(content_type), content_type


def test_loopback_hosts():
    for host in ('127.0.0.1', '127.1.2.3', '::1', '[::1]', 'localhost'):
        assert is_loopback_host(host)
    for host in ('0.0.0.0', '::', '192.0.2.7', 'rigboard'):
        assert not is_loopback_host(host)


def test_deep_and_large_json_are_400_before_json_parses():
    deep = '{"a": ' + '[' * 100_000 + ']' * 100_000 + '}'
    # even with no size limit, the depth scan refuses it (json would raise RecursionError)
    with pytest.raises(BadJson, match='deeper than') as caught:
        parse_json_object(deep, max_bytes=10**7)
    assert caught.value.status == 400
    with pytest.raises(BadJson, match='larger than') as caught:
        parse_json_object(deep)
    assert caught.value.status == 400
    # brackets inside strings are text, escaped quotes do not end a string
    text = json.dumps({'action': 'x', 'note': '[[[[' * 100 + '\\"]]' + '{' * 100})
    assert parse_json_object(text)['action'] == 'x'
    assert not json_too_deep(text, MAX_JSON_DEPTH)
    nested = '[' * MAX_JSON_DEPTH + ']' * MAX_JSON_DEPTH
    assert not json_too_deep(nested, MAX_JSON_DEPTH)
    assert json_too_deep('[' + nested + ']', MAX_JSON_DEPTH)
    for bad, fragment in ((b'\xff', 'UTF-8'), (b'[1]', 'JSON object'), (b'{', 'not JSON'),
                          (b'x' * (MAX_BODY_BYTES + 1), 'larger than')):
        with pytest.raises(BadJson, match=fragment):
            parse_json_object(bad)


def test_a_confirmation_is_single_use_for_its_action_and_expires():
    book = ConfirmationBook(ttl_s=10.0, capacity=3)
    nonce = book.issue('estop_release', now_s=100.0)
    assert not book.redeem('estop', nonce, now_s=101.0)          # another action: spent
    assert not book.redeem('estop_release', nonce, now_s=101.0)
    nonce = book.issue('estop_release', now_s=100.0)
    assert book.redeem('estop_release', nonce, now_s=109.9)
    assert not book.redeem('estop_release', nonce, now_s=109.9)  # used once
    late = book.issue('estop_release', now_s=100.0)
    assert not book.redeem('estop_release', late, now_s=110.0)   # expired
    old = book.issue('estop_release', now_s=200.0)
    newer = [book.issue('estop_release', now_s=200.0) for _ in range(3)]
    assert not book.redeem('estop_release', old, now_s=200.0)    # pushed out (capacity 3)
    assert all(book.redeem('estop_release', n, now_s=200.0) for n in newer)
    assert not book.redeem('estop_release', None, now_s=200.0)
    with pytest.raises(ValueError):
        ConfirmationBook(ttl_s=0.0)
