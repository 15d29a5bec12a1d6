#!/usr/bin/python3
"""Load test (issue 9): N concurrent clients against one fftuned on loopback for a bounded time.

Starts its own fftuned on a temporary SQLite database (its default flags), creates an axis, then
for --seconds S runs --clients N threads, each on its own keep-alive connection, drawing requests
from a fixed mix (seeded):

  upload_json  POST /axes/{id}/trials, JSON, 10 000–100 000 samples of e, y, u_fb   20 %
  upload_csv   the same as CSV                                                     20 %
  plot_png     GET /trials/{id}/plots/error.png?width=800&height=500 (a stored trial) 20 %
  report       GET /reports/axes/{id} or GET /reports                               15 %
  health       GET /health                                                         15 %
  trial        GET /trials/{id}                                                    10 %

The first half runs without jobs; in the second half one more thread keeps the job workers
saturated with `deltaf_search` jobs (--job-samples explicit target and input, the default
7 056 candidates), always two submitted and not finished, waiting on the oldest with
GET /jobs/{id}?wait=30. Figures per request kind and half: count, p50, p99, max. Also the
throughput, fftuned's peak RSS (VmHWM of /proc/PID/status) and checks that fail the run (exit
status 1): no 5xx, no connection error or timeout, the stored trials equal the 2xx uploads
(counted through the API after the run), every job succeeded.

Python's standard library only (Debian's python3).
usage: loadtest.py FFTUNED [--seconds S] [--clients N] [--max-samples M] [--job-samples J] [--json FILE]
       (defaults S = 60, N = 8, M = 100000, J = 60000; upload bodies of 10 000 … M samples)
"""
import http.client
import json
import os
import random
import statistics
import subprocess
import sys
import tempfile
import threading
import time

MIX = [("upload_json", 20), ("upload_csv", 20), ("plot_png", 20), ("report", 15), ("health", 15), ("trial", 10)]


def option(name, default, kind=int):
    return kind(sys.argv[sys.argv.index(name) + 1]) if name in sys.argv else default


class Client:
    """One keep-alive connection; reconnects after an error (counted by the caller). fftuned
    closes a connection idle for --keep-alive-s (5 s) without reading from it; a request that
    finds its reused connection closed that way is sent once more on a new one (as browsers do)."""

    stale_retries = 0

    def __init__(self, port, timeout=120):
        self.port, self.timeout, self.conn, self.used = port, timeout, None, False

    def request(self, method, path, body=None, content_type="application/json"):
        try:
            return self._once(method, path, body, content_type)
        except (http.client.RemoteDisconnected, ConnectionResetError, BrokenPipeError):
            if not self.used_before:
                raise
            Client.stale_retries += 1
            return self._once(method, path, body, content_type)

    def _once(self, method, path, body, content_type):
        if self.conn is None:
            self.conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=self.timeout)
            self.used = False
        self.used_before = self.used
        try:
            headers = {"Content-Type": content_type} if body is not None else {}
            self.conn.request(method, path if path.startswith("/reports") else "/api/v1" + path, body=body, headers=headers)
            r = self.conn.getresponse()
            data = r.read()
            self.used = True
            if r.getheader("Connection", "").lower() == "close":
                self.close()
            return r.status, data
        except Exception:
            self.close()
            raise

    def close(self):
        if self.conn is not None:
            self.conn.close()
            self.conn = None


def start_daemon(fftuned, tmp):
    port_file = os.path.join(tmp, "port")
    log = open(os.path.join(tmp, "fftuned.log"), "w")
    p = subprocess.Popen([fftuned, "serve", "--port", "0", "--storage", "sqlite:" + os.path.join(tmp, "db.sqlite"), "--port-file", port_file],
                         stdout=log, stderr=subprocess.STDOUT)
    for _ in range(400):
        if os.path.exists(port_file) and open(port_file).read().strip():
            return p, int(open(port_file).read().strip())
        time.sleep(0.025)
    p.kill()
    raise SystemExit("fftuned did not start; its log: " + open(os.path.join(tmp, "fftuned.log")).read()[-2000:])


def bodies(max_samples, rnd):
    """Upload bodies prepared before the run (the client's own CPU would otherwise be measured)."""
    sizes = sorted({10_000, min(max_samples, 30_000), min(max_samples, 60_000), max_samples})
    out = []
    for n in sizes:
        sig = {k: [rnd.gauss(0.0, 1e-6) for _ in range(n)] for k in ("e", "y", "u_fb")}
        as_json = json.dumps({"signals": sig, "applied": {"run": "load"}}).encode()
        rows = "\n".join("%.9g,%.9g,%.9g" % (sig["e"][i], sig["y"][i], sig["u_fb"][i]) for i in range(n))
        as_csv = ("e,y,u_fb\n" + rows + "\n").encode()
        out.append((n, as_json, as_csv))
    return out


def percentile(values, q):
    if not values:
        return float("nan")
    s = sorted(values)
    return s[min(len(s) - 1, max(0, int(round(q * (len(s) - 1)))))]


