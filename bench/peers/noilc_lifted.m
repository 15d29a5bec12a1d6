% Norm-optimal ILC (seed 003 Theorem 1), one update, in GNU Octave in lifted form as a user would
% write it: the Toeplitz matrix of the process's Markov parameters and one dense solve,
%   u_{i+1} = u_i + (G'W_e G + (w_u + w_du) I) \ (G'W_e ẽ − w_u u_i),
% with the error aligned by the relative degree r (ẽ[k] = e[k + r], the last r samples unweighted,
% as fftune's noilc.h). The peer of fftune's noilc_update (Riccati) and noilc_update_lifted
% (bench/kernels_peer.cc writes the data, runs this script and compares u_{i+1}).
%
% usage: octave-cli --norc --quiet --no-history noilc_lifted.m DIR N1 [N2 …]
%   DIR/abcd.bin: n, then A (n × n), B (n × 1), C (1 × n), D, column-major, then w_e, w_u, w_du, r
%   (float64, little-endian); DIR/u_<N>.bin, DIR/e_<N>.bin. Writes DIR/y_<N>.bin (u_{i+1}).
% prints one JSON line per N: N, seconds (one run, tic/toc around the Markov parameters, G, the
% products and the solve: Octave's start-up and the file reads are not counted), blas.
1;

addpath(fileparts(mfilename('fullpath')));  % read_doubles.m, write_doubles.m

function u_next = lifted_update(A, B, C, D, u, e, we, wu, wdu, r)
  N = numel(u);
  h = zeros(N + r, 1);                % Markov parameters D, CB, CAB, …
  h(1) = D;
  x = B;
  for k = 2:N + r
    h(k) = C * x;
    x = A * x;
  end
  g = h(r + 1:r + N);                 % aligned: u[j] first shows in ẽ[j]
  G = toeplitz(g, [g(1), zeros(1, N - 1)]);
  et = [e(r + 1:end); zeros(r, 1)];
  wv = we * [ones(N - r, 1); zeros(r, 1)];
  H = G' * (wv .* G) + (wu + wdu) * eye(N);
  u_next = u + H \ (G' * (wv .* et) - wu * u);
end

args = argv();
dir = args{1};
m = read_doubles(fullfile(dir, 'abcd.bin'));
n = m(1);
o = 1;
A = reshape(m(o + 1:o + n * n), n, n); o = o + n * n;
B = m(o + 1:o + n); o = o + n;
C = m(o + 1:o + n)'; o = o + n;
D = m(o + 1); o = o + 1;
we = m(o + 1); wu = m(o + 2); wdu = m(o + 3); r = m(o + 4);
for i = 2:numel(args)
  N = str2double(args{i});
  u = read_doubles(fullfile(dir, sprintf('u_%d.bin', N)));
  e = read_doubles(fullfile(dir, sprintf('e_%d.bin', N)));
  tic;
  u_next = lifted_update(A, B, C, D, u, e, we, wu, wdu, r);
  seconds = toc;
  write_doubles(fullfile(dir, sprintf('y_%d.bin', N)), u_next);
  printf('{"N": %d, "seconds": %.9g, "repetitions": 1}\n', N, seconds);
end
