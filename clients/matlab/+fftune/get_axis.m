function axis = get_axis(c, axis)
%GET_AXIS An axis's record (GET /axes/{id}): definition, models, loop analysis, units.
  axis = fftune.internal.request(c, 'GET', {'/axes/%d', axis}, []);
end
