"""Typed views of fftuned's answers.

Each record keeps the fields a script uses as attributes and the whole decoded answer in ``raw``
(fields added by newer daemons are there too). Per-channel metrics are a number for a
single-channel axis and a list with one value per channel otherwise (None where not finite).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Dict, List, Optional, Sequence, Union

if TYPE_CHECKING:  # pragma: no cover
    from .client import Client

PerChannel = Union[float, List[Optional[float]], None]
#: one channel: [x0, x1, …]; several: [[ch0…], [ch1…]]
Signal = Union[Sequence[float], Sequence[Sequence[float]]]

TERMINAL_JOB_STATES = ("succeeded", "failed", "cancelled")


@dataclass(frozen=True)
class Metrics:
    rms: PerChannel = None
    max: PerChannel = None
    two_norm: PerChannel = None

    @classmethod
    def from_json(cls, d: Optional[Dict[str, Any]]) -> "Metrics":
        d = d or {}
        return cls(d.get("rms"), d.get("max"), d.get("two_norm"))


@dataclass(frozen=True)
class Axis:
    id: int
    name: str
    preset: Optional[str]
    sample_time: float
    inputs: int
    outputs: int
    structure: str
    units: Dict[str, str]
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @classmethod
    def from_json(cls, d: Dict[str, Any]) -> "Axis":
        return cls(d["id"], d.get("name", ""), d.get("preset"), d.get("sample_time", 0.0),
                   d.get("inputs", 1), d.get("outputs", 1), d.get("structure", ""), d.get("units", {}), d)


@dataclass(frozen=True)
class Reference:
    id: int
    name: str
    kind: str
    sample_time: float
    length: int
    channels: int
    duration_s: float
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @classmethod
    def from_json(cls, d: Dict[str, Any]) -> "Reference":
        return cls(d["id"], d.get("name", ""), d.get("kind", ""), d.get("sample_time", 0.0),
                   d.get("length", 0), d.get("channels", 1), d.get("duration_s", 0.0), d)


@dataclass(frozen=True)
class Trial:
    id: int
    axis_id: int
    reference_id: Optional[int]
    source: str
    sample_time: float
    length: int
    metrics: Metrics
    applied: Dict[str, Any]
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @property
    def rms(self) -> PerChannel:
        return self.metrics.rms

    @classmethod
    def from_json(cls, d: Dict[str, Any]) -> "Trial":
        return cls(d["id"], d.get("axis_id", 0), d.get("reference_id"), d.get("source", ""),
                   d.get("sample_time", 0.0), d.get("length", 0), Metrics.from_json(d.get("metrics")),
                   d.get("applied", {}), d)


@dataclass(frozen=True)
class Signals:
    """A trial's or a reference's signals (those it has; None for the others)."""
    sample_time: float
    length: int
    e: Optional[Signal] = None
    y: Optional[Signal] = None
    r: Optional[Signal] = None
    u_ff: Optional[Signal] = None
    u_fb: Optional[Signal] = None
    raw: Dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    def as_dict(self) -> Dict[str, Signal]:
        """The signals present, by name (what an upload takes)."""
        return {k: v for k, v in (("e", self.e), ("y", self.y), ("r", self.r), ("u_ff", self.u_ff),
                                  ("u_fb", self.u_fb)) if v is not None}

    @classmethod
    def from_json(cls, d: Dict[str, Any]) -> "Signals":
        return cls(d.get("sample_time", 0.0), d.get("length", 0), d.get("e"), d.get("y"), d.get("r"),
                   d.get("u_ff"), d.get("u_fb"), d)


@dataclass(frozen=True)
class Controller:
    id: int
    axis_id: int
    kind: str
    name: str
    fit_error: Optional[float]
    evaluated_rms: Optional[float]
    definition: Dict[str, Any]
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @classmethod
    def from_json(cls, d: Dict[str, Any]) -> "Controller":
        return cls(d["id"], d.get("axis_id", 0), d.get("kind", ""), d.get("name", ""), d.get("fit_error"),
                   d.get("evaluated_rms"), d.get("definition", {}), d)


@dataclass
class Job:
    """A job as last seen. ``wait()``, ``refresh()`` and ``cancel()`` ask the daemon again."""
    id: int
    kind: str
    status: str
    progress: float
    message: str
    error: Optional[str]
    params: Dict[str, Any]
    result: Optional[Dict[str, Any]]
    estimate: Optional[Dict[str, Any]]
    signals: List[str]
    raw: Dict[str, Any] = field(repr=False, compare=False)
    _client: Optional["Client"] = field(default=None, repr=False, compare=False)

    @property
    def done(self) -> bool:
        return self.status in TERMINAL_JOB_STATES

    @property
    def succeeded(self) -> bool:
        return self.status == "succeeded"

    def wait(self, timeout: Optional[float] = None, check: bool = True) -> "Job":
        """Long-polls until the job ends (see Client.wait_job); returns the job and updates this one."""
        job = self._bound().wait_job(self.id, timeout=timeout, check=check)
        self._update(job)
        return self

    def refresh(self) -> "Job":
        self._update(self._bound().job(self.id))
        return self

    def cancel(self) -> "Job":
        self._update(self._bound().cancel_job(self.id))
        return self

    def signal(self, name: str) -> Dict[str, Any]:
        """One of the job's result signals (``{"name","sample_time","length","channels","values"}``)."""
        return self._bound().job_signal(self.id, name)

    def _bound(self) -> "Client":
        if self._client is None:
            raise RuntimeError("this Job is not bound to a Client")
        return self._client

    def _update(self, other: "Job") -> None:
        estimate = self.estimate
        for name in ("kind", "status", "progress", "message", "error", "params", "result", "signals", "raw"):
            setattr(self, name, getattr(other, name))
        self.estimate = other.estimate or estimate

    @classmethod
    def from_json(cls, d: Dict[str, Any], client: Optional["Client"] = None) -> "Job":
        return cls(d.get("id", d.get("job_id", 0)), d.get("kind", ""), d.get("status", ""),
                   d.get("progress", 0.0), d.get("message", ""), d.get("error"), d.get("params", {}),
                   d.get("result"), d.get("estimate"), d.get("signals", []), d, client)


