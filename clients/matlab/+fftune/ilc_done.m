function done = ilc_done(session)
%ILC_DONE Whether an ILC session's state is final: converged, diverged or stopped (no more trials).
  done = ~any(strcmp(session.status, {'waiting_for_trial', 'running'}));
end
