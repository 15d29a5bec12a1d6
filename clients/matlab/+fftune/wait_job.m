function job = wait_job(c, job, timeout, check)
%WAIT_JOB Waits until a job ends (succeeded, failed, cancelled): the job then, with its result.
%   JOB = fftune.wait_job(C, JOB, TIMEOUT) long-polls GET /jobs/{id}?wait= (at most 60 s a
%   request) for at most TIMEOUT seconds (default Inf), then raises fftune:timeout. A job that
%   failed or was cancelled raises fftune:jobFailed with its error, unless CHECK is false.
  if nargin < 3 || isempty(timeout)
    timeout = Inf;
  end
  if nargin < 4
    check = true;
  end
  id = fftune.internal.record_id(job);
  started = tic;
  while true
    left = timeout - toc(started);
    wait = max(0, min(60, left));
    job = fftune.internal.request(c, 'GET', {'/jobs/%d', id}, [], 'query', struct('wait', wait), ...
                                  'timeout', wait + c.timeout);
    if any(strcmp(job.status, {'succeeded', 'failed', 'cancelled'}))
      if check && ~strcmp(job.status, 'succeeded')
        why = 'no reason given';
        if isfield(job, 'error') && ischar(job.error) && ~isempty(job.error)
          why = job.error;
        elseif isfield(job, 'message') && ischar(job.message) && ~isempty(job.message)
          why = job.message;
        end
        error('fftune:jobFailed', 'job %d (%s) %s: %s', id, job.kind, job.status, why);
      end
      return;
    end
    if left <= 0
      error('fftune:timeout', 'job %d (%s) still %s after %g s', id, job.kind, job.status, timeout);
    end
  end
end
