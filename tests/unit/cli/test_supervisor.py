"""The embedded mode's supervisor: a child that exits is started again and said so, within a
bound on restarts in a time window."""

import signal
import subprocess
import sys

import pytest

from cli.supervisor import Child, GaveUp, Supervisor, exit_reason


def sleeper():
    return subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"],
                            start_new_session=True)


@pytest.fixture
def logged():
    return []


def supervisor(logged, max_restarts=2, window_s=60.0):
    return Supervisor([Child("worker", sleeper)], max_restarts, window_s, 5.0, logged.append)


def test_the_reason_of_an_exit_names_the_signal_or_the_exit_code():
    assert exit_reason(-signal.SIGKILL) == "signal SIGKILL"
    assert exit_reason(3) == "exit code 3"


def test_a_killed_child_is_restarted_and_the_log_says_why(logged):
    s = supervisor(logged)
    s.start()
    try:
        first = s.children[0].process
        first.kill()
        first.wait()
        s.check()
        second = s.children[0].process
        assert second.pid != first.pid and second.poll() is None
        assert len(logged) == 1
        assert f"the worker (pid {first.pid}) exited (signal SIGKILL); restarting it" in logged[0]
    finally:
        s.stop()


def test_a_live_child_is_left_alone(logged):
    s = supervisor(logged)
    s.start()
    try:
        pid = s.children[0].process.pid
        s.check()
        assert s.children[0].process.pid == pid and not logged
    finally:
        s.stop()


def test_a_child_that_keeps_dying_is_given_up_after_the_bound(logged):
    s = supervisor(logged, max_restarts=2)
    s.start()
    try:
        for _ in range(2):
            s.children[0].process.kill()
            s.children[0].process.wait()
            s.check()
        s.children[0].process.kill()
        s.children[0].process.wait()
        with pytest.raises(GaveUp, match="exited \\(signal SIGKILL\\) 3 times within 60 s"):
            s.check()
    finally:
        s.stop()


def test_restarts_older_than_the_window_no_longer_count(logged):
    s = supervisor(logged, max_restarts=1, window_s=0.0)
    s.start()
    try:
        for _ in range(3):  # each restart has left the window by the next exit
            s.children[0].process.kill()
            s.children[0].process.wait()
            s.check()
        assert len(logged) == 3
    finally:
        s.stop()


def test_stop_ends_every_child(logged):
    s = supervisor(logged)
    s.start()
    process = s.children[0].process
    s.stop()
    assert process.poll() == -signal.SIGTERM
