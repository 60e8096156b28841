#include "tools/app/progress.h"

#include <unistd.h>
#include <cstdio>

#include <fmt/format.h>

namespace tof::app {

std::string format_duration(double s) {
  if (s < 60) return fmt::format("{:.1f} s", s);
  if (s < 3600) return fmt::format("{} min {:02} s", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  return fmt::format("{} h {:02} min", static_cast<int>(s / 3600), static_cast<int>(s / 60) % 60);
}

ProgressBar::ProgressBar(std::string label)
    : label_(std::move(label)),
      enabled_(isatty(fileno(stderr)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_(start_ - std::chrono::seconds(1)) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(std::int64_t done, std::int64_t total) {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_ || done < last_done_) return;
  last_done_ = done;
  last_total_ = total;
  const auto now = std::chrono::steady_clock::now();
  if (done < total && now - last_ < std::chrono::milliseconds(100)) return;
  last_ = now;
  draw(done, total);
}

void ProgressBar::draw(std::int64_t done, std::int64_t total) {
  const double frac = total > 0 ? static_cast<double>(done) / total : 1.0;
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const int width = 30, filled = static_cast<int>(frac * width);
  std::string bar(filled, '#');
  bar.resize(width, '.');
  std::string eta = frac > 0 && frac < 1 ? ", " + format_duration(elapsed * (1 - frac) / frac) + " left" : "";
  std::fprintf(stderr, "\r%s [%s] %5.1f%% %s%s   ", label_.c_str(), bar.c_str(), 100 * frac,
               format_duration(elapsed).c_str(), eta.c_str());
  std::fflush(stderr);
}

void ProgressBar::finish() {
  if (!enabled_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (last_total_ > 0) {
    draw(last_done_, last_total_);
    std::fprintf(stderr, "\n");
  }
}

void ProgressBar::restart(std::string label) {
  finish();
  std::lock_guard<std::mutex> lock(mutex_);
  label_ = std::move(label);
  finished_ = false;
  start_ = std::chrono::steady_clock::now();
  last_ = start_ - std::chrono::seconds(1);
  last_done_ = last_total_ = 0;
}

}  // namespace tof::app
