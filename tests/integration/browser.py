"""Headless Chromium for the tests that look at a page as a browser renders it.

Where no Chromium is on PATH those tests are skipped, saying why, so that ``make test`` passes
on a fresh machine; where the environment promises a browser (``DEMISURV_REQUIRE_BROWSER=1``,
set by ``.ci/run`` and the compose test image, which install one) a missing one fails them.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

import pytest

REQUIRE_BROWSER = "DEMISURV_REQUIRE_BROWSER"


@dataclass(frozen=True)
class Chromium:
    executable: str

    def run(self, profile: Path, *args: str) -> subprocess.CompletedProcess:
        """Headless Chromium with a throw-away profile (the home folder may be read-only, as in
        the compose stack's test container); no background requests to hosts this machine
        cannot reach."""
        return subprocess.run([self.executable, "--headless", "--no-sandbox", "--disable-gpu",
                               "--hide-scrollbars", "--no-first-run",
                               "--disable-background-networking", "--disable-component-update",
                               "--disable-sync", f"--user-data-dir={profile}", *args],
                              capture_output=True, text=True, timeout=120)


def find_chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.fixture(scope="session")
def chromium() -> Chromium:
    """The browser, or a skip (a failure under DEMISURV_REQUIRE_BROWSER=1) where there is none."""
    executable = find_chromium()
    if executable is None:
        why = ("no Chromium on PATH (apt-get install chromium; .ci/run installs it and sets "
               f"{REQUIRE_BROWSER}=1)")
        if os.environ.get(REQUIRE_BROWSER) == "1":
            pytest.fail(f"{REQUIRE_BROWSER}=1 but {why}", pytrace=False)
        pytest.skip(why)
    return Chromium(executable)
