% Stable inversion of a biproper, non-minimum-phase plant in GNU Octave, as a user would write it
% with the signal package: the inverse 1/P(z) = den/num split into partial fractions
% (residuez), the terms with a pole inside the unit circle run causally (filter), those with a
% pole outside run anticausally — r/(1 − p z⁻¹) = −r Σ_{j≥1} p^{−j} z^{j} for |p| > 1, i.e. a
% backward recursion with coefficient 1/p over the reversed signal, from zero final state — plus
% the direct term. Zero before the first and after the last sample, like fftune's
% apply_stable_inverse with SignalExtension::kZero (bench/kernels_peer.cc compares the two).
% Where it stops applying: repeated poles (residuez then gives higher-order terms this script
% does not expand) and a plant that is not biproper (a preview shift would be needed).
%
% usage: octave-cli --norc --quiet --no-history stable_inverse.m DIR R N1 [N2 …]
%   DIR/num.bin, DIR/den.bin: the plant's coefficients in descending powers of z, equal degree;
%   DIR/u_<N>.bin: the signal θ of N samples. Writes DIR/y_<N>.bin (ζ, the last run's).
% prints one JSON line per N: N, seconds (median of R runs, tic/toc around the partial fractions
% and the filtering: Octave's start-up, pkg load and the file reads are not counted), repetitions,
% anticausal (the number of poles of 1/P outside the unit circle).
1;

addpath(fileparts(mfilename('fullpath')));  % read_doubles.m, write_doubles.m, median_time.m

function [y, anticausal] = invert_stably(num, den, u)
  [r, p, k] = residuez(den, num);   % 1/P; same degree: the z⁻¹ coefficients are the same vectors
  y = k(1) * u;
  anticausal = 0;
  for i = 1:numel(p)
    if abs(p(i)) < 1
      y = y + filter(r(i), [1, -p(i)], u);
    else
      w = flipud(filter(1, [1, -1 / p(i)], flipud(u)));
      y = y - r(i) * (w - u);
      anticausal = anticausal + 1;
    end
  end
  y = real(y);
end

pkg load signal
args = argv();
dir = args{1};
R = str2double(args{2});
num = read_doubles(fullfile(dir, 'num.bin'));
den = read_doubles(fullfile(dir, 'den.bin'));
for i = 3:numel(args)
  N = str2double(args{i});
  u = read_doubles(fullfile(dir, sprintf('u_%d.bin', N)));
  [seconds, y, anticausal] = median_time(R, @() invert_stably(num, den, u));
  write_doubles(fullfile(dir, sprintf('y_%d.bin', N)), y);
  printf('{"N": %d, "seconds": %.9g, "repetitions": %d, "anticausal": %d}\n', N, seconds, R, anticausal);
end
