// Screenshot tests: render offscreen through lavapipe with the validation layer on; any validation
// message fails the test.
#include "golden.hpp"
#include "test_paths.hpp"

#include "tapeline/engine/renderer.hpp"
#include "tapeline/geometry/features/feature_curves.hpp"
#include "tapeline/geometry/mesh/mesh_io.hpp"
#include "tapeline/geometry/mesh/panel_generator.hpp"
#include "tapeline/geometry/scissor/scissor.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

namespace fs = std::filesystem;
using namespace tapeline;

namespace {

// lavapipe renders deterministically on one machine; these tolerances absorb a different LLVM/Mesa build
// re-rounding edge pixels (MSAA coverage), not a change in shading: at most 0.5% of pixels may differ by
// more than 8 levels of 255.
constexpr test::GoldenTolerance kShaded{.max_channel_diff = 8, .max_differing_fraction = 0.005};
// Thin lines (wireframe, curves) move more under re-rounding: allow 1.5% of pixels.
constexpr test::GoldenTolerance kLines{.max_channel_diff = 8, .max_differing_fraction = 0.015};

class Render : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto r = engine::Renderer::create({.validation = true, .device_filter = "llvmpipe"});
    ASSERT_TRUE(r.has_value()) << r.error();
    s_renderer = std::move(*r);
    auto panel = geometry::load_mesh((fs::path(test::kSourceDir) / "assets/panel/panel.ply").string());
    ASSERT_TRUE(panel.has_value()) << panel.error();
    s_panel = std::make_unique<geometry::PanelMesh>(std::move(panel->mesh));
    auto b = geometry::render_buffers(*s_panel);
    auto id = s_renderer->upload_mesh(b.positions, b.normals, b.indices);
    ASSERT_TRUE(id.has_value()) << id.error();
    s_panel_id = *id;
  }
  static void TearDownTestSuite() {
    s_renderer.reset();
    s_panel.reset();
  }
  void SetUp() override {
    ASSERT_TRUE(s_renderer);
    const auto& dev = s_renderer->device();
    ASSERT_NE(dev.name.find("llvmpipe"), std::string::npos) << "render tests must run on lavapipe, got " << dev.name;
    ASSERT_TRUE(dev.validation_enabled);
    m_messages_before = s_renderer->validation_messages().size();
  }
  void TearDown() override {
    const auto msgs = s_renderer->validation_messages();
    EXPECT_EQ(msgs.size(), m_messages_before) << "validation: " << (msgs.empty() ? "" : msgs.back());
  }

  static engine::Bounds panel_bounds() {
    auto b = geometry::bounding_box(*s_panel);
    return {glm::vec3(b.min), glm::vec3(b.max)};
  }
  static engine::Camera driver(float aspect) {
    return engine::imaging_plane_camera(panel_bounds(), {1, 0, 0}, {0, 1, 0}, {0, 0, -1}, aspect);
  }
  static engine::Image render(const engine::Frame& f, uint32_t w, uint32_t h) {
    auto img = s_renderer->render(f, w, h);
    EXPECT_TRUE(img.has_value()) << img.error();
    return img ? *img : engine::Image{};
  }

  static inline std::unique_ptr<engine::Renderer> s_renderer;
  static inline std::unique_ptr<geometry::PanelMesh> s_panel;
  static inline engine::MeshId s_panel_id = 0;
  size_t m_messages_before = 0;
};

double luminance(const engine::Image& img, size_t i) {
  return 0.2126 * img.rgba[i * 4] + 0.7152 * img.rgba[i * 4 + 1] + 0.0722 * img.rgba[i * 4 + 2];
}

}  // namespace

TEST_F(Render, DriverViewIsShadedNotASilhouette) {
  engine::Frame f;
  f.camera = driver(640.0f / 260.0f);
  f.meshes.push_back({.mesh = s_panel_id});
  const auto img = render(f, 640, 260);
  ASSERT_EQ(img.rgba.size(), 640u * 260u * 4u);
  // Pixel statistics over the panel (pixels that are not the background colour).
  const uint8_t bg[3] = {uint8_t(std::lround(f.background.r * 255)), uint8_t(std::lround(f.background.g * 255)),
                         uint8_t(std::lround(f.background.b * 255))};
  std::set<int> levels;
  double sum = 0, sum2 = 0;
  size_t n = 0;
  for (size_t i = 0; i < size_t(img.width) * img.height; ++i) {
    if (std::abs(img.rgba[i * 4] - bg[0]) <= 1 && std::abs(img.rgba[i * 4 + 1] - bg[1]) <= 1 &&
        std::abs(img.rgba[i * 4 + 2] - bg[2]) <= 1)
      continue;
    const double l = luminance(img, i);
    levels.insert(int(l));
    sum += l;
    sum2 += l * l;
    ++n;
  }
  ASSERT_GT(n, size_t(img.width) * img.height / 2) << "the panel should fill most of the driver view";
  const double mean = sum / double(n), sd = std::sqrt(std::max(sum2 / double(n) - mean * mean, 0.0));
  EXPECT_GE(levels.size(), 40u) << "a shaded panel has many grey levels";
  EXPECT_GT(sd, 8.0) << "luminance barely varies: flat silhouette?";
  EXPECT_GT(mean, 80.0);
  EXPECT_LT(mean, 250.0);
  auto g = test::compare_golden(img, "panel_driver", kShaded);
  EXPECT_TRUE(g.ok) << g.message;
}

