function h = health(c)
%HEALTH The daemon's GET /health: status, version, storage, schema_version.
  h = fftune.internal.request(c, 'GET', '/health', []);
end
