#!/usr/bin/python3
"""Scale-out over PostgreSQL (issue 8): a batch of 20 `deltaf_search` jobs (10 000 samples, the
default 7 056 candidates) submitted at once, timed from the first submission to the last job
finished, on ONE fftuned and then on TWO fftuned sharing one PostgreSQL schema — each daemon with
one job worker and one compute thread (a 2-core machine: one core per daemon, as two single-core
hosts would be). Two sources of the jobs' data:

  - explicit: each job carries its target and input arrays (2 × 10 000 values, 415 KB of JSON);
  - stored ILC signals: each job names an ILC session (ilc_session_id) whose learned signal is
    in the database, as in a lab that searches ΔF for the ILC results it has; the 20 sessions
    (references of 9 900–10 000 samples on dai-double-mass, 2 learning iterations each) are made
    before the clock starts.

Checks that every job ran once (attempts 1), that both daemons took jobs, and that one and two
daemons selected the same ΔF for every job. Prints one markdown table. Python's standard library
only; psql on PATH.
usage: scaleout.py FFTUNED POSTGRES_SERVER_URL [--repetitions R]   (default R = 3)
"""
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request

from summary_row import summary_row

JOBS = 20
SAMPLES = 10_000


def request(base, method, path, body=None):
    """body: a JSON value, or bytes already encoded."""
    data = body if isinstance(body, bytes) else json.dumps(body).encode() if body is not None else None
    req = urllib.request.Request(base + path, data=data, method=method, headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=300) as r:
        return json.loads(r.read())


def wait(base, job_id):
    while True:
        job = request(base, "GET", "/jobs/%d?wait=60" % job_id)
        if job["status"] not in ("queued", "running"):
            return job


def psql(server, sql):
    subprocess.run(["psql", server, "-v", "ON_ERROR_STOP=1", "-qtAc", "SET client_min_messages = warning; " + sql], check=True, stdout=subprocess.DEVNULL)