TEST_F(Render, OrbitView) {
  engine::Frame f;
  f.camera = engine::orbit_camera(panel_bounds(), -35.0f, 20.0f, {0, 1, 0}, {0, 0, -1}, 640.0f / 400.0f);
  f.meshes.push_back({.mesh = s_panel_id});
  const auto img = render(f, 640, 400);
  auto g = test::compare_golden(img, "panel_orbit", kShaded);
  EXPECT_TRUE(g.ok) << g.message;
}

TEST_F(Render, WireframeCloseUpOfTheClusterHoodCorner) {
  ASSERT_TRUE(s_renderer->device().wireframe_supported);
  engine::Frame f;
  const engine::Bounds corner{{-600, 120, -60}, {-520, 170, 10}};
  f.camera = engine::imaging_plane_camera(corner, {1, 0, 0}, {0, 1, 0}, {0, 0, -1}, 640.0f / 400.0f);
  f.meshes.push_back({.mesh = s_panel_id, .wireframe = true});
  const auto img = render(f, 640, 400);
  // Wire pixels are dark: a wireframe shows plenty of them.
  size_t dark = 0;
  for (size_t i = 0; i < size_t(img.width) * img.height; ++i) dark += luminance(img, i) < 80;
  EXPECT_GT(dark, size_t(img.width) * img.height / 50);
  auto g = test::compare_golden(img, "panel_wireframe_closeup", kLines);
  EXPECT_TRUE(g.ok) << g.message;
}

namespace {
// A driver's-view render with feature curves drawn (red sharp, blue fillet boundaries): both kinds show,
// and the image matches its golden.
void expect_feature_overlay(const engine::Image& img, const char* golden) {
  size_t red = 0, blue = 0;
  for (size_t i = 0; i < size_t(img.width) * img.height; ++i) {
    const int r = img.rgba[i * 4], g = img.rgba[i * 4 + 1], b = img.rgba[i * 4 + 2];
    red += r > 170 && g < 90 && b < 90;
    blue += b > 170 && r < 90;
  }
  EXPECT_GT(red, 300u) << golden << ": the sharp crease line (red) spans the panel";
  EXPECT_GT(blue, 1000u) << golden << ": fillet boundaries (blue)";
  auto g = test::compare_golden(img, golden, kLines);
  EXPECT_TRUE(g.ok) << g.message;
}
}  // namespace

TEST_F(Render, FeatureCurvesOverlay) {
  std::ifstream in(fs::path(test::kSourceDir) / "assets/panel/ground_truth.json");
  auto j = nlohmann::json::parse(in);
  engine::Frame f;
  f.camera = driver(640.0f / 260.0f);
  f.meshes.push_back({.mesh = s_panel_id});
  for (const auto& c : j["curves"]) {
    engine::CurveDraw d;
    d.closed = c["closed"];
    d.color = c["type"] == "sharp"     ? glm::vec4(0.85f, 0.16f, 0.12f, 1)
              : c["type"] == "outline" ? glm::vec4(0.1f, 0.1f, 0.1f, 1)
                                       : glm::vec4(0.1f, 0.4f, 0.85f, 1);
    d.width_px = 2.0f;
    for (const auto& p : c["points"]) d.points.emplace_back(float(p[0]), float(p[1]), float(p[2]));
    f.curves.push_back(std::move(d));
  }
  expect_feature_overlay(render(f, 640, 260), "panel_curves");
}

