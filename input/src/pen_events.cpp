#include "tapeline/input/pen_events.hpp"

#include <bit>
#include <cassert>

namespace tapeline::input {

PenEventQueue::PenEventQueue(std::size_t capacity)
    : m_slots(std::bit_ceil(std::max<std::size_t>(capacity, 2 * kReserved))) {
  m_mask = m_slots.size() - 1;
}

bool PenEventQueue::push(const PenEvent& e) {
  const std::size_t head = m_head.load(std::memory_order_relaxed);
  const std::size_t tail = m_tail.load(std::memory_order_acquire);
  const std::size_t used = head - tail;
  const std::size_t limit = e.kind == PenEventKind::sample ? m_slots.size() - kReserved : m_slots.size();
  if (used >= limit) {
    m_dropped.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  m_slots[head & m_mask] = e;
  m_head.store(head + 1, std::memory_order_release);
  return true;
}

std::size_t PenEventQueue::drain(std::vector<PenEvent>& out) {
  const std::size_t tail = m_tail.load(std::memory_order_relaxed);
  const std::size_t head = m_head.load(std::memory_order_acquire);
  for (std::size_t i = tail; i != head; ++i) out.push_back(m_slots[i & m_mask]);
  m_tail.store(head, std::memory_order_release);
  return head - tail;
}

}  // namespace tapeline::input
