"""The served explorer answers only to its own names (docs/explorer.md,
"Who may use it"): requests as a DNS-rebinding page sends them (the Host
and the Origin of another site, to 127.0.0.1) get 403 and no session
token, on every path and for the websocket; the served names get the page
and the websocket. Plain HTTP and tornado's websocket client against the
explorer on a free local port; the allow-list's rules on their own."""

from __future__ import annotations

import asyncio
import http.client
import json
import logging
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time

import pytest

pytest.importorskip("panel")
pytest.importorskip("pint")

from tornado.httpclient import HTTPClientError, HTTPRequest  # noqa: E402
from tornado.websocket import websocket_connect  # noqa: E402

from islider_rs.explorer.hosts import Allowed  # noqa: E402

ATTACKER = "attacker.example"
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
# a Bokeh session token is a JSON web token: base64 of '{"session_id": ...'
JWT = re.compile(r"eyJ[A-Za-z0-9_-]{10,}")


@pytest.fixture(scope="module")
def port():
    """The explorer on a free local port (listening when serve returns)."""
    from islider_rs.explorer import serve

    served = serve(show=False, threaded=True)
    try:
        yield int(served.url.rstrip("/").rsplit(":", 1)[1])
    finally:
        served.stop()
        served.join(timeout=10)
    assert not served.is_alive()


def _request(port: int, host: str, path: str = "/", method: str = "GET", origin=None):
    """(status, body) of ``method path`` sent to 127.0.0.1:``port`` with the
    headers ``Host: host`` (and ``Origin: origin``), as a page whose name
    resolves to 127.0.0.1 sends it."""
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=30)
    try:
        conn.putrequest(method, path, skip_host=True)
        conn.putheader("Host", host)
        if origin is not None:
            conn.putheader("Origin", origin)
        conn.putheader("Content-Length", "0")
        conn.endheaders()
        response = conn.getresponse()
        return response.status, response.read().decode("utf-8", "replace")
    finally:
        conn.close()


@pytest.fixture(scope="module")
def token(port):
    """A session's token, from the page served to 127.0.0.1:port (200)."""
    status, body = _request(port, f"127.0.0.1:{port}")
    assert status == 200
    found = re.search(r'"token":\s*"([^"]+)"', body)
    assert found is not None, "the page carries its session's token"
    assert JWT.fullmatch(found.group(1))
    return found.group(1)


def _other_hosts(port):
    return [
        f"{ATTACKER}:{port}",  # the rebinding page: its own name, the explorer's port
        ATTACKER,
        f"localhost.{ATTACKER}:{port}",  # the served names as a prefix ...
        f"{ATTACKER}.localhost:{port}",  # ... and as a suffix
        f"127.0.0.1.{ATTACKER}:{port}",
        f"127.0.0.1:{port + 1 if port < 65535 else port - 1}",  # another port
        "",
    ]


@pytest.mark.parametrize("path", ["/", "/ws", "/autoload.js", "/favicon.ico", "/static/x.js"])
def test_a_request_for_another_host_gets_403_and_no_token(port, path):
    # a malformed Host tornado refuses itself (400)
    for host in [*_other_hosts(port), f"localhost:{port}@{ATTACKER}"]:
        for method in ("GET", "POST", "HEAD"):
            status, body = _request(port, host, path, method)
            assert status == (400 if "@" in host else 403), (host, path, method)
            assert "token" not in body and not JWT.search(body), (host, path, method)
            assert "session" not in body


def test_a_request_from_a_page_of_another_site_gets_403(port):
    for origin in (f"http://{ATTACKER}:{port}", f"http://{ATTACKER}", "null", "file://"):
        status, body = _request(port, f"127.0.0.1:{port}", "/", origin=origin)
        assert status == 403, origin
        assert not JWT.search(body)


def test_the_served_names_get_their_page(port, token):
    # the page and its token: the token fixture (Host 127.0.0.1:port, 200); the
    # other served name, and an Origin equal to the Host or another served name
    for host, origin in (
        (f"localhost:{port}", None),
        (f"LOCALHOST:{port}", f"http://localhost:{port}"),
        (f"127.0.0.1:{port}", f"http://localhost:{port}"),
    ):
        status, _ = _request(port, host, "/favicon.ico", origin=origin)
        assert status == 200, (host, origin)


async def _handshake(port: int, token: str, host: str, origin: str):
    """The first message of a websocket to the explorer opened with the
    headers ``Host`` and ``Origin`` (a refused handshake raises)."""
    request = HTTPRequest(
        f"ws://127.0.0.1:{port}/ws", headers={"Host": host, "Origin": origin}, request_timeout=30
    )
    conn = await websocket_connect(request, subprotocols=["bokeh", token])
    try:
        return await asyncio.wait_for(conn.read_message(), 30)
    finally:
        conn.close()
        while await asyncio.wait_for(conn.read_message(), 30) is not None:
            pass  # until the server has closed it too (read_message gives None)


