"""A campaign's progress as the gateway shows it, without the model: the samples its chunks
have recorded so far (each chunk's commit adds its samples; the job row is written by the
steps only, so concurrent chunks never contend for it)."""

from __future__ import annotations

from sqlalchemy import func, select
from sqlalchemy.orm import Session

from services.platform.orm import CampaignChunk, Job


def live_progress(session: Session, job: Job) -> dict | None:
    """A running campaign's progress with ``samples_done`` counted from its done chunks."""
    if job.status != "running":
        return job.progress
    progress = dict(job.progress or {})
    progress["samples_done"] = int(session.scalar(
        select(func.coalesce(func.sum(CampaignChunk.samples), 0))
        .where(CampaignChunk.job_id == job.id, CampaignChunk.done.is_(True))))
    return progress
