"""Casualty assessments through the real gateway, broker, demise worker and database, and the
compliance report rendered in a real headless browser (Debian's Chromium; skipped where there
is none, see tests/integration/browser.py)."""

import json
from html.parser import HTMLParser
from pathlib import Path

import pytest

from tests.integration.conftest import DEMISURV, free_port, http_ok, spawn, wait_until

ROOT = Path(__file__).resolve().parents[2]
CONFIG = json.loads((ROOT / "examples/casualty/reference.json").read_text())
FIRST_RUN_S = 240


class Tables(HTMLParser):
    """The rendered DOM's tables (rows of cell texts, by class) and figures."""

    def __init__(self):
        super().__init__()
        self.tables, self.svg_in_figure, self._figure, self._cell = {}, False, False, None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "table":
            self._rows = self.tables.setdefault(attrs.get("class") or "", [])
        elif tag == "tr":
            self._rows.append([])
        elif tag in ("td", "th"):
            self._cell = ""
        elif tag == "figure":
            self._figure = True
        elif tag == "svg" and self._figure:
            self.svg_in_figure = True

    def handle_endtag(self, tag):
        if tag in ("td", "th"):
            self._rows[-1].append(self._cell.strip())
            self._cell = None
        elif tag == "figure":
            self._figure = False

    def handle_data(self, data):
        if self._cell is not None:
            self._cell += data


@pytest.fixture(scope="module")
def assessment(stack):
    """The reference assessment through the stack with ``Prefer: wait``, its resource and its
    report (HTML and JSON), for the tests below."""
    with stack.client() as c:
        response = c.post("/v1/casualty-assessments", json=CONFIG,
                          headers={"Prefer": f"wait={FIRST_RUN_S}"}, timeout=FIRST_RUN_S + 30)
        assert response.status_code in (200, 202), response.text
        location = response.headers["location"]
        wait_until(lambda: c.get(location).json()["status"] in ("completed", "failed"),
                   FIRST_RUN_S, "casualty assessment done")
        job = c.get(location).json()
        assert job["status"] == "completed", job["error"]
        return {"location": location, "job": job, "page": c.get(f"{location}/report.html"),
                "report_json": c.get(f"{location}/report.json")}


def test_casualty_assessment_with_prefer_wait_and_its_report(assessment):
    result = assessment["job"]["result"]
    assert assessment["report_json"].json() == result
    assert result["casualty_expectation"] > 0 and {v["rule"] for v in result["verdicts"]} >= {
        "NASA-STD-8719.14", "ESSB-ST-U-007", "FR-RT-2011", "FAA-14-CFR-450.101"}
    page = assessment["page"]
    assert page.status_code == 200 and page.headers["content-type"].startswith("text/html")


def test_the_casualty_report_in_a_browser(chromium, assessment, stack, tmp_path):
    result, location = assessment["job"]["result"], assessment["location"]
    path = tmp_path / "report.html"
    path.write_bytes(assessment["page"].content)
    dom = chromium.run(tmp_path / "profile", "--dump-dom", path.as_uri())
    assert dom.returncode == 0, dom.stderr
    tables = Tables()
    tables.feed(dom.stdout)
    fragments = tables.tables["fragments"]
    assert [row[0] for row in fragments[1:]] == [f["name"] for f in result["fragments"]]
    verdicts = tables.tables["verdicts"]
    assert [row[4] for row in verdicts[1:]] == ["passed" if v["passed"] else "failed"
                                               for v in result["verdicts"]]
    assert tables.svg_in_figure
    shot = tmp_path / "report.png"
    out = chromium.run(tmp_path / "profile", "--window-size=1100,1500", f"--screenshot={shot}",
                       path.as_uri())
    assert out.returncode == 0 and shot.read_bytes()[:4] == b"\x89PNG"
    assert shot.stat().st_size > 50_000  # a rendered page, not a blank one

    # served by the gateway, under its Content-Security-Policy: the browser refuses nothing
    # (a browser sends no API key: a second gateway on the stack's database, open on loopback)
    port = free_port()
    api = spawn("api-open", [DEMISURV, "api", "--host", "127.0.0.1", "--port", str(port)],
                stack.env | {"DEMISURV_AUTH": "false"}, tmp_path)
    try:
        wait_until(lambda: http_ok(f"http://127.0.0.1:{port}/healthz"), 60, "open gateway",
                   [api])
        served = chromium.run(tmp_path / "profile", "--enable-logging=stderr", "--v=0",
                              "--dump-dom", f"http://127.0.0.1:{port}{location}/report.html")
    finally:
        api.stop()
    assert served.returncode == 0, served.stderr
    assert "Content Security Policy" not in served.stderr, served.stderr
    assert "<svg" in served.stdout and 'class="fragments"' in served.stdout


@pytest.mark.parametrize("patch, field", [({"orbit": {"inclination_deg": 200}}, "orbit.inclination_deg"),
                                          ({"reentry_year": 1800}, "reentry_year")])
def test_bad_casualty_input_is_refused_at_the_gateway_naming_the_field(stack, patch, field):
    with stack.client() as c:
        response = c.post("/v1/casualty-assessments", json=CONFIG | patch)
    assert response.status_code == 422, response.text
    assert response.json()["errors"][0]["field"] == field


def test_every_reentry_analysis_carries_its_casualty_risk(stack):
    config = {k: v for k, v in CONFIG.items() if k not in ("orbit", "reentry_year")}
    with stack.client() as c:
        response = c.post("/v1/reentry-analyses", json=config, headers={"Prefer": "wait=120"},
                          timeout=150)
        location = response.headers["location"]
        wait_until(lambda: c.get(location).json()["status"] in ("completed", "failed"),
                   FIRST_RUN_S, "re-entry analysis done")
        risk = c.get(location).json()["result"]["casualty_risk"]
    # the orbit from the initial state's ground track (heading -8 deg at the equator: 98 deg)
    assert risk["latitude_distribution"]["inclination_deg"] == pytest.approx(98.0)
    assert risk["casualty_expectation"] > 0
