% write_doubles(path, v): v as float64 little-endian values (read back by bench/kernels_peer.cc).
function write_doubles(path, v)
  f = fopen(path, 'w', 'ieee-le');
  fwrite(f, v, 'double');
  fclose(f);
end
