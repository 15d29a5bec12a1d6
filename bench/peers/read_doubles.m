% v = read_doubles(path): a file of float64 little-endian values as a column (the bench peers'
% input format, written by bench/kernels_peer.cc).
function v = read_doubles(path)
  f = fopen(path, 'r', 'ieee-le');
  v = fread(f, Inf, 'double');
  fclose(f);
end
