"""Completion hooks: what a job's callers do when it finishes (completed, failed or cancelled),
without the engine that finishes it knowing them (pymoo's ``Callback``).

A hook is registered for a job kind by the composition root (``workers.tasks``); the engine
runs the hooks of the job's kind in the transaction that made the job final, so that what they
write is seen with the job's final status or not at all, and sends the messages they return
(``(task name, *args)``) once that transaction commits. A hook must be idempotent: a job whose
finishing step is redelivered, or that a reconciler finds final, may run it again.
"""

from __future__ import annotations

from collections.abc import Callable

from sqlalchemy.orm import Session

from services.platform.orm import Job

#: ``hook(session, job) -> messages``: the job is final in the session's open transaction.
CompletionHook = Callable[[Session, Job], list[tuple]]

_hooks: dict[str, list[CompletionHook]] = {}


def on_finish(kind: str, hook: CompletionHook) -> None:
    """Run ``hook`` whenever a job of ``kind`` finishes (registering it twice runs it once)."""
    registered = _hooks.setdefault(kind, [])
    if hook not in registered:
        registered.append(hook)


def job_finished(session: Session, job: Job) -> list[tuple]:
    """Run the hooks of the job's kind; the messages they ask to send, in order. The caller
    commits, then sends them."""
    session.refresh(job)  # the status the finishing statement wrote, not the one loaded before
    return [message for hook in _hooks.get(job.kind, ()) for message in hook(session, job)]
