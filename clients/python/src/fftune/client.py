"""The HTTP client of fftuned (standard library only).

Every call maps to one request of the API (docs/api.md in the repository); an error answer raises
``ApiError`` with the problem's status, detail and ``field`` (the JSON path of the offending
input). Signals are lists of numbers (one channel) or lists of per-channel lists.
"""
from __future__ import annotations

import json
import time
import urllib.error
import urllib.parse
import urllib.request
from typing import Any, Dict, Mapping, Optional, Tuple

from .errors import ApiError, JobFailed, WaitTimeout
from .records import (Axis, Controller, Feedforward, IlcState, Job, Reference, Signal, Signals, Trial,
                      TuningState)
from .signals import signals_to_csv

_API = "/api/v1"


class Client:
    """fftuned at ``url`` (``http://host:port``), with a bearer ``token`` when the daemon runs with
    ``--auth on``. ``timeout`` is per request in seconds (a job's ``wait`` adds its own)."""

    def __init__(self, url: str = "http://127.0.0.1:8080", token: Optional[str] = None, timeout: float = 60.0):
        self.url = url.rstrip("/")
        self.token = token
        self.timeout = timeout

    # ---- transport ------------------------------------------------------------------------------

    def request(self, method: str, path: str, body: Any = None, query: Optional[Mapping[str, Any]] = None,
                content_type: Optional[str] = None, accept: str = "application/json",
                timeout: Optional[float] = None) -> Tuple[int, Dict[str, str], bytes]:
        """One request; ``body`` is JSON-encoded unless it is bytes or str (then sent as is with
        ``content_type``). Returns (status, headers, body); raises ApiError for 4xx/5xx."""
        url = self.url + (path if path.startswith("/api/") or path.startswith("/reports") else _API + path)
        if query:
            url += "?" + urllib.parse.urlencode({k: v for k, v in query.items() if v is not None})
        data: Optional[bytes] = None
        headers = {"Accept": accept}
        if body is not None:
            if isinstance(body, bytes):
                data = body
            elif isinstance(body, str):
                data = body.encode("utf-8")
            else:
                data = json.dumps(body, allow_nan=False).encode("utf-8")
                content_type = content_type or "application/json"
            headers["Content-Type"] = content_type or "application/octet-stream"
        elif method in ("POST", "PUT", "PATCH"):
            data = b""  # an empty body answers at once (Content-Length: 0)
        if self.token:
            headers["Authorization"] = "Bearer " + self.token
        req = urllib.request.Request(url, data=data, method=method, headers=headers)
        try:
            with urllib.request.urlopen(req, timeout=timeout or self.timeout) as r:
                return r.status, dict(r.headers.items()), r.read()
        except urllib.error.HTTPError as e:
            raise ApiError.from_response(e.code, e.reason, e.headers.get("Content-Type", ""), e.read(), method, url) from None

    def get(self, path: str, **query: Any) -> Dict[str, Any]:
        return self._json("GET", path, query=query)

    def post(self, path: str, body: Any = None, **query: Any) -> Dict[str, Any]:
        return self._json("POST", path, body, query=query)

    def _json(self, method: str, path: str, body: Any = None, query: Optional[Mapping[str, Any]] = None,
              timeout: Optional[float] = None, content_type: Optional[str] = None) -> Dict[str, Any]:
        _, _, raw = self.request(method, path, body, query, content_type, timeout=timeout)
        return json.loads(raw.decode("utf-8")) if raw else {}

    # ---- axes, references, trials ---------------------------------------------------------------

    def health(self) -> Dict[str, Any]:
        return self.get("/health")

    def create_axis(self, name: str, preset: Optional[str] = None, **definition: Any) -> Axis:
        """From a preset (``dai-double-mass``, ``feng-piezo``, ``boeren-two-mass``, ``bristow-pkm``) or
        from explicit models: ``sample_time``, ``plant``, ``feedback``, … as docs/api.md shows."""
        body = dict(definition, name=name)
        if preset is not None:
            body["preset"] = preset
        return Axis.from_json(self.post("/axes", body))

    def axis(self, axis_id: int) -> Axis:
        return Axis.from_json(self.get("/axes/%d" % axis_id))

    def create_reference(self, name: str, kind: str, sample_time: float, **params: Any) -> Reference:
        """``kind`` ``fourth_order`` (distance, velocity, acceleration, jerk, snap, lead_in, dwell),
        ``triangle``, ``star`` or ``samples`` (position)."""
        return Reference.from_json(self.post("/references", dict(params, name=name, kind=kind, sample_time=sample_time)))

    def reference_signals(self, reference_id: int) -> Dict[str, Any]:
        return self.get("/references/%d/signals" % reference_id)

    def simulate(self, axis_id: int, reference_id: int, feedforward: Optional[Signal] = None,
                 controller_id: Optional[int] = None, seed: Optional[int] = None) -> Trial:
        """One trial on the axis's virtual stage (stored), with a feedforward or a controller's."""
        body: Dict[str, Any] = {"reference_id": reference_id}
        if feedforward is not None:
            body["feedforward"] = list(feedforward)
        if controller_id is not None:
            body["controller_id"] = controller_id
        if seed is not None:
            body["seed"] = seed
        return Trial.from_json(self.post("/axes/%d/simulate" % axis_id, body))

    def upload_trial(self, axis_id: int, reference_id: int, signals: Mapping[str, Signal],
                     applied: Optional[Mapping[str, Any]] = None, csv: bool = False) -> Trial:
        """A trial measured on the rig: ``signals`` by name (``e``, ``u_fb``, ``u_ff``, ``y``, …), as
        JSON or (``csv=True``) as CSV."""
        path = "/axes/%d/trials" % axis_id
        if csv:
            return Trial.from_json(self._json("POST", path, signals_to_csv(signals), {"reference_id": reference_id}, content_type="text/csv"))
        body: Dict[str, Any] = {"reference_id": reference_id, "signals": {k: list(v) for k, v in signals.items()}}
        if applied is not None:
            body["applied"] = dict(applied)
        return Trial.from_json(self.post(path, body))

    def trial_signals(self, trial_id: int) -> Signals:
        return Signals.from_json(self.get("/trials/%d/signals" % trial_id))

    # ---- controllers and jobs ---------------------------------------------------------------------

    def controller(self, controller_id: int) -> Controller:
        return Controller.from_json(self.get("/controllers/%d" % controller_id))

    def controller_feedforward(self, controller_id: int, reference_id: int) -> Signal:
        return self.post("/controllers/%d/feedforward" % controller_id, {"reference_id": reference_id})["u_ff"]

    def export_controller(self, controller_id: int, fmt: str = "c") -> bytes:
        """``fmt`` ``c`` (a C99 file), ``mat`` or ``json``: the controller as a rig takes it."""
        _, _, raw = self.request("GET", "/controllers/%d/export" % controller_id, query={"format": fmt}, accept="*/*")
        return raw

    def submit_job(self, kind: str, **params: Any) -> Job:
        return Job.from_json(self.post("/jobs", {"kind": kind, "params": params}), self)

    def job(self, job_id: int) -> Job:
        return Job.from_json(self.get("/jobs/%d" % job_id), self)

    def cancel_job(self, job_id: int) -> Job:
        return Job.from_json(self.post("/jobs/%d/cancel" % job_id), self)

    def job_signal(self, job_id: int, name: str) -> Dict[str, Any]:
        return self.get("/jobs/%d/signals/%s" % (job_id, urllib.parse.quote(name, safe="")))

    def wait_job(self, job_id: int, timeout: Optional[float] = None, check: bool = True) -> Job:
        """Long-polls (``?wait=``, at most 60 s a request) until the job ends. ``check``: a failed or
        cancelled job raises JobFailed. ``timeout`` (s, None: no limit) raises WaitTimeout."""
        start = time.monotonic()
        while True:
            left = None if timeout is None else timeout - (time.monotonic() - start)
            wait = 60.0 if left is None else max(0.0, min(60.0, left))
            job = Job.from_json(self._json("GET", "/jobs/%d" % job_id, query={"wait": "%g" % wait}, timeout=wait + self.timeout), self)
            if job.done:
                if check and not job.succeeded:
                    raise JobFailed(job)
                return job
            if left is not None and left <= 0.0:
                raise WaitTimeout(job, timeout)

    def run_job(self, kind: str, timeout: Optional[float] = None, **params: Any) -> Job:
        """Submits and waits: the finished job (JobFailed if it failed)."""
        return self.wait_job(self.submit_job(kind, **params).id, timeout=timeout)

    # ---- the lab loop -----------------------------------------------------------------------------

    def create_ilc_session(self, axis_id: int, reference_id: int, stage: str = "lab", **params: Any) -> "IlcSession":
        """An ILC session (``stage`` ``lab``: the rig runs the trials; ``u_limit`` is required there).
        Its ``warnings`` (a reference without the rest the loop needs) are in ``session.warnings``."""
        d = self.post("/axes/%d/ilc-sessions" % axis_id, dict(params, reference_id=reference_id, stage=stage))
        return IlcSession(self, IlcState.from_json(d), list(d.get("warnings", [])))

    def ilc_session(self, session_id: int) -> "IlcSession":
        return IlcSession(self, IlcState.from_json(self.get("/ilc-sessions/%d" % session_id)), [])

    def create_tuning_session(self, axis_id: int, **params: Any) -> "TuningSession":
        return TuningSession(self, TuningState.from_json(self.post("/axes/%d/tuning-sessions" % axis_id, params)))


