from __future__ import annotations

from fastapi import APIRouter

from api.problems import PROBLEM_RESPONSES
from services.analyses.mission import MissionBudget, MissionBudgetRequest, budget_response

router = APIRouter(prefix="/v1/mission-budgets", tags=["mission sizing"])


@router.post("", summary="Delta-V budget, propellant mass and tankage volume (computed inline)",
             responses=PROBLEM_RESPONSES)
def post_budget(body: MissionBudgetRequest) -> MissionBudget:
    return budget_response(body)
