"""A whole lab ILC loop, with the daemon's virtual stage standing in for the rig.

The session is a *lab* session: fftuned issues the feedforward, "the rig" runs it and the trial is
uploaded with what was applied. Here the rig is a second axis of the same preset simulated by the
daemon (POST /axes/{id}/simulate with the issued u_ff); on a real stage replace run_on_rig() by
the rig's own I/O.

    python3 examples/lab_ilc.py http://127.0.0.1:8080
"""
from __future__ import annotations

import sys
from typing import List, Tuple

import fftune


def run_on_rig(client: fftune.Client, rig_axis: int, reference_id: int, u_ff) -> Tuple[list, list, list]:
    """Runs one trial with u_ff applied; returns the measured (e, u_fb, u_ff as applied)."""
    trial = client.simulate(rig_axis, reference_id, feedforward=u_ff)
    s = client.trial_signals(trial.id)
    return s.e, s.u_fb, s.u_ff


def lab_ilc(url: str, iterations: int = 6) -> Tuple[fftune.IlcState, List[float]]:
    client = fftune.Client(url)
    axis = client.create_axis("x stage (lab)", preset="dai-double-mass")
    rig = client.create_axis("x stage (the rig)", preset="dai-double-mass")
    ref = client.create_reference("trajectory one", kind="fourth_order", sample_time=axis.sample_time, distance=0.06,
                                  velocity=0.6, acceleration=30, jerk=2000, snap=6e6, lead_in=0.01, dwell=0.05)
    session = client.create_ilc_session(axis.id, ref.id, stage="lab", u_limit=2000)
    for w in session.warnings:
        print("warning:", w)
    history: List[float] = []
    for _ in range(iterations):
        if session.done:
            break
        issued = session.next_feedforward()
        e, u_fb, applied = run_on_rig(client, rig.id, ref.id, issued.u_ff)
        state = session.upload(e=e, u_fb=u_fb, u_ff=applied)
        history.append(fftune.rms(e))
        print("iteration %d: rms %.3g m, %s" % (state.iteration, history[-1], state.status))
    return session.state, history


if __name__ == "__main__":
    final, errors = lab_ilc(sys.argv[1] if len(sys.argv) > 1 else "http://127.0.0.1:8080")
    print("session %d %s: rms %.3g m -> %.3g m" % (final.id, final.status, errors[0], errors[-1]))
