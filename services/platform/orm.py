"""ORM tables. ``jobs`` carries every kind of work: sweeps, analyses and optimisations."""

from __future__ import annotations

import uuid
from datetime import datetime, timezone

from sqlalchemy import (JSON, Boolean, CheckConstraint, DateTime, Float, ForeignKey, Index, Integer,
                        LargeBinary, String, text)
from sqlalchemy.dialects.postgresql import JSONB
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column
from sqlalchemy.types import TypeDecorator

JSONType = JSON().with_variant(JSONB(), "postgresql")
#: A document read and written whole, never queried inside: PostgreSQL's json keeps the text as
#: is, where jsonb parses every number (0.6 ms more per generation record).
Document = JSON()

JOB_STATUSES = ("queued", "running", "completed", "failed", "cancelled")
FINAL_STATUSES = ("completed", "failed", "cancelled")


class UTCDateTime(TypeDecorator):
    """A timezone-aware timestamp on every backend (SQLite returns naive ones: they are UTC)."""

    impl = DateTime(timezone=True)
    cache_ok = True

    def process_result_value(self, value, dialect):
        if value is not None and value.tzinfo is None:
            value = value.replace(tzinfo=timezone.utc)
        return value


def utcnow() -> datetime:
    return datetime.now(timezone.utc)


def new_id() -> str:
    return str(uuid.uuid4())


class Base(DeclarativeBase):
    pass


class Job(Base):
    """A unit of user-visible work and its lifecycle: queued -> running -> completed | failed |
    cancelled. ``progress`` is free-form per kind (points done, generation k of N...)."""

    __tablename__ = "jobs"
    __table_args__ = (
        CheckConstraint(
            "status IN ('queued', 'running', 'completed', 'failed', 'cancelled')",
            name="ck_jobs_status"),
        Index("ix_jobs_kind_status", "kind", "status"),
        Index("ix_jobs_created_at", "created_at"),
        Index("ix_jobs_owner_kind_created_at", "owner", "kind", "created_at"),
        Index("ix_jobs_owner_status", "owner", "status"),
        Index("ix_jobs_finished_at", "finished_at"),  # the retention purge
        Index("ix_jobs_status_updated_at", "status", "updated_at"),  # the reconciler
    )

    id: Mapped[str] = mapped_column(String(36), primary_key=True, default=new_id)
    kind: Mapped[str] = mapped_column(String(40))
    status: Mapped[str] = mapped_column(String(16), default="queued")
    input: Mapped[dict] = mapped_column(JSONType)
    result: Mapped[dict | None] = mapped_column(JSONType, nullable=True)
    error: Mapped[dict | None] = mapped_column(JSONType, nullable=True)
    progress: Mapped[dict | None] = mapped_column(JSONType, nullable=True)
    attempts: Mapped[int] = mapped_column(Integer, default=0)
    cancel_requested: Mapped[bool] = mapped_column(Boolean, default=False)
    created_at: Mapped[datetime] = mapped_column(UTCDateTime, default=utcnow)
    updated_at: Mapped[datetime] = mapped_column(UTCDateTime, default=utcnow,
                                                 onupdate=utcnow)
    started_at: Mapped[datetime | None] = mapped_column(UTCDateTime, nullable=True)
    finished_at: Mapped[datetime | None] = mapped_column(UTCDateTime, nullable=True)
    #: a study's cell: the study and the cell's index in it (None for a job of its own)
    study_id: Mapped[str | None] = mapped_column(
        String(36), ForeignKey("studies.id", ondelete="CASCADE", name="fk_jobs_study_id"),
        nullable=True, index=True)
    study_cell: Mapped[int | None] = mapped_column(Integer, nullable=True)
    #: the API key that submitted it (ApiKey.id; "" with authentication off)
    owner: Mapped[str] = mapped_column(String(36), default="")
    #: when it was sent to the workers; None while the fair-share dispatcher holds it
    #: (services.platform.dispatch)
    dispatched_at: Mapped[datetime | None] = mapped_column(UTCDateTime, nullable=True)
    #: its kind's cost estimate in model seconds (services.platform.costs): the per-key budget
    #: sums it over the key's queued and running jobs
    cost_s: Mapped[float] = mapped_column(Float, default=0.0, server_default="0")
    #: its lease (services.platform.leases): the fencing token, bumped by every claim (a
    #: result is stored only by the holder of the current one), who holds it (host:pid) and
    #: until when unless renewed (None: released, or never claimed)
    lease_token: Mapped[int] = mapped_column(Integer, default=0, server_default="0")
    lease_holder: Mapped[str | None] = mapped_column(String(200), nullable=True)
    lease_expires_at: Mapped[datetime | None] = mapped_column(UTCDateTime, nullable=True)


