"""fftune: a thin, standard-library client of fftuned (the fftune feedforward-autotuning daemon)."""
from .client import Client, IlcSession, TuningSession
from .errors import ApiError, FftuneError, JobFailed, WaitTimeout
from .records import (Axis, Controller, Feedforward, IlcIteration, IlcState, Job, Metrics, Reference, Signals,
                      Trial, TuningState, TuningTask)
from .signals import parse_csv, rms, signals_to_csv

__all__ = ["Client", "IlcSession", "TuningSession", "ApiError", "FftuneError", "JobFailed", "WaitTimeout", "Axis",
           "Controller", "Feedforward", "IlcIteration", "IlcState", "Job", "Metrics", "Reference", "Signals", "Trial",
           "TuningState", "TuningTask", "parse_csv", "rms", "signals_to_csv"]
__version__ = "0.1.0"
