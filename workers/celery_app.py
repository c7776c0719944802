"""The Celery application the workers run: ``celery -A workers.celery_app worker -Q <queues>``.

The workers' composition root: the one place their settings are read (from the environment);
the tasks pass them down to services.
"""

from celery.signals import worker_init

from services.platform.queue import make_celery
from services.platform.settings import get_settings

settings = get_settings()
app = make_celery(settings)
app.conf.imports = ("workers.tasks",)


@worker_init.connect
def _warm_up(**_) -> None:
    """Before the worker consumes (and before prefork forks its children, who inherit it)."""
    if settings.worker_warm_up:
        from services.optimisation.warmup import warm_up

        warm_up()
