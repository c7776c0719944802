"""The embedded mode's broker: kombu's filesystem transport, with messages written atomically.

kombu's filesystem channel creates a message file under its final name and then writes it; a
consumer listing the folder in between moves and reads a file that is empty or half written,
and the worker dies of ``JSONDecodeError`` (kombu issue 1551). Here a message is written under a
name the consumer skips (``….msg.part``) and renamed to its final name once whole: a rename
within a folder is atomic, so a consumer sees no message or all of it. Reading and acknowledging
are kombu's, unchanged; the latency is the same (one file write and one rename per message,
then the consumer's polling interval).
"""

from __future__ import annotations

import json
import os
import uuid
from time import monotonic

from kombu.exceptions import ChannelError
from kombu.transport import filesystem
from kombu.utils.encoding import str_to_bytes
from kombu.utils.json import dumps

#: the ``broker_transport`` that Celery and kombu resolve for a ``filesystem://`` broker URL
TRANSPORT = "services.platform.filesystem_broker:Transport"


class Channel(filesystem.Channel):
    def _put(self, queue, payload, **kwargs):
        # kombu's name (milliseconds first: consumers take the oldest first); the consumer
        # matches names ending in ".<queue>.msg" exactly, so the ".part" file is skipped
        name = f"{int(round(monotonic() * 1000))}_{uuid.uuid4()}.{queue}.msg"
        final = os.path.join(self.data_folder_out, name)
        partial = final + ".part"
        try:
            with open(partial, "wb") as handle:
                handle.write(str_to_bytes(dumps(payload)))
            os.replace(partial, final)
        except OSError as exc:
            raise ChannelError(f"Cannot add file {final!r} to directory") from exc

    def get_table(self, exchange):
        # kombu creates an exchange's binding file empty and then locks and writes it: read in
        # between, it holds no binding yet (the fanout message finds no queue, as it would a
        # moment earlier), not a broken table
        try:
            return super().get_table(exchange)
        except json.JSONDecodeError:
            return []


class Transport(filesystem.Transport):
    Channel = Channel
