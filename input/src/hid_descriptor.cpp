// HID report descriptor parser and pen decoder. See hid_descriptor.hpp.
// Item grammar: HID 1.11 §6.2.2. Short item prefix: bSize (0,1,2,4 bytes) | bType << 2 | bTag << 4;
// long item: 0xFE, data size, long tag, data.
#include "tapeline/input/hid_descriptor.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

namespace tapeline::input {
namespace {

struct Globals {
  uint32_t usage_page = 0;
  int32_t logical_min = 0, logical_max = 0, physical_min = 0, physical_max = 0;
  bool logical_max_unsigned_hint = false;
  int8_t unit_exponent = 0;
  uint32_t unit = 0, report_size = 0, report_count = 0;
  uint8_t report_id = 0;
};

struct Locals {
  std::vector<uint32_t> usages;
  uint32_t usage_min = 0, usage_max = 0;
  bool have_min = false, have_max = false;
  void clear() { *this = Locals{}; }
};

int32_t signed_value(uint32_t raw, int size) {
  if (size == 1) return int8_t(raw);
  if (size == 2) return int16_t(raw);
  return int32_t(raw);
}

std::string hex(uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%X", v);
  return b;
}

}  // namespace

uint32_t map_vendor_usage(uint32_t u) {
  if ((u >> 16) != 0xFF0D) return u;
  const uint32_t id = u & 0xFFFF;
  if (id < 0x100) return 0x000D0000 | id;
  if (id < 0x200) return 0x00010000 | (id & 0xFF);
  return u;
}

const HidReport* HidDescriptor::find(uint8_t id, ReportKind kind) const {
  for (const auto& r : reports)
    if (r.id == id && r.kind == kind) return &r;
  return nullptr;
}

namespace {

// The parser's state between items: the global table (with its Push stack), the locals of the next main
// item, the open collections, the reports built so far.
class DescriptorParser {
 public:
  // Each item kind; an error is the reason (the caller names the item's byte).
  std::optional<std::string> main_item(int tag, uint32_t raw) {
    if (tag == 0x8 || tag == 0x9 || tag == 0xB) {
      const ReportKind kind = tag == 0x8 ? ReportKind::input : tag == 0x9 ? ReportKind::output : ReportKind::feature;
      if (m_g.report_size > 256) return "report size " + std::to_string(m_g.report_size) + " bits is m_out of range";
      const uint64_t count = m_g.report_count;
      if (m_total_fields + count > kMaxHidFields) return "more than " + std::to_string(kMaxHidFields) + " fields";
      add_fields(kind, raw, count);
      m_total_fields += count;
      m_l.clear();
    } else if (tag == 0xA) {  // collection
      if (m_collections.size() >= kMaxHidCollectionDepth) return std::string("m_collections nested too deep");
      const uint32_t u = !m_l.usages.empty() ? m_l.usages.front() : 0;
      m_collections.push_back({uint8_t(raw), map_vendor_usage(u)});
      m_l.clear();
    } else if (tag == 0xC) {  // end collection
      if (m_collections.empty()) return std::string("End Collection without a Collection");
      m_collections.pop_back();
      m_l.clear();
    } else {
      return "unknown main item tag " + hex(uint32_t(tag));
    }
    return std::nullopt;
  }

