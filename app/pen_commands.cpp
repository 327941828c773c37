#include "pen_commands.hpp"

#include "tapeline/geometry/mesh/mesh_io.hpp"
#include "tapeline/input/hid_descriptor.hpp"
#include "tapeline/input/hid_recording.hpp"

#include <nlohmann/json.hpp>

#include "tapeline/input/replay.hpp"
#include "tapeline/input/wacom_hid.hpp"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <thread>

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
  return {{"usage", usage},
          {"declared_usage", raw},
          {"bit_offset", f.bit_offset},
          {"bit_size", f.bit_size},
          {"logical", {f.logical_min, f.logical_max}},
          {"physical", {f.physical_min, f.physical_max}},
          {"unit", f.unit},
          {"unit_exponent", f.unit_exponent}};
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
    // The pen fields by name, packed as a table
    // clang-format off
    const std::pair<const char*, const std::optional<input::HidField>*> named[] = {
        {"x", &p.x}, {"y", &p.y}, {"tip_pressure", &p.pressure}, {"x_tilt", &p.tilt_x}, {"y_tilt", &p.tilt_y},
        {"tip_switch", &p.tip}, {"barrel_switch", &p.barrel1}, {"secondary_barrel_switch", &p.barrel2},
        {"eraser", &p.eraser}, {"invert", &p.invert}, {"in_range", &p.in_range}, {"serial", &p.serial},
        {"tool_type", &p.tool_type}};
    // clang-format on
    for (const auto& [name, f] : named)
      if (*f) fields[name] = field_json(**f);
    pens.push_back(r);
  }
  auto& all = j["reports"] = nlohmann::ordered_json::array();
  for (const auto& r : d->reports) {
    const char* kind = r.kind == input::ReportKind::input    ? "input"
                       : r.kind == input::ReportKind::output ? "output"
                                                             : "feature";
    all.push_back({{"report_id", r.id}, {"kind", kind}, {"bits", r.bit_length}, {"fields", r.fields.size()}});
  }
  std::cout << j.dump(2) << "\n";
  return 0;
}

namespace {

nlohmann::ordered_json sample_json(const input::PenSample& s) {
  nlohmann::ordered_json o{{"t_us", s.timestamp_us},
                           {"x", s.x},
                           {"y", s.y},
                           {"x_raw", s.x_raw},
                           {"y_raw", s.y_raw},
                           {"pressure", s.pressure},
                           {"pressure_raw", s.pressure_raw},
                           {"in_range", s.in_range},
                           {"tip", s.tip},
                           {"barrel1", s.barrel1},
                           {"barrel2", s.barrel2},
                           {"eraser", s.eraser},
                           {"invert", s.invert}};
  if (s.tilt_x_deg) o["tilt_x_deg"] = *s.tilt_x_deg;
  if (s.tilt_y_deg) o["tilt_y_deg"] = *s.tilt_y_deg;
  if (s.serial) o["serial"] = *s.serial;
  return o;
}

std::atomic<bool> g_interrupted{false};
void on_interrupt(int) { g_interrupted.store(true); }

}  // namespace

