function axis = create_axis(c, name, varargin)
%CREATE_AXIS A new axis (POST /axes): the answer's record (id, sample_time in s, units, ...).
%   AXIS = fftune.create_axis(C, NAME, 'preset', 'dai-double-mass') from a preset
%   (dai-double-mass, feng-piezo, boeren-two-mass, bristow-pkm), with optional 'structure' and
%   'simulator' (struct('noise_std', 1e-9, 'seed', 1): measurement noise in the axis's output
%   unit). Or from explicit models as docs/api.md shows: 'sample_time' (s), 'plant', 'feedback'
%   (structs; a one-element array inside them is written {x}, e.g. 'num', {1}).
  body = fftune.internal.pairs(varargin);
  body.name = name;
  axis = fftune.internal.request(c, 'POST', '/axes', body);
end
