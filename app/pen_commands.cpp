#include "pen_commands.hpp"

#include "tapeline/input/hid_descriptor.hpp"
#include "tapeline/input/hid_recording.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>

namespace tapeline::app {
namespace {

int fail(const std::string& m) {
  std::cerr << "tapeline: " << m << "\n";
  return 1;
}

nlohmann::ordered_json field_json(const input::HidField& f) {
  char usage[16];
  std::snprintf(usage, sizeof usage, "0x%08x", f.usage);
  char raw[16];
  std::snprintf(raw, sizeof raw, "0x%08x", f.raw_usage);
  return {{"usage", usage}, {"declared_usage", raw}, {"bit_offset", f.bit_offset}, {"bit_size", f.bit_size},
          {"logical", {f.logical_min, f.logical_max}}, {"physical", {f.physical_min, f.physical_max}},
          {"unit", f.unit}, {"unit_exponent", f.unit_exponent}};
}

}  // namespace

int pen_describe(const std::string& path) {
  auto bytes = input::read_descriptor_file(path);
  if (!bytes) return fail(bytes.error());
  auto d = input::parse_hid_descriptor(*bytes);
  if (!d) return fail(path + ": " + d.error());
  nlohmann::ordered_json j;
  j["file"] = path;
  j["descriptor_bytes"] = bytes->size();
  j["uses_report_ids"] = d->uses_report_ids;
  auto& pens = j["pen_reports"] = nlohmann::ordered_json::array();
  for (const auto& p : input::pen_layouts(*d)) {
    nlohmann::ordered_json r;
    r["report_id"] = p.report_id;
    r["report_bytes"] = p.report_bytes;
    r["width_mm"] = p.width_mm();
    r["height_mm"] = p.height_mm();
    auto& fields = r["fields"];
    const std::pair<const char*, const std::optional<input::HidField>*> named[] = {
        {"x", &p.x}, {"y", &p.y}, {"tip_pressure", &p.pressure}, {"x_tilt", &p.tilt_x}, {"y_tilt", &p.tilt_y},
        {"tip_switch", &p.tip}, {"barrel_switch", &p.barrel1}, {"secondary_barrel_switch", &p.barrel2},
        {"eraser", &p.eraser}, {"invert", &p.invert}, {"in_range", &p.in_range}, {"serial", &p.serial},
        {"tool_type", &p.tool_type}};
    for (const auto& [name, f] : named)
      if (*f) fields[name] = field_json(**f);
    pens.push_back(r);
  }
  auto& all = j["reports"] = nlohmann::ordered_json::array();
  for (const auto& r : d->reports) {
    const char* kind = r.kind == input::ReportKind::input ? "input" : r.kind == input::ReportKind::output ? "output" : "feature";
    all.push_back({{"report_id", r.id}, {"kind", kind}, {"bits", r.bit_length}, {"fields", r.fields.size()}});
  }
  std::cout << j.dump(2) << "\n";
  return 0;
}

int pen_replay(const std::string& path, bool json) {
  auto rec = input::read_hid_recording(path);
  if (!rec) return fail(rec.error());
  auto d = input::parse_hid_descriptor(rec->descriptor);
  if (!d) return fail(path + ": " + d.error());
  const auto layouts = input::pen_layouts(*d);
  size_t decoded = 0, refused = 0;
  std::string first_refusal;
  for (const auto& e : rec->events) {
    const uint8_t id = d->uses_report_ids && !e.bytes.empty() ? e.bytes[0] : 0;
    const input::PenLayout* layout = nullptr;
    for (const auto& l : layouts)
      if (l.report_id == id) layout = &l;
    if (!layout) {
      if (first_refusal.empty()) first_refusal = "report ID " + std::to_string(id) + " is not a pen report of this descriptor";
      ++refused;
      continue;
    }
    auto s = input::decode_pen_report(*layout, e.bytes, e.time_us);
    if (!s) {
      if (first_refusal.empty()) first_refusal = s.error();
      ++refused;
      continue;
    }
    ++decoded;
    if (json) {
      nlohmann::ordered_json o{{"t_us", s->timestamp_us}, {"x", s->x}, {"y", s->y}, {"x_raw", s->x_raw}, {"y_raw", s->y_raw},
                               {"pressure", s->pressure}, {"pressure_raw", s->pressure_raw}, {"in_range", s->in_range},
                               {"tip", s->tip}, {"barrel1", s->barrel1}, {"barrel2", s->barrel2}, {"eraser", s->eraser},
                               {"invert", s->invert}};
      if (s->tilt_x_deg) o["tilt_x_deg"] = *s->tilt_x_deg;
      if (s->tilt_y_deg) o["tilt_y_deg"] = *s->tilt_y_deg;
      std::cout << o.dump() << "\n";
    }
  }
  if (decoded == 0)
    return fail(path + ": no report matches a pen layout of its descriptor (" + first_refusal +
                "; a tablet in a vendor mode the descriptor does not describe?)");
  std::cerr << "tapeline: " << path << ": decoded " << decoded << " pen reports";
  if (refused) std::cerr << ", refused " << refused << " (" << first_refusal << ")";
  std::cerr << "\n";
  return 0;
}

}  // namespace tapeline::app
