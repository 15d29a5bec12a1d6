function [e, u_fb, u_ff] = run_on_rig(c, rig_axis, ref, u_ff, seed)
%RUN_ON_RIG One trial "on the rig" with U_FF applied: the measured E, U_FB and the U_FF applied.
%   Here the rig is an axis simulated by the daemon (POST /axes/{id}/simulate with the issued
%   feedforward, SEED drawing its measurement noise); on a real stage this is the rig's own I/O:
%   load U_FF (N x 1, the axis's input unit, one sample per sample time), run the move, and
%   return the error E (output unit), the feedback U_FB and the feedforward as applied.
  args = {'feedforward', u_ff};
  if nargin >= 5
    args(end + 1:end + 2) = {'seed', seed};
  end
  trial = fftune.simulate(c, rig_axis, ref, args{:});
  s = fftune.trial_signals(c, trial);
  e = s.e;
  u_fb = s.u_fb;
  u_ff = s.u_ff;
end
