// Pen events and the queue between a device thread and the UI.
//
// PenEventQueue is a bounded single-producer/single-consumer ring (lock-free: two atomics, no allocation
// after construction). The device thread pushes; the UI drains it once a frame and never blocks. When the
// UI falls behind, the oldest samples are not overwritten: push() fails and the producer counts a drop
// (proximity and device events are never dropped silently: the queue keeps kReserved slots for them).
#pragma once

#include "tapeline/input/hid_descriptor.hpp"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tapeline::input {

enum class PenEventKind {
  sample,         // a decoded report while the pen is in range
  proximity_in,   // the pen came into range (a stroke may start)
  proximity_out,  // the pen left range, or its device went away: any open stroke ends here
  device_added,
  device_removed,
};

struct PenEvent {
  PenEventKind kind = PenEventKind::sample;
  uint32_t device = 0;  // small id of the source device (stable while it is connected)
  PenSample sample;     // for samples and proximity events: the last known state
};

class PenEventQueue {
 public:
  explicit PenEventQueue(std::size_t capacity = 4096);  // rounded up to a power of two
  PenEventQueue(const PenEventQueue&) = delete;
  PenEventQueue& operator=(const PenEventQueue&) = delete;

  // Producer side (one thread). Returns false when full (samples) — the caller counts the drop.
  bool push(const PenEvent& e);
  // Consumer side (one thread): appends everything queued to `out`, returns how many.
  std::size_t drain(std::vector<PenEvent>& out);
  [[nodiscard]] std::size_t capacity() const { return m_slots.size(); }
  // Events queued now (exact for the producer's and the consumer's own view, approximate otherwise).
  [[nodiscard]] std::size_t size() const {
    return m_head.load(std::memory_order_acquire) - m_tail.load(std::memory_order_acquire);
  }
  [[nodiscard]] uint64_t dropped() const { return m_dropped.load(std::memory_order_relaxed); }

  static constexpr std::size_t kReserved = 16;  // slots only non-sample events may use

 private:
  std::vector<PenEvent> m_slots;
  std::size_t m_mask = 0;
  alignas(64) std::atomic<std::size_t> m_head{0};  // next slot to write (producer)
  alignas(64) std::atomic<std::size_t> m_tail{0};  // next slot to read (consumer)
  std::atomic<uint64_t> m_dropped{0};
};

}  // namespace tapeline::input
