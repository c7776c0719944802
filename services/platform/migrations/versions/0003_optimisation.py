"""optimisation generations, evaluation tasks, design cache

Revision ID: 0003
Revises: 0002
Create Date: 2026-12-14
"""
import sqlalchemy as sa
from alembic import op
from sqlalchemy.dialects import postgresql

revision = "0003"
down_revision = "0002"
branch_labels = None
depends_on = None

JSONType = sa.JSON().with_variant(postgresql.JSONB(), "postgresql")


def _job_fk():
    return sa.Column("job_id", sa.String(36), sa.ForeignKey("jobs.id", ondelete="CASCADE"),
                     primary_key=True)


def upgrade() -> None:
    op.create_table(
        "optimisation_generations",
        _job_fk(),
        sa.Column("generation", sa.Integer, primary_key=True),
        sa.Column("status", sa.String(16), nullable=False),
        sa.Column("population", JSONType, nullable=False),
        sa.Column("population_fitness", JSONType, nullable=True),
        sa.Column("candidates", JSONType, nullable=False),
        sa.Column("rng_state", JSONType, nullable=False),
        sa.Column("hypervolume", sa.Float, nullable=True),
        sa.Column("stats", JSONType, nullable=True),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("evaluated_at", sa.DateTime(timezone=True), nullable=True),
    )
    op.create_table(
        "evaluation_tasks",
        _job_fk(),
        sa.Column("generation", sa.Integer, primary_key=True),
        sa.Column("kind", sa.String(16), primary_key=True),
        sa.Column("chunk", sa.Integer, primary_key=True),
        sa.Column("design_keys", JSONType, nullable=False),
        sa.Column("done", sa.Boolean, nullable=False),
        sa.Column("sent_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("finished_at", sa.DateTime(timezone=True), nullable=True),
        sa.Column("compute_s", sa.Float, nullable=True),
    )
    op.create_table(
        "design_evaluations",
        sa.Column("scenario_key", sa.String(64), primary_key=True),
        sa.Column("design_key", sa.String(200), primary_key=True),
        sa.Column("demise", JSONType, nullable=True),
        sa.Column("survivability", JSONType, nullable=True),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
    )


def downgrade() -> None:
    op.drop_table("design_evaluations")
    op.drop_table("evaluation_tasks")
    op.drop_table("optimisation_generations")
