function session = upload(c, session, e, u_fb, varargin)
%UPLOAD The trial just run in a lab ILC session, with what the rig applied: the session's state.
%   STATE = fftune.upload(C, SESSION, E, U_FB, 'u_ff', U_FF_APPLIED) or
%   STATE = fftune.upload(C, SESSION, E, U_FB, 'feedforward_id', FF.feedforward_id)
%   posts POST /ilc-sessions/{id}/trials with the measured error E (the axis's output unit) and
%   feedback U_FB (input unit; [] to leave out — tc_inversion needs it), one sample per
%   reference sample. What was applied must be said: the u_ff the rig applied (the daemon
%   compares it with the issued one; within 0.1 % of its peak it is that one) or the
%   feedforward_id of the issue it ran exactly. A u_ff that differs, or another issue's id, is
%   refused with fftune:http409 naming signals.u_ff or feedforward_id and stores nothing;
%   saying neither is fftune:http400 naming u_ff.
%
%   Options: 'u_ff', 'y', 'r' (more signals), 'feedforward_id', 'accept_mismatch' (true: store a
%   mismatched trial anyway, with a warning; the session then never converges on it),
%   'applied' (a struct recorded with the trial). STATE.trial_id is the stored trial,
%   STATE.status the session's (see fftune.ilc_done).
  given = fftune.internal.pairs(varargin);
  signals = struct('e', fftune.internal.as_signal(e));
  if ~isempty(u_fb)
    signals.u_fb = fftune.internal.as_signal(u_fb);
  end
  body = struct();
  names = fieldnames(given);
  for k = 1:numel(names)
    switch names{k}
      case {'feedforward_id', 'accept_mismatch', 'applied'}
        body.(names{k}) = given.(names{k});
      otherwise
        signals.(names{k}) = fftune.internal.as_signal(given.(names{k}));
    end
  end
  body.signals = signals;
  session = fftune.internal.request(c, 'POST', {'/ilc-sessions/%d/trials', session}, body);
end
