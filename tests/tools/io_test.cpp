// tools/io: .npy round trips (checked against numpy itself where available), atomic writes,
// EXR round trips.
#include <algorithm>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>
#include "tof/check.h"

#include "tools/io/atomic_file.h"
#include "tools/io/exr.h"
#include "tools/io/npy.h"

namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("tof_io_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<std::string> files_in(const fs::path& d) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(d)) out.push_back(e.path().filename().string());
  return out;
}

TEST(Npy, RoundTripAllTypes) {
  const auto d = temp_dir("npy");
  const std::vector<float> f{1.5f, -2.0f, 3.25f, 0.0f, 1e-30f, 7.0f};
  const std::vector<std::complex<float>> c{{1, 2}, {-3, 4}};
  const std::vector<std::int32_t> i{-1, 0, 2147483647};
  const std::vector<std::uint8_t> u{0, 255, 7};
  tof::io::write_npy((d / "f.npy").string(), {2, 3}, f);
  tof::io::write_npy((d / "c.npy").string(), {2}, c);
  tof::io::write_npy((d / "i.npy").string(), {3}, i);
  tof::io::write_npy((d / "u.npy").string(), {1, 3}, u);
  const auto a = tof::io::read_npy((d / "f.npy").string());
  EXPECT_EQ(a.descr, "<f4");
  EXPECT_EQ(a.shape, (std::vector<std::size_t>{2, 3}));
  EXPECT_EQ(a.as<float>(), f);
  EXPECT_EQ(tof::io::read_npy((d / "c.npy").string()).as<std::complex<float>>(), c);
  EXPECT_EQ(tof::io::read_npy((d / "i.npy").string()).as<std::int32_t>(), i);
  EXPECT_EQ(tof::io::read_npy((d / "u.npy").string()).as<std::uint8_t>(), u);
  EXPECT_THROW(tof::io::read_npy((d / "f.npy").string()).as<double>(), std::runtime_error);
  // The header is padded so the data starts at a multiple of 64 bytes (npy format 1.0).
  EXPECT_EQ(fs::file_size(d / "f.npy") % 64, (6 * 4) % 64);
  fs::remove_all(d);
}

TEST(Npy, NumpyReadsWhatWeWrite) {
  // Independent implementation: numpy.load (Debian's python3-numpy, installed by tools/setup.sh).
  if (std::system("/usr/bin/python3 -c 'import numpy' 2>/dev/null") != 0) GTEST_SKIP() << "no /usr/bin/python3 numpy";
  const auto d = temp_dir("numpy");
  std::vector<std::complex<float>> c;
  for (int k = 0; k < 24; ++k) c.push_back({0.5f * k, -1.0f * k});
  tof::io::write_npy((d / "c.npy").string(), {2, 3, 4}, c);
  const std::string py = "import numpy as n; a=n.load('" + (d / "c.npy").string() +
                         "'); assert a.dtype==n.complex64 and a.shape==(2,3,4), (a.dtype,a.shape); "
                         "k=n.arange(24).reshape(2,3,4); assert (a.real==0.5*k).all() and (a.imag==-k).all()";
  EXPECT_EQ(std::system(("/usr/bin/python3 -c \"" + py + "\"").c_str()), 0);
  // And we read what numpy writes, including its own header layout.
  const std::string wr =
      "import numpy as n; n.save('" + (d / "w.npy").string() + "', n.arange(6, dtype=n.float32).reshape(3,2)*0.25)";
  ASSERT_EQ(std::system(("/usr/bin/python3 -c \"" + wr + "\"").c_str()), 0);
  const auto a = tof::io::read_npy((d / "w.npy").string());
  EXPECT_EQ(a.shape, (std::vector<std::size_t>{3, 2}));
  EXPECT_EQ(a.as<float>(), (std::vector<float>{0, 0.25f, 0.5f, 0.75f, 1.0f, 1.25f}));
  fs::remove_all(d);
}