namespace {
// Extracted curves as the review app colours them: sharp red, outline black, fillet boundaries blue.
void add_curves(const geometry::FeatureCurveSet& set, engine::Frame& f) {
  for (const auto& c : set.curves) {
    engine::CurveDraw d;
    d.closed = c.closed;
    d.color = c.type == geometry::FeatureCurveType::sharp     ? glm::vec4(0.85f, 0.16f, 0.12f, 1)
              : c.type == geometry::FeatureCurveType::outline ? glm::vec4(0.1f, 0.1f, 0.1f, 1)
                                                              : glm::vec4(0.1f, 0.4f, 0.85f, 1);
    d.width_px = 2.0f;
    for (const auto& p : c.points) d.points.emplace_back(float(p.x), float(p.y), float(p.z));
    f.curves.push_back(std::move(d));
  }
}
}  // namespace

// The default panel with the curves extract_feature_curves finds (not the ground truth).
TEST_F(Render, ExtractedFeatureCurves) {
  auto set = geometry::extract_feature_curves(*s_panel);
  ASSERT_TRUE(set) << set.error();
  engine::Frame f;
  f.camera = driver(640.0f / 260.0f);
  f.meshes.push_back({.mesh = s_panel_id});
  add_curves(*set, f);
  expect_feature_overlay(render(f, 640, 260), "panel_extracted_curves");
}

// A mesh of an orbit view with its extracted curves: meshes this project did not make (CGAL's fandisk, scaled to
// 300 mm as in the crease tests) and a scan (the generator's scan-like panel, noise 0.05 mm).
engine::Image mesh_with_curves(engine::Renderer& renderer, const geometry::PanelMesh& mesh, float azimuth,
                               float elevation, const glm::vec3& up, const glm::vec3& forward, uint32_t w, uint32_t h) {
  auto set = geometry::extract_feature_curves(mesh);
  EXPECT_TRUE(set) << set.error();
  auto b = geometry::render_buffers(mesh);
  auto id = renderer.upload_mesh(b.positions, b.normals, b.indices);
  EXPECT_TRUE(id.has_value());
  if (!set || !id) return {};
  const auto bb = geometry::bounding_box(mesh);
  engine::Frame f;
  f.camera = engine::orbit_camera({glm::vec3(bb.min), glm::vec3(bb.max)}, azimuth, elevation, up, forward,
                                  float(w) / float(h));
  f.meshes.push_back({.mesh = *id});
  add_curves(*set, f);
  auto img = renderer.render(f, w, h);
  renderer.release_mesh(*id);
  EXPECT_TRUE(img.has_value()) << img.error();
  return img ? *img : engine::Image{};
}

TEST_F(Render, FandiskWithItsCreases) {
  auto fandisk = geometry::load_mesh((fs::path(test::kCgalMeshes) / "fandisk.off").string());
  ASSERT_TRUE(fandisk.has_value()) << fandisk.error() << " (Debian package libcgal-demo)";
  auto& mesh = fandisk->mesh;
  const auto bb = geometry::bounding_box(mesh);
  const double scale = 300.0 / glm::length(bb.max - bb.min);
  for (auto v : mesh.vertices()) mesh.set_point(v, mesh.point(v) * scale);
  const auto img = mesh_with_curves(*s_renderer, mesh, 35.0f, 25.0f, {0, 1, 0}, {0, 0, -1}, 480, 400);
  size_t red = 0;
  for (size_t i = 0; i < size_t(img.width) * img.height; ++i)
    red += img.rgba[i * 4] > 170 && img.rgba[i * 4 + 1] < 90 && img.rgba[i * 4 + 2] < 90;
  EXPECT_GT(red, 1500u) << "fandisk's creases (red) run over the whole part";
  auto g = test::compare_golden(img, "fandisk_curves", kLines);
  EXPECT_TRUE(g.ok) << g.message;
}

TEST_F(Render, ScanWithItsFeatureCurves) {
  auto panel = geometry::generate_panel(
      geometry::default_panel_design(),
      {.target_faces = 60000, .triangulation = geometry::Triangulation::scan, .scan_noise_mm = 0.05});
  ASSERT_TRUE(panel.has_value()) << panel.error();
  const auto img = mesh_with_curves(*s_renderer, panel->mesh, 20.0f, 15.0f, {0, 1, 0}, {0, 0, -1}, 640, 300);
  size_t blue = 0;
  for (size_t i = 0; i < size_t(img.width) * img.height; ++i) blue += img.rgba[i * 4 + 2] > 170 && img.rgba[i * 4] < 90;
  EXPECT_GT(blue, 1000u) << "the scan's fillet boundaries (blue)";
  auto g = test::compare_golden(img, "scan_curves", kLines);
  EXPECT_TRUE(g.ok) << g.message;
}

