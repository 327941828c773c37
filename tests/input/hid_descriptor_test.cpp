// Against real descriptors and recordings in ../shared/data/hid (third-party captures, see its README).
#include "tapeline/input/hid_descriptor.hpp"
#include "tapeline/input/hid_recording.hpp"

#include "test_paths.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <map>

namespace fs = std::filesystem;
using namespace tapeline::input;

namespace {

fs::path hid_dir() { return fs::path(tapeline::test::kSharedDataDir) / "hid"; }

std::vector<uint8_t> read_bin(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

const PenLayout* layout_for(const std::vector<PenLayout>& ls, uint8_t id) {
  for (const auto& l : ls)
    if (l.report_id == id) return &l;
  return nullptr;
}

struct Expect {
  uint32_t offset, bits;
  int32_t lmin, lmax;
};
void expect_field(const std::optional<HidField>& f, const Expect& e, const std::string& what) {
  ASSERT_TRUE(f.has_value()) << what;
  EXPECT_EQ(f->bit_offset, e.offset) << what;
  EXPECT_EQ(f->bit_size, e.bits) << what;
  EXPECT_EQ(f->logical_min, e.lmin) << what;
  EXPECT_EQ(f->logical_max, e.lmax) << what;
}

}  // namespace

TEST(HidDescriptor, EveryRealDescriptorParses) {
  size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(hid_dir() / "descriptors")) {
    if (e.path().extension() != ".bin") continue;
    auto d = parse_hid_descriptor(read_bin(e.path()));
    EXPECT_TRUE(d.has_value()) << e.path() << ": " << (d ? "" : d.error());
    ++n;
  }
  EXPECT_GE(n, 100u);
}

TEST(HidDescriptor, PenLayoutsOfNamedDevices) {
  struct Case {
    const char* file;
    uint8_t report;
    Expect x, y, pressure;
  };
  // a table, one descriptor per row
  // clang-format off
  const Case cases[] = {
      {"wacom/wacom-cintiq-pro-16__0003-056a-0350-000b__whd.rdesc.bin", 16, {8, 24, 0, 69920}, {32, 24, 0, 39680}, {56, 16, 0, 8191}},
      {"wacom/wacom-cintiq-pro-16__0003-056a-0350-000b__whd.rdesc.bin", 6, {8, 24, 0, 34560}, {32, 24, 0, 19440}, {56, 16, 0, 2047}},
      {"wacom/wacom-cintiq-pro-27__0003-056a-03c0-0001__whd.rdesc.bin", 30, {16, 24, 0, 120032}, {40, 24, 0, 67868}, {64, 16, 0, 8191}},
      {"wacom/wacom-intuos-pro-m-pth-660-firmware-1-45__0003-056a-0357__hidtools.rdesc.bin", 16, {8, 24, 0, 44800}, {32, 24, 0, 29600}, {56, 16, 0, 8191}},
      {"wacom/wacom-one-13__0003-056a-03cb-0001__whd.rdesc.bin", 30, {16, 24, 0, 29376}, {40, 24, 0, 16524}, {64, 16, 0, 4095}},
      {"huion/huion-kamvas-13__0003-256c-006d-0006__whd.rdesc.bin", 8, {8, 24, 0, 58752}, {32, 24, 0, 33048}, {56, 16, 0, 8191}},
      {"huion/huion-kamvas-pro-19__0003-256c-006b__hidtools.rdesc.bin", 10, {8, 16, 0, 32767}, {24, 16, 0, 32767}, {40, 16, 0, 16383}},
  };
  // clang-format on
  for (const auto& c : cases) {
    auto d = parse_hid_descriptor(read_bin(hid_dir() / "descriptors" / c.file));
    ASSERT_TRUE(d.has_value()) << c.file << ": " << d.error();
    const auto layouts = pen_layouts(*d);
    const PenLayout* p = layout_for(layouts, c.report);
    ASSERT_NE(p, nullptr) << c.file << " report " << int(c.report);
    const std::string where = std::string(c.file) + " report " + std::to_string(c.report);
    expect_field(p->x, c.x, where + " X");
    expect_field(p->y, c.y, where + " Y");
    expect_field(p->pressure, c.pressure, where + " pressure");
    EXPECT_TRUE(p->tip.has_value()) << where;
    EXPECT_TRUE(p->in_range.has_value()) << where;
  }
  // Vendor page 0xFF0D: the Cintiq Pro 16's report 16 is declared on the Wacom page and maps onto X/Y/tilt.
  auto d = parse_hid_descriptor(
      read_bin(hid_dir() / "descriptors/wacom/wacom-cintiq-pro-16__0003-056a-0350-000b__whd.rdesc.bin"));
  const auto cintiq_layouts = pen_layouts(*d);  // keep the layouts alive: p points into them
  const PenLayout* p = layout_for(cintiq_layouts, 16);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->x->raw_usage >> 16, 0xFF0Du);
  EXPECT_TRUE(p->tilt_x.has_value() && p->tilt_y.has_value());
}

