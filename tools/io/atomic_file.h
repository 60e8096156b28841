// Outputs are written to a temporary name beside the final one and renamed when complete,
// so a failed run never leaves a half-written file under a final name.
//
// Every writer goes through temporary_name() before writing and commit_temporary() after,
// so the checks here hold for all of them: a final name that exists and is not of the kind
// being written (a device, FIFO, socket, or a folder where a file goes) is refused, never
// replaced (docs/formats.md, "Output safety").
#pragma once

#include <functional>
#include <string>
#include <string_view>

namespace tof::io {

// Throws std::runtime_error naming `path` when it exists (following symlinks) and is not a
// regular file: rename(2) over it would replace a device node or FIFO with our file.
void check_file_target(const std::string& path);

// The temporary name used for `path` (same folder, so rename(2) is atomic). The extension
// is kept last so that writers that pick a format by extension (OpenImageIO) still work.
// Calls check_file_target(path) first, so a writer fails before doing any work.
std::string temporary_name(const std::string& path);

// Renames a finished temporary file (or folder) onto its final name (throws naming both on
// failure). A file only replaces a regular file; a folder only an absent name or a folder.
void commit_temporary(const std::string& tmp, const std::string& path);

// Writes `contents` to `path` atomically. Throws std::runtime_error naming the file.
void write_file_atomic(const std::string& path, std::string_view contents);

// As write_file_atomic, for contents made piece by piece: `next(chunk)` fills `chunk` (cleared
// before each call) and returns false after the last piece, so a large file is never held whole.
void write_file_atomic_chunks(const std::string& path, const std::function<bool(std::string& chunk)>& next);

// Creates `dir` and its parents if missing; throws naming it when it cannot.
void ensure_directory(const std::string& dir);

// True when `name` is one of our temporaries (".<stem>.tmp<pid><ext>") and that process is
// gone; `pid` receives the pid. Used to clean up what a killed run left.
bool is_stale_temporary(const std::string& name, long* pid = nullptr);

// Removes every stale temporary (file or folder) directly in `dir`; returns how many.
int remove_stale_temporaries(const std::string& dir);

// An output folder that is complete or absent (docs/formats.md, "Output folders"): its files
// are written into a hidden sibling ".<name>.tmp<pid>", and commit() puts that folder in place
// with one atomic exchange (renameat2 RENAME_EXCHANGE; two renames where the file system
// lacks it), then deletes the old contents. A run that fails or is killed leaves the old
// folder untouched; its temporary is removed by the destructor, or (killed) by the next
// remove_stale_temporaries() of the parent folder.
class TemporaryFolder {
 public:
  // `replaceable(final_dir)` says whether an existing folder there may be replaced (e.g. it
  // is a finished output of ours, or empty); it is asked here, before any work, and again at
  // commit(). Throws std::runtime_error naming `final_dir` when it exists and may not be.
  TemporaryFolder(std::string final_dir, std::function<bool(const std::string&)> replaceable);
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  ~TemporaryFolder();

  const std::string& path() const { return tmp_; }  // write the outputs here
  void commit();

 private:
  std::string final_, tmp_;
  std::function<bool(const std::string&)> replaceable_;
  bool committed_ = false;
};

}  // namespace tof::io
