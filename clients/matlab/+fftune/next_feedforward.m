function ff = next_feedforward(c, session)
%NEXT_FEEDFORWARD What to apply in a lab session's next trial (GET /ilc-sessions/{id}/feedforward).
%   FF.u_ff is the feedforward (N x C, the axis's input unit, one sample per sample time),
%   FF.feedforward_id names this issue and FF.digest is the SHA-256 of its float64 samples.
%   Apply FF.u_ff on the rig, then fftune.upload the trial with what was applied.
%
%   The u_ff decoded here is within 2 units in the last place of the issued samples (Octave's
%   jsondecode), far inside the 0.1 % the daemon allows: uploading it as the applied u_ff is
%   accepted, and a rig that applied exactly this issue may say so with FF.feedforward_id.
  ff = fftune.internal.request(c, 'GET', {'/ilc-sessions/%d/feedforward', session}, []);
  ff = fftune.internal.decode_signals(ff, {'u_ff'});
end
