"""The worker's own limits for the solo pool (workers.limits), in a process of their own: the
hard time limit ends a process busy in a loop that never returns to a Python signal handler's
turn, the memory cap turns an allocation into MemoryError."""

import signal
import subprocess
import sys
import textwrap


def run(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, timeout=60)


def test_the_hard_time_limit_kills_a_busy_solo_task_with_sigprof():
    done = run("""
        from celery import signals
        from services.platform.settings import Settings
        from workers import limits
        limits.install(Settings(worker_memory_limit_mb=None))
        task = type("Task", (), {"soft_time_limit": 30, "time_limit": 0.5})()
        signals.task_prerun.send(sender=task, task=task)
        while True:
            pass
    """)
    assert done.returncode == -signal.SIGPROF


def test_the_soft_time_limit_raises_in_the_task():
    done = run("""
        import time
        from billiard.exceptions import SoftTimeLimitExceeded
        from celery import signals
        from services.platform.settings import Settings
        from workers import limits
        limits.install(Settings(worker_memory_limit_mb=None))
        task = type("Task", (), {"soft_time_limit": 0.2, "time_limit": 30})()
        signals.task_prerun.send(sender=task, task=task)
        try:
            time.sleep(5)
        except SoftTimeLimitExceeded:
            print("soft limit")
    """)
    assert done.stdout.strip() == "soft limit", done.stderr


def test_the_memory_cap_turns_an_allocation_beyond_it_into_memory_error():
    done = run("""
        from services.platform.settings import Settings
        from workers import limits
        limits.cap_memory(Settings(worker_memory_limit_mb=2048))
        try:
            bytearray(3 * 1024 ** 3)
        except MemoryError:
            print("MemoryError")
    """)
    assert done.stdout.strip() == "MemoryError", done.stderr
