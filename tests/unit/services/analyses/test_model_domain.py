"""Every model input the request schema allows is either refused (422: the schema's rules or
the gateway's checks) or runs to finite results: no schema-valid input fails in a worker with an
arithmetic error, and none completes with NaN or an infinity in its result.

The inputs are drawn (by schemathesis) from the request bodies of openapi/openapi.json, so a
bound missing from the published schema shows up here as a failing example.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import schemathesis
from hypothesis import HealthCheck, assume, given, note, settings, strategies as st
from pydantic import ValidationError

from models.materials import builtin_materials
from services.analyses.mission import (MissionBudgetRequest, MissionSweepRequest,
                                       budget_response, check_mission_sweep, run_mission_sweep)
from services.analyses.reentry_schema import ReentryConfig, check_reentry_config
from services.analyses.survivability_schema import (SurvivabilityRequest,
                                                    check_survivability_request)
from services.platform.errors import InputError

MATERIALS = {m.name: m for m in builtin_materials()}
OPENAPI = schemathesis.openapi.from_path(Path(__file__).parents[4] / "openapi" / "openapi.json")
PROPERTY = settings(max_examples=60, deadline=None, derandomize=True,
                    suppress_health_check=list(HealthCheck))


def documents(path: str) -> st.SearchStrategy[dict]:
    """Request bodies of ``POST path`` that its schema allows."""
    return OPENAPI[path]["POST"].as_strategy().map(lambda case: case.body)


def finite_json(result) -> str:
    """The result as stored: JSON without NaN or Infinity tokens (raises ValueError)."""
    note(f"result: {result!r:.2000}")
    return json.dumps(result, allow_nan=False, default=float)


def accepted(model, document, check=None):
    """The request the gateway accepts from ``document``, or None when it refuses it."""
    note(f"document: {json.dumps(document)}")
    try:
        request = model.model_validate(document)
        if check is not None:
            check(request, MATERIALS)
    except (ValidationError, InputError):
        return None
    return request


@PROPERTY
@given(documents("/v1/mission-budgets"))
def test_every_accepted_mission_budget_is_finite(document):
    request = accepted(MissionBudgetRequest, document)
    assume(request is not None)
    try:
        result = budget_response(request)
    except InputError:  # the gateway's 422
        return
    finite_json(result)


@PROPERTY
@given(documents("/v1/sweeps"))
def test_every_accepted_mission_sweep_is_finite(document):
    request = accepted(MissionSweepRequest, document, lambda r, _: check_mission_sweep(r))
    assume(request is not None and request.size <= 200)
    finite_json(run_mission_sweep(request))


@PROPERTY
@given(documents("/v1/survivability-analyses"))
def test_every_accepted_survivability_analysis_is_finite(document):
    from services.analyses.survivability import run_survivability

    request = accepted(SurvivabilityRequest, document, check_survivability_request)
    assume(request is not None and len(request.components) <= 20)
    finite_json(run_survivability(request, MATERIALS))


@pytest.fixture(scope="module")
def population():
    from services.analyses.casualty import deployment_population
    from services.platform.settings import Settings

    return deployment_population(Settings())


@PROPERTY
@given(document=documents("/v1/reentry-analyses"))
def test_every_accepted_reentry_analysis_is_finite(population, document):
    from services.analyses.reentry import run_reentry

    config = accepted(ReentryConfig, document, check_reentry_config)
    assume(config is not None and len(config.objects) <= 10)
    finite_json(run_reentry(config, MATERIALS, population))
