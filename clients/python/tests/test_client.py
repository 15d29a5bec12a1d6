"""The client against a real fftuned (FFTUNED: the daemon binary; ctest sets it).

Each test class starts its own daemon on a free port with a fresh SQLite file, so what it asserts
is what the daemon answered, not a mock."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "src"))
sys.path.insert(0, os.path.join(HERE, "..", "examples"))

import fftune  # noqa: E402
import lab_ilc  # noqa: E402


class Daemon:
    def __init__(self):
        binary = os.environ.get("FFTUNED")
        if not binary or not os.path.exists(binary):
            raise unittest.SkipTest("FFTUNED is not set to the fftuned binary (ctest sets it)")
        self.dir = tempfile.mkdtemp(prefix="fftune-client-")
        port_file = os.path.join(self.dir, "port")
        self.log = open(os.path.join(self.dir, "log"), "w")
        self.proc = subprocess.Popen([binary, "serve", "--listen", "127.0.0.1", "--port", "0", "--port-file", port_file,
                                      "--storage", "sqlite:" + os.path.join(self.dir, "db")], stdout=self.log, stderr=subprocess.STDOUT)
        for _ in range(200):
            if os.path.exists(port_file) and open(port_file).read().strip():
                break
            if self.proc.poll() is not None:
                raise RuntimeError("fftuned exited: " + open(os.path.join(self.dir, "log")).read())
            time.sleep(0.05)
        self.url = "http://127.0.0.1:%s" % open(port_file).read().strip()

    def close(self):
        self.proc.terminate()
        self.proc.wait(timeout=30)
        self.log.close()
        shutil.rmtree(self.dir, ignore_errors=True)


class ClientTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.daemon = Daemon()
        cls.c = fftune.Client(cls.daemon.url)

    @classmethod
    def tearDownClass(cls):
        cls.daemon.close()

    def test_the_example_lab_loop_learns_the_move(self):
        state, errors = lab_ilc.lab_ilc(self.daemon.url, iterations=5)
        self.assertEqual(state.stage, "lab")
        self.assertEqual(len(errors), 5)
        self.assertGreater(errors[0], 1e-5)                # feedback alone: tens of µm
        self.assertLess(errors[-1], 1e-4 * errors[0])      # five trials later: four decades less
        self.assertEqual(len(state.history), 5)

    def test_an_upload_that_did_not_apply_the_issue_is_refused_naming_u_ff(self):
        axis = self.c.create_axis("refused", preset="dai-double-mass")
        ref = self.c.create_reference("t", kind="fourth_order", sample_time=axis.sample_time, distance=0.06, velocity=0.6,
                                      acceleration=30, jerk=2000, snap=6e6, lead_in=0.01, dwell=0.05)
        session = self.c.create_ilc_session(axis.id, ref.id, stage="lab", u_limit=2000)
        self.assertEqual(session.warnings, [])
        first = session.next_feedforward()
        e, u_fb, applied = lab_ilc.run_on_rig(self.c, axis.id, ref.id, first.u_ff)
        session.upload(e=e, u_fb=u_fb)  # by the feedforward_id of the issue it ran
        second = session.next_feedforward()
        self.assertNotEqual(second.feedforward_id, first.feedforward_id)
        with self.assertRaises(fftune.ApiError) as caught:
            session.upload(e=e, u_fb=u_fb, u_ff=[0.0] * len(e))  # the rig ran without it
        self.assertEqual(caught.exception.status, 409)
        self.assertEqual(caught.exception.field, "signals.u_ff")
        self.assertEqual(session.refresh().iteration, 1)  # nothing stored

    def test_a_session_on_a_reference_without_rest_carries_the_warning(self):
        axis = self.c.create_axis("moving", preset="dai-double-mass")
        ref = self.c.create_reference("t", kind="fourth_order", sample_time=axis.sample_time, distance=0.06, velocity=0.6,
                                      acceleration=30, jerk=2000, snap=6e6)
        session = self.c.create_ilc_session(axis.id, ref.id, stage="lab", u_limit=2000)
        self.assertEqual(len(session.warnings), 1)
        self.assertIn("samples at rest before the move", session.warnings[0])

    def test_jobs_wait_and_bad_params_name_the_field(self):
        axis = self.c.create_axis("jobs", preset="dai-double-mass")
        ref = self.c.create_reference("t", kind="fourth_order", sample_time=axis.sample_time, distance=0.06, velocity=0.6,
                                      acceleration=30, jerk=2000, snap=6e6, lead_in=0.01, dwell=0.05)
        job = self.c.run_job("pipeline", timeout=120, axis_id=axis.id, reference_id=ref.id, d=[0, 8], m=[0, 8], n=[0, 2])
        self.assertTrue(job.succeeded)
        self.assertIn("basis", job.result["controller_ids"])
        u = self.c.controller_feedforward(job.result["controller_ids"]["basis"], ref.id)
        self.assertEqual(len(u), ref.length)
        c_file = self.c.export_controller(job.result["controller_ids"]["basis"], "c")
        self.assertIn(b"fftune_ff_step", c_file)
        with self.assertRaises(fftune.ApiError) as caught:
            self.c.submit_job("pipeline", axis_id=axis.id, reference_id=ref.id, pole_margn=0.0)
        self.assertEqual(caught.exception.status, 400)
        self.assertEqual(caught.exception.field, "params.pole_margn")

    def test_a_rig_trial_goes_up_as_json_and_as_csv_and_comes_back_the_same(self):
        axis = self.c.create_axis("upload", preset="dai-double-mass")
        ref = self.c.create_reference("t", kind="fourth_order", sample_time=axis.sample_time, distance=0.01, velocity=0.1,
                                      acceleration=2, jerk=100, snap=1e4, lead_in=0.01, dwell=0.05)
        sim = self.c.trial_signals(self.c.simulate(axis.id, ref.id).id)
        for csv in (False, True):
            t = self.c.upload_trial(axis.id, ref.id, {"e": sim.e, "u_fb": sim.u_fb}, csv=csv)
            back = self.c.trial_signals(t.id)
            self.assertEqual(len(back.e), len(sim.e))
            self.assertLess(max(abs(a - b) for a, b in zip(back.e, sim.e)), 1e-12 * max(abs(v) for v in sim.e))


if __name__ == "__main__":
    unittest.main()
