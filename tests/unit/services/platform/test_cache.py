"""services.platform.cache.LRUCache: the one small cache shared between threads."""

import threading

import pytest

from services.platform.cache import LRUCache


def test_a_key_is_built_once_and_then_served():
    cache, builds = LRUCache(2), []
    assert cache.get_or_build("a", lambda: builds.append("a") or 1) == 1
    assert cache.get_or_build("a", lambda: builds.append("a") or 2) == 1
    assert builds == ["a"]


def test_the_least_recently_used_key_is_evicted_first():
    cache = LRUCache(2)
    cache.get_or_build("a", lambda: 1)
    cache.get_or_build("b", lambda: 2)
    cache.get_or_build("a", lambda: 0)  # a is now the most recent
    cache.get_or_build("c", lambda: 3)
    assert "a" in cache and "c" in cache and "b" not in cache and len(cache) == 2


def test_threads_racing_for_a_key_all_get_the_one_stored_value():
    cache, start, results = LRUCache(4), threading.Barrier(8), []

    def work(i):
        start.wait()
        results.append(cache.get_or_build("k", lambda: object()))

    threads = [threading.Thread(target=work, args=(i,)) for i in range(8)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len({id(r) for r in results}) == 1


def test_a_failed_build_stores_nothing():
    cache = LRUCache(2)
    with pytest.raises(ZeroDivisionError):
        cache.get_or_build("k", lambda: 1 / 0)
    assert "k" not in cache
