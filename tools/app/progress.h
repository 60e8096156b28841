// A progress bar on stderr, drawn only when stderr is a terminal. Thread-safe: update() may
// be called from any worker thread; it redraws at most every 100 ms.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace tof::app {

class ProgressBar {
 public:
  explicit ProgressBar(std::string label);
  ~ProgressBar();
  void update(std::int64_t done, std::int64_t total);
  void finish();
  // Ends the current bar's line and starts a new bar (the next pass of a multi-pass run).
  void restart(std::string label);
  bool enabled() const { return enabled_; }

 private:
  void draw(std::int64_t done, std::int64_t total);
  std::string label_;
  bool enabled_;
  bool finished_ = false;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_, last_;
  std::int64_t last_done_ = 0, last_total_ = 0;
};

// "12.3 s", "4 min 05 s", "1 h 02 min"
std::string format_duration(double seconds);

}  // namespace tof::app
