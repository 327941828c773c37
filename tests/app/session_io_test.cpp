// The session and events files (tapeline/app/session_io.hpp, events.hpp): round trips bit for bit, and one clear
// error for each kind of bad input.
#include "tapeline/app/session_io.hpp"
#include "tapeline/app/events.hpp"

#include "test_paths.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace tapeline::app {
namespace {

Document sample_document() {
  Document d;
  d.mesh_path = "assets/panel/panel.ply";
  d.mesh_sha256 = std::string(64, 'a');
  d.plane.origin = {0.1, -2.0 / 3.0, 1e-300};
  for (int s = 0; s < 3; ++s) {
    DocStroke st;
    for (int i = 0; i < 50; ++i) {
      geometry::StrokeSample q;
      q.t_ms = 7.0 * i + 0.1 * s;
      q.position = {std::sin(i * 0.1) * 100.0 / 3.0, std::cos(i * 0.1 + s) * 1e-3 + i};
      q.pressure = 0.5 + 0.4 * std::sin(i);
      st.stroke.samples.push_back(q);
    }
    st.choice = std::size_t(s);
    st.accepted = s < 2;
    if (s == 1) st.offset_mm = -15.000000000000002;
    d.strokes.push_back(st);
  }
  d.cuts.push_back({0, 2, 40.25, true});
  return d;
}

TEST(SessionFile, RoundTripsBitForBit) {
  const Document d = sample_document();
  const std::string text = session_to_json(d);
  auto back = parse_session(text, "s.json");
  ASSERT_TRUE(back) << back.error();
  EXPECT_TRUE(*back == d);
  EXPECT_EQ(session_to_json(*back), text);
}

// A panel loaded with --repair: the session says so (with the weld distance) and round-trips; one without it has no
// "repair" (sessions written before it existed read as they were).
TEST(SessionFile, KeepsTheRepairOfThePanel) {
  Document d = sample_document();
  EXPECT_EQ(session_to_json(d).find("\"repair\""), std::string::npos);
  d.mesh_repair_weld_mm = 0.001;
  const std::string text = session_to_json(d);
  EXPECT_NE(text.find("\"repair\""), std::string::npos);
  auto back = parse_session(text, "s.json");
  ASSERT_TRUE(back) << back.error();
  EXPECT_TRUE(*back == d);
  EXPECT_EQ(session_to_json(*back), text);
  Document other = d;
  other.mesh_repair_weld_mm.reset();
  EXPECT_FALSE(other == d);
}

TEST(SessionFile, WritesAtomicallyAndReadsBack) {
  const std::string path = std::string(test::kOutputDir) + "/session_roundtrip.json";
  ASSERT_TRUE(write_session(sample_document(), path));
  auto back = read_session(path);
  ASSERT_TRUE(back) << back.error();
  EXPECT_TRUE(*back == sample_document());
  // No temporary file is left beside it.
  for (const auto& e : std::filesystem::directory_iterator(test::kOutputDir))
    EXPECT_EQ(e.path().filename().string().find(".session_roundtrip.json.tmp"), std::string::npos);
}

struct BadSession {
  std::string from, to, message;
};

TEST(SessionFile, RefusesBadSessionsWithOneClearError) {
  Document repaired = sample_document();
  repaired.mesh_repair_weld_mm = 1e-6;
  const std::string good = session_to_json(repaired);
  const std::vector<BadSession> cases = {
      {"\"format\": \"tapeline-session\"", "\"format\": \"other\"", "not a Tapeline session"},
      {"\"version\": 1", "\"version\": 7", "session version 7 is not supported"},
      {"\"units\": \"mm\"", "\"units\": \"furlong\"", "mesh.units \"furlong\" is not mm, cm, m or in"},
      {"\"choice\": 0", "\"choice\": -1", "strokes[0].choice is not a non-negative integer"},
      {"\"accepted\": true", "\"accepted\": false", "strokes[0] is not accepted but a later stroke exists"},
      {"\"hidden\": true", "\"hidden\": 3", "cuts[0].hidden is not true or false"},
      {"\"right\": [\n   1.0,", "\"right\": [\n   2.0,", "plane: plane.right is not unit length"},
      {"\"weld_tolerance_mm\": 1e-06", "\"weld_tolerance_mm\": -1", "mesh.repair.weld_tolerance_mm is not positive"},
      {"\"weld_tolerance_mm\": 1e-06", "\"weld\": 1", "mesh.repair has no \"weld_tolerance_mm\""},
  };
  for (const auto& c : cases) {
    std::string bad = good;
    const auto at = bad.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    bad.replace(at, c.from.size(), c.to);
    auto r = parse_session(bad, "bad.json");
    ASSERT_FALSE(r) << c.to;
    EXPECT_NE(r.error().find("bad.json: "), std::string::npos) << r.error();
    EXPECT_NE(r.error().find(c.message), std::string::npos) << r.error();
  }
  auto truncated = parse_session(good.substr(0, good.size() / 3), "cut.json");
  ASSERT_FALSE(truncated);
  EXPECT_NE(truncated.error().find("cut.json: not valid JSON"), std::string::npos) << truncated.error();
  auto limited = parse_session(good, "big.json", {.max_strokes = 2});
  ASSERT_FALSE(limited);
  EXPECT_NE(limited.error().find("more than the limit 2"), std::string::npos) << limited.error();
}

TEST(SessionFile, Sha256OfAFile) {
  // FIPS 180-2's example: "abc".
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  auto missing = sha256_file("/nonexistent/panel.ply");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().find("/nonexistent/panel.ply: cannot open"), std::string::npos);
}

