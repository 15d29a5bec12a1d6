function s = decode_signals(s, names)
%DECODE_SIGNALS The fields NAMES of S (default: every numeric array in it) as N x C signals.
  if nargin < 2
    names = fieldnames(s);
  end
  for k = 1:numel(names)
    if isfield(s, names{k}) && isnumeric(s.(names{k})) && numel(s.(names{k})) > 1
      s.(names{k}) = fftune.internal.from_signal(s.(names{k}));
    end
  end
end
