function job = get_job(c, job)
%GET_JOB A job as it is now (GET /jobs/{id}): status, progress, message, error, result.
  job = fftune.internal.request(c, 'GET', {'/jobs/%d', job}, []);
end