@pytest.mark.parametrize(
    "host, origin",
    [
        ("{a}:{p}", "http://{a}:{p}"),  # the rebinding page: Origin equals Host
        ("127.0.0.1:{p}", "http://{a}:{p}"),  # another site's page
        ("{a}:{p}", "http://127.0.0.1:{p}"),
        ("localhost:{p}", "http://localhost.{a}:{p}"),
    ],
    ids=["rebinding", "another-origin", "another-host", "a-served-name-as-prefix"],
)
def test_a_websocket_from_another_site_is_refused(port, token, host, origin):
    host, origin = (s.format(a=ATTACKER, p=port) for s in (host, origin))
    with pytest.raises(HTTPClientError) as refused:
        asyncio.run(_handshake(port, token, host, origin))
    assert refused.value.code == 403


@pytest.mark.parametrize(
    "host, origin",
    [("127.0.0.1:{p}", "http://127.0.0.1:{p}"), ("127.0.0.1:{p}", "http://localhost:{p}")],
    ids=["same", "the-other-served-name"],
)
def test_a_websocket_from_the_served_page_is_accepted(port, token, host, origin):
    host, origin = (s.format(p=port) for s in (host, origin))
    message = asyncio.run(_handshake(port, token, host, origin))
    assert message is not None and json.loads(message)["msgtype"] == "ACK"


# what the page's scripts do: ask for / and open the websocket, here or at `base`
_SCRIPT = """async ([base, token]) => {
  base = base || location.origin;
  let status = 'unreadable', found = null, jwt = false;
  try {  // a cross-origin fetch without CORS headers rejects: the page cannot read it
    const r = await fetch(base + '/');
    const text = await r.text();
    status = r.status;
    found = text.match(/"token":\\s*"([^"]+)"/);
    jwt = /eyJ[A-Za-z0-9_-]{10,}/.test(text);
  } catch (e) {}
  const ws = await new Promise((resolve) => {
    const s = new WebSocket(base.replace('http', 'ws') + '/ws', ['bokeh', token || found[1]]);
    s.onmessage = (e) => { s.close(); resolve(JSON.parse(e.data).msgtype); };
    s.onerror = () => resolve('refused');
  });
  return {status, token: found !== null || jwt, ws};
}"""


# Chromium's Private Network Access would stop the page's requests itself (a
# page of no known address asking for loopback); Firefox and Safari have no
# such block, and the server must refuse them alone: the test turns it off
NO_PNA = (
    "--disable-features=BlockInsecurePrivateNetworkRequests,PrivateNetworkAccessSendPreflights,"
    "PrivateNetworkAccessRespectPreflightResults,LocalNetworkAccessChecks"
)


class _Refusals(logging.Handler):
    def __init__(self):
        super().__init__(logging.WARNING)
        self.messages: list[str] = []

    def emit(self, record):
        self.messages.append(record.getMessage())


@pytest.mark.skipif(CHROMIUM is None, reason="needs chromium (apt-get install chromium)")
def test_in_a_browser_a_rebound_page_is_refused(port, token):
    """Chromium with attacker.example resolving to 127.0.0.1: the attacker's
    page (served before the rebinding, here by Playwright), now same-origin
    with the explorer's port, fetches / and opens the websocket: 403 and
    refused, by the server (its log says so); its websocket to 127.0.0.1
    is refused too. The same script from the explorer's own page gets the
    page, a token and Bokeh's ACK."""
    from playwright.sync_api import sync_playwright

    refusals = _Refusals()
    guard = logging.getLogger("islider_rs.explorer.hosts")
    guard.addHandler(refusals)
    own = f"http://127.0.0.1:{port}"
    evil = f"http://{ATTACKER}:{port}"
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(
                executable_path=CHROMIUM,
                args=["--no-sandbox", f"--host-resolver-rules=MAP {ATTACKER} 127.0.0.1", NO_PNA],
            )
            try:
                page = browser.new_page()
                page.route(
                    f"{evil}/page.html",
                    lambda route: route.fulfill(
                        status=200, content_type="text/html", body="<p>another site</p>"
                    ),
                )
                page.goto(f"{evil}/page.html")
                rebound = page.evaluate(_SCRIPT, ["", token])
                cross = page.evaluate(_SCRIPT, [own, token])
                navigated = page.goto(f"{evil}/")
                assert navigated is not None
                status, text = navigated.status, navigated.text()
                page.goto(f"{own}/no-such-page")  # a page of the explorer's origin (404)
                served = page.evaluate(_SCRIPT, ["", None])
            finally:
                browser.close()
    finally:
        guard.removeHandler(refusals)
    assert rebound == {"status": 403, "token": False, "ws": "refused"}
    assert status == 403 and "token" not in text and not JWT.search(text)
    # the page cannot read the explorer's page at 127.0.0.1 (no CORS), and its
    # websocket there is refused
    assert cross == {"status": "unreadable", "token": False, "ws": "refused"}
    assert served == {"status": 200, "token": True, "ws": "ACK"}
    logged = "\n".join(refusals.messages)
    for line in (
        f"refused GET / for Host '{ATTACKER}:{port}'",
        f"refused GET /ws for Host '{ATTACKER}:{port}', Origin '{evil}'",
        f"refused GET /ws for Host '127.0.0.1:{port}', Origin '{evil}'",
    ):
        assert line in logged, line


