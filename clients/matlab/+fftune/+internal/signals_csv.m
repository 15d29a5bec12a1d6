function text = signals_csv(signals)
%SIGNALS_CSV A struct of signals as the CSV fftuned reads: a header row, then one row per sample
%   with 17 significant digits. An N x C signal x is the columns x_0 ... x_{C-1}.
  names = fieldnames(signals);
  header = {};
  columns = {};
  for k = 1:numel(names)
    x = double(signals.(names{k}));
    if isvector(x)
      x = x(:);
    end
    if size(x, 2) == 1
      header{end + 1} = names{k};  %#ok<AGROW>
    else
      for ch = 1:size(x, 2)
        header{end + 1} = sprintf('%s_%d', names{k}, ch - 1);  %#ok<AGROW>
      end
    end
    columns{end + 1} = x;  %#ok<AGROW>
  end
  lengths = cellfun(@(x) size(x, 1), columns);
  if isempty(lengths) || any(lengths ~= lengths(1))
    error('fftune:signal', 'CSV signals must all have the same number of samples (%s)', mat2str(lengths));
  end
  data = [columns{:}];
  row = [repmat('%.17g,', 1, size(data, 2) - 1) '%.17g\n'];
  text = [strjoin(header, ',') sprintf('\n') sprintf(row, data.')];
end
