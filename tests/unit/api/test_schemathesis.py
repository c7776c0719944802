"""The gateway against its own OpenAPI document: schemathesis sends every operation requests
drawn from the schema, valid ones and invalid ones, and every response must be no server error
(5xx) and, where the document declares it, match the declared schema.

The app runs in-process (ASGI) on a migrated SQLite database with a queue that nobody consumes:
jobs are created and stay queued, which is what the gateway's answers depend on.
"""

from __future__ import annotations

import collections

import pytest
import schemathesis
from hypothesis import HealthCheck, given, settings
from hypothesis.errors import Unsatisfiable
from schemathesis import GenerationMode
from schemathesis.checks import not_a_server_error
from schemathesis.specs.openapi.checks import (content_type_conformance,
                                               response_schema_conformance)

#: Sent with every request: where an Authorization header goes once keys are required.
HEADERS: dict[str, str] = {}
EXAMPLES_PER_OPERATION = 12
CHECKS = [not_a_server_error, response_schema_conformance, content_type_conformance]


@pytest.fixture
def api_schema(settings):
    from api.main import create_app

    # Prefer: wait answers at once (nothing runs the jobs), whatever the drawn header says
    app = create_app(settings.model_copy(update={"max_wait_s": 0.0}))
    return schemathesis.openapi.from_asgi("/openapi.json", app)


def exercise(operation, mode: GenerationMode, tally: collections.Counter, failures: list):
    @settings(max_examples=EXAMPLES_PER_OPERATION, deadline=None, derandomize=True,
              suppress_health_check=list(HealthCheck), database=None)
    @given(operation.as_strategy(generation_mode=mode))
    def run(case):
        response = case.call(headers=HEADERS)
        tally["requests"] += 1
        checks = CHECKS
        if operation.path == "/readyz" and response.status_code == 503:
            checks = CHECKS[1:]  # no worker consumes the queues here: "not ready" is right
            tally["readyz 503"] += 1
        else:
            tally[f"{response.status_code // 100}xx"] += 1
        try:
            case.validate_response(response, checks=checks, headers=HEADERS)
        except Exception as exc:  # schemathesis raises a group of the failed checks
            failures.append(f"{operation.method.upper()} {operation.path} "
                            f"({mode.value}): {exc}"[:2000])

    try:
        run()
    except Unsatisfiable:  # negative mode: an operation without inputs has none to spoil
        assert mode is GenerationMode.NEGATIVE


def test_no_request_the_schema_describes_gets_a_server_error_or_an_undeclared_answer(api_schema):
    tally: collections.Counter = collections.Counter()
    failures: list[str] = []
    operations = [result.ok() for result in api_schema.get_all_operations()]
    for operation in operations:
        for mode in (GenerationMode.POSITIVE, GenerationMode.NEGATIVE):
            exercise(operation, mode, tally, failures)
    print(f"\nschemathesis: {len(operations)} operations, {tally['requests']} requests, "
          f"{dict(sorted((k, v) for k, v in tally.items() if k.endswith('xx')))}, "
          f"{len(failures)} failures")
    assert len(operations) >= 38
    assert tally["requests"] >= 10 * len(operations)
    assert tally["5xx"] == 0 and not failures, "\n".join(failures[:20])
