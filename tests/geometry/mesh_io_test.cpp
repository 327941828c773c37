#include "tapeline/geometry/mesh/mesh_io.hpp"
#include "tapeline/geometry/mesh/panel_generator.hpp"

#include "test_paths.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

namespace fs = std::filesystem;
using namespace tapeline::geometry;

namespace {

// Positions are stored as 32-bit floats by the PLY/STL/OBJ/OFF writers: a round trip is exact to
// float precision, i.e. a relative error of 2^-24 of the coordinate magnitude (≤ 700 mm here).
constexpr double kFloatRoundTrip = 700.0 * 6e-8;

fs::path scratch(const std::string& name) {
  fs::path dir = fs::path(tapeline::test::kOutputDir) / "mesh_io";
  fs::create_directories(dir);
  return dir / name;
}

void write_text(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

PanelMesh small_panel() {
  auto g = generate_panel(default_panel_design(), {.target_faces = 3000, .triangulation = Triangulation::scan});
  EXPECT_TRUE(g.has_value());
  return std::move(g->mesh);
}

// Corner positions of face f, in its own order.
std::array<glm::dvec3, 3> corners(const PanelMesh& m, PanelMesh::FaceHandle f) {
  std::array<glm::dvec3, 3> c;
  int k = 0;
  for (auto v : m.fv_range(f)) c[size_t(k++)] = to_glm(m.point(v));
  return c;
}

// Same faces, in the same order, with the same corners (up to rotation of the corner list), within tol;
// and the same edge/vertex counts so the connectivity is the same.
void expect_same_mesh(const PanelMesh& a, const PanelMesh& b, double tol) {
  ASSERT_EQ(a.n_faces(), b.n_faces());
  ASSERT_EQ(a.n_vertices(), b.n_vertices());
  ASSERT_EQ(a.n_edges(), b.n_edges());
  double worst = 0;
  for (size_t i = 0; i < a.n_faces(); ++i) {
    auto ca = corners(a, PanelMesh::FaceHandle(int(i)));
    auto cb = corners(b, PanelMesh::FaceHandle(int(i)));
    double best = 1e300;
    for (int r = 0; r < 3; ++r) {
      double d = 0;
      for (int k = 0; k < 3; ++k) d = std::max(d, glm::length(ca[size_t(k)] - cb[size_t((k + r) % 3)]));
      best = std::min(best, d);
    }
    worst = std::max(worst, best);
  }
  EXPECT_LE(worst, tol);
}

}  // namespace

class RoundTrip : public ::testing::TestWithParam<std::pair<std::string, bool>> {};

TEST_P(RoundTrip, LoadSaveLoadKeepsTopologyAndPositions) {
  const auto [ext, binary] = GetParam();
  const PanelMesh original = small_panel();
  const fs::path path = scratch(std::string("roundtrip_") + (binary ? "bin" : "ascii") + ext);
  ASSERT_TRUE(save_mesh(original, path.string(), {.binary = binary}).has_value());
  auto first = load_mesh(path.string());
  ASSERT_TRUE(first.has_value()) << first.error();
  expect_same_mesh(original, first->mesh, kFloatRoundTrip);
  EXPECT_GE(first->report.boundary_loops, 1u);  // the outline and the scan's holes
  EXPECT_EQ(first->report.components, 1u);
  EXPECT_TRUE(first->report.warnings.empty()) << first->report.to_text();
  // A second round trip from the loaded mesh is bit-stable.
  const fs::path again = scratch(std::string("roundtrip2_") + (binary ? "bin" : "ascii") + ext);
  ASSERT_TRUE(save_mesh(first->mesh, again.string(), {.binary = binary}).has_value());
  auto second = load_mesh(again.string());
  ASSERT_TRUE(second.has_value());
  expect_same_mesh(first->mesh, second->mesh, 0.0);
  EXPECT_EQ(first->report.boundary_loops, second->report.boundary_loops);
}

INSTANTIATE_TEST_SUITE_P(AllFormats, RoundTrip,
                         ::testing::Values(std::pair{".ply", true}, std::pair{".ply", false}, std::pair{".stl", true},
                                           std::pair{".stl", false}, std::pair{".obj", false},
                                           std::pair{".off", false}));

TEST(MeshIo, LoadsTheStanfordBunnyAndReportsIt) {
  auto bunny = load_mesh(tapeline::test::kBunny);
  ASSERT_TRUE(bunny.has_value()) << bunny.error();
  const auto& r = bunny->report;
  EXPECT_EQ(r.file_vertices, 34835u);
  EXPECT_EQ(r.file_faces, 69666u);
  EXPECT_GE(r.faces, 69000u);
  EXPECT_EQ(r.nonfinite_vertices, 0u);
  // glmark2's bunny is the watertight version: closed, one component, genus 0 (V - E + F = 2).
  EXPECT_EQ(r.boundary_loops, 0u);
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.non_manifold_edges, 0u);
  const auto& m = bunny->mesh;
  EXPECT_EQ(int64_t(m.n_vertices()) - int64_t(m.n_edges()) + int64_t(m.n_faces()), 2);
  EXPECT_GT(r.area_mm2, 0.0);
  EXPECT_FALSE(r.to_text().empty());
  EXPECT_NE(r.to_json().find("\"boundary_loops\""), std::string::npos);
}

