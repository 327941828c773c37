#include "tapeline/input/replay.hpp"

#include "tapeline/input/pen_stream.hpp"

#include <chrono>

namespace tapeline::input {

tl::expected<std::unique_ptr<ReplaySource>, std::string> ReplaySource::open(const std::string& path,
                                                                            const ReplayOptions& options) {
  auto rec = read_hid_recording(path);
  if (!rec) return tl::unexpected(rec.error());
  return open(std::move(*rec), path, options);
}

tl::expected<std::unique_ptr<ReplaySource>, std::string> ReplaySource::open(HidRecording recording,
                                                                            const std::string& name,
                                                                            const ReplayOptions& options) {
  // Built before the thread starts, so an error reaches the caller.
  auto stream = PenStream::from_descriptor(recording.descriptor, options.device,
                                           {.vendor_id = recording.vendor_id, .product_id = recording.product_id});
  if (!stream) return tl::unexpected(name + ": " + stream.error());
  std::unique_ptr<ReplaySource> r(new ReplaySource());
  r->m_stream = std::move(*stream);
  r->m_name = name;
  r->m_recording = std::move(recording);
  r->m_options = options;
  r->m_thread = std::thread([p = r.get()] { p->run(); });
  return r;
}

ReplaySource::~ReplaySource() {
  m_stop.store(true, std::memory_order_release);
  if (m_thread.joinable()) m_thread.join();
}

void ReplaySource::run() {
  auto& stream = m_stream;
  m_queue.push({.kind = PenEventKind::device_added, .device = m_options.device, .sample = {}});
  const auto start = std::chrono::steady_clock::now();
  const uint64_t t0 = m_recording.events.empty() ? 0 : m_recording.events.front().time_us;
  uint64_t last = t0;
  for (const auto& e : m_recording.events) {
    if (m_stop.load(std::memory_order_acquire)) break;
    if (m_options.real_time) {
      const auto due = start + std::chrono::microseconds(uint64_t(double(e.time_us - t0) / m_options.speed));
      std::this_thread::sleep_until(due);
    } else {
      // As fast as possible, but never overrun the queue: wait for the consumer.
      while (m_queue.size() > m_queue.capacity() / 2 && !m_stop.load(std::memory_order_acquire))
        std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    stream->feed(e.bytes, e.time_us, m_queue);
    last = e.time_us;
    m_decoded.store(stream->decoded(), std::memory_order_relaxed);
    m_ignored.store(stream->ignored(), std::memory_order_relaxed);
  }
  stream->end_of_device(last, m_queue);
  m_queue.push({.kind = PenEventKind::device_removed, .device = m_options.device, .sample = {}});
  m_finished.store(true, std::memory_order_release);
}

std::size_t ReplaySource::poll(std::vector<PenEvent>& out) { return m_queue.drain(out); }

}  // namespace tapeline::input
