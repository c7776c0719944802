"""design cache: a robust scenario's statistics beside the other scores (the fraction of its
N sampled re-entries in which every tank demises, the 95th percentile of the tanks' E_c), so a
step ranks designs by them without loading the halves.

Scenarios without an uncertainty block leave them null; rows written before are such.

Revision ID: 0008
Revises: 0007
Create Date: 2026-12-15
"""
import sqlalchemy as sa
from alembic import op

revision = "0008"
down_revision = "0007"
branch_labels = None
depends_on = None


def upgrade() -> None:
    with op.batch_alter_table("design_evaluations") as batch:
        batch.add_column(sa.Column("demise_probability", sa.Float, nullable=True))
        batch.add_column(sa.Column("casualty_expectation_p95", sa.Float, nullable=True))


def downgrade() -> None:
    with op.batch_alter_table("design_evaluations") as batch:
        batch.drop_column("casualty_expectation_p95")
        batch.drop_column("demise_probability")
