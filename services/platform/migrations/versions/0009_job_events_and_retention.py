"""A job that becomes final notifies the gateways (PostgreSQL: NOTIFY demisurv_job_finished with
the job's id, and its study's for a study's cell), which serve ``Prefer: wait`` from it
(api.job_events); an index on ``jobs.finished_at`` for the retention purge.

Revision ID: 0009
Revises: 0008
Create Date: 2026-12-15
"""
from alembic import op

revision = "0009"
down_revision = "0008"
branch_labels = None
depends_on = None

# A trigger, not a NOTIFY in the code: every path that finishes a job (the job lifecycle, a
# study's cancel, whatever comes) notifies, in the transaction that finishes it (sent on commit).
NOTIFY_FUNCTION = """
CREATE OR REPLACE FUNCTION demisurv_job_finished() RETURNS trigger AS $$
BEGIN
    PERFORM pg_notify('demisurv_job_finished', NEW.id);
    IF NEW.study_id IS NOT NULL THEN
        PERFORM pg_notify('demisurv_job_finished', NEW.study_id);
    END IF;
    RETURN NULL;
END
$$ LANGUAGE plpgsql
"""
NOTIFY_TRIGGER = """
CREATE TRIGGER jobs_finished_notify AFTER UPDATE OF status ON jobs FOR EACH ROW
WHEN (NEW.status IN ('completed', 'failed', 'cancelled')
      AND OLD.status IS DISTINCT FROM NEW.status)
EXECUTE FUNCTION demisurv_job_finished()
"""


def upgrade() -> None:
    op.create_index("ix_jobs_finished_at", "jobs", ["finished_at"])
    if op.get_bind().dialect.name == "postgresql":
        op.execute(NOTIFY_FUNCTION)
        op.execute(NOTIFY_TRIGGER)


def downgrade() -> None:
    if op.get_bind().dialect.name == "postgresql":
        op.execute("DROP TRIGGER IF EXISTS jobs_finished_notify ON jobs")
        op.execute("DROP FUNCTION IF EXISTS demisurv_job_finished()")
    op.drop_index("ix_jobs_finished_at", table_name="jobs")
