function session = get_ilc_session(c, session)
%GET_ILC_SESSION An ILC session's state (GET /ilc-sessions/{id}): status ('waiting_for_trial',
%   'running', 'converged', 'diverged', 'stopped'), status_reason, iteration, history (one
%   entry a trial: iteration, trial_id, rms, max in the axis's output unit, feedforward_max).
  session = fftune.internal.request(c, 'GET', {'/ilc-sessions/%d', session}, []);
end