@dataclass(frozen=True)
class Feedforward:
    """What a lab session issued for the next trial: apply ``u_ff`` on the rig, then upload the trial
    with the u_ff the rig applied or with this ``feedforward_id``."""
    session_id: int
    iteration: int
    u_ff: Signal
    feedforward_id: str
    digest: str
    sample_time: float
    length: int
    channels: int
    reference_id: Optional[int]
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @classmethod
    def from_json(cls, d: Dict[str, Any]) -> "Feedforward":
        return cls(d.get("session_id", 0), d.get("iteration", 0), d.get("u_ff", []), d.get("feedforward_id", ""),
                   d.get("digest", ""), d.get("sample_time", 0.0), d.get("length", 0), d.get("channels", 1),
                   d.get("reference_id"), d)


@dataclass(frozen=True)
class IlcIteration:
    iteration: int
    trial_id: int
    rms: PerChannel
    max: PerChannel
    feedforward_max: Optional[float]

    @classmethod
    def from_json(cls, d: Dict[str, Any]) -> "IlcIteration":
        return cls(d.get("iteration", 0), d.get("trial_id", 0), d.get("rms"), d.get("max"), d.get("feedforward_max"))


@dataclass(frozen=True)
class IlcState:
    """An ILC session's state: after an upload also ``trial_id`` (the stored trial) and, for a trial
    accepted with ``accept_mismatch``, ``warning``."""
    id: int
    axis_id: int
    reference_id: int
    stage: str
    algorithm: str
    iteration: int
    status: str
    status_reason: str
    history: List[IlcIteration]
    trial_id: Optional[int]
    warning: Optional[str]
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @classmethod
    def from_json(cls, d: Dict[str, Any]) -> "IlcState":
        warning = d.get("warning")
        if warning is not None and not isinstance(warning, str):
            warning = str(warning)
        return cls(d["id"], d.get("axis_id", 0), d.get("reference_id", 0), d.get("stage", ""),
                   d.get("algorithm", ""), d.get("iteration", 0), d.get("status", ""), d.get("status_reason", ""),
                   [IlcIteration.from_json(h) for h in d.get("history", [])], d.get("trial_id"), warning, d)


@dataclass(frozen=True)
class TuningTask:
    iteration: int
    reference_id: int
    trial_id: int
    rms: Optional[float]
    max: Optional[float]
    theta: List[float]
    condition_number: Optional[float]

    @classmethod
    def from_json(cls, d: Dict[str, Any]) -> "TuningTask":
        return cls(d.get("iteration", 0), d.get("reference_id", 0), d.get("trial_id", 0), d.get("rms"),
                   d.get("max"), d.get("theta", []), d.get("condition_number"))


@dataclass(frozen=True)
class TuningState:
    id: int
    axis_id: int
    method: str
    stage: str
    iteration: int
    status: str
    status_reason: str
    theta: List[float]
    history: List[TuningTask]
    trial_id: Optional[int]
    raw: Dict[str, Any] = field(repr=False, compare=False)

    @classmethod
    def from_json(cls, d: Dict[str, Any]) -> "TuningState":
        params = d.get("parameters", {})
        return cls(d["id"], d.get("axis_id", 0), d.get("method", params.get("method", "")),
                   d.get("stage", params.get("stage", "")), d.get("iteration", 0), d.get("status", ""),
                   d.get("status_reason", ""), d.get("theta", []),
                   [TuningTask.from_json(h) for h in d.get("history", [])], d.get("trial_id"), d)