def test_islider_explore_refuses_another_host_and_stops_on_ctrl_c():
    """The command's own server (serve in the main thread, as a user runs
    it): another Host gets 403, 127.0.0.1 the page; Ctrl-C ends it, 0."""
    from islider_rs.explorer import free_port

    port = free_port()
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    cmd = [sys.executable, "-m", "islider_rs.cli", "explore", "--port", str(port), "--no-browser"]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        end = time.monotonic() + 60
        while True:  # until it listens
            try:
                socket.create_connection(("127.0.0.1", port), timeout=1).close()
                break
            except OSError:
                assert time.monotonic() < end, "islider explore did not listen within 60 s"
            try:
                proc.wait(0.05)  # the pause between tries; returns early if it exited
            except subprocess.TimeoutExpired:
                continue
            pytest.fail(f"islider explore exited: {proc.communicate()}")
        status, body = _request(port, f"{ATTACKER}:{port}")
        assert status == 403 and not JWT.search(body)
        assert _request(port, f"127.0.0.1:{port}", "/favicon.ico")[0] == 200
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, err
    assert out.startswith(f"islider explorer on http://127.0.0.1:{port}/")
    assert f"refused GET / for Host '{ATTACKER}:{port}'" in err


# --- the allow-list's rules ---------------------------------------------------------------


def test_the_allow_list_is_the_served_names_at_the_port():
    a = Allowed("127.0.0.1", 5006)
    assert a.host("localhost:5006") and a.host("127.0.0.1:5006") and a.host("LocalHost:5006")
    for host in ("localhost:5007", "localhost", "192.168.1.5:5006", "[::1]:5006", None, ""):
        assert not a.host(host), host
    assert Allowed("127.0.0.1", 80).host("localhost")  # no port in Host: 80
    b = Allowed("192.168.1.5", 5006)
    assert b.host("192.168.1.5:5006") and not b.host("192.168.1.6:5006")
    v6 = Allowed("::1", 5006)
    assert v6.host("[::1]:5006") and not v6.host("[::2]:5006")
    assert "[::1]:5006" in v6.origins()


def test_bound_to_every_interface_any_address_but_no_other_name():
    a = Allowed("0.0.0.0", 5006)
    for host in ("192.168.1.5:5006", "10.0.0.7:5006", "[fe80::1]:5006", "localhost:5006"):
        assert a.host(host), host
    for host in ("192.168.1.5:5007", f"{ATTACKER}:5006", "0x7f000001:5006", "2130706433:5006"):
        assert not a.host(host), host


def test_allow_hosts_adds_names_at_the_port_or_their_own():
    a = Allowed("127.0.0.1", 5006, ["box.lan", "proxy.example:8443"])
    assert a.host("box.lan:5006") and not a.host("box.lan:8443")
    assert a.host("proxy.example:8443") and not a.host("proxy.example:5006")
    assert a.origin("http://box.lan:5006", "localhost:5006")
    for bad in ("a:b:c", "*", "*.lan", "", "box.lan:99999"):
        with pytest.raises(ValueError, match=r"^allow_hosts: .* is not a host name nor name:port"):
            Allowed("127.0.0.1", 5006, [bad])


def test_an_origin_is_the_requests_host_or_a_served_name():
    a = Allowed("127.0.0.1", 5006)
    host = "127.0.0.1:5006"
    assert a.origin(None, host)
    assert a.origin("http://127.0.0.1:5006", host) and a.origin("http://localhost:5006", host)
    for origin in (
        f"http://{ATTACKER}:5006",
        "http://127.0.0.1:5007",
        "null",
        "file://",
        "ws://127.0.0.1:5006",
        "http://user@127.0.0.1:5006",
        "http://[::1",
    ):
        assert not a.origin(origin, host), origin
    # bound to every interface: the address the page was served from
    b = Allowed("0.0.0.0", 5006)
    assert b.origin("http://192.168.1.5:5006", "192.168.1.5:5006")
    assert not b.origin("http://192.168.1.6:5006", "192.168.1.5:5006")


def test_cli_explore_refuses_a_bad_allow_host_in_one_line(capsys):
    from islider_rs.cli import main

    assert main(["explore", "--allow-host", "a:b:c", "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("islider: error: argument --allow-host: 'a:b:c'") and err.count("\n") == 1


def test_serve_refuses_bad_allow_hosts_before_serving():
    from islider_rs.explorer import serve

    with pytest.raises(TypeError, match=r"^allow_hosts='box.lan' must be a list of host names"):
        serve(show=False, threaded=True, allow_hosts="box.lan")
    with pytest.raises(ValueError, match=r"^allow_hosts: 'a:b:c' is not a host name"):
        serve(show=False, threaded=True, allow_hosts=["a:b:c"])
