function ref = get_reference(c, ref)
%GET_REFERENCE A reference's record (GET /references/{id}).
  ref = fftune.internal.request(c, 'GET', {'/references/%d', ref}, []);
end
