function s = trial_signals(c, trial)
%TRIAL_SIGNALS A trial's signals (GET /trials/{id}/signals): e, y, r, u_ff, u_fb (those it has)
%   as N x C columns in the axis's units, sample_time in s, length.
  s = fftune.internal.request(c, 'GET', {'/trials/%d/signals', trial}, []);
  s = fftune.internal.decode_signals(s);
end