  std::optional<std::string> global_item(int tag, uint32_t raw, int size) {
    switch (tag) {
      case 0x0: m_g.usage_page = raw; break;
      case 0x1: m_g.logical_min = signed_value(raw, size); break;
      case 0x2:
        m_g.logical_max = signed_value(raw, size);
        m_g.logical_max_unsigned_hint = size > 0 && size < 4;
        break;
      case 0x3: m_g.physical_min = signed_value(raw, size); break;
      case 0x4: m_g.physical_max = signed_value(raw, size); break;
      case 0x5: m_g.unit_exponent = int8_t((raw & 0xF) >= 8 ? int(raw & 0xF) - 16 : int(raw & 0xF)); break;
      case 0x6: m_g.unit = raw; break;
      case 0x7: m_g.report_size = raw; break;
      case 0x8:
        if (raw == 0 || raw > 255) return "report ID " + std::to_string(raw) + " is m_out of range";
        m_g.report_id = uint8_t(raw);
        m_out.uses_report_ids = true;
        break;
      case 0x9: m_g.report_count = raw; break;
      case 0xA:
        if (m_stack.size() >= 64) return "Push nested too deep";
        m_stack.push_back(m_g);
        break;
      case 0xB:
        if (m_stack.empty()) return "Pop without Push";
        m_g = m_stack.back();
        m_stack.pop_back();
        break;
      default: return "unknown global item tag " + hex(uint32_t(tag));
    }
    return std::nullopt;
  }

  void local_item(int tag, uint32_t raw, int size) {
    const uint32_t full = size == 4 ? raw : (m_g.usage_page << 16) | raw;  // 4 bytes: extended usage
    switch (tag) {
      case 0x0:
        if (m_l.usages.size() < 4096) m_l.usages.push_back(full);
        break;
      case 0x1:
        m_l.usage_min = full;
        m_l.have_min = true;
        break;
      case 0x2:
        m_l.usage_max = full;
        m_l.have_max = true;
        break;
      default: break;  // designators, strings, delimiters: not needed for layouts
    }
  }

  [[nodiscard]] bool inside_collection() const { return !m_collections.empty(); }
  HidDescriptor take() { return std::move(m_out); }

 private:
  // One field per report count of an Input, Output or Feature item, appended to its report.
  void add_fields(ReportKind kind, uint32_t raw, uint64_t count) {
    const auto key = std::pair<uint8_t, int>{m_g.report_id, int(kind)};
    auto it = m_report_index.find(key);
    if (it == m_report_index.end()) {
      it = m_report_index.emplace(key, m_out.reports.size()).first;
      m_out.reports.push_back(HidReport{m_g.report_id, kind, 0, {}});
    }
    HidReport& rep = m_out.reports[it->second];
    const bool constant = raw & 1, variable = raw & 2, relative = raw & 4;
    uint32_t application = 0, physical = 0;
    for (const auto& c : m_collections) {
      if (c.type == 1 && application == 0) application = c.usage;
      if (c.type == 0 || c.type == 2) physical = c.usage;
    }
    // Logical max declared with the sign bit set while min >= 0: read as unsigned (a common quirk).
    int32_t lmax = m_g.logical_max;
    if (m_g.logical_max_unsigned_hint && m_g.logical_min >= 0 && lmax < 0) lmax = int32_t(uint32_t(lmax) & 0x7FFFFFFF);
    const bool phys_given = m_g.physical_min != 0 || m_g.physical_max != 0;
    for (uint64_t k = 0; k < count; ++k) {
      HidField f;
      f.report_id = m_g.report_id;
      f.kind = kind;
      f.bit_offset = rep.bit_length;
      f.bit_size = m_g.report_size;
      f.logical_min = m_g.logical_min;
      f.logical_max = lmax;
      f.physical_min = phys_given ? m_g.physical_min : m_g.logical_min;
      f.physical_max = phys_given ? m_g.physical_max : lmax;
      f.unit = m_g.unit;
      f.unit_exponent = m_g.unit_exponent;
      f.constant = constant;
      f.variable = variable;
      f.relative = relative;
      f.application = application;
      f.physical_collection = physical;
      if (!constant) {
        if (variable) {
          if (!m_l.usages.empty())
            f.raw_usage = m_l.usages[std::min<size_t>(k, m_l.usages.size() - 1)];
          else if (m_l.have_min)
            f.raw_usage = m_l.usage_min + uint32_t(std::min<uint64_t>(k, uint64_t(m_l.usage_max - m_l.usage_min)));
        } else {
          f.raw_usage = !m_l.usages.empty() ? m_l.usages.front() : m_l.usage_min;
          f.usage_max = m_l.have_max ? map_vendor_usage(m_l.usage_max) : map_vendor_usage(f.raw_usage);
        }
        f.usage = map_vendor_usage(f.raw_usage);
      }
      rep.bit_length += m_g.report_size;
      rep.fields.push_back(f);
    }
  }

