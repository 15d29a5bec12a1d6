function s = tojson(v)
%TOJSON JSON text of V, numbers with 17 significant digits (they read back bit-exact).
%   A struct is an object (a struct array an array of them), a cell an array, a char a string, a
%   logical true/false. A numeric scalar is a number, a vector an array, a matrix an array of its
%   rows; NaN and Inf are null. A one-element array is written as a cell: {x} is [x].
%
%   Neither jsonencode will do: Octave 7's writes positive numbers below 2.2e-16 as 0 (an error
%   learned down to 1e-15 m has samples that small), and both write a 1 x 1 signal as a number.
  if isstruct(v)
    if numel(v) ~= 1
      s = array_of(arrayfun(@(x) fftune.internal.tojson(x), v(:)', 'UniformOutput', false));
      return;
    end
    names = fieldnames(v);
    parts = cell(1, numel(names));
    for k = 1:numel(names)
      parts{k} = [string_json(names{k}) ':' fftune.internal.tojson(v.(names{k}))];
    end
    s = ['{' strjoin(parts, ',') '}'];
  elseif iscell(v)
    s = array_of(cellfun(@(x) fftune.internal.tojson(x), v(:)', 'UniformOutput', false));
  elseif ischar(v) && size(v, 1) <= 1
    s = string_json(v);
  elseif isa(v, 'string')
    s = fftune.internal.tojson(char(v));
  elseif islogical(v) && isscalar(v)
    s = 'false';
    if v
      s = 'true';
    end
  elseif (isnumeric(v) || islogical(v)) && ismatrix(v)
    if isscalar(v)
      s = numbers(v);
    elseif isvector(v) || isempty(v)
      s = ['[' numbers(v) ']'];
    else
      rows = cell(1, size(v, 1));
      for k = 1:size(v, 1)
        rows{k} = ['[' numbers(v(k, :)) ']'];
      end
      s = array_of(rows);
    end
  else
    error('fftune:json', 'cannot write a %s of size %s as JSON', class(v), mat2str(size(v)));
  end
end

function s = array_of(parts)
  s = ['[' strjoin(parts, ',') ']'];
end

function s = numbers(x)
  % x's elements, comma-separated
  if isempty(x)
    s = '';
  elseif islogical(x)
    words = {'false', 'true'};
    s = strjoin(words(double(x(:)') + 1), ',');
  elseif isinteger(x)
    s = sprintf('%d,', x);
    s = s(1:end - 1);
  else
    x = double(x(:)');
    if all(isfinite(x))
      s = sprintf('%.17g,', x);
      s = s(1:end - 1);
    else
      parts = arrayfun(@(a) sprintf('%.17g', a), x, 'UniformOutput', false);
      parts(~isfinite(x)) = {'null'};
      s = strjoin(parts, ',');
    end
  end
end

function s = string_json(t)
  t = strrep(t, '\', '\\');
  t = strrep(t, '"', '\"');
  t = strrep(t, sprintf('\n'), '\n');
  t = strrep(t, sprintf('\r'), '\r');
  t = strrep(t, sprintf('\t'), '\t');
  control = find(double(t) < 32);
  for k = numel(control):-1:1
    i = control(k);
    t = [t(1:i - 1) sprintf('\\u%04x', double(t(i))) t(i + 1:end)];
  end
  s = ['"' t '"'];
end
