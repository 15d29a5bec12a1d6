function out = request(c, method, path, body, varargin)
%REQUEST One HTTP request to fftuned: the only place this client speaks HTTP.
%   OUT = REQUEST(C, METHOD, PATH, BODY, ...) sends METHOD ('GET', 'POST') to C.url + '/api/v1'
%   + PATH and answers the decoded JSON (a struct). PATH is a char, or {FORMAT, ARGS...} with a
%   record or its id for each %d of FORMAT and a char (percent-encoded) for each %s. BODY is [] (no body), a struct
%   (sent as JSON, see tojson) or a char (sent as is with 'content_type'). Options: 'query' (a
%   struct of query parameters), 'content_type' (default application/json), 'timeout' (s,
%   default C.timeout).
%
%   An answer of status 400 and above raises the error 'fftune:httpNNN' whose message names the
%   request, the status and the daemon's problem detail and field, e.g.
%     POST http://127.0.0.1:8080/api/v1/ilc-sessions/3/trials: 409 Conflict: the u_ff applied
%     differs from the one issued (...) (field: signals.u_ff)
%   A daemon that cannot be reached raises 'fftune:connection'.
%
%   MATLAB sends with webread/webwrite; they keep an error answer's body to themselves, so there
%   the message is the status and theirs. Octave's webwrite form-encodes its DATA (a JSON text
%   arrives empty or mangled) and its errors drop the body too, so under Octave the request goes
%   through curl, its config on stdin (the token is on no command line and in no file).
  o = struct('query', [], 'content_type', 'application/json', 'timeout', c.timeout);
  for k = 1:2:numel(varargin)
    o.(varargin{k}) = varargin{k + 1};
  end
  url = [c.url '/api/v1' resolve(path) query_string(o.query)];
  if isstruct(body)
    payload = fftune.internal.tojson(body);
  elseif ischar(body)
    payload = body;
  else
    payload = '';  % a bodiless POST goes with Content-Length: 0
  end
  headers = {'Accept', 'application/json'};
  if ~isempty(c.token)
    headers(end + 1, :) = {'Authorization', ['Bearer ' c.token]};
  end
  if exist('OCTAVE_VERSION', 'builtin')
    [status, text, ctype] = curl_request(method, url, headers, o.content_type, payload, o.timeout);
  else
    [status, text, ctype] = matlab_request(method, url, headers, o.content_type, payload, o.timeout);
  end
  if status >= 400
    raise_http(status, text, ctype, method, url);
  end
  if isempty(text)
    out = struct();
  else
    out = jsondecode(text);
  end
end

function [status, text, ctype] = matlab_request(method, url, headers, content_type, payload, timeout)
  opts = weboptions('Timeout', timeout, 'ContentType', 'text', 'MediaType', content_type, ...
                    'RequestMethod', lower(method), 'HeaderFields', headers);
  try
    if strcmp(method, 'GET')
      text = webread(url, opts);
    else
      if isempty(payload)
        payload = '{}';  % webwrite wants data; fftuned takes {} where a POST needs no body
      end
      text = webwrite(url, payload, opts);  % a char with MediaType application/json goes as is
    end
    status = 200;
    ctype = 'application/json';
  catch err
    code = regexp(err.identifier, 'HTTP(\d+)', 'tokens', 'once');
    if isempty(code)
      error('fftune:connection', '%s %s: %s', method, url, err.message);
    end
    status = str2double(code{1});
    text = err.message;
    ctype = 'text/plain';
  end
end