TEST(HidDescriptor, AgreesWithTheManifestSummaryEverywhere) {
  std::ifstream in(hid_dir() / "manifest.json");
  const auto m = nlohmann::json::parse(in);
  size_t checked = 0;
  for (const auto& e : m["descriptors"]) {
    if (!e.contains("pen_input_reports") || !e["pen_input_reports"].is_object()) continue;
    auto d = parse_hid_descriptor(read_bin(hid_dir() / e["file"].get<std::string>()));
    ASSERT_TRUE(d.has_value()) << e["file"];
    const auto layouts = pen_layouts(*d);
    for (const auto& [rid, rep] : e["pen_input_reports"].items()) {
      const auto& u = rep["usages"];
      if (!u.contains("X") || !u.contains("Y") || !(u.contains("Tip Pressure") || u.contains("Tip Switch"))) continue;
      const PenLayout* p = layout_for(layouts, uint8_t(std::stoi(rid)));
      ASSERT_NE(p, nullptr) << e["file"] << " report " << rid;
      for (const auto& [name, slot] :
           std::map<std::string, const std::optional<HidField>*>{{"X", &p->x},
                                                                 {"Y", &p->y},
                                                                 {"Tip Pressure", &p->pressure},
                                                                 {"Tip Switch", &p->tip},
                                                                 {"In Range", &p->in_range}}) {
        if (!u.contains(name)) continue;
        const auto& want = u[name];
        expect_field(*slot, {want["bit_offset"], want["bits"], want["logical"][0], want["logical"][1]},
                     e["file"].get<std::string>() + " report " + rid + " " + name);
      }
      ++checked;
    }
  }
  EXPECT_GE(checked, 30u);
}

TEST(HidDescriptor, PhysicalSizeMatchesLibwacom) {
  // libwacom lists the advertised drawing area; the descriptor's physical range is the sensing area, a few
  // percent larger or smaller: agree within 3%.
  constexpr double kSizeTolerance = 0.03;
  std::ifstream tsv(hid_dir() / "derived/libwacom-pen-displays.tsv");
  std::map<std::string, std::pair<double, double>> sizes;  // "vvvv:pppp" -> (w, h)
  for (std::string line; std::getline(tsv, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> col;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, '\t');) col.push_back(c);
    if (col.size() < 6 || col[0] == "name") continue;
    std::stringstream matches(col[2]);
    for (std::string mt; std::getline(matches, mt, ';');) {
      if (mt.rfind("usb|", 0) != 0 || mt.size() < 13) continue;
      try {
        sizes[mt.substr(4, 4) + ":" + mt.substr(9, 4)] = {std::stod(col[4]), std::stod(col[5])};
      } catch (...) {}
    }
  }
  const std::pair<const char*, uint8_t> cases[] = {
      {"wacom/wacom-cintiq-pro-16__0003-056a-0350-000b__whd.rdesc.bin", 16},
      {"wacom/wacom-cintiq-pro-27__0003-056a-03c0-0001__whd.rdesc.bin", 30}};
  for (const auto& [file, rid] : cases) {
    const std::string name(file);
    const std::string key = name.substr(name.find("__0003-") + 7, 4) + ":" + name.substr(name.find("__0003-") + 12, 4);
    ASSERT_TRUE(sizes.count(key)) << key;
    auto d = parse_hid_descriptor(read_bin(hid_dir() / "descriptors" / file));
    const auto layouts = pen_layouts(*d);
    const PenLayout* p = layout_for(layouts, rid);
    ASSERT_NE(p, nullptr);
    EXPECT_NEAR(p->width_mm(), sizes[key].first, kSizeTolerance * sizes[key].first) << key;
    EXPECT_NEAR(p->height_mm(), sizes[key].second, kSizeTolerance * sizes[key].second) << key;
  }
}

