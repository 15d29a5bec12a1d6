function trial = simulate(c, axis, ref, varargin)
%SIMULATE One trial on the axis's virtual stage (POST /axes/{id}/simulate), stored.
%   TRIAL = fftune.simulate(C, AXIS, REF) with feedback alone; options 'feedforward' (a signal
%   in the axis's input unit, one sample per reference sample), 'controller_id', 'noise_std',
%   'seed'. The answer is the trial's record (id, metrics.rms in the output unit, ...);
%   fftune.trial_signals fetches its signals.
  body = fftune.internal.pairs(varargin);
  if isfield(body, 'feedforward')
    body.feedforward = fftune.internal.as_signal(body.feedforward);
  end
  body.reference_id = fftune.internal.record_id(ref);
  trial = fftune.internal.request(c, 'POST', {'/axes/%d/simulate', axis}, body);
end
