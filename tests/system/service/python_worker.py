#!/usr/bin/env python3
"""A swarmgrid worker in Python, written from docs/protocol.md alone.

It speaks protocol version 2 over a ZeroMQ DEALER socket and runs each JOB by calling
`swarmgrid simulate` with the scenario it received (the design docs/protocol.md calls
legitimate), so its results are the simulator's bits. Up to --threads jobs run at once, each in
its own process. It follows the document's rules: READY with an instance, credit refilled after
every outcome, HEARTBEAT when it has sent nothing for heartbeat_ms, a new connection when the
coordinator is silent for 5 intervals or answers RECONNECT, ERROR for a job simulate refuses,
exit 0 on DONE, 4 on REFUSE, 3 when no coordinator answers within --patience.

Needs Debian's python3-zmq (deploy/setup.sh installs it).
"""

import argparse
import csv
import json
import os
import secrets
import socket
import subprocess
import sys
import tempfile
import time

import zmq

PROTOCOL = 2
LIVENESS = 5  # intervals of silence after which a peer is dead


def log(text):
    print("python-worker: " + text, file=sys.stderr, flush=True)


class Job:
    """One JOB running as a `swarmgrid simulate` process."""

    def __init__(self, swarmgrid, body, workdir, delay=0.0):
        self.lease = body["lease"]
        self.seed = body["seed"]
        self.series_every = body["series_every"]
        name = "job-%d-%d" % (self.lease["job"], self.lease["token"])
        self.scenario_file = os.path.join(workdir, name + ".json")
        self.series_file = os.path.join(workdir, name + ".csv")
        with open(self.scenario_file, "w") as f:
            json.dump(body["scenario"], f)
        command = [swarmgrid, "simulate", "--scenario", self.scenario_file,
                   "--seed", str(self.seed)]
        if self.series_every > 0:
            command += ["--series", self.series_file, "--every", repr(float(self.series_every))]
        self.command = command
        self.start_at = time.monotonic() + delay  # tests slow jobs down to catch them running
        self.process = None

    def kill(self):
        if self.process is not None:
            self.process.kill()
            self.process.wait()

    def outcome(self):
        """The RESULT or ERROR body (type, body) once simulate has ended, else None."""
        if self.process is None:
            if time.monotonic() < self.start_at:
                return None
            self.process = subprocess.Popen(self.command, stdout=subprocess.PIPE,
                                            stderr=subprocess.PIPE, text=True)
        if self.process.poll() is None:
            return None
        out, err = self.process.communicate()
        try:
            if self.process.returncode != 0:
                # simulate says why in one sentence: "swarmgrid: cannot place ...".
                sentence = err.strip().splitlines()[-1] if err.strip() else \
                    "swarmgrid simulate exited with status %d" % self.process.returncode
                if sentence.startswith("swarmgrid: "):
                    sentence = sentence[len("swarmgrid: "):]
                return "ERROR", {"lease": self.lease, "error": sentence}
            r = json.loads(out)
            series = []
            if self.series_every > 0:
                with open(self.series_file, newline="") as f:
                    rows = list(csv.reader(f))
                for row in rows[1:]:  # the first line is the header
                    values = [float(x) for x in row]
                    series.append({"t": values[0], "d": values[1], "u": values[2],
                                   "pc": values[3], "pc_groups": values[4:]})
            body = {"lease": self.lease, "seed": r["seed"], "sim_version": r["sim_version"],
                    "cost": r["cost"], "d": r["d"], "u": r["u"], "pc": r["pc"],
                    "d_groups": r["d_groups"], "u_groups": r["u_groups"],
                    "pc_groups": r["pc_groups"], "steps": r["steps"], "series": series,
                    "wall_seconds": r["wall_seconds"]}
            return "RESULT", body
        finally:
            for path in (self.scenario_file, self.series_file):
                if os.path.exists(path):
                    os.remove(path)


