"""The Celery application the workers run: ``celery -A workers.celery_app worker -Q <queues>``."""

from services.platform.queue import make_celery

app = make_celery()
app.conf.imports = ("workers.tasks",)
