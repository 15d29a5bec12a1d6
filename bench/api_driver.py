#!/usr/bin/python3
"""Whole operations through the HTTP API, timed from the client as a lab script sees them
(issue 8's driver for the API and whole jobs). Starts its own fftuned on a temporary database,
then measures, each the median of R runs:

  - the seed 000 `pipeline` job on dai-double-mass (learn ILC, fit acc/jerk/snap, relearn, ΔF
    search over the default 7 056 candidates, evaluate on trajectories one and two): submit →
    finished, with ?wait= (no polling delay);
  - ingest of a 100 000-sample trial (e, y, u_ff, u_fb: 400 000 values) as JSON and as CSV:
    request → 201, stored;
  - the 1000 × 600 PNG of that trial's 100 000-point error.

Prints one markdown table: figure, time, target, met. Python's standard library only.
usage: api_driver.py FFTUNED [--repetitions R]   (default R = 5)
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


def request(base, method, path, body=None, content_type="application/json"):
    data = None
    if body is not None:
        data = body if isinstance(body, bytes) else json.dumps(body).encode()
    req = urllib.request.Request(base + path, data=data, method=method, headers={"Content-Type": content_type})
    with urllib.request.urlopen(req, timeout=120) as r:
        return r.status, r.read()


def timed(f, repetitions):
    times = []
    for _ in range(repetitions):
        start = time.perf_counter()
        f()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main():
    fftuned = sys.argv[1]
    repetitions = int(sys.argv[sys.argv.index("--repetitions") + 1]) if "--repetitions" in sys.argv else 5
    with tempfile.TemporaryDirectory() as tmp:
        port_file = os.path.join(tmp, "port")
        daemon = subprocess.Popen([fftuned, "serve", "--port", "0", "--storage", "sqlite:" + os.path.join(tmp, "db.sqlite"),
                                   "--port-file", port_file], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            for _ in range(400):
                if os.path.exists(port_file) and open(port_file).read().strip():
                    break
                time.sleep(0.025)
            base = "http://127.0.0.1:%s/api/v1" % open(port_file).read().strip()
            rows = measure(base, repetitions)
        finally:
            daemon.terminate()
            daemon.wait()
    print("| figure (through the API, client wall time, median of %d) | time | target | met |" % repetitions)
    print("| --- | --- | --- | --- |")
    for name, seconds, target in rows:
        print("| %s | %.1f ms | ≤ %g ms | %s |" % (name, 1e3 * seconds, 1e3 * target, "yes" if seconds <= target else "NO"))
        summary_row(name + ", through the API", seconds, "target", target, "met" if seconds <= target else "NOT met")


def measure(base, repetitions):
    _, body = request(base, "POST", "/axes", {"name": "dai", "preset": "dai-double-mass"})
    axis = json.loads(body)["id"]
    one = {"name": "trajectory one", "sample_time": 2e-4, "kind": "fourth_order", "distance": 0.06, "velocity": 0.6,
           "acceleration": 30, "jerk": 2000, "snap": 6e6, "lead_in": 0.01, "dwell": 0.05}
    two = dict(one, name="trajectory two", velocity=0.7, acceleration=25, jerk=2500)
    r1 = json.loads(request(base, "POST", "/references", one)[1])["id"]
    r2 = json.loads(request(base, "POST", "/references", two)[1])["id"]

    def pipeline():
        job = json.loads(request(base, "POST", "/jobs", {"kind": "pipeline", "params": {
            "axis_id": axis, "reference_id": r1, "evaluate_reference_ids": [r2]}})[1])["id"]
        while True:
            j = json.loads(request(base, "GET", "/jobs/%d?wait=30" % job)[1])
            if j["status"] not in ("queued", "running"):
                break
        if j["status"] != "succeeded":
            raise RuntimeError("pipeline job %d: %s %s" % (job, j["status"], j.get("error")))

    rows = [("seed 000 pipeline job (ΔF over 7 056 candidates, 2 references)", timed(pipeline, repetitions), 1.0)]

    n = 100_000
    rnd = random.Random(1)
    signals = {k: [rnd.gauss(0.0, 1e-6) for _ in range(n)] for k in ("e", "y", "u_ff", "u_fb")}
    as_json = json.dumps({"signals": signals}).encode()
    lines = ["e,y,u_ff,u_fb"] + ["%.17g,%.17g,%.17g,%.17g" % tuple(signals[k][i] for k in ("e", "y", "u_ff", "u_fb")) for i in range(n)]
    as_csv = ("\n".join(lines) + "\n").encode()
    trial = {}

    def ingest_json():
        status, body = request(base, "POST", "/axes/%d/trials" % axis, as_json)
        assert status == 201, status
        trial["id"] = json.loads(body)["id"]

    def ingest_csv():
        status, _ = request(base, "POST", "/axes/%d/trials" % axis, as_csv, "text/csv")
        assert status == 201, status

    rows.append(("ingest: 100 000-sample trial (4 signals) as JSON, %.1f MB" % (len(as_json) / 1e6), timed(ingest_json, repetitions), 0.1))
    rows.append(("ingest: the same trial as CSV, %.1f MB" % (len(as_csv) / 1e6), timed(ingest_csv, repetitions), 0.1))

    def png():
        status, body = request(base, "GET", "/trials/%d/plots/error.png?width=1000&height=600" % trial["id"])
        assert status == 200 and body[:4] == b"\x89PNG"

    rows.append(("1000 × 600 PNG of the trial's 100 000-point error", timed(png, repetitions), 0.05))
    return rows


if __name__ == "__main__":
    main()
