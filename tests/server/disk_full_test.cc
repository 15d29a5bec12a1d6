// A full disk under a running fftuned (issue 9): the SQLite database lives on a 24 MiB tmpfs that
// trial uploads fill up. Uploads that no longer fit are refused with 507 and a problem+json body
// that says so; nothing is half-stored; the daemon stays up and keeps serving what it has; once
// space is freed it stores again without a restart; after it stops, SQLite's integrity check
// passes and every upload answered 201 is there bit-exact. Mounting needs root with CAP_SYS_ADMIN
// (CI here runs as root); elsewhere the test is skipped, saying why.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <random>

#include "tests/server/daemon_fixture.h"

namespace fftune::testing {
namespace {

/// A size-limited tmpfs mounted on a fresh directory, unmounted and removed on destruction.
class SmallDisk {
 public:
  explicit SmallDisk(const std::string& size) {
    char tmpl[] = "/tmp/fftune-full-XXXXXX";
    dir_ = mkdtemp(tmpl);
    mounted_ = ::mount("tmpfs", dir_.c_str(), "tmpfs", 0, ("size=" + size).c_str()) == 0;
    if (!mounted_) error_ = std::strerror(errno);
  }
  ~SmallDisk() {
    if (mounted_) ::umount2(dir_.c_str(), MNT_DETACH);
    ::rmdir(dir_.c_str());
  }
  bool mounted() const { return mounted_; }
  const std::string& dir() const { return dir_; }
  const std::string& error() const { return error_; }

 private:
  std::string dir_, error_;
  bool mounted_ = false;
};

std::vector<double> noise(std::mt19937& g, int n) {
  std::normal_distribution<double> d(0.0, 1e-6);
  std::vector<double> v(static_cast<std::size_t>(n));
  for (double& x : v) x = d(g);
  return v;
}

TEST(DiskFull, WritesAreRefusedWith507NothingIsCorruptedAndTheDaemonRecovers) {
  if (geteuid() != 0) GTEST_SKIP() << "mounting a size-limited tmpfs needs root";
  SmallDisk disk("24m");
  // Root without CAP_SYS_ADMIN (some containers) cannot mount either: skipped, saying why.
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs on " << disk.dir() << ": " << disk.error();
  // A filler file that takes a third of the disk, removed later to free space.
  const std::string filler = disk.dir() + "/filler";
  {
    std::ofstream f(filler, std::ios::binary);
    const std::string block(1 << 20, 'x');
    for (int i = 0; i < 8; ++i) f << block;
  }
  constexpr int kSamples = 50000;  // 3 signals × 400 kB per trial
  std::mt19937 g(7);
  std::map<int, std::vector<double>> answered;  // trial id → uploaded e
  int refused = 0;
  {
    Daemon d("", disk.dir());
    ASSERT_TRUE(d.running()) << d.log();
    const int axis = body_json(d.post_json("/api/v1/axes", {{"name", "full"}, {"preset", "dai-double-mass"}}))["id"];
    const std::string trials = "/api/v1/axes/" + std::to_string(axis) + "/trials";
    auto upload = [&]() -> int {
      const std::vector<double> e = noise(g, kSamples);
      const auto r = d.post_json(trials, {{"signals", {{"e", e}, {"y", e}, {"u_fb", e}}}});
      if (!r) return 0;
      if (r->status == 201) answered[body_json(r)["id"].get<int>()] = e;
      else if (r->status == 507) {
        EXPECT_TRUE(is_problem(r, 507)) << r->body;
        EXPECT_NE(r->body.find("full"), std::string::npos) << r->body;
      } else {
        ADD_FAILURE() << r->status << " " << r->body.substr(0, 300);
      }
      return r->status;
    };
    // Fill the disk: uploads until three in a row are refused.
    for (int i = 0; i < 200 && refused < 3; ++i) refused = upload() == 507 ? refused + 1 : 0;
    ASSERT_EQ(refused, 3) << "the disk never filled up";
    ASSERT_GE(answered.size(), 3u) << "hardly anything fitted before the disk was full";
    const std::size_t stored_when_full = answered.size();
    // The daemon is up, reads work, the listing holds exactly what was answered 201, each whole.
    EXPECT_EQ(d.get("/api/v1/health")->status, 200);
    const Json list = body_json(d.get(trials + "?limit=1000"));
    EXPECT_EQ(list["total"].get<std::size_t>(), stored_when_full);
    for (const Json& t : list["items"]) EXPECT_EQ(t["length"], kSamples) << t.dump();
    // Other writes are refused cleanly too.
    const auto reference = d.post_json("/api/v1/references", {{"name", "big"}, {"sample_time", 1e-4}, {"kind", "samples"}, {"position", noise(g, 200000)}});
    ASSERT_TRUE(reference);
    EXPECT_TRUE(is_problem(reference, 507)) << reference->status << " " << reference->body;
    EXPECT_EQ(body_json(d.get("/api/v1/references"))["total"], 0);
    // Space freed: the same daemon stores again.
    ASSERT_EQ(std::remove(filler.c_str()), 0);
    int after = 0;
    for (int i = 0; i < 3; ++i) after += upload() == 201 ? 1 : 0;
    EXPECT_EQ(after, 3) << "uploads still refused after space was freed";
    EXPECT_EQ(d.stop(), 0) << d.log();
  }
  EXPECT_EQ(sqlite_integrity_check(disk.dir() + "/fftune.db"), "ok");
  // A new daemon on the same file has every answered upload, bit-exact.
  Daemon d("", disk.dir());
  ASSERT_TRUE(d.running()) << d.log();
  for (const auto& [id, e] : answered) {
    const auto r = d.get("/api/v1/trials/" + std::to_string(id) + "/signals");
    ASSERT_TRUE(r && r->status == 200) << "trial " << id << " lost";
    EXPECT_EQ(body_json(r)["e"].get<std::vector<double>>(), e) << "trial " << id;
  }
  std::printf("%zu uploads stored, then refused with 507 until space was freed\n", answered.size());
}

}  // namespace
}  // namespace fftune::testing
