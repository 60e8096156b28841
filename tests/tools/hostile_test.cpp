// The hostile-input corpus: every file under tests/data/hostile/cases/ (one JSON case each,
// format in tests/data/hostile/README.md) runs the `tof` executable on a bad input and checks
// what a user sees: the exit code, the message, and what is (not) left on disk. Every case also
// asserts the properties no bad input may break: no crash (signal), no hang (time limit), no
// temporary file of ours left behind, no final output half-written.
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <sys/types.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/cli_util.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kData = fs::path(TOF_SOURCE_DIR) / "tests/data/hostile";

std::vector<std::string> case_names() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(kData / "cases"))
    if (e.path().extension() == ".json") names.push_back(e.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Replaces {tmp}, {data}, {src} in a case string.
std::string expand(std::string s, const fs::path& tmp) {
  const std::pair<std::string, std::string> vars[] = {
      {"{tmp}", tmp.string()}, {"{data}", kData.string()}, {"{src}", TOF_SOURCE_DIR}};
  for (const auto& [k, v] : vars)
    for (std::size_t at = s.find(k); at != std::string::npos; at = s.find(k, at + v.size())) s.replace(at, k.size(), v);
  return s;
}

// The case's argument list as one shell word string: " 'a' 'b' ...".
std::string shell_words(const json& args, const fs::path& tmp) {
  std::string line;
  for (const json& a : args) {
    line += " '";
    for (char c : expand(a.get<std::string>(), tmp)) {
      if (c == '\'')
        line += "'\\''";
      else
        line += c;
    }
    line += '\'';
  }
  return line;
}

std::string shell_quote(const std::string& s) { return shell_words(json::array({s}), fs::path()).substr(1); }

// The setup steps of a case, run in its temporary folder before the command.
void run_setup(const json& steps, const fs::path& tmp) {
  for (const json& s : steps) {
    if (s.contains("mkfifo")) {
      const fs::path p = tmp / s["mkfifo"].get<std::string>();
      fs::create_directories(p.parent_path());
      ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0) << p;
    } else if (s.contains("copy")) {
      const fs::path to = tmp / s["to"].get<std::string>();
      fs::create_directories(to.parent_path());
      fs::copy(expand(s["copy"].get<std::string>(), tmp), to, fs::copy_options::recursive);
    } else if (s.contains("write")) {
      const fs::path p = tmp / s["write"].get<std::string>();
      fs::create_directories(p.parent_path());
      std::ofstream(p, std::ios::binary) << expand(s["text"].get<std::string>(), tmp);
    } else if (s.contains("mkdir")) {
      fs::create_directories(tmp / s["mkdir"].get<std::string>());
    } else if (s.contains("run")) {  // a preparatory tof command that must succeed
      const std::string cmd = shell_words(s["run"], tmp);
      const tof_test::CliRun r = tof_test::run_tof(cmd);
      ASSERT_EQ(r.status, 0) << cmd << "\n" << r.output;
    } else {
      FAIL() << "unknown setup step " << s.dump();
    }
  }
}

// Files under `dir` named like io::temporary_name's output (".<stem>.tmp<pid>...").
std::vector<std::string> leftover_temporaries(const fs::path& dir) {
  std::vector<std::string> found;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() > 1 && name[0] == '.' && name.find(".tmp") != std::string::npos)
      found.push_back(it->path().string());
  }
  return found;
}

class Hostile : public ::testing::TestWithParam<std::string> {};

TEST_P(Hostile, FailsCleanly) {
  const std::string name = GetParam();
  const json c = tof_test::read_json(kData / "cases" / (name + ".json"));
  const fs::path tmp = tof_test::temp_dir("hostile_" + name);
  fs::create_directories(tmp);
  run_setup(c.value("setup", json::array()), tmp);
  if (HasFatalFailure()) return;

  const std::string cmd = shell_words(c.at("args"), tmp);
  const int limit = c.value("timeout_s", 60);
  // timeout(1) exits 124 on expiry and 128 + N when the command dies of signal N; tof's own
  // exits (0, 1, CLI11's 100-114) are all below 124.
  const std::string line =
      "cd " + shell_quote(tmp.string()) + " && timeout -k 5 " + std::to_string(limit) + " " + std::string(TOF_BIN) +
      cmd + (c.contains("stdin") ? " < " + shell_quote(expand(c.at("stdin").get<std::string>(), tmp)) : " < /dev/null");
  const tof_test::CliRun r = tof_test::run_shell(line);
  SCOPED_TRACE("case " + name + ": " + c.value("why", "") + "\n$" + cmd + "\n" + r.output);

  ASSERT_NE(r.status, 124) << "hang: no exit within " << limit << " s";
  ASSERT_TRUE(r.status >= 0 && r.status < 124) << "crash: exit status " << r.status;
  const json& want = c.at("exit");
  if (want.is_string()) {
    ASSERT_EQ(want.get<std::string>(), "nonzero");
    EXPECT_NE(r.status, 0);
  } else {
    EXPECT_EQ(r.status, want.get<int>());
  }
  for (const json& s : c.value("output_contains", json::array()))
    EXPECT_NE(r.output.find(expand(s.get<std::string>(), tmp)), std::string::npos) << "missing: " << s;
  for (const json& s : c.value("output_lacks", json::array()))
    EXPECT_EQ(r.output.find(expand(s.get<std::string>(), tmp)), std::string::npos) << "unexpected: " << s;
  for (const json& p : c.value("absent", json::array()))
    EXPECT_FALSE(fs::exists(fs::symlink_status(tmp / p.get<std::string>()))) << "left on disk: " << p;
  for (const json& p : c.value("present", json::array()))
    EXPECT_TRUE(fs::exists(tmp / p.get<std::string>())) << "missing on disk: " << p;
  for (const json& p : c.value("regular", json::array()))  // must still be (or not become) a non-regular file
    EXPECT_FALSE(fs::is_regular_file(fs::symlink_status(expand(p.get<std::string>(), tmp)))) << "replaced: " << p;
  // JSON checks on outputs: {"file": F, "pointer": P, "contains": S} (S in the dump of the value).
  for (const json& j : c.value("json", json::array())) {
    const fs::path f = tmp / j.at("file").get<std::string>();
    ASSERT_TRUE(fs::exists(f)) << f;
    const json doc = tof_test::read_json(f);
    const json::json_pointer ptr(j.at("pointer").get<std::string>());
    ASSERT_TRUE(doc.contains(ptr)) << f << " has no " << ptr;
    EXPECT_NE(doc.at(ptr).dump().find(j.at("contains").get<std::string>()), std::string::npos)
        << f << " " << ptr << " = " << doc.at(ptr).dump();
  }
  EXPECT_EQ(leftover_temporaries(tmp), std::vector<std::string>{});
  if (!HasFailure()) fs::remove_all(tmp);
}

INSTANTIATE_TEST_SUITE_P(Corpus, Hostile, ::testing::ValuesIn(case_names()),
                         [](const ::testing::TestParamInfo<std::string>& i) {
                           std::string n = i.param;
                           for (char& ch : n)
                             if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                           return n;
                         });

}  // namespace
