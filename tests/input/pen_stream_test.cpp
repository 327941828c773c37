// Tests for pen_events.hpp, pen_stream.hpp, replay.hpp and wacom_protocol4.hpp: the one path every pen
// source takes, on the real recordings of ../shared/data/hid and on protocol IV packets built per the
// documented layout.
#include "tapeline/input/pen_stream.hpp"
#include "tapeline/input/pen_events.hpp"
#include "tapeline/input/replay.hpp"
#include "tapeline/input/wacom_protocol4.hpp"

#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>

namespace tapeline::input {
namespace {

namespace fs = std::filesystem;
fs::path recordings() { return fs::path(tapeline::test::kSharedDataDir) / "hid" / "recordings"; }

TEST(PenEventQueue, SingleProducerSingleConsumerKeepsOrder) {
  PenEventQueue q(1024);
  constexpr int kEvents = 200'000;
  std::thread producer([&] {
    for (int i = 0; i < kEvents; ++i) {
      PenEvent e;
      e.sample.x_raw = i;
      while (!q.push(e)) std::this_thread::yield();  // full: wait (a device thread would count a drop)
    }
  });
  std::vector<PenEvent> got;
  while (got.size() < std::size_t(kEvents)) q.drain(got);
  producer.join();
  ASSERT_EQ(got.size(), std::size_t(kEvents));
  for (int i = 0; i < kEvents; ++i) ASSERT_EQ(got[std::size_t(i)].sample.x_raw, i);
}

TEST(PenEventQueue, FullQueueDropsSamplesButKeepsProximity) {
  PenEventQueue q(64);
  int accepted = 0;
  for (int i = 0; i < 200; ++i) accepted += q.push({.kind = PenEventKind::sample, .device = 0, .sample = {}}) ? 1 : 0;
  EXPECT_EQ(accepted, int(q.capacity() - PenEventQueue::kReserved));
  EXPECT_EQ(q.dropped(), uint64_t(200 - accepted));
  EXPECT_TRUE(q.push({.kind = PenEventKind::proximity_out, .device = 0, .sample = {}}));  // a stroke can still end
  std::vector<PenEvent> out;
  EXPECT_EQ(q.drain(out), std::size_t(accepted + 1));
  EXPECT_EQ(out.back().kind, PenEventKind::proximity_out);
}

// Every recording with a pen layout: proximity_in before the first sample, every sample inside an
// in/out bracket, tip only while in range, monotonic time, and the stroke closed at the end.
TEST(PenStream, RealRecordingsGiveWellFormedStrokes) {
  int files = 0;
  for (const auto& e : fs::directory_iterator(recordings())) {
    auto rec = read_hid_recording(e.path().string());
    ASSERT_TRUE(rec) << rec.error();
    auto stream =
        PenStream::from_descriptor(rec->descriptor, 7, {.vendor_id = rec->vendor_id, .product_id = rec->product_id});
    const std::string name = e.path().filename().string();
    if (name.rfind("huion", 0) == 0) {
      // Vendor-mode reports with a descriptor that describes no pen: refused with the reason, not misread.
      ASSERT_FALSE(stream) << name;
      EXPECT_NE(stream.error().find("no pen report"), std::string::npos) << stream.error();
      continue;
    }
    ASSERT_TRUE(stream) << e.path();
    PenEventQueue q(1 << 16);
    for (const auto& ev : rec->events) stream->feed(ev.bytes, ev.time_us, q);
    stream->end_of_device(rec->events.empty() ? 0 : rec->events.back().time_us, q);
    std::vector<PenEvent> out;
    q.drain(out);
    ++files;
    EXPECT_GT(stream->decoded(), rec->events.size() * 9 / 10) << name;
    bool in = false;
    uint64_t t = 0;
    std::size_t samples = 0, tips = 0;
    for (const auto& ev : out) {
      EXPECT_EQ(ev.device, 7u);
      EXPECT_GE(ev.sample.timestamp_us, t) << name;
      t = ev.sample.timestamp_us;
      switch (ev.kind) {
        case PenEventKind::proximity_in:
          EXPECT_FALSE(in) << name;
          in = true;
          break;
        case PenEventKind::proximity_out:
          EXPECT_TRUE(in) << name;
          EXPECT_FALSE(ev.sample.tip);
          in = false;
          break;
        case PenEventKind::sample:
          EXPECT_TRUE(in) << name;
          EXPECT_TRUE(ev.sample.in_range) << name;
          ++samples;
          tips += ev.sample.tip ? 1 : 0;
          break;
        default: ADD_FAILURE() << name;
      }
    }
    EXPECT_FALSE(in) << name << ": the last stroke was not closed";
    EXPECT_GT(samples, 0u) << name;
    if (name.find("pressure") != std::string::npos) {
      EXPECT_GT(tips, 0u) << name;
    }
    if (rec->vendor_id == 0x5543 && rec->product_id == 0x004d) {
      EXPECT_TRUE(stream->in_range_inverted()) << name;
    }
    if (rec->vendor_id == 0x28bd) {
      EXPECT_FALSE(stream->in_range_inverted()) << name;
    }
  }
  EXPECT_GE(files, 12);
}

TEST(ReplaySource, AsFastAsPossibleThroughTheSamePath) {
  const auto path = (recordings() / "xp-pen-artist-16-pro__0003-28bd-900a__pen-pressure.hid").string();
  auto rec = read_hid_recording(path);
  ASSERT_TRUE(rec);
  auto replay = ReplaySource::open(path, {.real_time = false, .speed = 1.0, .device = 3});
  ASSERT_TRUE(replay) << replay.error();
  std::vector<PenEvent> out;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (!(*replay)->finished() && std::chrono::steady_clock::now() < deadline) {
    (*replay)->poll(out);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  (*replay)->poll(out);
  ASSERT_TRUE((*replay)->finished());
  ASSERT_GE(out.size(), 3u);
  EXPECT_EQ(out.front().kind, PenEventKind::device_added);
  EXPECT_EQ(out.back().kind, PenEventKind::device_removed);
  EXPECT_EQ(out[out.size() - 2].kind, PenEventKind::proximity_out);  // the stream ends like an unplug
  EXPECT_EQ((*replay)->dropped(), 0u);
  // Same answer as decoding the file directly.
  auto stream = PenStream::from_descriptor(rec->descriptor, 3);
  PenEventQueue q(1 << 16);
  for (const auto& ev : rec->events) stream->feed(ev.bytes, ev.time_us, q);
  std::vector<PenEvent> direct;
  q.drain(direct);
  std::size_t replay_samples = 0;
  for (const auto& e : out) replay_samples += e.kind == PenEventKind::sample ? 1 : 0;
  std::size_t direct_samples = 0;
  for (const auto& e : direct) direct_samples += e.kind == PenEventKind::sample ? 1 : 0;
  EXPECT_EQ(replay_samples, direct_samples);
  EXPECT_EQ((*replay)->decoded(), stream->decoded());
}

TEST(ReplaySource, RealTimeNeverRunsAhead) {
  auto rec = read_hid_recording((recordings() / "yiynova-mvp20u-rh__0003-5543-004d__pen-pressure.hid").string());
  ASSERT_TRUE(rec);
  const uint64_t span_us = rec->events.back().time_us - rec->events.front().time_us;  // 0.4 s recorded
  const auto start = std::chrono::steady_clock::now();
  auto replay = ReplaySource::open(*rec, "yiynova", {.real_time = true, .speed = 4.0, .device = 1});
  ASSERT_TRUE(replay);
  std::vector<PenEvent> out;
  while (!(*replay)->finished()) {
    (*replay)->poll(out);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const auto elapsed_us =
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - start).count();
  // A lower bound only (sleep_until never wakes early): the replay kept the recorded pace, scaled.
  EXPECT_GE(uint64_t(elapsed_us), span_us / 4);
}

TEST(ReplaySource, VendorModeRecordingIsRefusedWithTheReason) {
  const auto path = (recordings() / "huion-kamvas-gt-191__0003-256c-006e__pen-pressure.hid").string();
  auto replay = ReplaySource::open(path, {.real_time = false});
  ASSERT_FALSE(replay);
  EXPECT_EQ(replay.error().rfind(path, 0), 0u) << replay.error();
  EXPECT_NE(replay.error().find("describes no pen report"), std::string::npos) << replay.error();
  auto missing = ReplaySource::open("/nonexistent/x.hid");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().find("/nonexistent/x.hid"), std::string::npos);
}

// Protocol IV packets built per the documented layout (wacom_protocol4.hpp).
std::vector<uint8_t> p4_pen(uint32_t x, uint32_t y, uint32_t pressure11, int tilt_x, int tilt_y, bool b1, bool b2) {
  std::vector<uint8_t> d(10, 0);
  d[0] = 2;
  const uint32_t p10 = pressure11 >> 1;
  d[1] = uint8_t(0xa0 | (pressure11 & 1) | (b1 ? 2 : 0) | (b2 ? 4 : 0));
  d[2] = uint8_t(x >> 9);
  d[3] = uint8_t((x >> 1) & 0xff);
  d[4] = uint8_t(y >> 9);
  d[5] = uint8_t((y >> 1) & 0xff);
  d[6] = uint8_t(p10 >> 2);
  const uint32_t tx = uint32_t(tilt_x + 64), ty = uint32_t(tilt_y + 64);
  d[7] = uint8_t(((p10 & 3) << 6) | ((tx >> 1) & 0x3f));
  d[8] = uint8_t(((tx & 1) << 7) | (ty & 0x7f));
  d[9] = uint8_t(((x & 1) << 1) | (y & 1));
  return d;
}

std::vector<uint8_t> p4_in(uint64_t tool_id) {
  std::vector<uint8_t> d(10, 0);
  d[0] = 2;
  d[1] = 0xc2;
  d[2] = uint8_t(tool_id >> 4);
  d[3] = uint8_t((tool_id & 0xf) << 4);
  return d;
}

TEST(Protocol4, DecodesPenPacketsAndProximity) {
  const auto model = protocol4_model(0x00cc);
  ASSERT_TRUE(model);
  EXPECT_STREQ(model->name, "Wacom Cintiq 21UX2");
  EXPECT_EQ(model->width_mm, 432.0);  // libwacom
  Protocol4State st;
  EXPECT_FALSE(decode_protocol4(*model, p4_in(0x802), st, 0));  // proximity in carries no sample
  EXPECT_TRUE(st.in_range);
  EXPECT_FALSE(st.eraser);
  auto s = decode_protocol4(*model, p4_pen(43601, 32801, 1023, -20, 35, true, false), st, 10);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->x_raw, 43601);
  EXPECT_EQ(s->y_raw, 32801);
  EXPECT_EQ(s->pressure_raw, 1023);
  EXPECT_NEAR(s->pressure, 1023.0 / 2047.0, 1e-12);
  EXPECT_EQ(*s->tilt_x_deg, -20.0);
  EXPECT_EQ(*s->tilt_y_deg, 35.0);
  EXPECT_TRUE(s->tip);
  EXPECT_TRUE(s->barrel1);
  EXPECT_FALSE(s->barrel2);
  EXPECT_NEAR(s->x, 43601.0 / 87200.0, 1e-12);
  std::vector<uint8_t> out(10, 0);
  out[0] = 2;
  out[1] = 0x80;
  auto gone = decode_protocol4(*model, out, st, 20);
  ASSERT_TRUE(gone);
  EXPECT_FALSE(gone->in_range);
  // The eraser end (tool id 0x80A).
  decode_protocol4(*model, p4_in(0x80a), st, 30);
  auto e = decode_protocol4(*model, p4_pen(100, 100, 500, 0, 0, false, false), st, 40);
  ASSERT_TRUE(e);
  EXPECT_TRUE(e->eraser);
  // Through a PenStream: proximity in, samples, proximity out.
  auto stream = PenStream::from_protocol4(*model, 2);
  PenEventQueue q;
  stream.feed(p4_in(0x802), 0, q);
  stream.feed(p4_pen(1000, 2000, 300, 0, 0, false, false), 5, q);
  stream.feed(out, 9, q);
  std::vector<PenEvent> ev;
  q.drain(ev);
  ASSERT_EQ(ev.size(), 3u);
  EXPECT_EQ(ev[0].kind, PenEventKind::proximity_in);
  EXPECT_EQ(ev[1].kind, PenEventKind::sample);
  EXPECT_EQ(ev[2].kind, PenEventKind::proximity_out);
  EXPECT_FALSE(protocol4_model(0x0350));  // a Cintiq Pro 16 has a real descriptor
}

TEST(Protocol4, ShortOrForeignPacketsAreIgnored) {
  const auto model = *protocol4_model(0x00f4);
  Protocol4State st;
  EXPECT_FALSE(decode_protocol4(model, std::vector<uint8_t>{2, 0xa0, 1}, st, 0));
  std::vector<uint8_t> touch(10, 0);
  touch[0] = 3;
  EXPECT_FALSE(decode_protocol4(model, touch, st, 0));
}

// A pen without an in-range usage (tip switch, X, Y only): leaving is detected by silence.
TEST(PenStream, NoInRangeUsageTimesOut) {
  const std::vector<uint8_t> desc = {
      0x05, 0x0d, 0x09, 0x02, 0xa1, 0x01, 0x85, 0x01, 0x09, 0x20, 0xa1, 0x00,  // digitizer pen, report 1
      0x09, 0x42, 0x15, 0x00, 0x25, 0x01, 0x75, 0x01, 0x95, 0x01, 0x81, 0x02,  // tip switch, 1 bit
      0x75, 0x07, 0x95, 0x01, 0x81, 0x03,                                      // padding
      0x05, 0x01, 0x09, 0x30, 0x09, 0x31, 0x15, 0x00, 0x26, 0xe8, 0x03,        // X, Y 0..1000
      0x75, 0x10, 0x95, 0x02, 0x81, 0x02, 0xc0, 0xc0};
  auto stream = PenStream::from_descriptor(desc, 1, {.proximity_timeout_us = 50'000});
  ASSERT_TRUE(stream) << stream.error();
  PenEventQueue q;
  const std::vector<uint8_t> r = {1, 1, 0x10, 0x00, 0x20, 0x00};
  stream->feed(r, 0, q);
  stream->feed(r, 8'000, q);
  stream->feed(r, 500'000, q);  // long silence before this one
  std::vector<PenEvent> ev;
  q.drain(ev);
  ASSERT_EQ(ev.size(), 6u);
  EXPECT_EQ(ev[0].kind, PenEventKind::proximity_in);
  EXPECT_EQ(ev[2].kind, PenEventKind::sample);
  EXPECT_EQ(ev[3].kind, PenEventKind::proximity_out);
  EXPECT_EQ(ev[3].sample.timestamp_us, 58'000u);
  EXPECT_EQ(ev[4].kind, PenEventKind::proximity_in);
}

}  // namespace
}  // namespace tapeline::input
