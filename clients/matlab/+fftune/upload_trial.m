function trial = upload_trial(c, axis, ref, signals, varargin)
%UPLOAD_TRIAL A trial measured on the rig (POST /axes/{id}/trials): the stored trial's record.
%   TRIAL = fftune.upload_trial(C, AXIS, REF, SIGNALS) with SIGNALS a struct of signals by name
%   (e required; y, r, u_ff, u_fb: vectors, or N x C matrices, in the axis's units, sampled at
%   its sample time). REF may be [] (then r comes from the signals). Options: 'applied' (a
%   struct recorded with the trial, e.g. struct('controller_id', 3)), 'format' 'json'
%   (default) or 'csv' (the same signals as text/csv, 17 significant digits).
  o = struct('applied', [], 'format', 'json');
  given = fftune.internal.pairs(varargin);
  names = fieldnames(given);
  for k = 1:numel(names)
    o.(names{k}) = given.(names{k});
  end
  path = {'/axes/%d/trials', axis};
  if strcmp(o.format, 'csv')
    query = struct();
    if ~isempty(ref)
      query.reference_id = fftune.internal.record_id(ref);
    end
    if ~isempty(o.applied)
      query.applied = fftune.internal.tojson(o.applied);
    end
    trial = fftune.internal.request(c, 'POST', path, fftune.internal.signals_csv(signals), 'query', query, ...
                                    'content_type', 'text/csv');
    return;
  end
  body = struct();
  if ~isempty(ref)
    body.reference_id = fftune.internal.record_id(ref);
  end
  body.signals = structfun(@(x) fftune.internal.as_signal(x), signals, 'UniformOutput', false);
  if ~isempty(o.applied)
    body.applied = o.applied;
  end
  trial = fftune.internal.request(c, 'POST', path, body);
end
