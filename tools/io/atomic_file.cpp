#include "tools/io/atomic_file.h"

#include "tof/regular_file.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace tof::io {
namespace {

using files::kind_of;

}  // namespace

void check_file_target(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return;  // absent (or a dangling link, which rename replaces)
  if (!S_ISREG(st.st_mode))
    throw std::runtime_error(path + ": exists and is " + kind_of(st.st_mode) +
                             ", not a regular file; refusing to replace it (give a new file name)");
}

std::string temporary_name(const std::string& path) {
  check_file_target(path);
  const std::filesystem::path p(path);
  const std::string stem = p.stem().string(), ext = p.extension().string();
  const std::string name = "." + stem + ".tmp" + std::to_string(::getpid()) + ext;
  return (p.parent_path() / name).string();
}

void commit_temporary(const std::string& tmp, const std::string& path) {
  struct stat ts {
  }, ps{};
  const bool tmp_is_dir = ::stat(tmp.c_str(), &ts) == 0 && S_ISDIR(ts.st_mode);
  if (::stat(path.c_str(), &ps) == 0 && (tmp_is_dir ? !S_ISDIR(ps.st_mode) : !S_ISREG(ps.st_mode))) {
    std::error_code ec;
    std::filesystem::remove_all(tmp, ec);
    throw std::runtime_error(path + ": exists and is " +
                             (S_ISREG(ps.st_mode) ? "a regular file" : kind_of(ps.st_mode)) + ", not a " +
                             (tmp_is_dir ? "folder" : "regular file") + "; refusing to replace it (give a new name)");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::error_code ec;
    std::filesystem::remove_all(tmp, ec);
    throw std::runtime_error(path + ": cannot rename " + tmp + " into place: " + why);
  }
}

void write_file_atomic(const std::string& path, std::string_view contents) {
  const std::string tmp = temporary_name(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) {
      out.close();
      std::remove(tmp.c_str());
      throw std::runtime_error(path + ": write failed (disk full?)");
    }
  }
  commit_temporary(tmp, path);
}

void write_file_atomic_chunks(const std::string& path, const std::function<bool(std::string& chunk)>& next) {
  const std::string tmp = temporary_name(path);
  try {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot open for writing: " + std::strerror(errno));
    std::string chunk;
    bool more = true;
    while (more) {
      chunk.clear();
      more = next(chunk);
      out.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));
      if (!out) throw std::runtime_error(path + ": write failed (disk full?)");
    }
    out.flush();
    if (!out) throw std::runtime_error(path + ": write failed (disk full?)");
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  commit_temporary(tmp, path);
}

void ensure_directory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw std::runtime_error(dir + ": cannot create output folder: " + ec.message());
}

bool is_stale_temporary(const std::string& name, long* pid_out) {
  if (name.size() < 6 || name[0] != '.') return false;
  // ".<stem>.tmp<digits>[<ext>]": the last ".tmp" followed by at least one digit.
  for (std::size_t at = name.rfind(".tmp"); at != std::string::npos && at > 0; at = name.rfind(".tmp", at - 1)) {
    std::size_t i = at + 4, j = i;
    while (j < name.size() && name[j] >= '0' && name[j] <= '9') ++j;
    if (j == i || j - i > 9 || (j < name.size() && name[j] != '.')) {
      continue;
    }
    const long pid = std::stol(name.substr(i, j - i));
    if (pid_out) *pid_out = pid;
    if (pid <= 0 || pid == ::getpid()) return false;
    return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;  // EPERM: alive, not ours
  }
  return false;
}

int remove_stale_temporaries(const std::string& dir) {
  std::error_code ec;
  int removed = 0;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (!is_stale_temporary(it->path().filename().string())) continue;
    std::error_code rm;
    if (std::filesystem::remove_all(it->path(), rm) > 0 && !rm) ++removed;
  }
  return removed;
}

namespace {

void check_replaceable(const std::string& dir, const std::function<bool(const std::string&)>& replaceable) {
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) return;
  if (!S_ISDIR(st.st_mode))
    throw std::runtime_error(dir + ": exists and is " + (S_ISREG(st.st_mode) ? "a regular file" : kind_of(st.st_mode)) +
                             ", not an output folder; refusing to replace it (give a new name)");
  if (!replaceable(dir))
    throw std::runtime_error(dir +
                             ": exists and is not an output folder of this command; refusing to replace it "
                             "(give a new name or remove it)");
}

}  // namespace

TemporaryFolder::TemporaryFolder(std::string final_dir, std::function<bool(const std::string&)> replaceable)
    : final_(std::move(final_dir)), replaceable_(std::move(replaceable)) {
  while (final_.size() > 1 && final_.back() == '/') final_.pop_back();
  check_replaceable(final_, replaceable_);
  const std::filesystem::path p(final_);
  const std::filesystem::path parent = p.parent_path();
  if (!parent.empty()) ensure_directory(parent.string());
  remove_stale_temporaries(parent.empty() ? "." : parent.string());
  std::string name = ".";  // appended, not "." + ...: GCC 12 warns (-Wrestrict) on that form
  name += p.filename().string();
  name += ".tmp" + std::to_string(::getpid());
  tmp_ = (parent / name).string();
  std::error_code ec;
  std::filesystem::remove_all(tmp_, ec);  // our own pid: a leftover of this process
  ensure_directory(tmp_);
}

TemporaryFolder::~TemporaryFolder() {
  if (committed_) return;
  std::error_code ec;
  std::filesystem::remove_all(tmp_, ec);
}

void TemporaryFolder::commit() {
  check_replaceable(final_, replaceable_);
  struct stat st {};
  if (::stat(final_.c_str(), &st) != 0) {
    if (std::rename(tmp_.c_str(), final_.c_str()) != 0)
      throw std::runtime_error(final_ + ": cannot rename " + tmp_ + " into place: " + std::strerror(errno));
    committed_ = true;
    return;
  }
  // Swap: the new folder takes the final name in one step, the old contents get the temporary
  // name and are deleted.
  if (::renameat2(AT_FDCWD, tmp_.c_str(), AT_FDCWD, final_.c_str(), RENAME_EXCHANGE) != 0) {
    if (errno != EINVAL && errno != ENOSYS)
      throw std::runtime_error(final_ + ": cannot exchange " + tmp_ + " into place: " + std::strerror(errno));
    // No exchange here: move the old folder aside under a temporary name, then rename.
    const std::string old = tmp_ + ".old";
    if (std::rename(final_.c_str(), old.c_str()) != 0)
      throw std::runtime_error(final_ + ": cannot move the old folder aside: " + std::strerror(errno));
    if (std::rename(tmp_.c_str(), final_.c_str()) != 0) {
      const std::string why = std::strerror(errno);
      std::rename(old.c_str(), final_.c_str());
      throw std::runtime_error(final_ + ": cannot rename " + tmp_ + " into place: " + why);
    }
    std::rename(old.c_str(), tmp_.c_str());
  }
  committed_ = true;
  std::error_code ec;
  std::filesystem::remove_all(tmp_, ec);
}

}  // namespace tof::io