TEST(EventsFile, ParsesEveryKind) {
  const std::string text =
      "# a comment\n"
      "{\"t_ms\": 0, \"type\": \"pen\", \"u_mm\": 1.5, \"v_mm\": -2, \"tip\": true, \"pressure\": 0.5}\n"
      "\n"
      "{\"t_ms\": 5, \"type\": \"pen\", \"x_px\": 10, \"y_px\": 20, \"barrel1\": true, \"in_range\": true}\n"
      "{\"t_ms\": 6, \"type\": \"key\", \"key\": \"Z\", \"mods\": [\"ctrl\", \"shift\"]}\n"
      "{\"t_ms\": 7, \"type\": \"text\", \"text\": \"15\"}\n"
      "{\"t_ms\": 8, \"type\": \"command\", \"name\": \"set_offset\", \"value\": 15}\n"
      "{\"t_ms\": 9, \"type\": \"command\", \"name\": \"save\", \"value\": \"s.json\"}\n"
      "{\"t_ms\": 9, \"type\": \"shot\", \"name\": \"after\"}\n";
  auto e = parse_events(text, "e.jsonl");
  ASSERT_TRUE(e) << e.error();
  ASSERT_EQ(e->size(), 7u);
  const auto& pen = std::get<PenInput>((*e)[0].event);
  EXPECT_EQ(*pen.uv_mm, glm::dvec2(1.5, -2.0));
  EXPECT_TRUE(pen.tip);
  EXPECT_EQ((*e)[0].line, 2u);
  EXPECT_EQ(*std::get<PenInput>((*e)[1].event).px, glm::dvec2(10, 20));
  const auto& key = std::get<KeyInput>((*e)[2].event);
  EXPECT_TRUE(key.ctrl && key.shift && !key.alt);
  EXPECT_EQ(std::get<TextInput>((*e)[3].event).text, "15");
  EXPECT_EQ(std::get<double>(std::get<CommandInput>((*e)[4].event).value), 15.0);
  EXPECT_EQ(std::get<std::string>(std::get<CommandInput>((*e)[5].event).value), "s.json");
  EXPECT_EQ(std::get<ShotInput>((*e)[6].event).name, "after");
}

TEST(EventsFile, RefusesBadEventsNamingTheLine) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"{\"t_ms\": 0, \"type\": \"command\", \"name\": \"explode\"}", "e.jsonl:1: unknown command \"explode\""},
      {"{\"t_ms\": 0, \"type\": \"command\", \"name\": \"set_offset\"}", "set_offset needs a number (mm)"},
      {"{\"t_ms\": 0, \"type\": \"command\", \"name\": \"choose\", \"value\": 1.5}", "choose needs a candidate index"},
      {"{\"t_ms\": 0, \"type\": \"pen\", \"u_mm\": 1}", "no \"v_mm\""},
      {"{\"t_ms\": 0, \"type\": \"pen\", \"u_mm\": 1, \"v_mm\": 1, \"x_px\": 3}",
       "one of u_mm and v_mm, x_px and y_px, or x_tablet"},
      {"{\"t_ms\": 0, \"type\": \"pen\", \"u_mm\": 1, \"v_mm\": 1, \"pressure\": 2}", "outside 0..1"},
      {"{\"t_ms\": 0, \"type\": \"key\", \"key\": \"F13\"}", "unknown key \"F13\""},
      {"{\"t_ms\": 0, \"type\": \"shot\", \"name\": \"../x\"}", "must be a plain file name"},
      {"{\"t_ms\": 0, \"type\": \"dance\"}", "unknown event type \"dance\""},
      {"{\"type\": \"text\", \"text\": \"1\"}", "no \"t_ms\""},
      {"{\"t_ms\": 5, \"type\": \"text\", \"text\": \"1\"}\n{\"t_ms\": 4, \"type\": \"text\", \"text\": \"1\"}",
       "e.jsonl:2: t_ms 4.000000 is before the previous event's 5.000000"},
      {"{\"t_ms\": 0, \"type\": \"text\"", "e.jsonl:1: not valid JSON"},
  };
  for (const auto& [text, message] : cases) {
    auto e = parse_events(text, "e.jsonl");
    ASSERT_FALSE(e) << text;
    EXPECT_NE(e.error().find(message), std::string::npos) << e.error();
  }
}

TEST(EventsFile, EveryCommandHasASpec) {
  for (const char* name : {"next_candidate", "previous_candidate", "choose", "set_offset", "accept", "cut", "move_out",
                           "put_back", "undo", "redo", "save", "driver_view"})
    EXPECT_NE(find_command(name), nullptr) << name;
}

}  // namespace
}  // namespace tapeline::app
