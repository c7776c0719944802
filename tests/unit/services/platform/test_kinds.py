"""The job-kind registry: each kind declared once, the tables built from the declarations."""

import pytest

from services.platform import kinds, queue, reconciler
from services.platform.kinds import JobKind, Task


def test_every_kind_starts_with_a_task_routed_to_its_declared_queue():
    table = queue.tasks()
    for kind in kinds.kinds():
        assert table[kind.first_task.name] == kind.first_task.queue
        assert queue.first_task(kind.name) == (kind.first_task.name, kind.first_args)


def test_the_single_task_kinds_share_one_reconcile_hook_and_each_other_hook_runs_once():
    hooks = reconciler.hooks()
    assert len(hooks) == len(set(hooks))
    assert reconciler.SINGLE_TASK in hooks
    assert "services.platform.barrier:reconcile" in hooks  # optimisation, design sweep, campaign


def test_every_dotted_name_of_a_declaration_resolves():
    for kind in kinds.kinds():
        for dotted in (kind.compute, kind.step, kind.reconcile, kind.request, kind.check,
                       kind.job_input, kind.live_progress, kind.fail):
            if dotted:
                assert callable(kinds.resolve(dotted)), (kind.name, dotted)


def test_a_kind_name_declared_twice_is_refused():
    first = kinds.kind("reentry_analysis")
    with pytest.raises(ValueError, match="declared twice"):
        kinds.register(JobKind(name=first.name, title="again", first_task=first.first_task,
                               compute=first.compute, prefix="/v1/again"))


def test_a_kind_needs_exactly_one_of_compute_and_step():
    with pytest.raises(ValueError, match="compute or a step"):
        kinds.register(JobKind(name="neither", title="neither",
                               first_task=Task("demisurv.none", "orchestrator")))
    assert "neither" not in {kind.name for kind in kinds.kinds()}


def test_an_unknown_kind_is_a_lookup_error():
    with pytest.raises(kinds.UnknownKind):
        kinds.kind("no_such_kind")
