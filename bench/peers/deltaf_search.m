% The ΔF structure search of seed 000 sec. V-B as a lab would write it in GNU Octave: the Octave
% peer that fftune's search_deltaf is compared with (bench/deltaf_peer.cc runs fftune, the
% numpy/scipy peer deltaf_search.py and this script on the same data file).
%
% Per (d, m, n), the same computation as fftune and the numpy peer: the equation-error least squares
%     t(i) = -sum_{k=1..n} a_k t(i-k) + sum_{k=0..m} b_k x(i+d-k) + e(i)
% (zero outside the data, columns scaled to unit norm), solved by column-pivoted QR — MATLAB's own
% `\` for a rectangular matrix — with its rank from the diagonal of R (tolerance
% max(size) · eps(|R(1,1)|)), candidates of lower rank skipped; A's stability by its roots (roots,
% all |z| < 1); for the stable candidates the output error of the filter as it runs:
% filter(b, a, x) shifted forward by d, against t. The best stable candidate by output error (ties
% within 1e-12 to fewer parameters, then smaller d). The lagged copies of t and x are built once
% (inside the timed part), as an Octave user would, instead of per candidate.
%
% usage: octave-cli --norc --quiet --no-history deltaf_search.m DATA.csv [d_max m_max n_max]
%   DATA: columns target,input; no header.
% prints one JSON line: seconds (tic/toc around the search only: Octave's start-up and the CSV
% read are not counted), best {d, m, n, output_error}, candidates, stable, octave version.
1;

function out = shifted(v, s)
  % v(i + s), zero outside [1, N].
  n = numel(v);
  out = zeros(n, 1);
  if s >= 0
    if s < n
      out(1:n - s) = v(1 + s:n);
    end
  elseif -s < n
    out(1 - s:n) = v(1:n + s);
  end
end

function b = better(ka, kb)
  % Keys (output error, m + n, d): lower error, ties within 1e-12 relative to fewer parameters, then smaller d.
  tol = 1e-12 * max(ka(1), kb(1));
  if abs(ka(1) - kb(1)) > tol
    b = ka(1) < kb(1);
  elseif ka(2) ~= kb(2)
    b = ka(2) < kb(2);
  else
    b = ka(3) < kb(3);
  end
end

args = argv();
data = dlmread(args{1}, ',');
ranges = [15 20 20];
if numel(args) >= 4
  ranges = cellfun(@str2double, args(2:4));
end
d_max = ranges(1); m_max = ranges(2); n_max = ranges(3);
t = data(:, 1);
x = data(:, 2);

tic;
N = numel(t);
T_lag = zeros(N, n_max);                  % T_lag(:, k) = t(i - k)
for k = 1:n_max
  T_lag(:, k) = shifted(t, -k);
end
X_lag = zeros(N, d_max + m_max + 1);      % X_lag(:, s + m_max + 1) = x(i + s), s = -m_max … d_max
for s = -m_max:d_max
  X_lag(:, s + m_max + 1) = shifted(x, s);
end
best = [];
best_key = [];
candidates = 0;
stable = 0;
for d = 0:d_max
  for n = 0:n_max
    for m = 0:m_max
      candidates = candidates + 1;
      A = [T_lag(:, 1:n), X_lag(:, (d - (0:m)) + m_max + 1)];
      norms = sqrt(sum(A .^ 2, 1));
      if any(norms == 0)
        continue;
      end
      An = A ./ norms;
      [Q, R, p] = qr(An, 0);
      r = abs(diag(R));
      if sum(r > max(size(An)) * eps(r(1))) < columns(An)
        continue;
      end
      theta = zeros(columns(An), 1);
      theta(p) = R \ (Q' * t);
      theta = theta ./ norms';
      a = [1; -theta(1:n)];
      b = theta(n + 1:end);
      if n > 0 && max(abs(roots(a))) >= 1
        continue;
      end
      stable = stable + 1;
      y = shifted(filter(b, a, x), d);
      err = sqrt(mean((t - y) .^ 2));
      key = [err, m + n, d];
      if isempty(best) || better(key, best_key)
        best_key = key;
        best = [d, m, n];
      end
    end
  end
end
seconds = toc;
printf('{"seconds": %.9g, "candidates": %d, "stable": %d, "octave": "%s", "best": {"d": %d, "m": %d, "n": %d, "output_error": %.17g}}\n',
       seconds, candidates, stable, OCTAVE_VERSION, best(1), best(2), best(3), best_key(1));
