"""Retention deletes a job row and relies on the database to delete what belongs to it: every
foreign key to ``jobs`` must cascade, or a purge would fail (or, on SQLite without foreign
keys, leave orphans). A table added later with a job reference is held to it here."""

from sqlalchemy import inspect

from services.platform.db import get_engine
from services.platform.orm import Base


def _references_to_jobs(tables):
    return [(table, fk) for table in tables for fk in table.foreign_keys
            if fk.column.table.name == "jobs"]


def test_every_orm_foreign_key_to_a_job_cascades_on_delete():
    references = _references_to_jobs(Base.metadata.tables.values())
    assert {t.name for t, _ in references} >= {"job_artifacts", "optimisation_generations",
                                               "evaluation_tasks", "campaign_waves",
                                               "campaign_chunks"}
    assert [(t.name, fk.ondelete) for t, fk in references if fk.ondelete != "CASCADE"] == []


def test_every_migrated_foreign_key_to_a_job_or_study_cascades_on_delete(settings):
    inspector = inspect(get_engine(settings))
    wrong = [(table, fk["referred_table"], fk.get("options", {}).get("ondelete"))
             for table in inspector.get_table_names()
             for fk in inspector.get_foreign_keys(table)
             if fk["referred_table"] in ("jobs", "studies")
             and (fk.get("options", {}).get("ondelete") or "").upper() != "CASCADE"]
    assert wrong == []
