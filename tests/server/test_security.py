"""The server's doors: token, Host, Origin, static files only from the package, headers."""

from __future__ import annotations

import httpx
import pytest
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from .helpers import WAIT_S


def client() -> httpx.Client:
    return httpx.Client(timeout=WAIT_S, follow_redirects=False)


@pytest.mark.parametrize("path", ["/", "/static/index.html", "/static/app.js", "/ws",
                                  "/nothing"])
def test_a_request_without_the_token_gets_403(shared_server, path):
    with client() as http:
        assert http.get(shared_server.http(path)).status_code == 403
        assert http.get(shared_server.http(path + "?token=wrong")).status_code == 403
        wrong = {"cookie": f"lrp-token-{shared_server.port}=wrong"}
        assert http.get(shared_server.http(path), headers=wrong).status_code == 403


def test_the_token_in_the_url_becomes_a_cookie_then_the_page_loads(shared_server):
    with client() as http:
        first = http.get(shared_server.url)
        assert first.status_code == 303 and first.headers["location"] == "/"
        cookie = first.headers["set-cookie"]
        assert cookie.startswith(f"lrp-token-{shared_server.port}={shared_server.token};")
        assert "HttpOnly" in cookie and "SameSite=Strict" in cookie
        page = http.get(shared_server.http("/"),
                        headers={"cookie": f"lrp-token-{shared_server.port}={shared_server.token}"})
        assert page.status_code == 200 and "<html" in page.text
        policy = page.headers["content-security-policy"]
        assert "default-src 'self'" in policy and "script-src 'self';" in policy
        assert "frame-ancestors 'none'" in policy and "http" not in policy.split("connect-src")[0]
        assert page.headers["x-content-type-options"] == "nosniff"


@pytest.mark.parametrize("path", [
    "/static/../__init__.py", "/static/%2e%2e/__init__.py", "/static/..%2f__init__.py",
    "/static/%2e%2e%2f%2e%2e%2fcli/__init__.py", "/static//etc/passwd",
    "/static/%2fetc%2fpasswd", "/static/..\\__init__.py", "/static/./../../../pyproject.toml",
    "/static/", "/static/nothing.js", "/../../etc/passwd",
])
def test_traversal_paths_get_404(shared_server, path):
    cookies = {f"lrp-token-{shared_server.port}": shared_server.token}
    with httpx.Client(timeout=WAIT_S, cookies=cookies) as http:
        response = http.get(shared_server.http(path))
        assert response.status_code == 404, (path, response.status_code)
        assert "import" not in response.text and "root:" not in response.text


def test_a_foreign_host_header_is_refused(shared_server):
    with client() as http:
        evil = {"host": f"evil.example:{shared_server.port}"}
        assert http.get(shared_server.url, headers=evil).status_code == 403


@pytest.mark.parametrize("origin", ["http://evil.example", "http://127.0.0.1:1",
                                    "null", "https://127.0.0.1"])
def test_a_websocket_from_a_foreign_origin_is_refused(shared_server, origin):
    with pytest.raises(InvalidStatus) as refused:
        url = f"ws://127.0.0.1:{shared_server.port}/ws?token={shared_server.token}"
        with connect(url, origin=origin, open_timeout=WAIT_S):
            pass
    assert refused.value.response.status_code == 403


def test_a_websocket_without_the_token_or_origin_is_refused(shared_server):
    with pytest.raises(InvalidStatus) as refused:
        with connect(f"ws://127.0.0.1:{shared_server.port}/ws", origin=shared_server.origin,
                     open_timeout=WAIT_S):
            pass
    assert refused.value.response.status_code == 403
    with pytest.raises(InvalidStatus):
        with connect(f"ws://127.0.0.1:{shared_server.port}/ws?token={shared_server.token}",
                     open_timeout=WAIT_S):
            pass
    page = shared_server.page()  # with both it works
    assert page.hello["protocol"] == 1
    page.close()