def main():
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    fftuned = sys.argv[1]
    seconds = option("--seconds", 60.0, float)
    clients = option("--clients", 8)
    max_samples = option("--max-samples", 100_000)
    job_samples = option("--job-samples", 60_000)
    json_out = option("--json", "", str)
    rnd = random.Random(9)
    prepared = bodies(max_samples, rnd)
    rng_job = random.Random(1)
    x = [rng_job.gauss(0.0, 1.0) for _ in range(job_samples)]
    job_params = {"target": [0.0, 0.0] + [0.5 * x[k] - 0.2 * x[k - 1] + 0.1 * x[k - 2] for k in range(2, job_samples)],
                  "input": x, "sample_time": 2e-4}
    job_body = json.dumps({"kind": "deltaf_search", "params": job_params}).encode()

    with tempfile.TemporaryDirectory() as tmp:
        daemon, port = start_daemon(fftuned, tmp)
        try:
            summary = run(port, daemon.pid, seconds, clients, prepared, job_body)
        finally:
            daemon.terminate()
            daemon.wait()
            log = open(os.path.join(tmp, "fftuned.log")).read()
    summary["daemon_log_warnings"] = [line for line in log.splitlines() if "[warning]" in line or "[error]" in line][:20]
    report(summary)
    if json_out:
        with open(json_out, "w") as f:
            json.dump(summary, f, indent=1)
    if summary["failures"]:
        raise SystemExit("load test FAILED: " + "; ".join(summary["failures"]))


def run(port, pid, seconds, clients, prepared, job_body):
    setup = Client(port)
    axis = json.loads(setup.request("POST", "/axes", json.dumps({"name": "load", "preset": "dai-double-mass"}).encode())[1])["id"]
    trial_ids = []
    for n, as_json, _ in prepared[:1]:
        status, body = setup.request("POST", "/axes/%d/trials" % axis, as_json)
        assert status == 201, (status, body[:300])
        trial_ids.append(json.loads(body)["id"])
    initial_trials = len(trial_ids)
    lock = threading.Lock()
    samples = []  # (kind, half, seconds, status)
    errors = []
    uploaded = {"2xx": 0, "bytes": 0}
    jobs = {"submitted": [], "finished": [], "durations": []}
    rss = {"max_kib": 0}
    t0 = time.perf_counter()
    half_at, end_at = t0 + seconds / 2, t0 + seconds
    stop = threading.Event()

    def half(t):
        return "no jobs" if t < half_at else "jobs running"

    def record(kind, started, status):
        with lock:
            samples.append((kind, half(started), time.perf_counter() - started, status))

    def client_loop(seed):
        r = random.Random(seed)
        c = Client(port)
        kinds = [k for k, w in MIX for _ in range(w)]
        while time.perf_counter() < end_at:
            kind = r.choice(kinds)
            started = time.perf_counter()
            try:
                if kind in ("upload_json", "upload_csv"):
                    n, as_json, as_csv = r.choice(prepared)
                    body = as_json if kind == "upload_json" else as_csv
                    status, data = c.request("POST", "/axes/%d/trials" % axis, body, "application/json" if kind == "upload_json" else "text/csv")
                    if 200 <= status < 300:
                        with lock:
                            uploaded["2xx"] += 1
                            uploaded["bytes"] += len(body)
                            trial_ids.append(json.loads(data)["id"])
                elif kind == "plot_png":
                    with lock:
                        tid = r.choice(trial_ids)
                    status, data = c.request("GET", "/trials/%d/plots/error.png?width=800&height=500" % tid)
                    if status == 200 and data[:4] != b"\x89PNG":
                        status = -2
                elif kind == "report":
                    status, _ = c.request("GET", "/reports/axes/%d" % axis if r.random() < 0.7 else "/reports")
                elif kind == "health":
                    status, _ = c.request("GET", "/health")
                else:
                    with lock:
                        tid = r.choice(trial_ids)
                    status, _ = c.request("GET", "/trials/%d" % tid)
                record(kind, started, status)
            except Exception as e:  # a connection error or timeout: a failure of the run
                with lock:
                    errors.append("%s: %s" % (kind, e))
        c.close()

    def job_loop():
        c = Client(port)
        outstanding = []
        while not stop.is_set() and time.perf_counter() < half_at:
            time.sleep(0.05)
        while time.perf_counter() < end_at or outstanding:
            try:
                while len(outstanding) < 2 and time.perf_counter() < end_at:
                    started = time.perf_counter()
                    status, data = c.request("POST", "/jobs", job_body)
                    record("job_submit", started, status)
                    if status != 202:
                        with lock:
                            errors.append("job submit answered %d: %s" % (status, data[:200]))
                        break
                    outstanding.append((json.loads(data)["id"], started))
                    with lock:
                        jobs["submitted"].append(outstanding[-1][0])
                if not outstanding:
                    break
                job_id, submitted = outstanding[0]
                status, data = c.request("GET", "/jobs/%d?wait=30" % job_id)
                job = json.loads(data)
                if job["status"] in ("queued", "running"):
                    if time.perf_counter() > end_at + 300:
                        with lock:
                            errors.append("job %d still %s 300 s after the run" % (job_id, job["status"]))
                        break
                    continue
                outstanding.pop(0)
                with lock:
                    jobs["finished"].append((job_id, job["status"], job.get("error")))
                    jobs["durations"].append(time.perf_counter() - submitted)
            except Exception as e:
                with lock:
                    errors.append("job: %s" % e)
                break
        c.close()

    def rss_loop():
        while not stop.is_set():
            try:
                for line in open("/proc/%d/status" % pid):
                    if line.startswith("VmRSS:"):
                        rss["max_kib"] = max(rss["max_kib"], int(line.split()[1]))
            except OSError:
                pass
            stop.wait(0.25)

    threads = [threading.Thread(target=client_loop, args=(100 + i,)) for i in range(clients)]
    threads += [threading.Thread(target=job_loop), threading.Thread(target=rss_loop)]
    for t in threads:
        t.start()
    for t in threads[:-1]:
        t.join()
    elapsed = time.perf_counter() - t0
    stop.set()
    threads[-1].join()
    hwm_kib = 0
    for line in open("/proc/%d/status" % pid):
        if line.startswith("VmHWM:"):
            hwm_kib = int(line.split()[1])
    stored = json.loads(setup.request("GET", "/axes/%d/trials?limit=1" % axis)[1])["total"]

    failures = []
    fivexx = [s for s in samples if s[3] >= 500]
    if fivexx:
        failures.append("%d answers were 5xx (%s)" % (len(fivexx), sorted({s[3] for s in fivexx})))
    bad = [s for s in samples if s[3] < 0 or (s[3] >= 400 and s[3] < 500)]
    if bad:
        failures.append("%d answers were 4xx or not PNG (%s)" % (len(bad), sorted({(s[0], s[3]) for s in bad})[:5]))
    if errors:
        failures.append("%d connection errors or timeouts, e.g. %s" % (len(errors), errors[:3]))
    if stored != initial_trials + uploaded["2xx"]:
        failures.append("stored trials %d != %d set up + %d uploads answered 2xx" % (stored, initial_trials, uploaded["2xx"]))
    not_ok = [j for j in jobs["finished"] if j[1] != "succeeded"]
    if not_ok or len(jobs["finished"]) != len(jobs["submitted"]):
        failures.append("jobs: %d submitted, %d finished, not succeeded: %s" % (len(jobs["submitted"]), len(jobs["finished"]), not_ok[:3]))

    by = {}
    for kind, h, sec, status in samples:
        by.setdefault((kind, h), []).append(sec)
    rows = []
    for (kind, h), secs in sorted(by.items()):
        rows.append({"kind": kind, "half": h, "count": len(secs), "p50_ms": 1e3 * statistics.median(secs),
                     "p99_ms": 1e3 * percentile(secs, 0.99), "max_ms": 1e3 * max(secs)})
    return {"seconds": elapsed, "clients": clients, "requests": len(samples), "throughput_per_s": len(samples) / elapsed,
            "uploads_2xx": uploaded["2xx"], "upload_mb_per_s": uploaded["bytes"] / 1e6 / elapsed, "stored_trials": stored,
            "initial_trials": initial_trials, "jobs_submitted": len(jobs["submitted"]), "jobs_finished": len(jobs["finished"]),
            "job_seconds_median": statistics.median(jobs["durations"]) if jobs["durations"] else None,
            "peak_rss_mib": hwm_kib / 1024, "max_sampled_rss_mib": rss["max_kib"] / 1024,
            "status_counts": {str(s): n for s, n in sorted(count_statuses(samples).items())},
            "stale_keep_alive_retries": Client.stale_retries, "rows": rows, "failures": failures, "errors": errors[:10], "cpus": os.cpu_count()}