  struct Collection {
    uint8_t type;
    uint32_t usage;
  };
  Globals m_g;
  std::vector<Globals> m_stack;
  Locals m_l;
  std::vector<Collection> m_collections;
  std::map<std::pair<uint8_t, int>, size_t> m_report_index;  // (id, kind) -> reports[]
  size_t m_total_fields = 0;
  HidDescriptor m_out;
};

}  // namespace

tl::expected<HidDescriptor, std::string> parse_hid_descriptor(std::span<const uint8_t> bytes) {
  DescriptorParser parser;
  size_t i = 0;
  auto fail = [&](const std::string& why) {
    return tl::unexpected("HID descriptor byte " + std::to_string(i) + ": " + why);
  };
  while (i < bytes.size()) {
    const uint8_t prefix = bytes[i];
    if (prefix == 0xFE) {  // long item: skip (no long items are defined for reports)
      if (i + 2 >= bytes.size()) return fail("long item runs past the end");
      const size_t size = bytes[i + 1];
      if (i + 3 + size > bytes.size()) return fail("long item runs past the end");
      i += 3 + size;
      continue;
    }
    const int size = (prefix & 3) == 3 ? 4 : (prefix & 3);
    const int type = (prefix >> 2) & 3, tag = prefix >> 4;
    if (i + 1 + size_t(size) > bytes.size()) return fail("item runs past the end of the descriptor");
    uint32_t raw = 0;
    for (int k = 0; k < size; ++k) raw |= uint32_t(bytes[i + 1 + size_t(k)]) << (8 * k);
    const size_t item_at = i;
    i += 1 + size_t(size);
    std::optional<std::string> error;
    if (type == 0)
      error = parser.main_item(tag, raw);
    else if (type == 1)
      error = parser.global_item(tag, raw, size);
    else if (type == 2)
      parser.local_item(tag, raw, size);
    else
      error = "reserved item type";
    if (error) {
      i = item_at;
      return fail(*error);
    }
  }
  if (parser.inside_collection()) return tl::unexpected(std::string("HID descriptor ends inside a collection"));
  return parser.take();
}

static double length_mm(const HidField& f) {
  const double range = double(f.physical_max) - double(f.physical_min);
  const double scale = std::pow(10.0, f.unit_exponent);
  const uint32_t system = f.unit & 0xF, length = (f.unit >> 4) & 0xF;
  if (length != 1) return 0.0;                   // not length¹
  if (system == 1) return range * scale * 10.0;  // SI linear: cm
  if (system == 3) return range * scale * 25.4;  // English linear: inch
  return 0.0;
}

double PenLayout::width_mm() const { return x ? length_mm(*x) : 0.0; }
double PenLayout::height_mm() const { return y ? length_mm(*y) : 0.0; }

std::vector<PenLayout> pen_layouts(const HidDescriptor& d) {
  std::vector<PenLayout> out;
  for (const auto& r : d.reports) {
    if (r.kind != ReportKind::input) continue;
    PenLayout p;
    p.report_id = r.id;
    p.report_bytes = (r.bit_length + 7) / 8 + (d.uses_report_ids ? 1 : 0);
    auto take = [&](std::optional<HidField>& slot, const HidField& f) {
      if (!slot) slot = f;
    };
    for (const auto& f : r.fields) {
      if (f.constant || !f.variable) continue;
      switch (f.usage) {
        case usage::kX: take(p.x, f); break;
        case usage::kY: take(p.y, f); break;
        case usage::kTipPressure: take(p.pressure, f); break;
        case usage::kXTilt: take(p.tilt_x, f); break;
        case usage::kYTilt: take(p.tilt_y, f); break;
        case usage::kTipSwitch: take(p.tip, f); break;
        case usage::kBarrelSwitch: take(p.barrel1, f); break;
        case usage::kSecondaryBarrel: take(p.barrel2, f); break;
        case usage::kEraser: take(p.eraser, f); break;
        case usage::kInvert: take(p.invert, f); break;
        case usage::kInRange: take(p.in_range, f); break;
        case usage::kSerial: take(p.serial, f); break;
        case usage::kToolType: take(p.tool_type, f); break;
        default: break;
      }
    }
    if (p.x && p.y && (p.tip || p.pressure)) out.push_back(p);
  }
  return out;
}

int64_t read_field(const HidField& f, std::span<const uint8_t> payload) {
  uint64_t v = 0;
  const uint32_t n = std::min<uint32_t>(f.bit_size, 64);
  for (uint32_t b = 0; b < n; ++b) {
    const uint32_t bit = f.bit_offset + b;
    if (bit / 8 >= payload.size()) break;
    v |= uint64_t((unsigned(payload[bit / 8]) >> (bit % 8)) & 1u) << b;
  }
  if (f.logical_min < 0 && n > 0 && n < 64 && ((v >> (n - 1)) & 1)) return int64_t(v) - (int64_t(1) << n);
  return int64_t(v);
}

tl::expected<PenSample, std::string> decode_pen_report(const PenLayout& p, std::span<const uint8_t> report,
                                                       uint64_t timestamp_us) {
  std::span<const uint8_t> payload = report;
  if (p.report_id != 0) {
    if (report.empty() || report[0] != p.report_id)
      return tl::unexpected("report ID " + std::to_string(report.empty() ? -1 : int(report[0])) +
                            " is not the pen report " + std::to_string(p.report_id));
    payload = report.subspan(1);
  }
  if (report.size() < p.report_bytes)
    return tl::unexpected("pen report " + std::to_string(p.report_id) + " has " + std::to_string(report.size()) +
                          " bytes, the descriptor says " + std::to_string(p.report_bytes));
  PenSample s;
  s.timestamp_us = timestamp_us;
  auto norm = [](const HidField& f, int64_t v) {
    const double span = double(f.logical_max) - double(f.logical_min);
    return span > 0 ? std::clamp((double(v) - f.logical_min) / span, 0.0, 1.0) : 0.0;
  };
  s.x_raw = read_field(*p.x, payload);
  s.y_raw = read_field(*p.y, payload);
  s.x = norm(*p.x, s.x_raw);
  s.y = norm(*p.y, s.y_raw);
  if (p.pressure) {
    s.pressure_raw = read_field(*p.pressure, payload);
    s.pressure = norm(*p.pressure, s.pressure_raw);
  }
  auto degrees = [&](const HidField& f) {
    const double v = double(read_field(f, payload));
    // Unit 0x14: English rotation (degrees). Physical range maps the logical one.
    const double ls = double(f.logical_max) - f.logical_min, ps = double(f.physical_max) - f.physical_min;
    const double phys = ls > 0 ? f.physical_min + (v - f.logical_min) * ps / ls : v;
    return (f.unit & 0xFF) == 0x14 ? phys * std::pow(10.0, f.unit_exponent) : phys;
  };
  if (p.tilt_x) s.tilt_x_deg = degrees(*p.tilt_x);
  if (p.tilt_y) s.tilt_y_deg = degrees(*p.tilt_y);
  auto bit = [&](const std::optional<HidField>& f) { return f && read_field(*f, payload) != 0; };
  s.tip = p.tip ? bit(p.tip) : s.pressure_raw > 0;
  s.in_range = p.in_range ? bit(p.in_range) : true;
  s.barrel1 = bit(p.barrel1);
  s.barrel2 = bit(p.barrel2);
  s.eraser = bit(p.eraser);
  s.invert = bit(p.invert);
  if (p.serial) s.serial = uint64_t(read_field(*p.serial, payload));
  if (p.tool_type) s.tool_type = uint64_t(read_field(*p.tool_type, payload));
  return s;
}

}  // namespace tapeline::input