// Replays through the same path a live device takes (input::ReplaySource -> PenStream -> queue).
int pen_replay(const std::string& path, bool json, bool real_time, double speed) {
  auto replay = input::ReplaySource::open(path, {.real_time = real_time, .speed = speed, .device = 1});
  if (!replay) return fail(replay.error() + " (a tablet in a vendor mode the descriptor does not describe?)");
  std::vector<input::PenEvent> events;
  std::size_t samples = 0, strokes = 0;
  auto flush = [&] {
    for (const auto& e : events) {
      if (e.kind == input::PenEventKind::sample) ++samples;
      if (e.kind == input::PenEventKind::proximity_in) ++strokes;
      if (!json) continue;
      if (e.kind == input::PenEventKind::sample) {
        std::cout << sample_json(e.sample).dump() << "\n";
      } else {
        const char* kind = e.kind == input::PenEventKind::proximity_in    ? "proximity_in"
                           : e.kind == input::PenEventKind::proximity_out ? "proximity_out"
                           : e.kind == input::PenEventKind::device_added  ? "device_added"
                                                                          : "device_removed";
        std::cout << nlohmann::ordered_json{{"event", kind}, {"t_us", e.sample.timestamp_us}}.dump() << "\n";
      }
    }
    events.clear();
  };
  while (!(*replay)->finished()) {
    (*replay)->poll(events);
    flush();
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  (*replay)->poll(events);
  flush();
  if ((*replay)->decoded() == 0)
    return fail(path + ": no report matches a pen layout of its descriptor (" + std::to_string((*replay)->ignored()) +
                " reports ignored; a tablet in a vendor mode the descriptor does not describe?)");
  std::cerr << "tapeline: " << path << ": decoded " << (*replay)->decoded() << " pen reports, " << samples
            << " samples in range, " << strokes << " proximity periods";
  if ((*replay)->ignored()) std::cerr << ", ignored " << (*replay)->ignored() << " non-pen reports";
  std::cerr << "\n";
  return 0;
}

int pen_list() {
  auto pens = input::probe_usb_pens();
  if (!pens) return fail(pens.error());
  std::cout << pens->size() << " pen tablet(s)\n";
  for (const auto& p : *pens) {
    std::printf("  bus %03u address %03u  %04x:%04x  %s\n", p.bus, p.address, p.vendor_id, p.product_id,
                p.name.c_str());
    if (!p.problem.empty()) {
      std::printf("      not usable: %s\n", p.problem.c_str());
      continue;
    }
    std::printf("      mode: %s; drawing area %.1f x %.1f mm; interface %d, endpoint 0x%02x\n", p.mode.c_str(),
                p.width_mm, p.height_mm, p.interface_number, p.endpoint);
  }
  if (pens->empty()) std::cout << "  (none: the app uses the mouse, right button = stylus button)\n";
  return 0;
}

int pen_record(const std::string& out, double seconds) {
  std::mutex mutex;
  input::HidRecording rec;
  bool have_device = false;
  uint64_t t0 = 0;
  std::string device_name;
  auto source = input::UsbPenSource::open(
      {.custom_mode = true, .raw_report = [&](const input::UsbPenInfo& d, const std::vector<uint8_t>& r, uint64_t t) {
         std::lock_guard lock(mutex);
         if (!have_device) {  // the first device that reports is recorded
           have_device = true;
           device_name = d.name;
           rec.name = d.name;
           rec.bus = 3;
           rec.vendor_id = d.vendor_id;
           rec.product_id = d.product_id;
           rec.descriptor = d.descriptor;
           t0 = t;
         }
         if (d.name == device_name) rec.events.push_back({t - t0, r});
       }});
  if (!source) return fail(source.error());
  if ((*source)->device_count() == 0) {
    std::string why;
    for (const auto& p : (*source)->problems()) why += "\n  " + p;
    return fail("no pen tablet to record from" + (why.empty() ? std::string(" (none found)") : why));
  }
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  std::cerr << "tapeline: recording " << (*source)->device_count() << " tablet(s) for " << seconds
            << " s (Ctrl-C stops)\n";
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  std::vector<input::PenEvent> events;
  while (std::chrono::steady_clock::now() < end && !g_interrupted.load()) {
    (*source)->poll(events);
    events.clear();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  source->reset();  // gives the device back (kernel driver reattached)
  std::lock_guard lock(mutex);
  if (rec.events.empty()) return fail("the tablet sent no reports (move the pen over it while recording)");
  if (auto ok = geometry::write_text_atomic(out, input::format_hid_recording(rec)); !ok) return fail(ok.error());
  std::cout << "wrote " << out << " (" << rec.events.size() << " reports from " << rec.name << ")\n";
  return 0;
}

}  // namespace tapeline::app