TEST(Npy, MalformedFilesNameTheFile) {
  const auto d = temp_dir("bad");
  const std::string p = (d / "bad.npy").string();
  std::ofstream(p) << "not numpy";
  try {
    tof::io::read_npy(p);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
  // Truncated data.
  tof::io::write_npy(p, {100}, std::vector<float>(100, 1.0f));
  fs::resize_file(p, fs::file_size(p) - 8);
  EXPECT_THROW(tof::io::read_npy(p), std::runtime_error);
  // Shape and data size must agree when writing: a caller's bug, a failed invariant check.
  EXPECT_THROW(tof::io::write_npy((d / "x.npy").string(), {3}, std::vector<float>(2)), tof::CheckError);
  EXPECT_FALSE(fs::exists(d / "x.npy"));
  fs::remove_all(d);
}

// A format-1.0 file with the given header dict and `data_bytes` zero bytes of data.
void write_raw_npy(const std::string& path, const std::string& dict, std::size_t data_bytes) {
  std::string header = dict;
  header.append((64 - (10 + header.size() + 1) % 64) % 64, ' ');
  header.push_back('\n');
  std::string out("\x93NUMPY\x01\x00", 8);
  out.push_back(static_cast<char>(header.size() & 0xff));
  out.push_back(static_cast<char>(header.size() >> 8));
  out += header;
  out.append(data_bytes, '\0');
  std::ofstream(path, std::ios::binary) << out;
}

std::string read_error(const std::string& path) {
  try {
    tof::io::read_npy(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no error";
}

TEST(Npy, HostileShapesAreRefusedWithTheField) {
  const auto d = temp_dir("shape");
  const std::string p = (d / "s.npy").string();
  // 2^62 x 4 float32: 2^66 bytes, whose unchecked product wraps; 64 bytes of data in the file.
  write_raw_npy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (4611686018427387904, 4), }", 64);
  std::string e = read_error(p);
  EXPECT_NE(e.find(p), std::string::npos) << e;
  EXPECT_NE(e.find("'shape'"), std::string::npos) << e;
  // A shape larger than the data, without overflow.
  write_raw_npy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (1000, 1000), }", 64);
  e = read_error(p);
  EXPECT_NE(e.find("'shape'"), std::string::npos) << e;
  // Not a number (std::stoull's bare "stoull" before), and a dimension beyond 2^64.
  for (const char* shape : {"(a, 4)", "(99999999999999999999999, 1)", "(4, -1)", "(4 4)"}) {
    write_raw_npy(p, std::string("{'descr': '<f4', 'fortran_order': False, 'shape': ") + shape + ", }", 64);
    e = read_error(p);
    EXPECT_NE(e.find(p + ": npy header field 'shape'"), std::string::npos) << shape << ": " << e;
  }
  // A matching shape still reads.
  write_raw_npy(p, "{'descr': '<f4', 'fortran_order': False, 'shape': (4, 4), }", 64);
  EXPECT_EQ(tof::io::read_npy(p).count(), 16u);
  // Header length beyond the file.
  std::ofstream(p, std::ios::binary) << std::string("\x93NUMPY\x02\x00\xff\xff\xff\x7f", 12);
  EXPECT_NE(read_error(p).find("header length"), std::string::npos) << read_error(p);
  fs::remove_all(d);
}

TEST(Npy, DtypeMismatchNamesTheFile) {
  const auto d = temp_dir("dtype");
  const std::string p = (d / "c.npy").string();
  tof::io::write_npy(p, {2}, std::vector<std::complex<float>>(2));
  try {
    (void)tof::io::read_npy(p).as<float>();
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("<c8"), std::string::npos) << e.what();
  }
  fs::remove_all(d);
}

TEST(Npy, OnlyRegularFilesAreRead) {
  const auto d = temp_dir("fifo");
  const std::string p = (d / "pipe.npy").string();
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
  // Before: blocked in open() for ever (no writer). Now: refused at once.
  EXPECT_NE(read_error(p).find("not a regular file"), std::string::npos) << read_error(p);
  EXPECT_NE(read_error("/dev/zero").find("not a regular file"), std::string::npos);
  EXPECT_NE(read_error(d.string()).find(d.string()), std::string::npos);  // a folder
  fs::remove_all(d);
}

TEST(AtomicFile, LeavesOnlyTheFinalFile) {
  const auto d = temp_dir("atomic");
  const std::string p = (d / "meta.json").string();
  tof::io::write_file_atomic(p, "{}\n");
  EXPECT_EQ(files_in(d), std::vector<std::string>{"meta.json"});
  std::ifstream in(p);
  std::string s;
  std::getline(in, s);
  EXPECT_EQ(s, "{}");
  // The temporary name is in the same folder (atomic rename) and keeps the extension.
  const std::string t = tof::io::temporary_name((d / "a.exr").string());
  EXPECT_EQ(fs::path(t).parent_path(), d);
  EXPECT_EQ(fs::path(t).extension(), ".exr");
  EXPECT_NE(fs::path(t).filename(), "a.exr");
  fs::remove_all(d);
}