def _upload_body(signals: Dict[str, Optional[Signal]], feedforward_id: Optional[str], issued_id: Optional[str]) -> Dict[str, Any]:
    """A lab upload's body: the signals given (None left out), and the feedforward_id named — or,
    without a u_ff to compare, that of the last issue."""
    body: Dict[str, Any] = {"signals": {k: list(v) for k, v in signals.items() if v is not None}}
    fid = feedforward_id if feedforward_id is not None else (issued_id if signals.get("u_ff") is None else None)
    if fid is not None:
        body["feedforward_id"] = fid
    return body


class IlcSession:
    """A lab ILC session: before each trial ``next_feedforward()``, after it ``upload(...)``."""

    def __init__(self, client: Client, state: IlcState, warnings: list):
        self.client = client
        self.state = state
        self.warnings = warnings
        self._issued: Optional[Feedforward] = None

    @property
    def id(self) -> int:
        return self.state.id

    @property
    def done(self) -> bool:
        return self.state.status not in ("waiting_for_trial", "running")

    def refresh(self) -> IlcState:
        self.state = self.client.ilc_session(self.id).state
        return self.state

    def next_feedforward(self) -> Feedforward:
        """What to apply in the next trial (``u_ff``), with the ``feedforward_id`` naming it."""
        self._issued = Feedforward.from_json(self.client.get("/ilc-sessions/%d/feedforward" % self.id))
        return self._issued

    def upload(self, e: Signal, u_fb: Optional[Signal] = None, u_ff: Optional[Signal] = None,
               feedforward_id: Optional[str] = None, accept_mismatch: bool = False, **signals: Signal) -> IlcState:
        """The trial just run: its error ``e``, feedback ``u_fb`` (tc_inversion needs it) and what the
        rig applied — ``u_ff`` as measured, or the ``feedforward_id`` of the issue it ran exactly (the
        last ``next_feedforward()``'s when neither is given). A u_ff that differs from the issued one
        is refused (ApiError 409, field signals.u_ff) unless ``accept_mismatch``."""
        body = _upload_body(dict(signals, e=e, u_fb=u_fb, u_ff=u_ff), feedforward_id,
                            self._issued.feedforward_id if self._issued else None)
        if accept_mismatch:
            body["accept_mismatch"] = True
        self.state = IlcState.from_json(self.client.post("/ilc-sessions/%d/trials" % self.id, body))
        return self.state

    def stop(self) -> IlcState:
        self.state = IlcState.from_json(self.client.post("/ilc-sessions/%d/stop" % self.id))
        return self.state


class TuningSession:
    """A tuning session (seed 001 / 003 task by task): ``next_feedforward(reference_id)`` then ``upload``."""

    def __init__(self, client: Client, state: TuningState):
        self.client = client
        self.state = state
        self._issued: Optional[Dict[str, Any]] = None

    @property
    def id(self) -> int:
        return self.state.id

    def next_feedforward(self, reference_id: int) -> Dict[str, Any]:
        self._issued = self.client.get("/tuning-sessions/%d/feedforward" % self.id, reference_id=reference_id)
        return self._issued

    def upload(self, reference_id: int, e: Signal, y: Optional[Signal] = None, u_ff: Optional[Signal] = None,
               feedforward_id: Optional[str] = None, **signals: Signal) -> TuningState:
        body = _upload_body(dict(signals, e=e, y=y, u_ff=u_ff), feedforward_id, (self._issued or {}).get("feedforward_id"))
        body["reference_id"] = reference_id
        self.state = TuningState.from_json(self.client.post("/tuning-sessions/%d/trials" % self.id, body))
        return self.state
