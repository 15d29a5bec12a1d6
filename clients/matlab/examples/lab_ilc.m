function [state, errors] = lab_ilc(url, varargin)
%LAB_ILC A whole lab ILC loop, with the daemon's virtual stage standing in for the rig.
%   [STATE, ERRORS] = lab_ilc(URL) learns the feedforward of the dai double mass on trajectory
%   one in a lab session: fftuned issues the feedforward, "the rig" runs it (run_on_rig: a
%   second axis of the same preset, simulated by the daemon) and the trial is uploaded with
%   the u_ff applied. ERRORS(k) is trial k's rms error (m); STATE the session's last state.
%
%   Options: 'iterations' (trials at most, default 6), 'rig_noise' (the rig's measurement noise,
%   m rms; default 0, a noise-free rig), 'session' (a struct of more session parameters, e.g.
%   struct('convergence_tolerance', 0.05)), 'token'.
%
%     addpath('clients/matlab', 'clients/matlab/examples');
%     [state, errors] = lab_ilc('http://127.0.0.1:8080');
  o = struct('iterations', 6, 'rig_noise', 0, 'session', struct(), 'token', '');
  for k = 1:2:numel(varargin)
    o.(varargin{k}) = varargin{k + 1};
  end
  c = fftune.connect(url, o.token);
  axis = fftune.create_axis(c, 'x stage (lab)', 'preset', 'dai-double-mass');
  rig_definition = {'preset', 'dai-double-mass'};
  if o.rig_noise > 0
    rig_definition(end + 1:end + 2) = {'simulator', struct('noise_std', o.rig_noise, 'seed', 1)};
  end
  rig = fftune.create_axis(c, 'x stage (the rig)', rig_definition{:});
  ref = fftune.create_reference(c, 'trajectory one', 'fourth_order', axis.sample_time, ...
                                'distance', 0.06, 'velocity', 0.6, 'acceleration', 30, 'jerk', 2000, ...
                                'snap', 6e6, 'lead_in', 0.01, 'dwell', 0.05);
  params = o.session;
  params.u_limit = 2000;  % N: the largest |u_ff| the rig may be given
  state = fftune.create_ilc_session(c, axis, ref, params);
  for k = 1:numel(state.warnings)
    fprintf('warning: %s\n', state.warnings{k});
  end
  errors = [];
  for k = 1:o.iterations
    if fftune.ilc_done(state)
      break;
    end
    issued = fftune.next_feedforward(c, state);
    [e, u_fb, applied] = run_on_rig(c, rig, ref, issued.u_ff, k);
    state = fftune.upload(c, state, e, u_fb, 'u_ff', applied);
    errors(end + 1) = sqrt(mean(e .^ 2));  %#ok<AGROW>
    fprintf('iteration %d: rms %.3g m, %s\n', state.iteration, errors(end), state.status);
  end
  fprintf('session %d %s: rms %.3g m -> %.3g m\n', state.id, state.status, errors(1), errors(end));
end