TEST_F(Render, StanfordBunnyScan) {
  auto bunny = geometry::load_mesh(test::kBunny);
  ASSERT_TRUE(bunny.has_value()) << bunny.error();
  auto b = geometry::render_buffers(bunny->mesh);
  auto id = s_renderer->upload_mesh(b.positions, b.normals, b.indices);
  ASSERT_TRUE(id.has_value());
  auto bb = geometry::bounding_box(bunny->mesh);
  engine::Frame f;
  f.camera = engine::orbit_camera({glm::vec3(bb.min), glm::vec3(bb.max)}, 20.0f, 10.0f, {0, 1, 0}, {0, 0, -1}, 1.0f);
  f.meshes.push_back({.mesh = *id});
  const auto img = render(f, 320, 320);
  s_renderer->release_mesh(*id);
  auto g = test::compare_golden(img, "bunny_orbit", kShaded);
  EXPECT_TRUE(g.ok) << g.message;
}

namespace {
// The bundled panel with the glove-box loop cut out, as panel + sub-panel meshes uploaded to the renderer.
struct CutScene {
  engine::MeshId panel = 0, sub = 0;
  glm::vec3 normal{0.0f};
};
CutScene upload_cut(engine::Renderer& renderer, const geometry::PanelMesh& panel_mesh) {
  geometry::PanelMesh mesh = panel_mesh;
  auto loop = geometry::read_loop_json((fs::path(test::kSourceDir) / "assets/loops/glovebox.json").string());
  EXPECT_TRUE(loop.has_value());
  geometry::VisibilityIndex index(mesh, loop->plane);
  auto cut = geometry::scissor(mesh, index, *loop);
  EXPECT_TRUE(cut.has_value()) << (cut ? "" : cut.error().message);
  CutScene scene;
  if (!cut) return scene;
  auto panel = geometry::render_buffers(geometry::extract_region(mesh, cut->subpanel_region, true));
  auto sub = geometry::render_buffers(geometry::extract_region(mesh, cut->subpanel_region));
  scene.panel = *renderer.upload_mesh(panel.positions, panel.normals, panel.indices);
  scene.sub = *renderer.upload_mesh(sub.positions, sub.normals, sub.indices);
  scene.normal = glm::vec3(cut->average_normal);
  return scene;
}
}  // namespace

TEST_F(Render, CutWithTheSubPanelMovedOut) {
  const CutScene scene = upload_cut(*s_renderer, *s_panel);
  engine::Frame f;
  f.camera = engine::orbit_camera(panel_bounds(), -40.0f, 25.0f, {0, 1, 0}, {0, 0, -1}, 640.0f / 400.0f);
  f.meshes.push_back({.mesh = scene.panel});
  f.meshes.push_back({.mesh = scene.sub, .albedo = {0.80f, 0.55f, 0.35f}, .offset = 60.0f * scene.normal});
  const auto img = render(f, 640, 400);
  // The moved-out sub-panel is drawn in its own tint: plenty of warm pixels.
  size_t warm = 0;
  for (size_t i = 0; i < size_t(img.width) * img.height; ++i) warm += img.rgba[i * 4] > img.rgba[i * 4 + 2] + 40;
  EXPECT_GT(warm, 2000u);
  s_renderer->release_mesh(scene.panel);
  s_renderer->release_mesh(scene.sub);
  auto g = test::compare_golden(img, "cut_moved_out", kShaded);
  EXPECT_TRUE(g.ok) << g.message;
}

TEST_F(Render, CutSeamCloseUpInWireframe) {
  const CutScene scene = upload_cut(*s_renderer, *s_panel);
  engine::Frame f;
  // The glove box's lower-right corner: the seam's conformal embedding in the grid.
  const engine::Bounds corner{{520, 105, -5}, {585, 150, 5}};
  f.camera = engine::imaging_plane_camera(corner, {1, 0, 0}, {0, 1, 0}, {0, 0, -1}, 640.0f / 440.0f);
  f.meshes.push_back({.mesh = scene.panel, .wireframe = true});
  f.meshes.push_back({.mesh = scene.sub, .albedo = {0.80f, 0.55f, 0.35f}, .wireframe = true});
  const auto img = render(f, 640, 440);
  s_renderer->release_mesh(scene.panel);
  s_renderer->release_mesh(scene.sub);
  auto g = test::compare_golden(img, "cut_seam_wireframe", kLines);
  EXPECT_TRUE(g.ok) << g.message;
}

