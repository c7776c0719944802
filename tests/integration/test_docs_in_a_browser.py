"""The documentation pages (DEMISURV_DOCS=true) in a real browser, served by a real gateway:
they render the API from this gateway's OpenAPI document, under the gateway's
Content-Security-Policy, without a request to another host (skipped where there is no
Chromium, see tests/integration/browser.py)."""

import re

import pytest

from tests.integration.conftest import DEMISURV, free_port, http_ok, spawn, wait_until


@pytest.fixture(scope="module")
def docs_gateway(stack, tmp_path_factory):
    logdir = tmp_path_factory.mktemp("docs")
    port = free_port()
    api = spawn("api-docs", [DEMISURV, "api", "--port", str(port)],
                stack.env | {"DEMISURV_DOCS": "true"}, logdir)
    base = f"http://127.0.0.1:{port}"
    try:
        wait_until(lambda: http_ok(f"{base}/healthz"), 60, "gateway up", [api])
        yield base
    finally:
        api.stop()


@pytest.mark.parametrize("page, rendered", [
    ("/docs", 'class="opblock-summary-path"'),  # Swagger UI lists the operations
    ("/redoc", "/v1/mission-budgets"),           # ReDoc lists the paths
])
def test_the_documentation_renders_the_api_in_a_browser_loading_nothing_elsewhere(
        chromium, docs_gateway, tmp_path, page, rendered):
    # --host-resolver-rules: any host but this gateway's fails to resolve, so a page that
    # needed a CDN would render nothing
    out = chromium.run(tmp_path / "profile", "--enable-logging=stderr", "--v=0",
                   "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
                   "--virtual-time-budget=15000", "--dump-dom", f"{docs_gateway}{page}")
    assert out.returncode == 0, out.stderr
    assert rendered in out.stdout
    # the policy lets the page's own scripts, styles and workers run; what it refuses is only
    # what would come from another host (ReDoc's bundle links a logo on its vendor's CDN)
    refused = [line for line in out.stderr.splitlines() if "Content Security Policy" in line]
    assert [line for line in refused if not re.search(r"'https?://(?!127\.0\.0\.1)", line)] \
        == [], refused
