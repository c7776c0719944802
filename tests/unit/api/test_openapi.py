"""openapi/openapi.json is generated from the app (`make openapi`) and must not drift."""

import json
from pathlib import Path

from api.main import create_app

SPEC = Path(__file__).resolve().parents[3] / "openapi" / "openapi.json"


def test_checked_in_openapi_document_matches_the_app():
    assert json.loads(SPEC.read_text()) == json.loads(json.dumps(create_app().openapi())), \
        "openapi/openapi.json is stale: run `make openapi`"


def test_openapi_documents_every_v1_resource():
    paths = json.loads(SPEC.read_text())["paths"]
    for path in ("/v1/materials", "/v1/mission-budgets", "/v1/sweeps", "/v1/sweeps/{job_id}",
                 "/healthz", "/readyz"):
        assert path in paths
