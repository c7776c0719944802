"""A re-entry campaign as a job: waves of chunked tasks, state in the database.

* :func:`step` (orchestrator queue) for wave w: reads the records of the waves before, applies
  the stopping rule (:func:`services.analyses.campaign.run.wave_total`) and either writes wave w
  with its chunks (``campaign_waves``, ``campaign_chunks``: one transaction, committed before
  any message is sent) and sends them to the demise queue, or, when the campaign is complete,
  computes the result, its plots and the samples' CSV and completes the job. A wave goes out
  in as many chunks as its model time, measured on the waves before (wave 0 is one pilot
  chunk), is worth at ``campaign_chunk_s`` seconds each (at most ``campaign_max_chunks``).
* :func:`run_chunk` (demise queue): computes its samples in this process and, in one
  transaction, stores their records, flips its ``done`` flag and counts its wave down; the
  chunk that reaches 0 marks the wave evaluated and sends the step for the next. A chunk
  delivered twice counts once; a chunk killed midway leaves nothing but an undone chunk.
* :func:`reconcile` (the orchestrator's beat): re-sends the chunks of a running campaign whose
  worker died or whose message was lost (their leases tell, services.platform.leases), and a
  lost step.

The records are keyed by sample index, never by arrival order, and sample k's inputs depend on
(seed, k) only: the result is the same bit for bit however many workers ran it and however it
was chunked. A cancelled campaign stops at its next step; chunks still queued do nothing.
"""

from __future__ import annotations

import logging
import math
import time

from sqlalchemy import and_, bindparam, case, func, insert, or_, select, update
from sqlalchemy.exc import IntegrityError
from sqlalchemy.orm import Session

from services.analyses.campaign import run as C
from services.analyses.campaign.records import StoredRecords
from services.analyses.campaign.schema import KIND_CAMPAIGN, CampaignConfig
from services.platform import jobs, leases
from services.platform.cache import LRUCache
from services.platform.db import session_scope
from services.platform.materials import materials as material_database
from services.platform.orm import (FINAL_STATUSES, CampaignChunk, CampaignWave, Document, Job,
                                   UTCDateTime, utcnow)
from services.platform.queue import CAMPAIGN_CHUNK, CAMPAIGN_STEP, Send
from services.platform.settings import Settings

log = logging.getLogger(__name__)

_jobs, _waves, _chunks = Job.__table__, CampaignWave.__table__, CampaignChunk.__table__
_campaigns: LRUCache[C.Campaign] = LRUCache(8)

_CHUNK_KEY = and_(_chunks.c.job_id == bindparam("p_job_id"),
                  _chunks.c.chunk == bindparam("p_chunk"), _chunks.c.done.is_(False))
_CHUNK = (select(_chunks.c.wave, _chunks.c.first_sample, _chunks.c.samples, _jobs.c.status,
                 _jobs.c.cancel_requested)
          .select_from(_chunks.join(_jobs, _jobs.c.id == _chunks.c.job_id)).where(_CHUNK_KEY))
_FLIP = (update(_chunks).where(_CHUNK_KEY)
         .values(done=True, finished_at=bindparam("p_now", type_=UTCDateTime),
                 compute_s=bindparam("p_compute_s"), task_s=bindparam("p_task_s"),
                 records=bindparam("p_records", type_=Document))
         .returning(_chunks.c.chunk))
_LAST = _waves.c.tasks_left == 1
_COUNT_DOWN = (update(_waves)
               .where(_waves.c.job_id == bindparam("p_job_id"),
                      _waves.c.wave == bindparam("p_wave"), _waves.c.status == "evaluating")
               .values(tasks_left=_waves.c.tasks_left - 1,
                       status=case((_LAST, "evaluated"), else_=_waves.c.status),
                       evaluated_at=case((_LAST, bindparam("p_now", type_=UTCDateTime)),
                                         else_=_waves.c.evaluated_at))
               .returning(_waves.c.tasks_left))


def campaign_of(session: Session, settings: Settings, job_id: str) -> C.Campaign:
    """The job's campaign, built once per process (its input never changes)."""
    from services.analyses.casualty.risk import deployment_population

    def build() -> C.Campaign:
        job = session.get(Job, job_id)
        config = CampaignConfig.model_validate(job.input)
        return C.prepare(config, material_database(session, settings, job.owner),
                         deployment_population(settings), settings.max_campaign_samples)

    return _campaigns.get_or_build(job_id, build)