TEST(MeshIo, ClearErrorsForBadFiles) {
  auto expect_error = [](const fs::path& p, const std::string& needle) {
    auto r = load_mesh(p.string());
    ASSERT_FALSE(r.has_value()) << p;
    EXPECT_NE(r.error().find(p.string()), std::string::npos) << r.error();
    EXPECT_NE(r.error().find(needle), std::string::npos) << r.error();
    EXPECT_EQ(r.error().find('\n'), std::string::npos) << "one line: " << r.error();
  };
  expect_error(scratch("does_not_exist.ply"), "no such file");
  write_text(scratch("empty.obj"), "");
  expect_error(scratch("empty.obj"), "empty");
  write_text(scratch("unknown.xyz"), "1 2 3");
  expect_error(scratch("unknown.xyz"), "unknown mesh format");
  write_text(scratch("huge.off"), "OFF\n4000000000 4000000000 0\n0 0 0\n");
  expect_error(scratch("huge.off"), "more than");
  write_text(scratch("huge.ply"),
             "ply\nformat binary_little_endian 1.0\nelement vertex 3000000000\nproperty float x\n"
             "property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\n"
             "end_header\n\x01\x02");
  expect_error(scratch("huge.ply"), "truncated");
  {
    std::string stl(84, '\0');
    const uint32_t n = 1000000;
    std::memcpy(stl.data() + 80, &n, 4);
    write_text(scratch("truncated.stl"), stl + std::string(100, '\0'));
    expect_error(scratch("truncated.stl"), "binary STL declares 1000000 triangles");
  }
  {
    // Binary STL with a NaN coordinate (OpenMesh's text readers drop unparsable numbers themselves).
    std::string stl(84, '\0');
    const uint32_t n = 1;
    std::memcpy(stl.data() + 80, &n, 4);
    float tri[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, std::nanf(""), 1, 0};
    stl.append(reinterpret_cast<const char*>(tri), sizeof tri);
    stl.append(2, '\0');
    write_text(scratch("nan.stl"), stl);
    expect_error(scratch("nan.stl"), "NaN");
  }
  // Text readers would skip an unparsable coordinate and shift every later vertex index: refuse instead.
  write_text(scratch("nan.obj"), "v 0 0 0\nv 1 0 0\nv nan 1 0\nv 0 1 0\nf 1 2 4\n");
  expect_error(scratch("nan.obj"), "line 3");
  write_text(scratch("inf.off"), "OFF\n3 1 0\n0 0 0\n1 -inf 0\n0 1 0\n3 0 1 2\n");
  expect_error(scratch("inf.off"), "non-finite");
  {
    static const char kGarbage[] = "ply\n\xff\xfe garbage \x00\x01";
    write_text(scratch("garbage.ply"), std::string(kGarbage, sizeof kGarbage - 1));
  }
  expect_error(scratch("garbage.ply"), "PLY");
  write_text(scratch("noface.obj"), "v 0 0 0\nv 1 0 0\n");
  expect_error(scratch("noface.obj"), "no faces");
}