class Study(Base):
    """A parametric study: one optimisation job per cell (``jobs.study_id``). At most
    ``running_cells`` of its cells run at once: cells ``0 .. released - 1`` have been sent, the
    others wait queued until a running one finishes (services.optimisation.study.jobs)."""

    __tablename__ = "studies"
    __table_args__ = (Index("ix_studies_owner_created_at", "owner", "created_at"),)

    id: Mapped[str] = mapped_column(String(36), primary_key=True, default=new_id)
    owner: Mapped[str] = mapped_column(String(36), default="")
    #: the request as submitted: base scenario, axes or cells, name
    input: Mapped[dict] = mapped_column(JSONType)
    #: each cell's values by scenario field path, in cell order
    cells: Mapped[list] = mapped_column(Document)
    cell_count: Mapped[int] = mapped_column(Integer)
    running_cells: Mapped[int] = mapped_column(Integer)
    released: Mapped[int] = mapped_column(Integer, default=0)
    cancel_requested: Mapped[bool] = mapped_column(Boolean, default=False)
    created_at: Mapped[datetime] = mapped_column(UTCDateTime, default=utcnow)
    updated_at: Mapped[datetime] = mapped_column(UTCDateTime, default=utcnow, onupdate=utcnow)


class UserMaterial(Base):
    """A material added through the API, private to the key that added it (``owner``); the
    built-in ones live in models/data/materials.json, the operator's in DEMISURV_MATERIALS_FILE."""

    __tablename__ = "user_materials"

    owner: Mapped[str] = mapped_column(String(36), primary_key=True)
    name: Mapped[str] = mapped_column(String(80), primary_key=True)
    properties: Mapped[dict] = mapped_column(JSONType)
    created_at: Mapped[datetime] = mapped_column(UTCDateTime, default=utcnow)


class JobArtifact(Base):
    """A file a job produced (a plot), written in the same transaction that completes the job."""

    __tablename__ = "job_artifacts"

    job_id: Mapped[str] = mapped_column(String(36), ForeignKey("jobs.id", ondelete="CASCADE"),
                                        primary_key=True)
    name: Mapped[str] = mapped_column(String(80), primary_key=True)
    media_type: Mapped[str] = mapped_column(String(80))
    content: Mapped[bytes] = mapped_column(LargeBinary)
    created_at: Mapped[datetime] = mapped_column(UTCDateTime, default=utcnow)


class StudyArtifact(Base):
    """A file a study produced (its plots), drawn by a worker when its last cell finished, in
    the transaction that made the study final (services.optimisation.study.artifacts)."""

    __tablename__ = "study_artifacts"

    study_id: Mapped[str] = mapped_column(String(36), ForeignKey("studies.id", ondelete="CASCADE"),
                                          primary_key=True)
    name: Mapped[str] = mapped_column(String(80), primary_key=True)
    media_type: Mapped[str] = mapped_column(String(80))
    content: Mapped[bytes] = mapped_column(LargeBinary)
    created_at: Mapped[datetime] = mapped_column(UTCDateTime, default=utcnow)


