// A hid-recorder file replayed as a pen device: a background thread feeds the recorded reports through
// the same PenStream a live device uses, in real time (at the recorded pace, scaled by `speed`) or as
// fast as possible. The stream ends like an unplug: an open stroke gets its proximity_out.
#pragma once

#include "tapeline/input/hid_recording.hpp"
#include "tapeline/input/pen_source.hpp"
#include "tapeline/input/pen_stream.hpp"

#include <tl/expected.hpp>

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <thread>

namespace tapeline::input {

struct ReplayOptions {
  bool real_time = true;  // false: as fast as the queue takes them
  double speed = 1.0;     // real time only: 2 = twice as fast
  uint32_t device = 1;    // device id the events carry
};

class ReplaySource final : public PenSource {
 public:
  // Errors name the file: unreadable, no pen report in its descriptor (a vendor mode), ...
  static tl::expected<std::unique_ptr<ReplaySource>, std::string> open(const std::string& path,
                                                                       const ReplayOptions& options = {});
  static tl::expected<std::unique_ptr<ReplaySource>, std::string> open(HidRecording recording, const std::string& name,
                                                                       const ReplayOptions& options = {});
  ~ReplaySource() override;
  [[nodiscard]] std::string name() const override { return m_name; }
  std::size_t poll(std::vector<PenEvent>& out) override;
  [[nodiscard]] bool finished() const { return m_finished.load(std::memory_order_acquire); }
  [[nodiscard]] uint64_t dropped() const { return m_queue.dropped(); }
  [[nodiscard]] uint64_t decoded() const { return m_decoded.load(std::memory_order_relaxed); }  // pen reports
  [[nodiscard]] uint64_t ignored() const { return m_ignored.load(std::memory_order_relaxed); }  // not pen reports

 private:
  ReplaySource() = default;
  void run();
  std::string m_name;
  HidRecording m_recording;
  std::optional<PenStream> m_stream;  // built and checked in open(); fed on the thread
  ReplayOptions m_options;
  PenEventQueue m_queue{1 << 14};
  std::atomic<bool> m_stop{false}, m_finished{false};
  std::atomic<uint64_t> m_decoded{0}, m_ignored{0};
  std::thread m_thread;
};

}  // namespace tapeline::input
