"""A queue in a list: a multi-task job's messages delivered in order, in this process, so a
unit test can drive a job's steps and units and see every message they send."""

from collections.abc import Callable


def drive(first: tuple, deliver: Callable[[tuple, Callable[..., None]], None],
          twice: bool = False) -> list[tuple]:
    """Deliver ``first``, then every message sent, until none is left (each twice with
    ``twice``, as a broker redelivering everything would); every message sent, in order."""
    sent: list[tuple] = []
    pending = [first]

    def send(*message) -> None:
        sent.append(message)
        pending.append(message)

    while pending:
        message = pending.pop(0)
        for _ in range(2 if twice else 1):
            deliver(message, send)
    return sent
