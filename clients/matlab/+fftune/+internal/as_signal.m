function v = as_signal(x)
%AS_SIGNAL A signal as tojson writes it for fftuned: always an array.
%   A vector (row or column) is one channel, [x0, x1, ...]; an N x C matrix is C channels of N
%   samples, [[ch0...], [ch1...]]. A one-sample channel becomes {x} so that it stays an array.
  if ~isnumeric(x) && ~islogical(x)
    error('fftune:signal', 'a signal must be numeric, not a %s', class(x));
  end
  x = double(x);
  if isvector(x)
    v = channel(x);
  else
    v = cell(1, size(x, 2));
    for k = 1:size(x, 2)
      v{k} = channel(x(:, k));
    end
  end
end

function v = channel(x)
  if isscalar(x)
    v = {x};
  else
    v = x(:)';
  end
end
