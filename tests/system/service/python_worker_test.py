#!/usr/bin/env python3
"""The Python worker (python_worker.py, written from docs/protocol.md) against a real coordinator.

1. It completes a search with a time series whose stored results and series are bit-identical
   to those of `swarmgrid run` (the built-in worker) on the same spec, through a coordinator
   that is killed mid-search and started again: the worker must come back through RECONNECT.
2. It reports the jobs simulate refuses as ERRORs: they fail for good after 3 attempts with the
   simulator's sentence in jobs.error, and the rest of the search is stored.

Usage: python_worker_test.py SWARMGRID_BINARY
"""

import os
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print("FAIL: " + what, file=sys.stderr, flush=True)


def eventually(condition, timeout=60.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return True
        time.sleep(0.05)
    return False


def rows(db, sql):
    connection = sqlite3.connect("file:%s?mode=ro" % db, uri=True, timeout=5)
    try:
        return connection.execute(sql).fetchall()
    except sqlite3.OperationalError:
        return []  # the tables are not created yet
    finally:
        connection.close()


def results_in(db):
    if not os.path.exists(db):
        return 0
    r = rows(db, "SELECT count(*) FROM results")
    return r[0][0] if r else 0


def read(path):
    with open(path) as f:
        return f.read()


class Run:
    """A process with its output in a log file."""

    def __init__(self, command, log):
        self.log_path = log
        self.file = open(log, "w")
        self.process = subprocess.Popen(command, stdout=self.file, stderr=subprocess.STDOUT)

    def wait(self, timeout=120):
        try:
            return self.process.wait(timeout)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
            return None
        finally:
            self.file.close()

    def log(self):
        return read(self.log_path)


def coordinator(swarmgrid, spec, db, endpoint, log):
    return Run([swarmgrid, "coordinator", "--spec", spec, "--db", db, "--bind", endpoint,
                "--progress", "lines", "--heartbeat-ms", "2000"], log)


def python_worker(swarmgrid, endpoint, name, log, threads=2, delay=0.0):
    return Run([sys.executable, os.path.join(HERE, "python_worker.py"), "--connect", endpoint,
                "--swarmgrid", swarmgrid, "--name", name, "--threads", str(threads),
                "--patience", "60", "--test-job-delay", str(delay)], log)


# Every stored column that comes from the simulator, and every series row, by job.
RESULT_COLUMNS = "job_id, cost, d, u, pc, groups_json, steps, seed, sim_version"
SERIES_COLUMNS = "job_id, t, d, u, pc, pc_groups_json"


def test_search_with_restart(swarmgrid, tmp):
    spec = os.path.join(tmp, "series.json")
    with open(spec, "w") as f:
        f.write("""{"name": "python-worker",
          "scenario": {"groups": 2, "robots_per_group": 5, "arena": 120.0, "duration": 8.0},
          "axes": [{"field": "controller.vl2", "values": [-0.7, 0.5]},
                   {"field": "controller.vr2", "values": [-1.0, 0.3]}],
          "seeds": 4, "series_every": 2.0}""")
    reference = os.path.join(tmp, "builtin.db")
    builtin = Run([swarmgrid, "run", "--spec", spec, "--db", reference, "--threads", "2",
                   "--progress", "none"], os.path.join(tmp, "builtin.log"))
    check(builtin.wait() == 0, "swarmgrid run finishes: " + builtin.log())

    db = os.path.join(tmp, "python.db")
    endpoint = "ipc://" + os.path.join(tmp, "coordinator.sock")
    first = coordinator(swarmgrid, spec, db, endpoint, os.path.join(tmp, "coordinator1.log"))
    # 0.2 s per job on 2 threads: the 16 jobs take 1.6 s, so the kill comes mid-search.
    worker = python_worker(swarmgrid, endpoint, "py", os.path.join(tmp, "worker.log"), delay=0.2)
    check(eventually(lambda: results_in(db) >= 3), "results before the restart")
    first.process.send_signal(signal.SIGKILL)
    first.wait()
    stored = results_in(db)
    check(stored < 16, "the kill comes mid-search (%d of 16 stored)" % stored)
    # Started again at once: well within the worker's liveness (5 x 2 s), so the worker's next
    # message reaches a coordinator that does not know it, and RECONNECT brings it back.
    second = coordinator(swarmgrid, spec, db, endpoint, os.path.join(tmp, "coordinator2.log"))
    check(second.wait() == 0, "the restarted coordinator finishes: " + second.log())
    check(worker.wait() == 0, "the Python worker exits 0 on DONE: " + worker.log())
    check("RECONNECT" in worker.log(), "the worker came back through RECONNECT: " + worker.log())
    check("resuming search python-worker" in second.log(), "the second run resumed")

    ours = rows(db, "SELECT %s FROM results ORDER BY job_id" % RESULT_COLUMNS)
    theirs = rows(reference, "SELECT %s FROM results ORDER BY job_id" % RESULT_COLUMNS)
    check(len(ours) == 16 and len(theirs) == 16, "16 results each (%d, %d)"
          % (len(ours), len(theirs)))
    # sqlite3 returns REAL columns as Python floats: == compares the bits (no NaN can be stored).
    check(ours == theirs, "results bit-identical to the built-in worker's")
    series = rows(db, "SELECT %s FROM series ORDER BY job_id, t" % SERIES_COLUMNS)
    check(len(series) == 16 * 5, "5 series rows (t = 0, 2, 4, 6, 8) per job, got %d" % len(series))
    check(series == rows(reference, "SELECT %s FROM series ORDER BY job_id, t" % SERIES_COLUMNS),
          "series bit-identical to the built-in worker's")
    check(rows(db, "SELECT count(*) FROM results WHERE worker <> 'py'") == [(0,)],
          "every result is the Python worker's")
    check(rows(db, "SELECT count(*) FROM workers WHERE id = 'py'") == [(1,)],
          "the worker's --name is its identity in workers")


def test_errors(swarmgrid, tmp):
    spec = os.path.join(tmp, "crowded.json")
    # 3 x 10 robots do not fit in a 40 cm arena: simulate refuses those jobs every time.
    with open(spec, "w") as f:
        f.write("""{"name": "crowded",
          "scenario": {"groups": 3, "arena": 40.0, "duration": 5.0},
          "axes": [{"field": "robots_per_group", "values": [2, 10]}], "seeds": 2}""")
    db = os.path.join(tmp, "crowded.db")
    endpoint = "ipc://" + os.path.join(tmp, "crowded.sock")
    served = coordinator(swarmgrid, spec, db, endpoint, os.path.join(tmp, "crowded.log"))
    worker = python_worker(swarmgrid, endpoint, "py-errors",
                           os.path.join(tmp, "crowded-worker.log"))
    check(served.wait() == 4, "exit 4: some jobs failed for good: " + served.log())
    check(worker.wait() == 0, "the worker exits 0 on DONE: " + worker.log())
    failed = rows(db, "SELECT attempts, error FROM jobs WHERE state = 'failed' ORDER BY id")
    check(len(failed) == 2, "the two crowded jobs failed: %r" % failed)
    for attempts, error in failed:
        check(attempts == 3, "3 attempts, got %d" % attempts)
        check(error.startswith("cannot place 30 robots"), "the simulator's sentence: " + error)
    check(rows(db, "SELECT count(*) FROM results") == [(2,)], "the two that fit are stored")


def main():
    swarmgrid = os.path.abspath(sys.argv[1])
    try:
        import zmq  # noqa: F401  (the worker needs it; say so plainly if it is missing)
    except ImportError:
        print("FAIL: %s cannot import zmq: install Debian's python3-zmq (deploy/setup.sh)"
              % sys.executable, file=sys.stderr)
        return 1
    with tempfile.TemporaryDirectory(prefix="swarmgrid-python-worker-") as tmp:
        test_search_with_restart(swarmgrid, tmp)
        test_errors(swarmgrid, tmp)
        if failures or os.environ.get("SWARMGRID_TEST_VERBOSE"):
            for name in sorted(os.listdir(tmp)):
                if name.endswith(".log"):
                    print("---- %s\n%s" % (name, read(os.path.join(tmp, name))), file=sys.stderr)
    if failures:
        print("%d check(s) failed" % len(failures), file=sys.stderr)
        return 1
    print("python worker: all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