class OptimisationGeneration(Base):
    """Generation k of an optimisation job: the population (genes) with its fitness, the genes
    this generation evaluates (the initial population for k = 0, the offspring after), and the
    optimiser's RNG state after producing them. Written once; ``status`` goes
    evaluating -> evaluated when the last evaluation task of the generation has reported."""

    __tablename__ = "optimisation_generations"

    job_id: Mapped[str] = mapped_column(String(36), ForeignKey("jobs.id", ondelete="CASCADE"),
                                        primary_key=True)
    generation: Mapped[int] = mapped_column(Integer, primary_key=True)
    status: Mapped[str] = mapped_column(String(16), default="evaluating")
    population: Mapped[list] = mapped_column(Document)
    population_fitness: Mapped[list | None] = mapped_column(Document, nullable=True)
    candidates: Mapped[list] = mapped_column(Document)
    #: the candidates' design keys, in order: the next step looks their fitness up by them
    candidate_keys: Mapped[list | None] = mapped_column(Document, nullable=True)
    #: the scores the design cache held of them when they were dispatched, per half:
    #: {"demise": {key: [LMF, violation]}, "survivability": {key: PNP}}; the tasks report the rest
    known_scores: Mapped[dict | None] = mapped_column(Document, nullable=True)
    rng_state: Mapped[list] = mapped_column(Document)
    hypervolume: Mapped[float | None] = mapped_column(Float, nullable=True)
    stats: Mapped[dict | None] = mapped_column(Document, nullable=True)
    #: evaluation tasks not yet done: each task's commit counts itself down once; the one that
    #: reaches 0 marks the generation evaluated and sends the next step (the hand-off)
    tasks_left: Mapped[int] = mapped_column(Integer, default=0)
    created_at: Mapped[datetime] = mapped_column(UTCDateTime, default=utcnow)
    evaluated_at: Mapped[datetime | None] = mapped_column(UTCDateTime, nullable=True)


class EvaluationTask(Base):
    """One chunk of a generation's designs sent to one queue (kind: demise | survivability).
    ``done`` flips once, so a task delivered twice counts once towards the hand-off."""

    __tablename__ = "evaluation_tasks"
    __table_args__ = (Index("ix_evaluation_tasks_outstanding", "job_id",
                            postgresql_where=text("NOT done"), sqlite_where=text("NOT done")),)

    job_id: Mapped[str] = mapped_column(String(36), ForeignKey("jobs.id", ondelete="CASCADE"),
                                        primary_key=True)
    generation: Mapped[int] = mapped_column(Integer, primary_key=True)
    kind: Mapped[str] = mapped_column(String(16), primary_key=True)
    chunk: Mapped[int] = mapped_column(Integer, primary_key=True)
    #: the keys of the designs whose half this task evaluates (services.optimisation.design.Design.from_key)
    design_keys: Mapped[list] = mapped_column(Document)
    done: Mapped[bool] = mapped_column(Boolean, default=False)
    sent_at: Mapped[datetime] = mapped_column(UTCDateTime, default=utcnow)
    #: starts (model executions): counted by the lease that runs it (services.platform.leases)
    attempts: Mapped[int] = mapped_column(Integer, default=0, server_default="0")
    started_at: Mapped[datetime | None] = mapped_column(UTCDateTime, nullable=True)
    finished_at: Mapped[datetime | None] = mapped_column(UTCDateTime, nullable=True)
    #: its lease (services.platform.leases): the fencing token, bumped by every claim (a
    #: result is stored only by the holder of the current one), who holds it (host:pid) and
    #: until when unless renewed (None: released, or never claimed)
    lease_token: Mapped[int] = mapped_column(Integer, default=0, server_default="0")
    lease_holder: Mapped[str | None] = mapped_column(String(200), nullable=True)
    lease_expires_at: Mapped[datetime | None] = mapped_column(UTCDateTime, nullable=True)
    compute_s: Mapped[float | None] = mapped_column(Float, nullable=True)
    #: its half's score per design key, [LMF, violation, casualty area, ...] or PNP
    #: (services.optimisation.design_cache.score_of): the ones sent with it (a
    #: benchmark sends cached designs through the queue), then all, as the task reports them
    #: for the next step to read with the generation's known_scores
    scores: Mapped[dict | None] = mapped_column(Document, nullable=True)