TEST(AtomicFile, FailureLeavesNothing) {
  const auto d = temp_dir("fail");
  // A folder that does not exist: the write fails and names the file.
  const std::string p = (d / "missing" / "x.json").string();
  try {
    tof::io::write_file_atomic(p, "x");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos);
  }
  EXPECT_TRUE(files_in(d).empty());
  fs::remove_all(d);
}

// A FIFO (or device) given as an output name: rename(2) would replace the node with our file
// (as root, `--out /dev/null` replaced the system's /dev/null). It must be refused, untouched.
TEST(AtomicFile, RefusesToReplaceAFifo) {
  const auto d = temp_dir("fifo");
  const std::string p = (d / "out.mp4").string();
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
  try {
    tof::io::write_file_atomic(p, "x");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("FIFO"), std::string::npos) << e.what();
  }
  struct stat st {};
  ASSERT_EQ(::stat(p.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_EQ(files_in(d), std::vector<std::string>{"out.mp4"});  // no temporary left
  // The EXR writer and a bare commit of a finished temporary refuse it too.
  EXPECT_THROW(tof::io::write_exr(p, 1, 1, {"Y"}, {1.0f}), std::runtime_error);
  const std::string tmp = (d / "t").string();
  std::ofstream(tmp) << "x";
  EXPECT_THROW(tof::io::commit_temporary(tmp, p), std::runtime_error);
  EXPECT_FALSE(fs::exists(tmp));
  ASSERT_EQ(::stat(p.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  // A folder where a file goes is refused as well; a regular file is replaced.
  fs::create_directories(d / "dir.json");
  EXPECT_THROW(tof::io::write_file_atomic((d / "dir.json").string(), "x"), std::runtime_error);
  tof::io::write_file_atomic((d / "f.json").string(), "1");
  tof::io::write_file_atomic((d / "f.json").string(), "2");
  std::ifstream in(d / "f.json");
  std::string s;
  std::getline(in, s);
  EXPECT_EQ(s, "2");
  fs::remove_all(d);
}

// Temporaries of a process that died are recognised by name and pid and removed; those of a
// live process (this one) and other files are kept.
TEST(AtomicFile, RemovesTemporariesOfDeadProcessesOnly) {
  const auto d = temp_dir("stale");
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);  // reaped: its pid names no process now
  const std::string dead = std::to_string(child), self = std::to_string(::getpid());
  for (const std::string& n : {".phasors.tmp" + dead + ".npy", ".meta.tmp" + dead, ".phasors.tmp" + self + ".npy",
                               std::string(".tmp123.npy"), std::string(".x.tmpabc.npy"), std::string("phasors.npy")})
    std::ofstream(d / n) << "x";
  fs::create_directories(d / (".out.tmp" + dead));
  std::ofstream(d / (".out.tmp" + dead) / "a.npy") << "x";
  long pid = 0;
  EXPECT_TRUE(tof::io::is_stale_temporary(".phasors.tmp" + dead + ".npy", &pid));
  EXPECT_EQ(pid, child);
  EXPECT_FALSE(tof::io::is_stale_temporary(".phasors.tmp" + self + ".npy"));
  EXPECT_FALSE(tof::io::is_stale_temporary("phasors.npy"));
  EXPECT_EQ(tof::io::remove_stale_temporaries(d.string()), 3);
  auto left = files_in(d);
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left,
            (std::vector<std::string>{".phasors.tmp" + self + ".npy", ".tmp123.npy", ".x.tmpabc.npy", "phasors.npy"}));
  fs::remove_all(d);
}

// A re-render into a finished folder left old files beside new ones (an old transient.npy the
// new run did not make; after a kill, an old meta.json beside new arrays). A TemporaryFolder is
// complete or absent: until commit() the old folder is untouched, after it only the new files.
TEST(TemporaryFolder, ReplacesTheOldFolderWholeOrNotAtAll) {
  const auto d = temp_dir("tmpfolder");
  const fs::path out = d / "out";
  auto ours = [](const std::string& dir) { return fs::exists(fs::path(dir) / "meta.json") || fs::is_empty(dir); };
  {
    tof::io::TemporaryFolder f(out.string(), ours);  // absent: created at commit
    EXPECT_FALSE(fs::exists(out));
    std::ofstream(fs::path(f.path()) / "meta.json") << "1";
    std::ofstream(fs::path(f.path()) / "transient.npy") << "old";
    f.commit();
  }
  EXPECT_TRUE(fs::exists(out / "transient.npy"));
  {
    tof::io::TemporaryFolder f(out.string(), ours);
    std::ofstream(fs::path(f.path()) / "meta.json") << "2";
    // Not committed (the run failed): the old folder is as it was, the temporary gone.
  }
  EXPECT_TRUE(fs::exists(out / "transient.npy"));
  EXPECT_EQ(files_in(d), std::vector<std::string>{"out"});
  {
    tof::io::TemporaryFolder f(out.string(), ours);
    std::ofstream(fs::path(f.path()) / "meta.json") << "3";
    f.commit();
  }
  EXPECT_EQ(files_in(out), std::vector<std::string>{"meta.json"});  // no old transient.npy
  EXPECT_EQ(files_in(d), std::vector<std::string>{"out"});          // no temporary left
  std::ifstream in(out / "meta.json");
  std::string s;
  std::getline(in, s);
  EXPECT_EQ(s, "3");
  // A folder that is not ours is refused before any work, and kept.
  fs::create_directories(d / "mine");
  std::ofstream(d / "mine" / "notes.txt") << "x";
  EXPECT_THROW(tof::io::TemporaryFolder((d / "mine").string(), ours), std::runtime_error);
  EXPECT_TRUE(fs::exists(d / "mine" / "notes.txt"));
  // So is a FIFO or a regular file under the folder's name.
  ASSERT_EQ(::mkfifo((d / "pipe").c_str(), 0600), 0);
  EXPECT_THROW(tof::io::TemporaryFolder((d / "pipe").string(), ours), std::runtime_error);
  fs::remove_all(d);
}

// OpenImageIO stamps a wall-clock capDate / DateTime into EXR headers unless told not to: two
// writes of the same pixels, a second apart, must still be byte-identical.
TEST(Exr, SameImageGivesIdenticalBytes) {
  const auto d = temp_dir("exr_bytes");
  const std::vector<float> px{1.0f, 2.0f, 3.0f, 4.0f};
  auto bytes = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  tof::io::write_exr((d / "a.exr").string(), 2, 2, {"Y"}, px);
  ::sleep(1);  // a clock stamp would differ by a second (not a timing threshold: any delay shows it)
  tof::io::write_exr((d / "b.exr").string(), 2, 2, {"Y"}, px);
  const std::string a = bytes(d / "a.exr"), b = bytes(d / "b.exr");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.find("capDate"), std::string::npos);
  EXPECT_EQ(a.find("DateTime"), std::string::npos);
  fs::remove_all(d);
}

