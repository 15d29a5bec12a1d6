function x = from_signal(v)
%FROM_SIGNAL A signal as jsondecode gives it (flat: N x 1; per channel: C x N) as N x C.
  if isnumeric(v) && size(v, 2) > 1
    x = v.';
  else
    x = v;
  end
end
