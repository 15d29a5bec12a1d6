"""Exceptions of the fftune client."""
from __future__ import annotations

import json
from typing import Any, Dict, Optional


class FftuneError(Exception):
    """Base class of every exception this package raises on its own."""


class ApiError(FftuneError):
    """An HTTP error answer of fftuned (4xx/5xx), with its application/problem+json fields.

    ``status``, ``title``, ``detail`` and ``field`` are the problem's (``field`` is the JSON path of
    the offending input, e.g. ``signals.u_ff`` or ``params.reference_id``; None when no single input
    is at fault). ``problem`` is the whole decoded body, ``method`` and ``url`` the request.
    """

    def __init__(self, status: int, title: str, detail: str, field: Optional[str] = None,
                 type: str = "about:blank", problem: Optional[Dict[str, Any]] = None,
                 method: str = "", url: str = ""):
        self.status = status
        self.title = title
        self.detail = detail
        self.field = field
        self.type = type
        self.problem = problem if problem is not None else {}
        self.method = method
        self.url = url
        super().__init__(str(self))

    def __str__(self) -> str:
        where = ("%s %s: " % (self.method, self.url)) if self.method else ""
        text = "%s%d %s: %s" % (where, self.status, self.title, self.detail)
        if self.field:
            text += " (field: %s)" % self.field
        return text

    def __reduce__(self):  # picklable with its fields
        return (ApiError, (self.status, self.title, self.detail, self.field, self.type, self.problem,
                           self.method, self.url))

    @classmethod
    def from_response(cls, status: int, reason: str, content_type: str, body: bytes,
                      method: str = "", url: str = "") -> "ApiError":
        """Builds the error from an answer: problem+json when it is one, else the body as text."""
        problem: Dict[str, Any] = {}
        if "json" in (content_type or ""):
            try:
                decoded = json.loads(body.decode("utf-8"))
                if isinstance(decoded, dict):
                    problem = decoded
            except (ValueError, UnicodeDecodeError):
                pass
        if problem:
            return cls(int(problem.get("status", status)), str(problem.get("title", reason)),
                       str(problem.get("detail", "")), problem.get("field"),
                       str(problem.get("type", "about:blank")), problem, method, url)
        text = body.decode("utf-8", "replace").strip()
        if len(text) > 500:
            text = text[:500] + "…"
        return cls(status, reason, text, None, "about:blank", {}, method, url)


class JobFailed(FftuneError):
    """A job that ended ``failed`` or ``cancelled`` while it was waited for with ``check=True``."""

    def __init__(self, job: Any):
        self.job = job
        why = job.error or job.message or "no reason given"
        super().__init__("job %d (%s) %s: %s" % (job.id, job.kind, job.status, why))


class WaitTimeout(FftuneError, TimeoutError):
    """A job that had not ended when ``wait(timeout=…)`` ran out; ``job`` is its last state."""

    def __init__(self, job: Any, timeout: float):
        self.job = job
        super().__init__("job %d (%s) still %s after %g s" % (job.id, job.kind, job.status, timeout))
