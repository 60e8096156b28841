// Reading the files a user names (scenes, buffers, images, rigs, measurements, arrays): only
// regular files of bounded size. A FIFO blocks open(2) and read(2) until a writer comes, a
// device such as /dev/zero never ends, a folder is not data; each is refused with a message
// saying what the path is. Every reader of user-named files goes through here
// (docs/formats.md, "Limits").
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string>

namespace tof::files {

// The largest file a reader takes whole (a scene, a buffer, an image, a JSON document).
inline constexpr std::uint64_t kMaxFileBytes = std::uint64_t(1) << 30;

// "a FIFO", "a character device", ...: what a non-regular file is, for messages.
inline const char* kind_of(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  if (S_ISREG(m)) return "a regular file";
  return "not a regular file";
}

// The reason a stat result is refused ("" when it is a regular file of at most max_bytes).
inline std::string refusal(const std::string& path, const struct stat& st, std::uint64_t max_bytes) {
  if (!S_ISREG(st.st_mode)) return path + ": is " + kind_of(st.st_mode) + ", not a regular file";
  if (static_cast<std::uint64_t>(st.st_size) > max_bytes)
    return path + ": file of " + std::to_string(st.st_size) + " bytes is larger than the limit of " +
           std::to_string(max_bytes) + " bytes";
  return "";
}

// Opens `path` read-only when it is a regular file of at most max_bytes: stat first, so that
// open never touches a device; open with O_NONBLOCK, so that a FIFO swapped in meanwhile does
// not block; fstat the descriptor again. Returns the descriptor (blocking mode restored) and
// its size, or -1 with *why naming the path and the reason.
inline int open_regular(const std::string& path, std::uint64_t max_bytes, std::uint64_t* size, std::string* why) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    *why = path + ": cannot open (" + std::strerror(errno) + ")";
    return -1;
  }
  if (!(*why = refusal(path, st, max_bytes)).empty()) return -1;
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    *why = path + ": cannot open (" + std::strerror(errno) + ")";
    return -1;
  }
  if (::fstat(fd, &st) != 0) {
    *why = path + ": cannot stat (" + std::strerror(errno) + ")";
  } else {
    *why = refusal(path, st, max_bytes);
  }
  if (!why->empty()) {
    ::close(fd);
    return -1;
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  *size = static_cast<std::uint64_t>(st.st_size);
  return fd;
}

// Reads up to n bytes into `to`, retrying short reads; false when the file ends first.
inline bool read_exact(int fd, void* to, std::size_t n) {
  std::size_t got = 0;
  while (got < n) {
    const ssize_t r = ::read(fd, static_cast<char*>(to) + got, n - got);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    got += static_cast<std::size_t>(r);
  }
  return true;
}

// Reads the whole of a regular file of at most max_bytes into `out` (a std::string or a
// std::vector of bytes). False with *why naming the path and the reason.
template <class Bytes>
bool read_regular(const std::string& path, Bytes* out, std::string* why, std::uint64_t max_bytes = kMaxFileBytes) {
  out->clear();
  std::uint64_t size = 0;
  const int fd = open_regular(path, max_bytes, &size, why);
  if (fd < 0) return false;
  out->resize(static_cast<std::size_t>(size));
  const bool ok = read_exact(fd, out->data(), out->size());
  ::close(fd);
  if (!ok) {
    *why = path + ": read error (the file shrank while being read?)";
    out->clear();
  }
  return ok;
}

}  // namespace tof::files
