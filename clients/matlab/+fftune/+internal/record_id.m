function id = record_id(x)
%RECORD_ID The id of a record given as the number or as the struct an answer decoded to.
  if isstruct(x) && isfield(x, 'id')
    id = x.id;
  elseif isnumeric(x) && isscalar(x)
    id = x;
  else
    error('fftune:arguments', 'expected an id (a number) or a record with an id field');
  end
  if id ~= round(id) || id < 1
    error('fftune:arguments', 'an id is a positive integer, not %g', id);
  end
  id = double(id);
end
