#!/usr/bin/python3
"""Scale-out over PostgreSQL (issue 8): a batch of 20 `deltaf_search` jobs (explicit target and
input, 10 000 samples, the default 7 056 candidates) submitted at once, timed from the first
submission to the last job finished, on ONE fftuned and then on TWO fftuned sharing one PostgreSQL
schema — each daemon with one job worker and one compute thread (a 2-core machine: one core per
daemon, as two single-core hosts would be). Checks that every job ran once (attempts 1) and that
both daemons took jobs. Prints one markdown table. Python's standard library only; psql on PATH.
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
    data = json.dumps(body).encode() if body is not None else None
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


def params(seed):
    rng = random.Random(seed)
    x = [rng.gauss(0.0, 1.0) for _ in range(SAMPLES)]
    target = [0.0, 0.0] + [0.5 * x[k] - 0.2 * x[k - 1] + 0.1 * x[k - 2] for k in range(2, SAMPLES)]
    return {"target": target, "input": x, "sample_time": 2e-4}


def batch(fftuned, server, daemons, bodies):
    schema = "scaleout_%d_%d" % (os.getpid(), daemons)
    psql(server, "DROP SCHEMA IF EXISTS %s CASCADE; CREATE SCHEMA %s" % (schema, schema))
    storage = server + ("&" if "?" in server else "?") + "options=-csearch_path%3D" + schema
    with tempfile.TemporaryDirectory() as tmp:
        procs = [start(fftuned, storage, tmp, "d%d" % i) for i in range(daemons)]
        try:
            bases = [b for _, b in procs]
            t0 = time.perf_counter()
            ids = [request(bases[i % daemons], "POST", "/jobs", {"kind": "deltaf_search", "params": p})["id"] for i, p in enumerate(bodies)]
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
    bodies = [params(100 + i) for i in range(JOBS)]
    one, two = [], []
    for _ in range(repetitions):
        t, _, best_one = batch(fftuned, server, 1, bodies)
        one.append(t)
        t, daemons_used, best_two = batch(fftuned, server, 2, bodies)
        two.append(t)
        if best_one != best_two:
            raise SystemExit("two daemons selected other ΔF than one")
        if daemons_used != 2:
            raise SystemExit("only %d daemon took jobs" % daemons_used)
    m1, m2 = statistics.median(one), statistics.median(two)
    print("| figure | one fftuned | two fftuned (one PostgreSQL) | speed-up |")
    print("| --- | --- | --- | --- |")
    print("| %d deltaf_search jobs, %d samples, 7 056 candidates, 1 core per daemon (median of %d) | %.2f s | %.2f s | %.2f× |"
          % (JOBS, SAMPLES, repetitions, m1, m2, m1 / m2))
    summary_row("%d deltaf_search jobs on two fftuned sharing one PostgreSQL (1 core each)" % JOBS, m2, "the same batch on one fftuned", m1,
                "same selections, every job run once; target about 2× (taken as ≥ 1.8×): %s" % ("met" if m1 / m2 >= 1.8 else "NOT met"))


if __name__ == "__main__":
    main()
