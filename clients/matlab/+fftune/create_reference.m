function ref = create_reference(c, name, kind, sample_time, varargin)
%CREATE_REFERENCE A new reference (POST /references): the record (id, length, duration_s, ...).
%   REF = fftune.create_reference(C, NAME, KIND, SAMPLE_TIME, ...) with SAMPLE_TIME in s and
%   KIND 'fourth_order' ('distance', 'velocity', 'acceleration', 'jerk', 'snap' in the axis's
%   output unit and s; optional 'lead_in', 'dwell' in s), 'triangle', 'star' or 'samples'
%   ('position': the samples).
%
%     ref = fftune.create_reference(c, 'trajectory one', 'fourth_order', 2e-4, 'distance', 0.06, ...
%             'velocity', 0.6, 'acceleration', 30, 'jerk', 2000, 'snap', 6e6, 'lead_in', 0.01, 'dwell', 0.05);
  body = fftune.internal.pairs(varargin);
  if isfield(body, 'position')
    body.position = fftune.internal.as_signal(body.position);
  end
  body.name = name;
  body.kind = kind;
  body.sample_time = sample_time;
  ref = fftune.internal.request(c, 'POST', '/references', body);
end