TEST(MeshIo, HugeOrMalformedIndicesAreRefusedWithTheLine) {
  write_text(scratch("bad_index.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 999999999\n");
  auto r = load_mesh(scratch("bad_index.obj").string());
  ASSERT_FALSE(r.has_value());
  EXPECT_NE(r.error().find("line 5"), std::string::npos) << r.error();
  write_text(scratch("bad_corner.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf /1 2 3\n");
  EXPECT_FALSE(load_mesh(scratch("bad_corner.obj").string()).has_value());
  write_text(scratch("bad_face.off"), "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  auto off = load_mesh(scratch("bad_face.off").string());
  ASSERT_FALSE(off.has_value());
  EXPECT_NE(off.error().find("line 6"), std::string::npos) << off.error();
  // Negative (relative) OBJ indices are valid.
  write_text(scratch("relative.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n");
  auto rel = load_mesh(scratch("relative.obj").string());
  ASSERT_TRUE(rel.has_value()) << rel.error();
  EXPECT_EQ(rel->report.faces, 1u);
}

TEST(MeshIo, NonManifoldFanIsKeptAndReported) {
  // Three triangles share the edge (0,1): a non-manifold edge. All three faces must survive.
  write_text(scratch("nonmanifold.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n");
  auto r = load_mesh(scratch("nonmanifold.obj").string());
  ASSERT_TRUE(r.has_value()) << r.error();
  EXPECT_EQ(r->report.non_manifold_edges, 1u);
  EXPECT_EQ(r->report.faces, 3u);
  EXPECT_EQ(r->report.faces_on_duplicated_vertices, 1u);
  EXPECT_FALSE(r->report.warnings.empty());
}

TEST(MeshIo, FoldedFacesAreReportedWithWhere) {
  // Triangle 0 1 2 in z = 0, and across its edge 1-2 a sliver whose far corner lies back over the first (0.2, 0.2):
  // consistently oriented, but the two faces are back to back (bent by about 172 degrees). The same sliver with its
  // corner beyond the edge (0.8, 0.8) is a gentle bend (under 5 degrees): no fold.
  write_text(scratch("fold.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0.2 0.2 0.05\nf 1 2 3\nf 3 2 4\n");
  write_text(scratch("nofold.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0.8 0.8 0.05\nf 1 2 3\nf 3 2 4\n");
  auto folded = load_mesh(scratch("fold.obj").string());
  auto plain = load_mesh(scratch("nofold.obj").string());
  ASSERT_TRUE(folded.has_value()) << folded.error();
  ASSERT_TRUE(plain.has_value()) << plain.error();
  EXPECT_EQ(folded->report.inconsistent_edges, 0u);  // a fold, not a flipped orientation
  EXPECT_EQ(folded->report.folded_edges, 1u);
  EXPECT_EQ(plain->report.folded_edges, 0u);
  const auto& w = folded->report.warnings;
  const auto it = std::find_if(w.begin(), w.end(), [](const std::string& s) { return s.find("folded") != s.npos; });
  ASSERT_NE(it, w.end());
  EXPECT_NE(it->find("(0.500, 0.500, 0.000) mm"), std::string::npos) << *it;  // the edge's midpoint
  EXPECT_EQ(nlohmann::json::parse(folded->report.to_json()).at("folded_edges"), 1);
}

TEST(MeshIo, BowTieVertexIsNonManifold) {
  write_text(scratch("bowtie.obj"), "v 0 0 0\nv 1 0 0\nv 1 1 0\nv -1 0 0\nv -1 -1 0\nf 1 2 3\nf 1 4 5\n");
  auto r = load_mesh(scratch("bowtie.obj").string());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->report.non_manifold_vertices, 1u);
  EXPECT_EQ(r->report.non_manifold_edges, 0u);
}

TEST(MeshIo, RepairWeldsDropsAndOrients) {
  // Two triangles of a square with duplicated corner vertices, the second flipped; plus a degenerate face,
  // a duplicate face, and a NaN vertex with a face on it.
  const double nan = std::nan("");
  TriangleSoup soup{{{0, 0, 0},
                     {1, 0, 0},
                     {1, 1, 0},  // 0 1 2
                     {0, 0, 0},
                     {1, 1, 0},
                     {0, 1, 0},  // 3 4 5 (3, 4 duplicate 0, 2)
                     {2, 0, 0},
                     {nan, 0, 0}},  // 6 7
                    {{0, 1, 2}, {3, 5, 4}, {0, 1, 6}, {0, 1, 2}, {1, 6, 7}}};
  auto plain = build_mesh(soup, {}, "dirty");
  ASSERT_FALSE(plain.has_value());  // NaN without repair is an error
  EXPECT_NE(plain.error().find("--repair"), std::string::npos);
  auto r = build_mesh(soup, {.repair = true, .weld_tolerance_mm = 1e-9}, "dirty");
  ASSERT_TRUE(r.has_value()) << r.error();
  const auto& rep = r->report;
  EXPECT_EQ(rep.duplicate_vertices, 2u);
  EXPECT_EQ(rep.degenerate_faces, 2u);  // collinear (0,1,6) and the face on the NaN vertex
  EXPECT_EQ(rep.duplicate_faces, 1u);
  EXPECT_EQ(rep.nonfinite_vertices, 1u);
  // The duplicate face repeats edges (1,2), (2,0) in the same direction; (0,1,6) and (1,6,7) both run 1->6.
  EXPECT_EQ(rep.inconsistent_edges, 3u);
  EXPECT_EQ(rep.faces, 2u);
  EXPECT_EQ(rep.components, 1u);
  EXPECT_EQ(rep.boundary_loops, 1u);
  EXPECT_EQ(rep.faces_on_duplicated_vertices, 0u);
  EXPECT_GE(rep.repairs.size(), 4u) << rep.to_text();
  // Both faces now point the same way.
  auto n0 = r->mesh.normal(PanelMesh::FaceHandle(0)), n1 = r->mesh.normal(PanelMesh::FaceHandle(1));
  EXPECT_GT(OpenMesh::dot(n0, n1), 0.99);
}

TEST(MeshIo, InconsistentOrientationIsReportedAndKept) {
  TriangleSoup soup{{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}},
                    {
                        {0, 1, 2},
                        {0, 2, 3},
                    }};
  soup.triangles[1] = {0, 3, 2};  // flipped: shares edge (0,2) in the same direction
  auto r = build_mesh(soup);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->report.inconsistent_edges, 1u);
  EXPECT_EQ(r->report.faces, 2u);  // both kept, the second on duplicated vertices
  EXPECT_EQ(r->report.faces_on_duplicated_vertices, 1u);
  auto fixed = build_mesh(soup, {.repair = true});
  ASSERT_TRUE(fixed.has_value());
  EXPECT_EQ(fixed->report.components, 1u);
  EXPECT_EQ(fixed->report.faces_on_duplicated_vertices, 0u);
}

TEST(MeshIo, FailedSaveLeavesTheOldFile) {
  const PanelMesh m = small_panel();
  const fs::path p = scratch("keep.ply");
  write_text(p, "previous contents");
  auto bad = save_mesh(m, (scratch("no_such_dir") / "x.ply").string());
  EXPECT_FALSE(bad.has_value());
  auto bad_ext = save_mesh(m, scratch("keep.xyz").string());
  EXPECT_FALSE(bad_ext.has_value());
  std::ifstream in(p);
  std::string s((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(s, "previous contents");
}

// OFF and OBJ are written to the bit (OpenMesh's writers pass positions through single precision: a point at
// 500 mm moved by up to 3e-5 mm); a repaired copy saved that way reads back as the mesh that was repaired.
TEST(MeshIo, OffAndObjSaveEveryPositionToTheBit) {
  PanelMesh m = small_panel();
  int k = 0;
  for (auto v : m.vertices()) {  // coordinates no float holds: thirds, a tenth of a micrometre, 500 mm out
    const auto p = m.point(v);
    m.set_point(v, {p[0] / 3.0 + 500.0, p[1] + 1e-7 * ++k, p[2] - 1.0 / 7.0});
  }
  for (const char* ext : {".off", ".obj"}) {
    SCOPED_TRACE(ext);
    const fs::path path = scratch(std::string("exact") + ext);
    ASSERT_TRUE(save_mesh(m, path.string()));
    auto back = load_mesh(path.string());
    ASSERT_TRUE(back) << back.error();
    ASSERT_EQ(back->mesh.n_vertices(), m.n_vertices());
    ASSERT_EQ(back->mesh.n_faces(), m.n_faces());
    for (auto v : m.vertices()) EXPECT_EQ(back->mesh.point(v), m.point(v)) << v.idx();
    for (auto f : m.faces()) {
      std::vector<int> a, b;
      for (auto v : m.fv_range(f)) a.push_back(v.idx());
      for (auto v : back->mesh.fv_range(PanelMesh::FaceHandle(f.idx()))) b.push_back(v.idx());
      EXPECT_EQ(a, b) << f.idx();
    }
  }
}

// Units: a file in metres (or cm, inches) read with its unit is the same mesh in mm; a size implausible for a panel
// part in the declared unit gets one warning line naming the size and the likely unit.
TEST(MeshIo, UnitsScaleToMillimetresAndImplausibleSizesWarn) {
  EXPECT_EQ(parse_mesh_unit("m").value(), MeshUnit::m);
  EXPECT_EQ(parse_mesh_unit("in").value(), MeshUnit::in);
  const auto bad = parse_mesh_unit("furlong");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("furlong"), std::string::npos);
  EXPECT_NE(bad.error().find("mm, cm, m or in"), std::string::npos);

  // A 1.2 x 0.5 x 0.3 box in metres, written in full precision.
  const fs::path p = fs::path(tapeline::test::kOutputDir) / "mesh_io" / "box_in_metres.off";
  fs::create_directories(p.parent_path());
  {
    std::ofstream out(p);
    out << "OFF\n8 12 0\n";
    for (int i = 0; i < 8; ++i)
      out << (i & 1 ? 1.2 : 0.0) << ' ' << (i & 2 ? 0.5 : 0.0) << ' ' << (i & 4 ? 0.3 : 0.0) << '\n';
    const int q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& f : q)
      out << "3 " << f[0] << ' ' << f[1] << ' ' << f[2] << "\n3 " << f[0] << ' ' << f[2] << ' ' << f[3] << '\n';
  }
  const auto as_mm = load_mesh(p.string());
  ASSERT_TRUE(as_mm) << as_mm.error();
  ASSERT_FALSE(as_mm->report.warnings.empty());
  const std::string& w = as_mm->report.warnings.front();
  EXPECT_NE(w.find("1.334 mm across"), std::string::npos) << w;  // the diagonal, sqrt(1.2² + 0.5² + 0.3²)
  EXPECT_NE(w.find("--units m"), std::string::npos) << w;

  const auto as_m = load_mesh(p.string(), {.unit = MeshUnit::m});
  ASSERT_TRUE(as_m) << as_m.error();
  for (const auto& x : as_m->report.warnings) EXPECT_EQ(x.find("across"), std::string::npos) << x;
  EXPECT_EQ(as_m->report.unit, MeshUnit::m);
  EXPECT_DOUBLE_EQ(as_m->report.bounds.max.x, 1200.0);
  EXPECT_DOUBLE_EQ(as_m->report.bounds.max.y, 500.0);
  EXPECT_DOUBLE_EQ(as_m->report.bounds.max.z, 300.0);

  EXPECT_TRUE(implausible_size_warning(300.0, MeshUnit::mm).empty());
  // 12 km of "mm": no unit makes it plausible except reading the numbers as smaller units; none here is.
  EXPECT_NE(implausible_size_warning(1.2e7, MeshUnit::mm).find("in any of"), std::string::npos);
  // A 300 mm part exported in inches and read as mm: 11.8 "mm".
  EXPECT_NE(implausible_size_warning(11.8, MeshUnit::mm).find("--units in"), std::string::npos);
}

// OFF files from elsewhere (off_reader.hpp): every OFF mesh of CGAL's data set loads, with the counts its header
// declares. (OpenMesh's reader, used before, knows no '#' comments: 7 of them failed and 2 loaded without faces.)
TEST(MeshIo, EveryCgalOffMeshLoadsWithTheCountsItsHeaderDeclares) {
  ASSERT_TRUE(fs::is_directory(tapeline::test::kCgalMeshes)) << "install libcgal-demo (scripts/install-deps.sh)";
#ifdef TAPELINE_SANITIZED
  constexpr uintmax_t kMaxBytes = 300'000;  // the same reader on the smaller files; the big ones only add time
#else
  constexpr uintmax_t kMaxBytes = UINTMAX_MAX;
#endif
  size_t files = 0, with_comments = 0;
  for (const auto& entry : fs::directory_iterator(tapeline::test::kCgalMeshes)) {
    if (entry.path().extension() != ".off" || entry.file_size() > kMaxBytes) continue;
    ++files;
    // The header's counts, read here independently: the first line that is not blank or a comment is the magic
    // (its counts may follow on it), else the next such line holds them.
    std::ifstream in(entry.path());
    std::vector<std::string> words;
    bool comment = false;
    for (std::string line; words.size() < 3 && std::getline(in, line);) {
      const auto hash = line.find('#');
      comment |= hash != std::string::npos;
      std::istringstream ls(line.substr(0, hash));
      for (std::string w; ls >> w;) words.push_back(w);
    }
    with_comments += comment;
    ASSERT_GE(words.size(), 3u) << entry.path();
    const size_t nv = std::stoul(words[1]), nf = std::stoul(words[2]);
    auto r = load_mesh(entry.path().string());
    ASSERT_TRUE(r.has_value()) << r.error();
    EXPECT_EQ(r->report.file_vertices, nv) << entry.path();
    EXPECT_EQ(r->report.file_faces, nf) << entry.path();
    EXPECT_GT(r->report.faces, 0u) << entry.path();
  }
  EXPECT_GE(files, 20u) << "CGAL's data set should have more OFF meshes than this";
  EXPECT_GE(with_comments, 1u) << "the set should include files with comments (sphere966.off, prim.off)";
}

// A plain OFF face line may carry a colour after its corners; the next face keeps its own line. (OpenMesh read
// plain OFF faces as one token stream: the colour became the next face; the fuzzer turned that into 1.2 GB.)
TEST(MeshIo, OffValuesAfterAFacesCornersStayOnItsLine) {
  const std::string square = "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n";
  write_text(scratch("face_colour.off"), square + "3 0 1 2 255 0 0\n3 0 2 3 0.5 0.5 0.5 1\n");
  auto r = load_mesh(scratch("face_colour.off").string());
  ASSERT_TRUE(r.has_value()) << r.error();
  ASSERT_EQ(r->mesh.n_faces(), 2u);
  EXPECT_EQ(r->report.missing_vertex_faces, 0u);
  const auto second = corners(r->mesh, PanelMesh::FaceHandle(1));
  EXPECT_EQ(second[0], glm::dvec3(0, 0, 0));
  EXPECT_EQ(second[1], glm::dvec3(1, 1, 0));
  EXPECT_EQ(second[2], glm::dvec3(0, 1, 0));
  // The fuzzer's file: a face line with three values after its corners, one of them 07777777777.
  write_text(scratch("fuzz_colour.off"), square + "3 1 2 0 07777777777 1 3\n3 0 2 3\n");
  auto f = load_mesh(scratch("fuzz_colour.off").string());
  ASSERT_TRUE(f.has_value()) << f.error();
  EXPECT_EQ(f->mesh.n_faces(), 2u);
  // More values than any colour has: refused, naming the line.
  write_text(scratch("face_extra.off"), square + "3 0 1 2\n3 0 2 3 1 2 3 4 5\n");
  auto e = load_mesh(scratch("face_extra.off").string());
  ASSERT_FALSE(e.has_value());
  EXPECT_NE(e.error().find("line 8"), std::string::npos) << e.error();
  EXPECT_NE(e.error().find("not a colour"), std::string::npos) << e.error();
}

// Comments anywhere, counts on the magic line, positions in double precision; binary OFF and 4D vertices refused
// with the reason.
TEST(MeshIo, OffCommentsPrecisionAndUnsupportedVariants) {
  write_text(scratch("commented.off"),
             "# written by hand\nNOFF 3 1 3  # counts here\n\n# vertices: x y z nx ny nz\n"
             "0.1234567890123 0 0 0 0 1\n1 0 0 0 0 1 # a comment after a vertex\n0 1 0 0 0 1\n# faces\n3 0 1 2\n");
  auto r = load_mesh(scratch("commented.off").string());
  ASSERT_TRUE(r.has_value()) << r.error();
  EXPECT_EQ(r->report.file_vertices, 3u);
  ASSERT_EQ(r->mesh.n_faces(), 1u);
  EXPECT_EQ(corners(r->mesh, PanelMesh::FaceHandle(0))[0].x, 0.1234567890123);  // not its float, 0.12345679
  auto expect_off_error = [](const std::string& name, const std::string& text, const std::string& needle) {
    write_text(scratch(name), text);
    auto e = load_mesh(scratch(name).string());
    ASSERT_FALSE(e.has_value()) << name;
    EXPECT_NE(e.error().find(needle), std::string::npos) << e.error();
  };
  expect_off_error("binary.off", "OFF BINARY\n\x00\x00\x00\x03", "binary OFF is not supported");
  expect_off_error("four.off", "4OFF\n3 1 0\n0 0 0 1\n1 0 0 1\n0 1 0 1\n3 0 1 2\n", "vertices must be x y z");
  expect_off_error("short.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "ends after 1 of 2 faces");
  expect_off_error("big.off", "OFF\n3 1 0\n0 0 0\n1e39 0 0\n0 1 0\n3 0 1 2\n", "line 4");
  expect_off_error("counts.off", "OFF\n3 x 0\n", "line 2: OFF counts");
}
