"""The studies' part of the orchestrator's beat: it releases the next cells of studies whose
running cells ended without releasing them (failed, or cancelled on their own); a study's cells
not yet released are not its business. What running optimisations miss (evaluation tasks whose
worker died or whose message was lost, lost hand-offs and steps) is the barrier's
(services.platform.barrier.reconcile)."""

from __future__ import annotations

from services.optimisation.study.jobs import release, releasable
from services.platform import leases
from services.platform.db import session_scope
from services.platform.queue import OPTIMISATION_STEP, Send
from services.platform.settings import Settings


def reconcile(settings: Settings, send: Send, survey: leases.Survey) -> dict[str, int]:
    """Release the studies' cells that are due; their count."""
    cells = 0
    with session_scope(settings, redoable=True) as session:
        for study_id in releasable(session.connection()):
            released = release(session.connection(), study_id)
            session.commit()
            for job_id in released:
                send(OPTIMISATION_STEP, job_id, 0)
            cells += len(released)
    return {"cells": cells}