def step(settings: Settings, job_id: str, wave: int, send: Send) -> None:
    """Make wave ``wave`` exist and be under evaluation, or finish the campaign (module
    docstring); a duplicate or early step does nothing."""
    to_send: list[int] = []
    with session_scope(settings, redoable=True) as session:
        job = session.get(Job, job_id)
        if job is None or job.status in FINAL_STATUSES:
            return
        if job.cancel_requested:
            jobs.cancel_job(session, job_id)
            return
        waves = {w.wave: w for w in session.scalars(
            select(CampaignWave).where(CampaignWave.job_id == job_id))}
        if wave in waves or (wave > 0 and (wave - 1 not in waves
                                           or waves[wave - 1].status != "evaluated")):
            log.info("campaign %s: wave %s exists or the one before is not evaluated; "
                     "skipping", job_id, wave)
            return
        campaign = campaign_of(session, settings, job_id)
        done = sum(w.samples for w in waves.values())
        counts = C.survival_counts(StoredRecords(session, job_id)) if wave else {}
        total = C.wave_total(campaign, done, counts, settings.campaign_pilot_samples)
        if total <= done:
            _finish(session, campaign, job_id, done)
            return
        seconds = session.execute(select(func.sum(_chunks.c.compute_s), func.sum(
            _chunks.c.samples)).where(_chunks.c.job_id == job_id, _chunks.c.done.is_(True))
        ).one()
        per_sample = seconds[0] / seconds[1] if seconds[1] else None
        count = total - done
        chunks = (1 if per_sample is None else
                  max(1, min(settings.campaign_max_chunks, count,
                             math.ceil(count * per_sample / settings.campaign_chunk_s))))
        first_chunk = session.scalar(select(func.count()).select_from(_chunks).where(
            _chunks.c.job_id == job_id))
        now = utcnow()
        bounds = [done + count * i // chunks for i in range(chunks + 1)]
        rows = [{"job_id": job_id, "chunk": first_chunk + i, "wave": wave,
                 "first_sample": bounds[i], "samples": bounds[i + 1] - bounds[i],
                 "done": False, "sent_at": now} for i in range(chunks)]
        try:
            _write_wave(session, job, wave, done, total, chunks, rows, now)
        except IntegrityError:  # a duplicate step wrote the wave first
            session.rollback()
            log.info("campaign %s: wave %s written by another step; skipping", job_id, wave)
            return
        to_send = [r["chunk"] for r in rows]
    for chunk in to_send:
        send(CAMPAIGN_CHUNK, job_id, chunk)


def _write_wave(session: Session, job: Job, wave: int, done: int, total: int, chunks: int,
                rows: list[dict], now) -> None:
    """Wave ``wave`` and its chunks, the job running with its progress: one commit."""
    session.execute(insert(_waves), {"job_id": job.id, "wave": wave, "status": "evaluating",
                                     "first_sample": done, "samples": total - done,
                                     "tasks_left": chunks, "created_at": now})
    session.execute(insert(_chunks), rows)
    values = {"updated_at": now, "progress": {"samples_done": done, "samples_planned": total,
                                              "wave": wave, "chunks": chunks}}
    if job.status == "queued":
        values |= {"status": "running", "started_at": now, "attempts": 1}
    session.execute(update(_jobs).where(_jobs.c.id == job.id).values(**values))
    session.commit()


def _finish(session: Session, campaign: C.Campaign, job_id: str, done: int) -> None:
    from services.analyses.campaign.plots import campaign_figures

    columns = C.sample_columns(campaign, StoredRecords(session, job_id))
    result = C.summarise(campaign, columns, C.stopping_reason(campaign, done))
    artifacts = campaign_figures(result, columns.ec)  # samples.csv is streamed from the records
    job = session.get(Job, job_id)
    progress = {"samples_done": done, "samples_planned": done,
                "wall_s": (utcnow() - job.created_at).total_seconds()}
    jobs.complete_job(session, job_id, result, progress=progress, artifacts=artifacts)


def run_chunk(settings: Settings, job_id: str, chunk: int, send: Send) -> None:
    """Compute and record one chunk, under its lease; hand off if it was its wave's last
    (module docstring)."""
    unit = leases.campaign_chunk_unit(job_id, chunk)
    with leases.hold(settings, unit) as attempts:
        if attempts is not None:  # else done already (a redelivery), or running elsewhere
            leases.inject_fault(settings, unit)  # test-only (settings.test_fault)
            _run_chunk(settings, job_id, chunk, send)


def _run_chunk(settings: Settings, job_id: str, chunk: int, send: Send) -> None:
    started = time.perf_counter()
    ids = {"p_job_id": job_id, "p_chunk": chunk}
    with session_scope(settings, redoable=True) as session:
        connection = session.connection()
        row = connection.execute(_CHUNK, ids).first()
        if row is None or row.status in FINAL_STATUSES or row.cancel_requested:
            return  # done already (a redelivery), over, or being cancelled (the step ends it)
        campaign = campaign_of(session, settings, job_id)
        session.rollback()  # no transaction held open while the model runs
        model_started = time.perf_counter()
        records = C.run_samples(campaign, row.first_sample, row.samples)
        compute_s = time.perf_counter() - model_started
        connection = session.connection()
        now = utcnow()
        flipped = connection.execute(_FLIP, ids | {
            "p_now": now, "p_compute_s": compute_s, "p_records": records,
            "p_task_s": time.perf_counter() - started}).first()
        last = False
        if flipped is not None:
            counted = connection.execute(_COUNT_DOWN, {"p_job_id": job_id, "p_wave": row.wave,
                                                       "p_now": now}).first()
            last = counted is not None and counted.tasks_left == 0
        session.commit()
    if last:
        send(CAMPAIGN_STEP, job_id, row.wave + 1)


def reconcile(settings: Settings, send: Send, survey: leases.Survey) -> dict[str, int]:
    """Re-send what running campaigns are missing: chunks whose worker died or whose message
    was lost (services.platform.leases), lost steps; fail a campaign whose chunk killed its
    worker ``max_task_attempts`` times."""
    counts = {"campaign_chunks": 0, "campaign_steps": 0}
    with session_scope(settings, redoable=True) as session:
        active = session.scalars(select(Job).where(
            Job.kind == KIND_CAMPAIGN, Job.status.in_(("queued", "running")),
            # a job the fair share holds is the dispatcher's (services.platform.dispatch)
            or_(Job.status != "queued", Job.dispatched_at.is_not(None)))).all()
        for job in active:
            latest = session.scalars(select(CampaignWave).where(CampaignWave.job_id == job.id)
                                     .order_by(CampaignWave.wave.desc()).limit(1)).first()
            if job.cancel_requested or latest is None:
                if survey.due(job.id, job.updated_at):
                    send(CAMPAIGN_STEP, job.id, 0 if latest is None else latest.wave + 1)
                    counts["campaign_steps"] += 1
                continue
            if latest.status == "evaluated":
                if survey.due(job.id, latest.evaluated_at or latest.created_at):
                    send(CAMPAIGN_STEP, job.id, latest.wave + 1)
                    counts["campaign_steps"] += 1
                continue
            outstanding = session.scalars(select(CampaignChunk).where(
                CampaignChunk.job_id == job.id, CampaignChunk.wave == latest.wave,
                CampaignChunk.done.is_(False))).all()
            again = []
            for chunk in outstanding:
                unit = leases.campaign_chunk_unit(job.id, chunk.chunk)
                state = survey.verdict(unit, job.id, chunk.sent_at, chunk.started_at)
                if state == leases.DIED and chunk.attempts >= settings.max_task_attempts:
                    jobs.fail_job(session, job.id, "WorkerLost",
                                  leases.died_reason(unit, chunk.attempts))
                    again = []
                    break
                if state in (leases.DIED, leases.LOST):
                    chunk.sent_at = survey.now
                    again.append(chunk.chunk)
            session.commit()
            for chunk in again:
                send(CAMPAIGN_CHUNK, job.id, chunk)
                counts["campaign_chunks"] += 1
    return counts
