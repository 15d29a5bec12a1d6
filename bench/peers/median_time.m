% [seconds, out1, out2, …] = median_time(R, f): calls f() R times (R ≥ 1), timing each call with
% tic/toc, and returns the median time in seconds and the outputs of the last call (as many as
% requested). The bench peers time only their computation with it (and one function-handle call,
% microseconds): not Octave's start-up, the package loads or the file reads.
function [seconds, varargout] = median_time(R, f)
  t = zeros(R, 1);
  for rep = 1:R
    tic;
    [varargout{1:max(nargout - 1, 1)}] = f();
    t(rep) = toc;
  end
  seconds = median(t);
end
