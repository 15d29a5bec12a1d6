% Causal filtering of a transfer function in GNU Octave, as a user would write it: y = filter(b, a, u)
% (core Octave; the signal package is not needed for it). The peer of fftune's filter_causal on a
% transfer function (bench/kernels_peer.cc writes the data, runs this script, and compares).
%
% usage: octave-cli --norc --quiet --no-history filter_tf.m DIR R N1 [N2 …]
%   DIR/num.bin, DIR/den.bin: coefficients in descending powers of z (float64, little-endian);
%   DIR/u_<N>.bin: the input of N samples. Writes DIR/y_<N>.bin (the output of the last run).
% prints one JSON line per N: N, seconds (median of R runs, tic/toc around filter() only:
% Octave's start-up and the file reads are not counted), repetitions.
1;

addpath(fileparts(mfilename('fullpath')));  % read_doubles.m, write_doubles.m, median_time.m

args = argv();
dir = args{1};
R = str2double(args{2});
b = read_doubles(fullfile(dir, 'num.bin'));
a = read_doubles(fullfile(dir, 'den.bin'));
for i = 3:numel(args)
  N = str2double(args{i});
  u = read_doubles(fullfile(dir, sprintf('u_%d.bin', N)));
  [seconds, y] = median_time(R, @() filter(b, a, u));
  write_doubles(fullfile(dir, sprintf('y_%d.bin', N)), y);
  printf('{"N": %d, "seconds": %.9g, "repetitions": %d}\n', N, seconds, R);
end
