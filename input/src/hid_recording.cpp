#include "tapeline/input/hid_recording.hpp"

#include <cctype>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>

namespace tapeline::input {
namespace {

// Upper bound on one line's bytes (a HID report is at most a few KiB; descriptors likewise).
constexpr size_t kMaxHexBytes = 1 << 16;

// Digits only, at most 18 of them (no exceptions, no overflow).
std::optional<uint64_t> parse_digits(const std::string& t) {
  if (t.empty() || t.size() > 18) return std::nullopt;
  uint64_t v = 0;
  for (char c : t) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + uint64_t(c - '0');
  }
  return v;
}

bool parse_hex_bytes(std::istringstream& in, size_t count, std::vector<uint8_t>& out) {
  out.clear();
  std::string tok;
  while (out.size() < count && (in >> tok)) {
    if (tok.size() > 2 || tok.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos) return false;
    out.push_back(uint8_t(std::stoul(tok, nullptr, 16)));
  }
  return out.size() == count;
}

}  // namespace

tl::expected<HidRecording, std::string> parse_hid_recording(const std::string& text, const std::string& name) {
  HidRecording r;
  std::istringstream lines(text);
  std::string line;
  bool have_descriptor = false;
  uint64_t last_t = 0;
  for (size_t lineno = 1; std::getline(lines, line); ++lineno) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    auto fail = [&](const std::string& why) {
      return tl::unexpected(name + ": line " + std::to_string(lineno) + ": " + why);
    };
    if (line.size() < 2 || line[1] != ':') return fail("not a hid-recorder line");
    std::istringstream in(line.substr(2));
    switch (line[0]) {
      case 'N': {
        std::string n = line.substr(2);
        while (!n.empty() && n.front() == ' ') n.erase(0, 1);
        r.name = n;
        break;
      }
      case 'I': {
        unsigned bus = 0, vid = 0, pid = 0;
        if (!(in >> std::hex >> bus >> vid >> pid) || bus > 0xFFFF || vid > 0xFFFF || pid > 0xFFFF)
          return fail("bad I: line");
        r.bus = uint16_t(bus);
        r.vendor_id = uint16_t(vid);
        r.product_id = uint16_t(pid);
        break;
      }
      case 'R': {
        size_t len = 0;
        if (!(in >> len) || len == 0 || len > kMaxHexBytes) return fail("bad descriptor length");
        if (!parse_hex_bytes(in, len, r.descriptor)) return fail("descriptor bytes do not match its length");
        have_descriptor = true;
        break;
      }
      case 'E': {
        std::string stamp;
        size_t len = 0;
        if (!(in >> stamp >> len) || len == 0 || len > kMaxHexBytes) return fail("bad event header");
        const auto dot = stamp.find('.');
        const auto sec = dot == std::string::npos ? std::nullopt : parse_digits(stamp.substr(0, dot));
        const auto usec = dot == std::string::npos ? std::nullopt : parse_digits(stamp.substr(dot + 1));
        if (!sec || !usec || stamp.size() - dot - 1 != 6 || *sec > 1000000000000ull)
          return fail("bad event time '" + stamp.substr(0, 24) + "' (want SECONDS.MICROSECONDS)");
        const uint64_t t = *sec * 1000000ull + *usec;
        if (t < last_t) return fail("event time goes backwards");
        last_t = t;
        HidRecording::Event e;
        e.time_us = t;
        if (!parse_hex_bytes(in, len, e.bytes)) return fail("event bytes do not match its length");
        r.events.push_back(std::move(e));
        break;
      }
      default: break;  // other hid-recorder lines (P:, D:) are not needed
    }
  }
  if (!have_descriptor) return tl::unexpected(name + ": no R: (report descriptor) line");
  return r;
}

tl::expected<HidRecording, std::string> read_hid_recording(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return tl::unexpected(path + ": cannot open");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  return parse_hid_recording(text, path);
}

std::string format_hid_recording(const HidRecording& r) {
  std::ostringstream os;
  char buf[64];
  os << "# recorded by tapeline\n";
  os << "R: " << r.descriptor.size();
  for (auto b : r.descriptor) {
    std::snprintf(buf, sizeof buf, " %02x", b);
    os << buf;
  }
  os << "\nN: " << r.name << "\n";
  std::snprintf(buf, sizeof buf, "I: %x %04x %04x\n", r.bus, r.vendor_id, r.product_id);
  os << buf;
  for (const auto& e : r.events) {
    std::snprintf(buf, sizeof buf, "E: %llu.%06llu %zu", static_cast<unsigned long long>(e.time_us / 1000000),
                  static_cast<unsigned long long>(e.time_us % 1000000), e.bytes.size());
    os << buf;
    for (auto b : e.bytes) {
      std::snprintf(buf, sizeof buf, " %02x", b);
      os << buf;
    }
    os << "\n";
  }
  return os.str();
}

tl::expected<std::vector<uint8_t>, std::string> read_descriptor_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return tl::unexpected(path + ": cannot open");
  std::string data((std::istreambuf_iterator<char>(in)), {});
  if (data.size() > kMaxHexBytes * 4) return tl::unexpected(path + ": too large for a report descriptor");
  if (path.size() >= 4 && path.substr(path.size() - 4) == ".hid") {
    auto r = parse_hid_recording(data, path);
    if (!r) return tl::unexpected(r.error());
    return r->descriptor;
  }
  // Hex text when every character is a hex digit or whitespace; raw bytes otherwise.
  bool text = !data.empty();
  for (char c : data)
    if (!std::isxdigit(static_cast<unsigned char>(c)) && !std::isspace(static_cast<unsigned char>(c))) {
      text = false;
      break;
    }
  if (text) {
    std::istringstream hex_in(data);
    std::vector<uint8_t> out;
    std::string tok;
    while (hex_in >> tok) {
      if (tok.size() != 2) return tl::unexpected(path + ": hex text must be two digits a byte");
      out.push_back(uint8_t(std::stoul(tok, nullptr, 16)));
    }
    return out;
  }
  return std::vector<uint8_t>(data.begin(), data.end());
}

}  // namespace tapeline::input
