function session = create_ilc_session(c, axis, ref, varargin)
%CREATE_ILC_SESSION An ILC session that learns the feedforward of AXIS on REF: its state.
%   SESSION = fftune.create_ilc_session(C, AXIS, REF, 'u_limit', 2000) is a lab session (POST
%   /axes/{id}/ilc-sessions): the rig runs the trials. 'u_limit' (the largest |u_ff| the rig
%   may be given, in the axis's input unit) is required there. Other options as docs/api.md
%   lists them: 'stage' ('lab', default, or 'sim'), 'algorithm', 'gamma', 'q' (a struct,
%   e.g. struct('type', 'gaussian', 'bandwidth_hz', 500)), 'max_iterations',
%   'convergence_tolerance' (the relative change of the rms error that ends the session),
%   'base_controller_id'. SESSION.warnings (a cell of char, maybe empty) says what the
%   reference lacks for the loop (e.g. samples at rest before the move).
%
%   Then, trial after trial: fftune.next_feedforward, run it on the rig, fftune.upload.
  body = fftune.internal.pairs(varargin);
  if ~isfield(body, 'stage')
    body.stage = 'lab';
  end
  body.reference_id = fftune.internal.record_id(ref);
  session = fftune.internal.request(c, 'POST', {'/axes/%d/ilc-sessions', axis}, body);
  session = with_warnings(session);
end

function s = with_warnings(s)
  if ~isfield(s, 'warnings') || isempty(s.warnings)
    s.warnings = {};
  elseif ischar(s.warnings)
    s.warnings = {s.warnings};
  end
end