function [status, text, ctype] = curl_request(method, url, headers, content_type, payload, timeout)
  % curl reads its config (the URL, the headers, the token) from stdin; the body goes in a file
  base = tempname();
  files = {[base '.in'], [base '.out'], [base '.said']};
  cleanup = onCleanup(@() delete_files(files));
  cfg = {['url = ' quoted(url)], ['request = ' quoted(method)], ['output = ' quoted(files{2})], ...
         'silent', 'show-error', sprintf('max-time = %.6g', timeout), ...
         'write-out = "\nfftune-status %{http_code} %{content_type}\n"', 'header = "Expect:"'};
  for k = 1:size(headers, 1)
    cfg{end + 1} = ['header = ' quoted([headers{k, 1} ': ' headers{k, 2}])];
  end
  if ~strcmp(method, 'GET')
    write_bytes(files{1}, payload);
    cfg{end + 1} = ['header = ' quoted(['Content-Type: ' content_type])];
    cfg{end + 1} = ['data-binary = ' quoted(['@' files{1}])];
  end
  fid = popen(['curl -q -K - > "' files{3} '" 2>&1'], 'w');
  fputs(fid, sprintf('%s\n', cfg{:}));
  pclose(fid);  % waits for curl; its exit status is lost, the write-out says it instead
  said = strtrim(read_bytes(files{3}));
  parts = regexp(said, '^fftune-status (\d{3}) ?([^\n]*)$', 'tokens', 'once', 'lineanchors');
  if isempty(parts) || strcmp(parts{1}, '000')
    error('fftune:connection', '%s %s: %s', method, url, strtrim(regexprep(said, 'fftune-status.*', '')));
  end
  status = str2double(parts{1});
  ctype = parts{2};
  text = read_bytes(files{2});
end

function raise_http(status, text, ctype, method, url)
  problem = struct();
  if ~isempty(strfind(ctype, 'json'))
    try
      problem = jsondecode(text);
    catch
    end
  end
  if isstruct(problem) && isfield(problem, 'detail')
    msg = sprintf('%s %s: %d %s: %s', method, url, status, field_or(problem, 'title', ''), problem.detail);
    if isfield(problem, 'field') && ischar(problem.field) && ~isempty(problem.field)
      msg = sprintf('%s (field: %s)', msg, problem.field);
    end
  else
    if numel(text) > 500
      text = [text(1:500) '...'];
    end
    msg = sprintf('%s %s: %d: %s', method, url, status, strtrim(text));
  end
  error(sprintf('fftune:http%d', status), '%s', msg);
end

function v = field_or(s, name, default)
  if isfield(s, name)
    v = s.(name);
  else
    v = default;
  end
end

function p = resolve(path)
  p = path;
  if iscell(path)
    args = path(2:end);
    for k = 1:numel(args)
      if ischar(args{k})
        args{k} = percent_encode(args{k});
      else
        args{k} = fftune.internal.record_id(args{k});
      end
    end
    p = sprintf(path{1}, args{:});
  end
end

function q = query_string(query)
  q = '';
  if isempty(query)
    return;
  end
  names = fieldnames(query);
  for k = 1:numel(names)
    v = query.(names{k});
    if islogical(v)
      v = lower(mat2str(v));
    elseif isnumeric(v)
      v = sprintf('%.17g', v);
    end
    sep = '&';
    if k == 1
      sep = '?';
    end
    q = [q sep names{k} '=' percent_encode(v)];  %#ok<AGROW>
  end
end

function s = percent_encode(s)
  bytes = unicode2native(s, 'UTF-8');
  keep = (bytes >= 'a' & bytes <= 'z') | (bytes >= 'A' & bytes <= 'Z') | (bytes >= '0' & bytes <= '9') | ...
         bytes == '-' | bytes == '_' | bytes == '.' | bytes == '~';
  parts = cell(1, numel(bytes));
  for k = 1:numel(bytes)
    if keep(k)
      parts{k} = char(bytes(k));
    else
      parts{k} = sprintf('%%%02X', bytes(k));
    end
  end
  s = [parts{:}];
end

function s = quoted(text)
  % a curl config string: backslash and double quote escaped
  s = ['"' strrep(strrep(text, '\', '\\'), '"', '\"') '"'];
end

function write_bytes(file, text)
  fid = fopen(file, 'w');
  if fid < 0
    error('fftune:io', 'cannot write %s', file);
  end
  fwrite(fid, text);
  fclose(fid);
end

function text = read_bytes(file)
  text = '';
  fid = fopen(file, 'r');
  if fid >= 0
    text = fread(fid, Inf, '*char')';
    fclose(fid);
  end
end

function delete_files(files)
  for k = 1:numel(files)
    if exist(files{k}, 'file')
      delete(files{k});
    end
  end
end
