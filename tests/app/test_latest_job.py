"""The latest request wins (kviewer.app.jobs.LatestJob): while a job runs, a request for
another key cancels it and starts nothing; when it ends, only the latest request is
started; a failed key is not started again."""

import threading

from kviewer.app import jobs


def _waiting_job(gate: threading.Event, key):
    def work(ctx):
        while not gate.wait(0.01):
            ctx.check()
        return key

    return jobs.start(work, name="test", key=key)


def test_requests_in_flight_cancel_and_only_the_latest_is_started(qtbot):
    gate = threading.Event()
    started: list = []
    done: set = set()
    wanted = {"key": "a"}

    def ask():  # what the panel's refresh does: nothing once the latest is there
        key = wanted["key"]
        if key in done:
            return
        job = slot.want(key, lambda: _waiting_job(gate, key))
        if job is not None:
            started.append(key)
            job.succeeded.connect(done.add)

    slot = jobs.LatestJob(ask)
    ask()
    first = slot.job
    assert started == ["a"] and first.key == "a"
    for key in ("b", "c", "d"):  # edits while "a" runs: none starts
        wanted["key"] = key
        ask()
    assert started == ["a"] and first.cancel_requested
    gate.set()
    qtbot.waitUntil(lambda: started == ["a", "d"], timeout=10000)
    qtbot.waitUntil(lambda: slot.job is None, timeout=10000)
    assert started == ["a", "d"]  # "b" and "c" were never computed


def test_a_failed_key_is_not_started_and_the_same_key_is_not_cancelled(qtbot):
    gate = threading.Event()
    slot = jobs.LatestJob(lambda: None)
    job = slot.want("a", lambda: _waiting_job(gate, "a"))
    assert slot.want("a", lambda: _waiting_job(gate, "x")) is None
    assert not job.cancel_requested
    assert slot.want("b", lambda: _waiting_job(gate, "b"), cancel=False) is None
    assert not job.cancel_requested  # a drag keeps the job in flight
    gate.set()
    qtbot.waitUntil(lambda: slot.job is None, timeout=10000)
    assert slot.want("b", lambda: _waiting_job(gate, "b"), failed=True) is None
