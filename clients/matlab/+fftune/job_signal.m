function s = job_signal(c, job, name)
%JOB_SIGNAL One of a job's result signals (GET /jobs/{id}/signals/{name}): name, sample_time
%   (s), length, channels and values (N x C).
  s = fftune.internal.request(c, 'GET', {'/jobs/%d/signals/%s', job, name}, []);
  s = fftune.internal.decode_signals(s, {'values'});
end
