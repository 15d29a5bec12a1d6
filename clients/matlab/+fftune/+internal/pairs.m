function o = pairs(args)
%PAIRS Name/value pairs (or one struct) as a struct, the fields of a request's body.
%   A struct's fields are taken as they are; pairs are set in order, a later one winning.
  if numel(args) == 1 && isstruct(args{1})
    o = args{1};
    return;
  end
  if mod(numel(args), 2) ~= 0
    error('fftune:arguments', 'options come as name/value pairs (or one struct)');
  end
  o = struct();
  for k = 1:2:numel(args)
    if ~ischar(args{k})
      error('fftune:arguments', 'option %d: a name must be a char, not a %s', (k + 1) / 2, class(args{k}));
    end
    o.(args{k}) = args{k + 1};
  end
end