def count_statuses(samples):
    out = {}
    for s in samples:
        out[s[3]] = out.get(s[3], 0) + 1
    return out


def report(s):
    print("load test: %d clients for %.1f s on loopback, %d CPUs: %d requests (%.1f/s), %d uploads answered 2xx (%.1f MB/s), "
          "stored trials %d (= %d set up + %d), %d deltaf_search jobs (median %.1f s from submission to end), fftuned peak RSS %.0f MiB; "
          "statuses %s" % (s["clients"], s["seconds"], s["cpus"], s["requests"], s["throughput_per_s"], s["uploads_2xx"], s["upload_mb_per_s"],
                           s["stored_trials"], s["initial_trials"], s["uploads_2xx"], s["jobs_finished"], s["job_seconds_median"] or 0.0,
                           s["peak_rss_mib"], s["status_counts"]))
    print("| request | half | count | p50 | p99 | max |")
    print("| --- | --- | --- | --- | --- | --- |")
    for r in s["rows"]:
        print("| %s | %s | %d | %.1f ms | %.1f ms | %.1f ms |" % (r["kind"], r["half"], r["count"], r["p50_ms"], r["p99_ms"], r["max_ms"]))
    for w in s["daemon_log_warnings"]:
        print("fftuned: " + w)
    print("checks: " + ("all held" if not s["failures"] else "FAILED: " + "; ".join(s["failures"])))


if __name__ == "__main__":
    main()
