"""The platform wing: what every job kind stands on.

settings (one ``Settings``, read by the composition roots only), db (engines and sessions),
orm and migrations/ (the schema), queue (Celery configuration and the one table of task
names), jobs (a job's lifecycle), errors (``InputError`` and its field paths), materials (the
deployment's material table), migrate, cache (one locked LRU cache).
"""