TEST(Exr, RoundTripNamedChannels) {
  const auto d = temp_dir("exr");
  const int W = 5, H = 3;
  std::vector<float> planar(2 * W * H);
  for (std::size_t i = 0; i < planar.size(); ++i) planar[i] = 0.125f * static_cast<float>(i) - 1.0f;
  const std::string p = (d / "img.exr").string();
  tof::io::write_exr(p, W, H, {"total", "direct"}, planar);
  EXPECT_EQ(files_in(d), std::vector<std::string>{"img.exr"});
  int w = 0, h = 0;
  std::vector<std::string> names;
  const auto back = tof::io::read_exr(p, w, h, names);
  EXPECT_EQ(w, W);
  EXPECT_EQ(h, H);
  // OpenEXR stores channels sorted by name; compare plane by plane through the names.
  ASSERT_EQ(names.size(), 2u);
  for (std::size_t c = 0; c < 2; ++c) {
    const std::size_t src = names[c] == "total" ? 0 : names[c] == "direct" ? 1 : 99;
    ASSERT_LT(src, 2u) << names[c];
    for (int i = 0; i < W * H; ++i) EXPECT_EQ(back[c * W * H + i], planar[src * W * H + i]);  // zip is lossless
  }
  EXPECT_THROW(tof::io::write_exr((d / "bad.exr").string(), W, H, {"a"}, planar), std::runtime_error);
  EXPECT_FALSE(fs::exists(d / "bad.exr"));
  fs::remove_all(d);
}

}  // namespace
