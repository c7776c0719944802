"""api keys: hashed API keys, an owner on every job, study and user material, the fair-share
dispatcher's ``jobs.dispatched_at``, and idempotency keys.

Rows from before authentication belong to no key (owner ""): an admin key sees them. User
materials move to ``user_materials``, keyed by (owner, name).

Revision ID: 0010
Revises: 0009
Create Date: 2026-12-15
"""
import sqlalchemy as sa
from alembic import op
from sqlalchemy.dialects import postgresql

revision = "0010"
down_revision = "0009"
branch_labels = None
depends_on = None

JSONType = sa.JSON().with_variant(postgresql.JSONB(), "postgresql")


def upgrade() -> None:
    op.create_table(
        "api_keys",
        sa.Column("id", sa.String(36), primary_key=True),
        sa.Column("name", sa.String(64), nullable=False),
        sa.Column("prefix", sa.String(16), nullable=False),
        sa.Column("token_hash", sa.String(64), nullable=False, unique=True),
        sa.Column("admin", sa.Boolean, nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
        sa.Column("revoked_at", sa.DateTime(timezone=True), nullable=True),
    )
    op.create_index("ix_api_keys_active_name", "api_keys", ["name"], unique=True,
                    sqlite_where=sa.text("revoked_at IS NULL"),
                    postgresql_where=sa.text("revoked_at IS NULL"))
    op.create_table(
        "idempotency_keys",
        sa.Column("owner", sa.String(36), primary_key=True),
        sa.Column("key", sa.String(255), primary_key=True),
        sa.Column("request_hash", sa.String(64), nullable=False),
        sa.Column("resource_id", sa.String(36), nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
    )
    with op.batch_alter_table("jobs") as batch:
        batch.add_column(sa.Column("owner", sa.String(36), nullable=False, server_default=""))
        batch.add_column(sa.Column("dispatched_at", sa.DateTime(timezone=True), nullable=True))
        batch.create_index("ix_jobs_owner_kind_created_at", ["owner", "kind", "created_at"])
        batch.create_index("ix_jobs_owner_status", ["owner", "status"])
    # every job from before was sent when it was created (study cells: those released)
    op.execute("UPDATE jobs SET dispatched_at = created_at WHERE study_id IS NULL")
    op.execute("UPDATE jobs SET dispatched_at = created_at WHERE study_id IS NOT NULL AND "
               "study_cell < (SELECT released FROM studies WHERE studies.id = jobs.study_id)")
    with op.batch_alter_table("studies") as batch:
        batch.add_column(sa.Column("owner", sa.String(36), nullable=False, server_default=""))
        batch.create_index("ix_studies_owner_created_at", ["owner", "created_at"])
    op.create_table(
        "user_materials",
        sa.Column("owner", sa.String(36), primary_key=True),
        sa.Column("name", sa.String(80), primary_key=True),
        sa.Column("properties", JSONType, nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
    )
    op.execute("INSERT INTO user_materials (owner, name, properties, created_at) "
               "SELECT '', name, properties, created_at FROM materials")
    op.drop_table("materials")


def downgrade() -> None:
    op.create_table(
        "materials",
        sa.Column("name", sa.String(80), primary_key=True),
        sa.Column("properties", JSONType, nullable=False),
        sa.Column("created_at", sa.DateTime(timezone=True), nullable=False),
    )
    op.execute("INSERT INTO materials (name, properties, created_at) "
               "SELECT name, properties, created_at FROM user_materials WHERE owner = ''")
    op.drop_table("user_materials")
    with op.batch_alter_table("studies") as batch:
        batch.drop_index("ix_studies_owner_created_at")
        batch.drop_column("owner")
    with op.batch_alter_table("jobs") as batch:
        batch.drop_index("ix_jobs_owner_status")
        batch.drop_index("ix_jobs_owner_kind_created_at")
        batch.drop_column("dispatched_at")
        batch.drop_column("owner")
    op.drop_table("idempotency_keys")
    op.drop_table("api_keys")