TEST(HidRecording, RealRecordingsReplayAsPlausibleStrokes) {
  size_t decoded_files = 0;
  for (const auto& e : fs::directory_iterator(hid_dir() / "recordings")) {
    auto rec = read_hid_recording(e.path().string());
    ASSERT_TRUE(rec.has_value()) << rec.error();
    auto d = parse_hid_descriptor(rec->descriptor);
    ASSERT_TRUE(d.has_value()) << e.path() << ": " << d.error();
    const auto layouts = pen_layouts(*d);
    size_t ok = 0, refused = 0, pressed = 0;
    uint64_t last_t = 0;
    for (const auto& ev : rec->events) {
      const PenLayout* p = ev.bytes.empty() ? nullptr : layout_for(layouts, d->uses_report_ids ? ev.bytes[0] : 0);
      if (!p) {
        ++refused;
        continue;
      }
      auto s = decode_pen_report(*p, ev.bytes, ev.time_us);
      if (!s) {
        ++refused;
        continue;
      }
      ++ok;
      EXPECT_GE(s->timestamp_us, last_t);
      last_t = s->timestamp_us;
      EXPECT_GE(s->x_raw, p->x->logical_min);
      EXPECT_LE(s->x_raw, p->x->logical_max);
      EXPECT_GE(s->y_raw, p->y->logical_min);
      EXPECT_LE(s->y_raw, p->y->logical_max);
      // UC-Logic devices (vid 5543) report in-range inverted against their descriptor (the kernel's uclogic
      // driver patches this); the decoder follows the descriptor, so the check is for the others.
      if (s->pressure_raw > 0 && rec->vendor_id != 0x5543) {
        EXPECT_TRUE(s->in_range) << e.path().filename();
      }
      if (s->tip) {
        ++pressed;
        EXPECT_GE(s->pressure_raw, 0);
      }
    }
    const std::string name = e.path().filename().string();
    if (name.rfind("huion", 0) == 0) {
      // Huion tablets stream vendor-mode reports their descriptor does not describe as a pen: refused.
      EXPECT_EQ(ok, 0u) << name;
      EXPECT_GT(refused, 0u) << name;
    } else {
      EXPECT_GT(ok, rec->events.size() * 9 / 10) << name;
      ++decoded_files;
      if (name.find("pressure") != std::string::npos) {
        EXPECT_GT(pressed, 0u) << name << ": a pressure recording has the tip down";
      }
    }
  }
  EXPECT_GE(decoded_files, 8u);
}

TEST(HidRecording, RoundTripAndBadInput) {
  HidRecording r;
  r.name = "test pen";
  r.bus = 3;
  r.vendor_id = 0x056a;
  r.product_id = 0x0350;
  r.descriptor = {0x05, 0x0d, 0x09, 0x02, 0xa1, 0x01, 0xc0};
  r.events.push_back({1000001, {0x10, 0x01, 0x02}});
  auto back = parse_hid_recording(format_hid_recording(r));
  ASSERT_TRUE(back.has_value()) << back.error();
  EXPECT_EQ(back->descriptor, r.descriptor);
  EXPECT_EQ(back->events.size(), 1u);
  EXPECT_EQ(back->events[0].time_us, 1000001u);
  EXPECT_EQ(back->events[0].bytes, r.events[0].bytes);
  EXPECT_EQ(back->vendor_id, 0x056a);
  EXPECT_FALSE(parse_hid_recording("E: 0.000001 2 01 02\n").has_value());       // no descriptor
  EXPECT_FALSE(parse_hid_recording("R: 3 01 02\n").has_value());                // short
  EXPECT_FALSE(parse_hid_recording("R: 1 01\nE: 1.0 1 01\n").has_value());      // bad time
  EXPECT_FALSE(parse_hid_recording("R: 1 01\nE: .000001 1 01\n").has_value());  // no seconds (found by the fuzzer)
  EXPECT_FALSE(parse_hid_recording("R: 1 01\nE: 2.000000 1 01\nE: 1.000000 1 01\n").has_value());  // backwards
}

TEST(HidDescriptor, MalformedDescriptorsAreRefusedWithTheByte) {
  auto err = [](std::vector<uint8_t> b) {
    auto d = parse_hid_descriptor(b);
    return d ? std::string() : d.error();
  };
  EXPECT_NE(err({0x05}).find("past the end"), std::string::npos);  // truncated item
  EXPECT_NE(err({0xc0}).find("End Collection without"), std::string::npos);
  EXPECT_NE(err({0xb4}).find("Pop without Push"), std::string::npos);
  EXPECT_NE(err({0x85, 0x00}).find("report ID 0"), std::string::npos);
  EXPECT_NE(err({0xa1, 0x01}).find("inside a collection"), std::string::npos);
  // 100000 one-bit fields: over the field limit, refused rather than allocated.
  EXPECT_NE(err({0x75, 0x01, 0x97, 0xa0, 0x86, 0x01, 0x00, 0x81, 0x02}).find("fields"), std::string::npos);
  // A long item is skipped.
  auto ok = parse_hid_descriptor(std::vector<uint8_t>{0xfe, 0x02, 0x10, 0xaa, 0xbb, 0x05, 0x01});
  EXPECT_TRUE(ok.has_value());
}

TEST(HidDescriptor, ReadFieldSignExtendsAndDecodeChecksTheReport) {
  HidField f;
  f.bit_offset = 4;
  f.bit_size = 8;
  f.logical_min = -64;
  f.logical_max = 63;
  const uint8_t payload[] = {0xF0, 0x0F};  // bits 4..11 = 0xFF -> -1
  EXPECT_EQ(read_field(f, payload), -1);
  f.logical_min = 0;
  f.logical_max = 255;
  EXPECT_EQ(read_field(f, payload), 255);
  PenLayout p;
  p.report_id = 2;
  p.report_bytes = 4;
  p.x = HidField{};
  p.y = HidField{};
  EXPECT_FALSE(decode_pen_report(p, std::vector<uint8_t>{3, 0, 0, 0}).has_value());  // wrong ID
  EXPECT_FALSE(decode_pen_report(p, std::vector<uint8_t>{2, 0}).has_value());        // short
}
