// libFuzzer targets: server::io::MatReader (server/io/mat_file.h), the in-process .mat parser,
// on arbitrary bytes. The daemon runs it in a child process (read_mat_file, mat_child.cc: the
// directory, then read_real_matrix of the variables an upload maps); here it is called directly,
// as the child does, on every real numeric 2-D variable of the file.
//
// Two executables from this file, because their findings belong to different code:
//  - fuzz_mat: v5/v7 files (the header check, fftune's own directory walk and zlib check, then
//    matio decoding one validated variable); inputs whose header says v7.3 end the run. Its
//    findings are fftune's (or matio's v5 decoder's behind fftune's checks); a ctest test (fuzz.mat).
//  - fuzz_mat_v73 (FFTUNE_FUZZ_MAT_V73): only v7.3 files, read through HDF5. HDF5 1.10 is known
//    to read freed memory and overflow heap buffers on damaged files (commit 49cba1d); the child
//    process isolates those, so its findings are HDF5's, and what fftune owes for each is a 400
//    from the daemon (tests/server/mat_api_test.cc). No ctest test; ./fftune.sh fuzz runs it.
//
// Expected: a directory and matrices, or MatError. A finding: any other exception (std::bad_alloc
// included: the child would die of it at its address-space limit, the harness has no limit below
// libFuzzer's -rss_limit_mb), a crash, a sanitizer report, a matrix of another size than the
// directory says.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "fuzz/fuzz_support.h"
#include "server/io/mat_file.h"

namespace {

using fftune::fuzz::finding;
using namespace fftune::server::io;

constexpr std::size_t kMaxElements = 1 << 20;  // what an upload of 10^6 samples asks for, about

/// Bytes 124–125 of the 128-byte header: 0x0200 (either byte order) for v7.3.
bool says_v73(std::string_view bytes) {
  if (bytes.size() < 128) return false;
  const auto* u = reinterpret_cast<const unsigned char*>(bytes.data());
  return (u[124] == 0x00 && u[125] == 0x02) || (u[124] == 0x02 && u[125] == 0x00);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
#ifdef FFTUNE_FUZZ_MAT_V73
  if (!says_v73(bytes)) return 0;
#else
  if (says_v73(bytes)) return 0;
#endif
  try {
    const MatReader reader(bytes);
    for (const MatVariableInfo& v : reader.variables()) {
      const MatVariableInfo* first = reader.find(v.name);
      if (!first) finding("MatReader::find misses the listed variable \"" + v.name + "\"");
      (void)v.describe();
      // A name given twice: the daemon reads the first one, as find() does.
      if (first != &v || !v.real_numeric() || v.dims.size() != 2) continue;
      try {
        const Eigen::MatrixXd m = reader.read_real_matrix(v.name, kMaxElements);
        if (static_cast<std::size_t>(m.rows()) != v.dims[0] || static_cast<std::size_t>(m.cols()) != v.dims[1]) {
          finding("read_real_matrix(\"" + v.name + "\") returned another size than the directory's " + v.describe());
        }
      } catch (const MatError&) {
      }
    }
  } catch (const MatError&) {
  } catch (...) {
    fftune::fuzz::unexpected_exception("MatReader");
  }
  return 0;
}
