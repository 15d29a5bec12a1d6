function c = connect(url, token, varargin)
%CONNECT The fftuned to talk to: pass what this answers to every fftune.* call.
%   C = fftune.connect() is http://127.0.0.1:8080; C = fftune.connect(URL) another daemon,
%   C = fftune.connect(URL, TOKEN) with a bearer token (a daemon run with --auth on; [] for
%   none). Option 'timeout': seconds one request may take (default 60; waiting for a job adds
%   its own). Nothing is sent yet: fftune.health(C) checks the daemon answers.
%
%     c = fftune.connect('http://127.0.0.1:8080');
%     c = fftune.connect('http://lab-host:8080', getenv('FFTUNE_TOKEN'), 'timeout', 120);
  if nargin < 1 || isempty(url)
    url = 'http://127.0.0.1:8080';
  end
  if nargin < 2
    token = '';
  end
  o = struct('timeout', 60);
  for k = 1:2:numel(varargin)
    o.(varargin{k}) = varargin{k + 1};
  end
  url = char(url);
  while ~isempty(url) && url(end) == '/'
    url(end) = [];
  end
  if isempty(regexp(url, '^https?://', 'once'))
    error('fftune:arguments', 'the URL must start with http:// or https://, got "%s"', url);
  end
  c = struct('url', url, 'token', char(token), 'timeout', o.timeout);
end
