#!/usr/bin/python3
"""Each job kind's memory against its estimate (issue 19, "budgets per job"): starts its own
fftuned, and for every kind at two sizes runs one job and reads the daemon's peak RSS growth
over it (VmHWM after the job minus VmRSS before, with the peak reset through
/proc/PID/clear_refs). The estimate is what POST /api/v1/jobs answered in "estimate.bytes",
the figure the daemon compares with --job-memory-mb. An estimate below the measured peak is a
finding (exit status 1): the budget would let a job through that takes more than it says.

Prints one markdown table: kind, samples, measured MiB, estimated MiB, ratio.
usage: job_memory.py FFTUNED [--samples N1,N2]   (default 20000,100000)
Each job runs on a daemon of its own, so that heap another job freed is not reused unseen.
Python's standard library only.
"""
import json
import os
import subprocess
import sys
import tempfile
import time
import urllib.error
import urllib.request

from summary_row import summary_row


def call(base, method, path, body=None):
    data = json.dumps(body).encode() if body is not None else None
    req = urllib.request.Request(base + path, data=data, method=method, headers={"Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(req, timeout=600) as r:
            return r.status, json.loads(r.read() or b"{}")
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read() or b"{}")


def kib(pid, key):
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith(key + ":"):
                return int(line.split()[1])
    return 0


def reset_peak(pid):
    with open("/proc/%d/clear_refs" % pid, "w") as f:
        f.write("5")


def fourth_order(base, name, T, seconds):
    # A move of 10 mm, then at rest: `seconds` of samples at T.
    status, r = call(base, "POST", "/references", {"name": name, "sample_time": T, "kind": "fourth_order", "distance": 0.01,
                                                    "velocity": 0.2, "acceleration": 10, "jerk": 1000, "snap": 1e6, "lead_in": 0.01,
                                                    "dwell": seconds})
    assert status == 201, r
    return r["id"]


def wait(base, job_id):
    for _ in range(20):
        status, done = call(base, "GET", "/jobs/%d?wait=60" % job_id)
        if done.get("status") in ("succeeded", "failed", "cancelled"):
            return done
    return done


def run_job(base, pid, kind, params):
    time.sleep(0.2)
    before = kib(pid, "VmRSS")
    reset_peak(pid)
    status, job = call(base, "POST", "/jobs", {"kind": kind, "params": params})
    if status != 202:
        return None, "%d: %s" % (status, job.get("detail", str(job))), None
    done = wait(base, job["id"])
    peak = kib(pid, "VmHWM")
    if done.get("status") != "succeeded":
        return None, "%s: %s" % (done.get("status"), done.get("error", "")), job.get("estimate")
    return (peak - before) / 1024.0, "", job.get("estimate")


def case(base, kind, samples):
    """The params of `kind` at `samples` samples (about) of its reference, on a fresh daemon."""
    def axis(preset):
        return call(base, "POST", "/axes", {"name": preset, "preset": preset})[1]["id"]
    if kind == "pipeline":
        return {"axis_id": axis("dai-double-mass"), "reference_id": fourth_order(base, "r", 2e-4, samples * 2e-4 - 0.06), "ilc_iterations": 3,
                "d": [0, 5], "m": [0, 6], "n": [0, 6]}
    if kind == "deltaf_search":
        return {"target": [((i * 7919) % 1000) / 1000.0 - 0.5 for i in range(samples)],
                "input": [((i * 104729) % 997) / 997.0 - 0.5 for i in range(samples)], "sample_time": 2e-4, "d": [0, 5], "m": [0, 6], "n": [0, 6]}
    if kind in ("ilc_run", "ff_fit", "evaluate", "wvtf"):
        a = axis("dai-double-mass")
        r = fourth_order(base, "r", 2e-4, samples * 2e-4 - 0.06)
        if kind == "wvtf":
            status, trial = call(base, "POST", "/axes/%d/simulate" % a, {"reference_id": r})
            return {"trial_id": trial["id"], "window": 64, "lti_bandwidth_hz": 200.0}
        status, session = call(base, "POST", "/axes/%d/ilc-sessions" % a, {"reference_id": r, "stage": "sim"})
        assert status == 201, session
        if kind == "ilc_run":
            return {"session_id": session["id"], "iterations": 3}
        status, job = call(base, "POST", "/jobs", {"kind": "ilc_run", "params": {"session_id": session["id"], "iterations": 2}})
        wait(base, job["id"])
        if kind == "ff_fit":
            return {"ilc_session_id": session["id"]}
        status, job = call(base, "POST", "/jobs", {"kind": "ff_fit", "params": {"ilc_session_id": session["id"]}})
        done = wait(base, job["id"])
        return {"controller_id": done["result"]["controller_id"], "reference_ids": [r]}
    if kind == "tuning_run":
        a = axis("feng-piezo")
        r = fourth_order(base, "r", 1e-4, samples * 1e-4 - 0.07)
        status, session = call(base, "POST", "/axes/%d/tuning-sessions" % a, {"method": "iv", "stage": "sim",
                                                                              "terms": ["position", "velocity", "acceleration", "jerk"]})
        assert status == 201, session
        return {"session_id": session["id"], "reference_id": r, "iterations": 3}
    if kind in ("iv_tuning", "mdi_ilc", "compare", "noilc"):
        p = {"axis_id": axis("feng-piezo")}
        r = fourth_order(base, "r", 1e-4, samples * 1e-4 - 0.07)
        if kind == "iv_tuning":
            p.update({"reference_id": r, "iterations": 3, "terms": ["position", "velocity", "acceleration", "jerk"]})
        elif kind == "mdi_ilc":
            p.update({"reference_id": r, "iterations": 3})
        elif kind == "compare":
            p.update({"methods": ["zpetc", "noilc", "basis_ls"], "schedule": [{"reference_id": r, "iterations": 2}]})
        else:
            p.update({"reference_id": r, "iterations": 2})
        return p
    p = {"axis_id": axis("bristow-pkm"), "reference_id": fourth_order(base, "r", 2.5e-4, samples * 2.5e-4 - 0.06), "iterations": 2}
    if kind == "q_bandwidth_search":
        p.update({"start_hz": 250.0, "step_hz": 50.0, "max_hz": 300.0})
    else:
        p["lti_bandwidth_hz"] = 300.0
    return p


KINDS = ["pipeline", "ff_fit", "deltaf_search", "evaluate", "ilc_run", "iv_tuning", "mdi_ilc", "tuning_run", "compare", "noilc",
         "q_bandwidth_search", "wvtf", "ltv_q_tuning"]


def measure(fftuned, kind, samples):
    """One job on a daemon of its own: memory another job freed is not there to be reused."""
    with tempfile.TemporaryDirectory() as tmp:
        port_file = os.path.join(tmp, "port")
        daemon = subprocess.Popen([fftuned, "serve", "--port", "0", "--storage", "sqlite:" + os.path.join(tmp, "db.sqlite"),
                                   "--port-file", port_file, "--job-memory-mb", "8192", "--job-time-limit-s", "36000"],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            for _ in range(400):
                if os.path.exists(port_file) and open(port_file).read().strip():
                    break
                time.sleep(0.025)
            base = "http://127.0.0.1:%s/api/v1" % open(port_file).read().strip()
            return run_job(base, daemon.pid, kind, case(base, kind, samples))
        finally:
            daemon.terminate()
            daemon.wait(timeout=30)


def main():
    fftuned = sys.argv[1]
    sizes = [int(x) for x in sys.argv[sys.argv.index("--samples") + 1].split(",")] if "--samples" in sys.argv else [20000, 100000]
    rows, findings, ratios = [], 0, []
    start = time.perf_counter()
    for samples in sizes:
        for kind in KINDS:
            measured, error, estimate = measure(fftuned, kind, samples)
            if measured is None:
                rows.append((kind, samples, "—", "—", error[:80]))
                findings += 1
                continue
            est = estimate["bytes"] / 2**20
            ok = est >= measured
            findings += 0 if ok else 1
            ratios.append(est / max(measured, 0.1))
            rows.append((kind, samples, "%.1f" % measured, "%.1f" % est, "%.2f%s" % (ratios[-1], "" if ok else " UNDER")))
    if ratios:
        summary_row("job memory: every kind's estimate against its measured peak, %d jobs" % len(rows), time.perf_counter() - start, "target",
                    None, ("met" if findings == 0 else "NOT met (%d findings)" % findings) +
                    ": estimate / measured peak %.2f … %.2f" % (min(ratios), max(ratios)))
    print("| kind | samples | measured peak (MiB) | estimate (MiB) | estimate / measured |")
    print("| --- | --- | --- | --- | --- |")
    for r in rows:
        print("| %s | %d | %s | %s | %s |" % r)
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())