class Worker:
    def __init__(self, args):
        self.args = args
        self.context = zmq.Context()
        self.socket = None
        self.instance = secrets.token_hex(8)  # one per process, kept across connections
        self.interval = 1.0  # seconds; WELCOME's heartbeat_ms replaces it
        self.registered = False
        self.running = []  # Job
        self.asked = 0  # credit asked for and not yet used by a JOB
        self.last_heard = self.last_contact = time.monotonic()
        self.last_sent = 0.0
        self.workdir = tempfile.mkdtemp(prefix="python-worker-")

    # --- the wire ------------------------------------------------------------------------

    def send(self, kind, body=None):
        message = {"protocol": PROTOCOL}
        message.update(body or {})
        # allow_nan=False: JSON has no NaN; repr() of floats reads back to the same bits.
        self.socket.send_multipart([kind.encode("ascii"),
                                    json.dumps(message, allow_nan=False).encode("utf-8")])
        self.last_sent = time.monotonic()

    def connect(self):
        if self.socket is not None:
            self.socket.close(linger=0)
        self.socket = self.context.socket(zmq.DEALER)
        self.socket.setsockopt(zmq.LINGER, 0)
        if self.args.connect.startswith("tcp://["):
            self.socket.setsockopt(zmq.IPV6, 1)
        self.socket.connect(self.args.connect)
        self.registered = False
        self.asked = 0
        self.last_heard = time.monotonic()
        self.send("READY", {"sim_version": self.args.sim_version, "host": socket.gethostname(),
                            "worker": self.args.name, "threads": self.args.threads,
                            "instance": self.instance})

    def refill(self):
        """Asks for as many jobs as there are free threads (credit is incremental)."""
        free = self.args.threads - len(self.running) - self.asked
        if self.registered and free > 0:
            self.send("REQUEST", {"credit": free})
            self.asked += free

    # --- the loop ------------------------------------------------------------------------

    def handle(self, kind, body):
        """Returns an exit status to stop with, or None."""
        if kind == "WELCOME":
            self.interval = body["heartbeat_ms"] / 1000.0
            self.registered = True
            self.asked = 0  # credit starts at 0 on every registration
            log("registered with %s (search %s, heartbeat %d ms)"
                % (self.args.connect, body["search"], body["heartbeat_ms"]))
        elif kind == "REFUSE":
            log("refused: " + body["reason"])
            return 4
        elif kind == "JOB":
            self.asked = max(0, self.asked - 1)
            self.running.append(Job(self.args.swarmgrid, body, self.workdir,
                                    self.args.test_job_delay))
        elif kind == "ERROR":
            lease = body.get("lease")
            log("the coordinator refused %s: %s"
                % ("job %d" % lease["job"] if lease else "a message", body["error"]))
        elif kind == "RECONNECT":
            # Our leases are gone with the registration; their results would be dropped.
            log("RECONNECT (%s): registering again" % body["reason"])
            for job in self.running:
                job.kill()
            self.running = []
            self.connect()
        elif kind == "DONE":
            log("done: " + body["reason"])
            return 0
        # HEARTBEAT: being heard is all it says.
        return None

    def run(self):
        self.connect()
        poller = zmq.Poller()
        while True:
            now = time.monotonic()
            if not self.registered and now - self.last_contact > self.args.patience:
                log("giving up: no coordinator at %s for %.1f s"
                    % (self.args.connect, now - self.last_contact))
                return 3
            if now - self.last_heard > LIVENESS * self.interval:
                log("the coordinator at %s is silent (%.1f s): new connection"
                    % (self.args.connect, now - self.last_heard))
                self.connect()
            if now - self.last_sent >= self.interval:
                self.send("HEARTBEAT")

            poller.register(self.socket, zmq.POLLIN)
            events = dict(poller.poll(50))
            poller.unregister(self.socket)
            if events.get(self.socket):
                while True:
                    try:
                        frames = self.socket.recv_multipart(zmq.NOBLOCK)
                    except zmq.Again:
                        break
                    self.last_heard = self.last_contact = time.monotonic()
                    if len(frames) != 2:
                        log("ignored a message of %d frames" % len(frames))
                        continue
                    kind = frames[0].decode("ascii", "replace")
                    body = json.loads(frames[1])
                    if body.get("protocol") != PROTOCOL and kind != "REFUSE":
                        log("the coordinator speaks protocol %s" % body.get("protocol"))
                        return 4
                    status = self.handle(kind, body)
                    if status is not None:
                        return status
                    if kind == "RECONNECT":
                        break  # the old socket is closed

            for job in list(self.running):
                outcome = job.outcome()
                if outcome is not None:
                    self.running.remove(job)
                    if self.registered:
                        self.send(*outcome)
            self.refill()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--connect", required=True, help="the coordinator's endpoint")
    parser.add_argument("--swarmgrid", required=True, help="the swarmgrid binary for simulate")
    parser.add_argument("--name", default="%s/%d" % (socket.gethostname(), os.getpid()))
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--patience", type=float, default=60.0, help="seconds")
    parser.add_argument("--test-job-delay", type=float, default=0.0,
                        help="seconds to wait before each job (tests)")
    parser.add_argument("--sim-version", type=int,
                        help="default: the sim_version of --swarmgrid, which runs the jobs")
    args = parser.parse_args()
    if args.sim_version is None:
        version = subprocess.run([args.swarmgrid, "--version"], capture_output=True, text=True,
                                 check=True).stdout
        args.sim_version = int(version.split("sim_version:")[1].split()[0])
    try:
        status = Worker(args).run()
    except KeyboardInterrupt:
        status = 130
    sys.exit(status)


if __name__ == "__main__":
    main()
