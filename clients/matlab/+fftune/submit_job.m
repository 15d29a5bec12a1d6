function job = submit_job(c, kind, varargin)
%SUBMIT_JOB A new job (POST /jobs) of KIND with its params: the job as queued (id, status, ...).
%   JOB = fftune.submit_job(C, 'pipeline', 'axis_id', 1, 'reference_id', 1, 'd', [0 8]) or
%   with the params as one struct. An unknown or bad param is refused at once (fftune:http400
%   naming params.<name>). fftune.wait_job waits for it to end.
  body = struct('kind', kind, 'params', fftune.internal.pairs(varargin));
  job = fftune.internal.request(c, 'POST', '/jobs', body);
end