def start(fftuned, storage, tmp, name):
    port_file = os.path.join(tmp, name + ".port")
    p = subprocess.Popen([fftuned, "serve", "--port", "0", "--storage", storage, "--workers", "1", "--compute-threads", "1",
                          "--port-file", port_file], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    for _ in range(400):
        if os.path.exists(port_file) and open(port_file).read().strip():
            return p, "http://127.0.0.1:%s/api/v1" % open(port_file).read().strip()
        time.sleep(0.025)
    p.kill()
    raise SystemExit("fftuned did not start")


def explicit_jobs(base):
    """20 explicit deltaf_search bodies (the data differ per job)."""
    bodies = []
    for seed in range(100, 100 + JOBS):
        rng = random.Random(seed)
        x = [rng.gauss(0.0, 1.0) for _ in range(SAMPLES)]
        target = [0.0, 0.0] + [0.5 * x[k] - 0.2 * x[k - 1] + 0.1 * x[k - 2] for k in range(2, SAMPLES)]
        bodies.append({"kind": "deltaf_search", "params": {"target": target, "input": x, "sample_time": 2e-4}})
    return bodies


def stored_ilc_jobs(base):
    """20 ILC sessions learned on the virtual stage (not timed); the bodies name them."""
    axis = request(base, "POST", "/axes", {"name": "scale-out", "preset": "dai-double-mass"})["id"]
    bodies = []
    for i in range(JOBS):
        # 10 000 samples at 0.2 ms: a move, then the dwell; each reference a little faster.
        ref = request(base, "POST", "/references", {"name": "move %d" % i, "sample_time": 2e-4, "kind": "fourth_order", "distance": 0.06,
                                                     "velocity": 0.6 + 0.005 * i, "acceleration": 30, "jerk": 2000, "snap": 6e6,
                                                     "lead_in": 0.01, "dwell": 1.853})
        if abs(ref["length"] - SAMPLES) > SAMPLES // 100:
            raise SystemExit("reference %d has %d samples, not about %d" % (i, ref["length"], SAMPLES))
        session = request(base, "POST", "/axes/%d/ilc-sessions" % axis, {"reference_id": ref["id"]})["id"]
        job = wait(base, request(base, "POST", "/ilc-sessions/%d/run" % session, {"iterations": 2})["job_id"])
        if job["status"] != "succeeded":
            raise SystemExit("ILC session %d: %s" % (session, job.get("error")))
        bodies.append({"kind": "deltaf_search", "params": {"ilc_session_id": session}})
    return bodies


def batch(fftuned, server, daemons, make_jobs):
    schema = "scaleout_%d_%d" % (os.getpid(), daemons)
    psql(server, "DROP SCHEMA IF EXISTS %s CASCADE; CREATE SCHEMA %s" % (schema, schema))
    storage = server + ("&" if "?" in server else "?") + "options=-csearch_path%3D" + schema
    with tempfile.TemporaryDirectory() as tmp:
        procs = [start(fftuned, storage, tmp, "d%d" % i) for i in range(daemons)]
        try:
            bases = [b for _, b in procs]
            # The bodies are encoded before the clock starts, as they are made before it: the
            # figure is the daemons' time, not Python's json.dumps of 2 × 10⁴ floats per job.
            bodies = [json.dumps(b).encode() for b in make_jobs(bases[0])]
            t0 = time.perf_counter()
            ids = [request(bases[i % daemons], "POST", "/jobs", body)["id"] for i, body in enumerate(bodies)]
            jobs = [wait(bases[0], i) for i in ids]
            elapsed = time.perf_counter() - t0
        finally:
            for p, _ in procs:
                p.terminate()
                p.wait()
    psql(server, "DROP SCHEMA %s CASCADE" % schema)
    bad = [j for j in jobs if j["status"] != "succeeded" or j["attempts"] != 1]
    if bad:
        raise SystemExit("jobs not run exactly once: %s" % [(j["id"], j["status"], j["attempts"]) for j in bad])
    workers = {j["worker"].split("/")[1] for j in jobs}
    return elapsed, len(workers), [j["result"]["best"] for j in jobs]


def main():
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    fftuned, server = sys.argv[1], sys.argv[2]
    repetitions = int(sys.argv[sys.argv.index("--repetitions") + 1]) if "--repetitions" in sys.argv else 3
    print("| figure (median of %d) | one fftuned | two fftuned (one PostgreSQL) | speed-up |" % repetitions)
    print("| --- | --- | --- | --- |")
    for source, make_jobs in (("explicit arrays in each job (415 KB)", explicit_jobs), ("stored ILC signals (ilc_session_id)", stored_ilc_jobs)):
        one, two = [], []
        for _ in range(repetitions):
            t, _, best_one = batch(fftuned, server, 1, make_jobs)
            one.append(t)
            t, daemons_used, best_two = batch(fftuned, server, 2, make_jobs)
            two.append(t)
            if best_one != best_two:
                raise SystemExit("two daemons selected other ΔF than one (%s)" % source)
            if daemons_used != 2:
                raise SystemExit("only %d daemon took jobs (%s)" % (daemons_used, source))
        print("  %s: one %s s, two %s s" % (source, " ".join("%.2f" % t for t in one), " ".join("%.2f" % t for t in two)), file=sys.stderr)
        m1, m2 = statistics.median(one), statistics.median(two)
        figure = "%d deltaf_search jobs, about %d samples, 7 056 candidates, 1 core per daemon; data: %s" % (JOBS, SAMPLES, source)
        print("| %s | %.2f s | %.2f s | %.2f× |" % (figure, m1, m2, m1 / m2))
        summary_row(figure + "; two fftuned on one PostgreSQL", m2, "the same batch on one fftuned", m1,
                    "same selections, every job run once; target about 2× (taken as ≥ 1.8×): %s" % ("met" if m1 / m2 >= 1.8 else "NOT met"))


if __name__ == "__main__":
    main()
