"""task leases: each evaluation task and campaign chunk counts its starts (``attempts``) and
records the last (``started_at``); the reconciler's queries get indexes. The lease itself is a
PostgreSQL advisory lock held by the worker's connection (services.platform.leases): no row.

Revision ID: 0011
Revises: 0010
Create Date: 2026-12-15
"""
import sqlalchemy as sa
from alembic import op

revision = "0011"
down_revision = "0010"
branch_labels = None
depends_on = None


def upgrade() -> None:
    for table in ("evaluation_tasks", "campaign_chunks"):
        op.add_column(table, sa.Column("attempts", sa.Integer, nullable=False,
                                       server_default="0"))
        op.add_column(table, sa.Column("started_at", sa.DateTime(timezone=True), nullable=True))
    # the reconciler reads only what is outstanding: partial indexes stay as small as that
    op.create_index("ix_evaluation_tasks_outstanding", "evaluation_tasks", ["job_id"],
                    postgresql_where=sa.text("NOT done"), sqlite_where=sa.text("NOT done"))
    op.create_index("ix_jobs_status_updated_at", "jobs", ["status", "updated_at"])


def downgrade() -> None:
    op.drop_index("ix_jobs_status_updated_at", "jobs")
    op.drop_index("ix_evaluation_tasks_outstanding", "evaluation_tasks")
    for table in ("evaluation_tasks", "campaign_chunks"):
        op.drop_column(table, "started_at")
        op.drop_column(table, "attempts")
