function job = run_job(c, kind, params, timeout)
%RUN_JOB Submits a job and waits for it: the succeeded job (job.result), else an error.
%   JOB = fftune.run_job(C, KIND, PARAMS, TIMEOUT) with PARAMS a struct and TIMEOUT in s
%   (default Inf): fftune.submit_job, then fftune.wait_job.
  if nargin < 4
    timeout = Inf;
  end
  job = fftune.wait_job(c, fftune.submit_job(c, kind, params), timeout);
end
