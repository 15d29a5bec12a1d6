function job = cancel_job(c, job)
%CANCEL_JOB Asks a queued or running job to stop (POST /jobs/{id}/cancel).
  job = fftune.internal.request(c, 'POST', {'/jobs/%d/cancel', job}, []);
end
