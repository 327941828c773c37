#include "tapeline/input/pen_stream.hpp"

namespace tapeline::input {

bool in_range_inverted_quirk(uint16_t vendor_id, uint16_t product_id) {
  return vendor_id == 0x5543 && product_id == 0x004d;
}

tl::expected<PenStream, std::string> PenStream::from_descriptor(std::span<const uint8_t> descriptor, uint32_t device,
                                                                const PenStreamOptions& options) {
  auto d = parse_hid_descriptor(descriptor);
  if (!d) return tl::unexpected(d.error());
  PenStream s;
  s.m_layouts = pen_layouts(*d);
  if (s.m_layouts.empty()) return tl::unexpected(std::string("the report descriptor describes no pen report"));
  s.m_uses_ids = d->uses_report_ids;
  s.m_options = options;
  s.m_device = device;
  s.m_invert_in_range = in_range_inverted_quirk(options.vendor_id, options.product_id);
  for (const auto& l : s.m_layouts) s.m_has_in_range_usage = s.m_has_in_range_usage || l.in_range.has_value();
  return s;
}

PenStream PenStream::from_protocol4(const Protocol4Model& model, uint32_t device, const PenStreamOptions& options) {
  PenStream s;
  s.m_protocol4 = model;
  s.m_options = options;
  s.m_device = device;
  return s;
}

double PenStream::width_mm() const {
  if (m_protocol4) return m_protocol4->width_mm;
  return m_layouts.empty() ? 0.0 : m_layouts.front().width_mm();
}

double PenStream::height_mm() const {
  if (m_protocol4) return m_protocol4->height_mm;
  return m_layouts.empty() ? 0.0 : m_layouts.front().height_mm();
}

void PenStream::emit(const PenSample& s, PenEventQueue& queue) {
  if (s.in_range && !m_in_range) queue.push({.kind = PenEventKind::proximity_in, .device = m_device, .sample = s});
  if (!s.in_range && m_in_range) {
    PenSample out = m_last;
    out.timestamp_us = s.timestamp_us;
    out.in_range = false;
    out.tip = false;
    queue.push({.kind = PenEventKind::proximity_out, .device = m_device, .sample = out});
  }
  m_in_range = s.in_range;
  if (s.in_range) {
    queue.push({.kind = PenEventKind::sample, .device = m_device, .sample = s});
    m_last = s;
  }
}

void PenStream::feed(std::span<const uint8_t> report, uint64_t time_us, PenEventQueue& queue) {
  // Without an in-range usage, a long silence means the pen left.
  if (m_in_range && time_us > m_last.timestamp_us + m_options.proximity_timeout_us && !m_protocol4) {
    if (!m_has_in_range_usage) {
      PenSample gone = m_last;
      gone.timestamp_us = m_last.timestamp_us + m_options.proximity_timeout_us;
      gone.in_range = false;
      emit(gone, queue);
    }
  }
  if (m_protocol4) {
    if (auto s = decode_protocol4(*m_protocol4, report, m_p4state, time_us)) {
      ++m_decoded;
      emit(*s, queue);
    } else {
      ++m_ignored;
    }
    return;
  }
  const uint8_t id = m_uses_ids && !report.empty() ? report[0] : 0;
  for (const auto& l : m_layouts) {
    if (l.report_id != id) continue;
    auto s = decode_pen_report(l, report, time_us);
    if (!s) break;
    ++m_decoded;
    if (l.in_range) {
      if (!m_invert_in_range && s->tip && !s->in_range) m_invert_in_range = true;  // impossible unless inverted
      if (m_invert_in_range) s->in_range = !s->in_range || s->tip;
    }
    emit(*s, queue);
    return;
  }
  ++m_ignored;
}

void PenStream::end_of_device(uint64_t time_us, PenEventQueue& queue) {
  if (m_in_range) {
    PenSample gone = m_last;
    gone.timestamp_us = time_us;
    gone.in_range = false;
    emit(gone, queue);
  }
}

}  // namespace tapeline::input
