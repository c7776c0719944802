"""design cache: the scores the optimiser reads, beside each half; the generation's count of
undone tasks (the hand-off), its candidates' design keys and the scores known of them; each
task's scores; the optimisation's documents as json, stored uncompressed.

Finish or cancel running optimisations first: the design cache's key changes with these
scores (services.optimisation.scenario.PROBLEM_VERSION 2), so a job running across the
upgrade fails at its next step (its designs evaluated before are not found), with that error
recorded.

Revision ID: 0004
Revises: 0003
Create Date: 2026-12-14
"""
import sqlalchemy as sa
from alembic import op

revision = "0004"
down_revision = "0003"
branch_labels = None
depends_on = None

COLUMNS = ("liquid_mass_fraction", "constraint_violation", "probability_of_no_penetration")
# Read and written whole, never queried inside: json keeps the text, jsonb parses every number.
DOCUMENTS = {"optimisation_generations": ("population", "population_fitness", "candidates",
                                          "rng_state", "stats"),
             "evaluation_tasks": ("design_keys",),
             "design_evaluations": ("demise", "survivability")}
# Documents of a few kB written once per generation or task: PostgreSQL compresses values over
# 2 kB (pglz), which took 2.3 ms of a generation's 27 kB record against 0.3 ms stored as is.
UNCOMPRESSED = {"optimisation_generations": ("population", "population_fitness", "candidates",
                                             "candidate_keys", "known_scores", "rng_state"),
                "evaluation_tasks": ("design_keys", "scores")}


def _alter(columns: dict[str, tuple[str, ...]], clause: str) -> None:
    """ALTER COLUMN <c> <clause> on PostgreSQL (SQLite keeps JSON as text, uncompressed)."""
    if op.get_bind().dialect.name != "postgresql":
        return
    for table, names in columns.items():
        op.execute(f"ALTER TABLE {table} " + ", ".join(
            f"ALTER COLUMN {c} {clause.format(c=c)}" for c in names))


def upgrade() -> None:
    # rows written before these columns have none: PROBLEM_VERSION 2
    # (services.optimisation.scenario) keys them out of every lookup, so they are only ever
    # evaluated again, never read half-scored
    with op.batch_alter_table("design_evaluations") as batch:
        for name in COLUMNS:
            batch.add_column(sa.Column(name, sa.Float, nullable=True))
    with op.batch_alter_table("optimisation_generations") as batch:
        batch.add_column(sa.Column("tasks_left", sa.Integer, nullable=False, server_default="0"))
        batch.add_column(sa.Column("candidate_keys", sa.JSON, nullable=True))
        batch.add_column(sa.Column("known_scores", sa.JSON, nullable=True))
    with op.batch_alter_table("evaluation_tasks") as batch:
        batch.add_column(sa.Column("scores", sa.JSON, nullable=True))
    _alter(DOCUMENTS, "TYPE json USING {c}::json")
    _alter(UNCOMPRESSED, "SET STORAGE EXTERNAL")


def downgrade() -> None:
    _alter(UNCOMPRESSED, "SET STORAGE EXTENDED")
    _alter(DOCUMENTS, "TYPE jsonb USING {c}::jsonb")
    with op.batch_alter_table("evaluation_tasks") as batch:
        batch.drop_column("scores")
    with op.batch_alter_table("optimisation_generations") as batch:
        batch.drop_column("known_scores")
        batch.drop_column("candidate_keys")
        batch.drop_column("tasks_left")
    with op.batch_alter_table("design_evaluations") as batch:
        for name in reversed(COLUMNS):
            batch.drop_column(name)
