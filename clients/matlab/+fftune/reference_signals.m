function s = reference_signals(c, ref)
%REFERENCE_SIGNALS A reference's samples (GET /references/{id}/signals): position, velocity, ...
%   as N x C columns, sample_time in s.
  s = fftune.internal.request(c, 'GET', {'/references/%d/signals', ref}, []);
  s = fftune.internal.decode_signals(s);
end
