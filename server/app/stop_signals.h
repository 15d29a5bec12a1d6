#pragma once
/// @file
/// SIGTERM and SIGINT for the daemon, whichever thread the kernel delivers them to.
///
/// Blocking the signals in every thread (pthread_sigmask before starting threads) does not cover
/// threads a library started before main: OpenBLAS (Debian's libopenblas0, the BLAS numpy and
/// scipy install) starts its pool when it is loaded, and a SIGTERM delivered to one of those
/// threads killed the daemon with its default action (exit 143, jobs not handed back). Here
/// the signals get a handler in the whole process: it only writes the signal's number to a
/// pipe (write(2) is async-signal-safe), and wait() reads it on a normal thread.

namespace fftune::server {

class StopSignals {
 public:
  /// Installs the handlers of SIGTERM and SIGINT (SA_RESTART). One instance per process.
  /// @throws std::runtime_error if the pipe cannot be made or the handlers installed.
  StopSignals();
  /// Restores the default actions.
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

  /// Blocks until a stop signal arrives (returns its number) or release() is called (returns 0).
  int wait();
  /// Wakes wait() without a signal. Thread-safe, async-signal-safe.
  void release();
};

}  // namespace fftune::server