// A frame that changes only its curves starts from the kept scene (no scene pass) and gives the image a full
// redraw gives, byte for byte: curves in front of and behind the panel, so the kept depth is tested too.
TEST_F(Render, KeptSceneGivesTheImageOfAFullRedraw) {
  const auto b = panel_bounds();
  const glm::vec3 c = 0.5f * (b.min + b.max);
  auto curve = [&](float z, float dy, glm::vec4 color) {  // across the middle 80 % of the panel, inside its outline
    engine::CurveDraw d;
    for (int i = 0; i <= 40; ++i) {
      const float x = b.min.x + (b.max.x - b.min.x) * (0.1f + 0.8f * float(i) / 40.0f);
      d.points.emplace_back(x, c.y + dy + 20.0f * std::sin(0.2f * float(i)), z);
    }
    d.color = color;
    d.width_px = 3.0f;
    return d;
  };
  engine::Frame f;
  f.camera = driver(480.0f / 200.0f);
  f.meshes.push_back({.mesh = s_panel_id});
  f.curves.push_back(curve(b.max.z + 50.0f, 0.0f, {0.9f, 0.2f, 0.1f, 1.0f}));
  const auto before = s_renderer->stats();
  (void)render(f, 480, 200);
  EXPECT_EQ(s_renderer->stats().scene_passes, before.scene_passes + 1) << "a new image size draws the scene";

  f.curves = {curve(b.max.z + 50.0f, 30.0f, {0.1f, 0.6f, 0.2f, 1.0f}),    // in front of the panel
              curve(b.min.z - 50.0f, -30.0f, {0.1f, 0.2f, 0.9f, 1.0f})};  // behind it: hidden by the kept depth
  const auto kept = render(f, 480, 200);
  EXPECT_EQ(s_renderer->stats().scene_passes, before.scene_passes + 1) << "only the curves changed";
  EXPECT_EQ(s_renderer->stats().frames, before.frames + 2);

  auto fresh = engine::Renderer::create({.validation = true, .device_filter = "llvmpipe", .reuse_scene = false});
  ASSERT_TRUE(fresh.has_value()) << fresh.error();
  const auto buffers = geometry::render_buffers(*s_panel);
  auto id = (*fresh)->upload_mesh(buffers.positions, buffers.normals, buffers.indices);
  ASSERT_TRUE(id.has_value()) << id.error();
  f.meshes[0].mesh = *id;
  auto full = (*fresh)->render(f, 480, 200);
  ASSERT_TRUE(full.has_value()) << full.error();
  EXPECT_TRUE(full->rgba == kept.rgba) << "the kept scene differs from a full redraw";
  EXPECT_TRUE((*fresh)->validation_messages().empty());
  size_t blue = 0, green = 0;
  for (size_t i = 0; i < kept.rgba.size(); i += 4) {
    blue += kept.rgba[i + 2] > 200 && kept.rgba[i] < 60;
    green += kept.rgba[i + 1] > 120 && kept.rgba[i] < 60 && kept.rgba[i + 2] < 90;
  }
  EXPECT_GT(green, 400u) << "the curve in front of the panel shows";
  EXPECT_EQ(blue, 0u) << "the curve behind the panel shows";

  f.meshes[0].mesh = s_panel_id;
  f.meshes[0].offset = glm::vec3(0, 0, 5);
  (void)render(f, 480, 200);
  EXPECT_EQ(s_renderer->stats().scene_passes, before.scene_passes + 2) << "a moved mesh draws the scene";
  f.camera = engine::orbit_camera(b, 20.0f, 10.0f, {0, 1, 0}, {0, 0, -1}, 480.0f / 200.0f);
  (void)render(f, 480, 200);
  EXPECT_EQ(s_renderer->stats().scene_passes, before.scene_passes + 3) << "a new camera draws the scene";
}

TEST_F(Render, RejectsBadInput) {
  EXPECT_FALSE(s_renderer->render({}, 0, 10).has_value());
  engine::Frame f;
  f.meshes.push_back({.mesh = 9999});
  EXPECT_FALSE(s_renderer->render(f, 64, 64).has_value());
  const std::vector<float> p{0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::vector<uint32_t> bad{0, 1, 3};
  EXPECT_FALSE(s_renderer->upload_mesh(p, p, bad).has_value());
}

TEST(RenderDevice, MissingDeviceIsAClearError) {
  auto r = engine::Renderer::create({.device_filter = "no-such-gpu-xyz"});
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().find("no-such-gpu-xyz"), std::string::npos) << r.error();
  EXPECT_NE(r.error().find("llvmpipe"), std::string::npos) << "lists what it found: " << r.error();
}
