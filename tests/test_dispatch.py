"""The driver loop's dispatch: at most one job per slot, the costliest ready job first."""

from __future__ import annotations

from agents.study.backends import drive


def _run(payloads, follow_ups, slots):
    """Drive fake jobs that finish in submission order; the order in which they were started."""
    started = []

    def submit(payload):
        started.append(payload["job"])
        return payload["job"]

    def wait(pending):
        return pending[:1], pending[1:]

    def on_result(result):
        return follow_ups.get(result, [])

    drive(payloads, submit, wait, lambda handle: handle, on_result, lambda job, text: None, slots=slots)
    return started


def test_a_chains_next_stage_goes_ahead_of_shorter_ready_jobs():
    payloads = [
        {"job": "long-1", "cost": 9.0},
        {"job": "short-a", "cost": 1.0},
        {"job": "short-b", "cost": 1.0},
    ]
    follow_ups = {"long-1": [{"job": "long-2", "cost": 8.0}], "long-2": [{"job": "long-3", "cost": 7.0}]}
    assert _run(payloads, follow_ups, slots=1) == ["long-1", "long-2", "long-3", "short-a", "short-b"]
    # with every job submitted at once (a worker pool's queue) the chain waited behind the rest
    assert _run(payloads, follow_ups, slots=None) == ["long-1", "short-a", "short-b", "long-2", "long-3"]


def test_no_more_jobs_in_flight_than_slots_and_every_job_runs():
    in_flight, most = set(), [0]
    payloads = [{"job": i, "cost": float(i % 3)} for i in range(7)]

    def submit(payload):
        in_flight.add(payload["job"])
        most[0] = max(most[0], len(in_flight))
        return payload["job"]

    def wait(pending):
        in_flight.discard(pending[0])
        return pending[:1], pending[1:]

    done = []
    drive(payloads, submit, wait, lambda h: h, lambda r: done.append(r) or [], lambda j, t: None, slots=2)
    assert most[0] == 2 and sorted(done) == list(range(7))
    # ties keep the given order; costlier first
    assert done[:2] == [2, 5]