class DesignEvaluation(Base):
    """The design cache: each half of a design's evaluation in a scenario, written by the task
    that computed it. A design evaluated before (same scenario key) is not evaluated again."""

    __tablename__ = "design_evaluations"

    scenario_key: Mapped[str] = mapped_column(String(64), primary_key=True)
    design_key: Mapped[str] = mapped_column(String(200), primary_key=True)
    demise: Mapped[dict | None] = mapped_column(Document, nullable=True)
    survivability: Mapped[dict | None] = mapped_column(Document, nullable=True)
    # What the optimiser reads of each half (services.optimisation.problem.demise_scores
    # and survivability_score), so a step loads three floats per design, not two documents.
    liquid_mass_fraction: Mapped[float | None] = mapped_column(Float, nullable=True)
    constraint_violation: Mapped[float | None] = mapped_column(Float, nullable=True)
    casualty_area_m2: Mapped[float | None] = mapped_column(Float, nullable=True)  # the tanks'
    probability_of_no_penetration: Mapped[float | None] = mapped_column(Float, nullable=True)
    # a robust scenario's (an uncertainty block): over its N samples, the fraction in which
    # every tank demises and the 95th percentile of the tanks' E_c (a robust spacecraft
    # input's: every component of interest demises, the spacecraft's E_c)
    demise_probability: Mapped[float | None] = mapped_column(Float, nullable=True)
    casualty_expectation_p95: Mapped[float | None] = mapped_column(Float, nullable=True)
    # a spacecraft problem's (services.optimisation.spacecraft_design.engine): the copies
    # landing with 15 J or more, and the demised share of all the mass the re-entry flies
    harmful_copies: Mapped[int | None] = mapped_column(Integer, nullable=True)
    demisability_index: Mapped[float | None] = mapped_column(Float, nullable=True)
    created_at: Mapped[datetime] = mapped_column(UTCDateTime, default=utcnow)


class CampaignWave(Base):
    """Round ``wave`` of a re-entry campaign: samples ``first_sample`` .. ``first_sample +
    samples - 1`` in chunks; ``tasks_left`` counts its chunks down, and the chunk that reaches
    0 marks it evaluated and sends the campaign's step (the stopping rule, the next wave or the
    result)."""

    __tablename__ = "campaign_waves"

    job_id: Mapped[str] = mapped_column(String(36), ForeignKey("jobs.id", ondelete="CASCADE"),
                                        primary_key=True)
    wave: Mapped[int] = mapped_column(Integer, primary_key=True)
    status: Mapped[str] = mapped_column(String(16), default="evaluating")
    first_sample: Mapped[int] = mapped_column(Integer)
    samples: Mapped[int] = mapped_column(Integer)
    tasks_left: Mapped[int] = mapped_column(Integer, default=0)
    created_at: Mapped[datetime] = mapped_column(UTCDateTime, default=utcnow)
    evaluated_at: Mapped[datetime | None] = mapped_column(UTCDateTime, nullable=True)


