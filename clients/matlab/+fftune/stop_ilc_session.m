function session = stop_ilc_session(c, session)
%STOP_ILC_SESSION Ends an ILC session (POST /ilc-sessions/{id}/stop): its final state.
  session = fftune.internal.request(c, 'POST', {'/ilc-sessions/%d/stop', session}, []);
end
