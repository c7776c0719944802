"""The embedded broker writes each message whole before a consumer can see it (kombu issue
1551: a consumer that read a half-written message file killed the worker)."""

import json
from queue import Empty

import pytest
from kombu import Connection

from services.platform.queue import broker_transport, celery_config, transport_options
from services.platform.settings import Settings


@pytest.fixture
def channel(tmp_path):
    settings = Settings(data_dir=tmp_path, broker_url="filesystem://")
    with Connection(settings.broker_url, transport=broker_transport(settings),
                    transport_options=transport_options(settings)) as connection:
        yield connection.default_channel, tmp_path / "broker" / "queue"


def test_a_filesystem_broker_url_uses_the_atomic_transport(tmp_path):
    settings = Settings(data_dir=tmp_path, broker_url="filesystem://")
    assert broker_transport(settings) == "services.platform.filesystem_broker:Transport"
    assert celery_config(settings)["broker_transport"] == broker_transport(settings)
    assert broker_transport(Settings(broker_url="redis://127.0.0.1:6379/0")) is None


def test_a_message_put_is_one_whole_file_under_its_final_name(channel):
    chan, folder = channel
    chan._put("demise", {"body": "x" * 100_000})
    (name,) = [p.name for p in folder.iterdir()]
    assert name.endswith(".demise.msg")
    assert json.loads((folder / name).read_text()) == {"body": "x" * 100_000}
    assert chan._get("demise") == {"body": "x" * 100_000}


def test_a_message_still_being_written_is_not_read(channel):
    chan, folder = channel
    # what the transport writes before its rename: the consumer must skip it, not read it
    (folder / "1_a.demise.msg.part").write_text('{"bo')
    chan._put("demise", {"n": 1})
    assert chan._get("demise") == {"n": 1}
    with pytest.raises(Empty):
        chan._get("demise")
    assert (folder / "1_a.demise.msg.part").exists()


def test_an_exchange_file_created_and_not_yet_written_holds_no_binding(channel):
    chan, _folder = channel
    chan.control_folder.mkdir(parents=True, exist_ok=True)
    (chan.control_folder / "demisurv.exchange").write_text("")
    assert chan.get_table("demisurv") == []


def test_a_message_appears_under_its_final_name_only_once_written(channel, monkeypatch):
    import os

    from services.platform import filesystem_broker

    chan, folder = channel
    seen, rename = [], os.replace

    def replace(source, target):
        # the moment before the rename: what a consumer listing the folder finds
        seen.append(([p.name for p in folder.iterdir()], json.loads(open(source).read())))
        rename(source, target)

    monkeypatch.setattr(filesystem_broker.os, "replace", replace)
    chan._put("demise", {"n": 2})
    ((names, body),) = seen
    assert [n for n in names if n.endswith(".demise.msg")] == [] and body == {"n": 2}
    assert chan._get("demise") == {"n": 2}


def _write_messages(transport: str, options: dict, count: int) -> None:
    with Connection("filesystem://", transport=transport, transport_options=options) as c:
        for i in range(count):
            c.default_channel._put("demise", {"i": i, "pad": "x" * 20_000})


def test_a_consumer_racing_a_writing_process_reads_every_message_whole(tmp_path):
    # kombu's own channel loses a few messages in a thousand this way (read half written)
    import multiprocessing

    settings = Settings(data_dir=tmp_path, broker_url="filesystem://")
    transport, options, count = broker_transport(settings), transport_options(settings), 1000
    writer = multiprocessing.get_context("spawn").Process(
        target=_write_messages, args=(transport, options, count))
    writer.start()
    read = []
    with Connection("filesystem://", transport=transport, transport_options=options) as c:
        while len(read) < count and (writer.is_alive() or any(
                p.name.endswith(".msg") for p in (tmp_path / "broker" / "queue").iterdir())):
            try:
                read.append(c.default_channel._get("demise")["i"])
            except Empty:
                pass
    writer.join(30)
    assert writer.exitcode == 0 and sorted(read) == list(range(count))