class CampaignChunk(Base):
    """One task of a campaign: a run of consecutive samples, numbered across waves. ``done``
    flips once, in the transaction that stores its samples' records (per sample: inputs, E_c,
    casualty area, per fragment demised / altitude / energy / casualty area)."""

    __tablename__ = "campaign_chunks"
    __table_args__ = (Index("ix_campaign_chunks_wave", "job_id", "wave", "done"),)

    job_id: Mapped[str] = mapped_column(String(36), ForeignKey("jobs.id", ondelete="CASCADE"),
                                        primary_key=True)
    chunk: Mapped[int] = mapped_column(Integer, primary_key=True)
    wave: Mapped[int] = mapped_column(Integer)
    first_sample: Mapped[int] = mapped_column(Integer)
    samples: Mapped[int] = mapped_column(Integer)
    done: Mapped[bool] = mapped_column(Boolean, default=False)
    sent_at: Mapped[datetime] = mapped_column(UTCDateTime, default=utcnow)
    #: starts (model executions): counted by the lease that runs it (services.platform.leases)
    attempts: Mapped[int] = mapped_column(Integer, default=0, server_default="0")
    started_at: Mapped[datetime | None] = mapped_column(UTCDateTime, nullable=True)
    finished_at: Mapped[datetime | None] = mapped_column(UTCDateTime, nullable=True)
    #: its lease (services.platform.leases): the fencing token, bumped by every claim (a
    #: result is stored only by the holder of the current one), who holds it (host:pid) and
    #: until when unless renewed (None: released, or never claimed)
    lease_token: Mapped[int] = mapped_column(Integer, default=0, server_default="0")
    lease_holder: Mapped[str | None] = mapped_column(String(200), nullable=True)
    lease_expires_at: Mapped[datetime | None] = mapped_column(UTCDateTime, nullable=True)
    #: model seconds, and seconds inside the task (model, sampling and database)
    compute_s: Mapped[float | None] = mapped_column(Float, nullable=True)
    task_s: Mapped[float | None] = mapped_column(Float, nullable=True)
    records: Mapped[list | None] = mapped_column(Document, nullable=True)


class PeriodicLease(Base):
    """A periodic run's election (services.platform.periodic): the worker whose claim finds
    ``expires_at`` passed runs it (the reconciler's pass, the purge) and holds it until then."""

    __tablename__ = "periodic_leases"

    name: Mapped[str] = mapped_column(String(40), primary_key=True)
    holder: Mapped[str | None] = mapped_column(String(200), nullable=True)
    token: Mapped[int] = mapped_column(Integer, default=0, server_default="0")
    expires_at: Mapped[datetime | None] = mapped_column(UTCDateTime, nullable=True)


class ApiKey(Base):
    """A client's API key. Only the SHA-256 of the token is stored; ``prefix`` (the token's
    first characters) identifies it in listings. A revoked key keeps its row: it still owns
    its jobs and materials, and its name may be given to a new key."""

    __tablename__ = "api_keys"
    __table_args__ = (
        Index("ix_api_keys_active_name", "name", unique=True,
              sqlite_where=text("revoked_at IS NULL"),
              postgresql_where=text("revoked_at IS NULL")),
    )

    id: Mapped[str] = mapped_column(String(36), primary_key=True, default=new_id)
    name: Mapped[str] = mapped_column(String(64))
    prefix: Mapped[str] = mapped_column(String(16))
    token_hash: Mapped[str] = mapped_column(String(64), unique=True)
    admin: Mapped[bool] = mapped_column(Boolean, default=False)
    created_at: Mapped[datetime] = mapped_column(UTCDateTime, default=utcnow)
    revoked_at: Mapped[datetime | None] = mapped_column(UTCDateTime, nullable=True)


class IdempotencyKey(Base):
    """An ``Idempotency-Key`` a key sent with a POST that created a job: the request's hash
    (method path and body) and the resource it created."""

    __tablename__ = "idempotency_keys"

    owner: Mapped[str] = mapped_column(String(36), primary_key=True)
    key: Mapped[str] = mapped_column(String(255), primary_key=True)
    request_hash: Mapped[str] = mapped_column(String(64))
    resource_id: Mapped[str] = mapped_column(String(36))
    created_at: Mapped[datetime] = mapped_column(UTCDateTime, default=utcnow)
