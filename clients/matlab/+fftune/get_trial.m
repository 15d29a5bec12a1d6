function trial = get_trial(c, trial)
%GET_TRIAL A trial's record (GET /trials/{id}): metrics (rms, max, two_norm), applied, ...
  trial = fftune.internal.request(c, 'GET', {'/trials/%d', trial}, []);
end
