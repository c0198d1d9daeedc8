// The viewer's data: base64 against RFC 4648's vectors, the .splat layout decoded back, vertex
// clustering's invariants, and a viewer of two real episodes checked against their files.

#include "occamview/experiment/viewer_export.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>

#include "occamview/core/error.h"
#include "occamview/core/pose.h"
#include "occamview/episode/episode.h"
#include "occamview/experiment/step_figure.h"
#include "occamview/scene/primitives.h"
#include "occamview/scene/scene_io.h"
#include "test_utils.h"

namespace occamview {
namespace {

namespace fs = std::filesystem;
using test::slurp;

std::string decodeBase64(const std::string& s) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : 63;
  };
  std::string out;
  for (std::size_t i = 0; i + 3 < s.size(); i += 4) {
    const int v = (val(s[i]) << 18) | (val(s[i + 1]) << 12) | ((s[i + 2] == '=' ? 0 : val(s[i + 2])) << 6) |
                  (s[i + 3] == '=' ? 0 : val(s[i + 3]));
    out += static_cast<char>((v >> 16) & 255);
    if (s[i + 2] != '=') out += static_cast<char>((v >> 8) & 255);
    if (s[i + 3] != '=') out += static_cast<char>(v & 255);
  }
  return out;
}

TEST(ViewerExport, Base64MatchesRfc4648AndRoundTripsRandomBytes) {
  const std::pair<const char*, const char*> vectors[] = {{"", ""},
                                                         {"f", "Zg=="},
                                                         {"fo", "Zm8="},
                                                         {"foo", "Zm9v"},
                                                         {"foob", "Zm9vYg=="},
                                                         {"fooba", "Zm9vYmE="},
                                                         {"foobar", "Zm9vYmFy"}};
  for (const auto& [in, out] : vectors) EXPECT_EQ(base64Encode(in), out) << in;
  std::mt19937 rng(7);
  for (int n = 0; n < 40; ++n) {
    std::string b(static_cast<std::size_t>(n * 7 + n % 3), '\0');
    for (auto& c : b) c = static_cast<char>(rng() & 255);
    EXPECT_EQ(decodeBase64(base64Encode(b)), b) << n;
  }
}

template <typename T>
T at(const std::string& b, std::size_t off) {
  T v;
  std::memcpy(&v, b.data() + off, sizeof(T));
  return v;
}

TEST(ViewerExport, SplatBytesDecodeToTheMap) {
  GaussianMap iso;
  iso.add(Vec3f(1.f, -2.f, 3.5f), std::log(0.02f), 0.0f, Vec3f(1.f, 0.5f, 0.f));
  iso.add(Vec3f(0.f, 0.f, 0.f), std::log(0.1f), 3.0f, Vec3f(0.2f, 1.4f, -0.3f));  // colours outside [0, 1] clamp
  const std::string b = splatBytes(iso);
  ASSERT_EQ(b.size(), 64u);
  EXPECT_EQ(at<float>(b, 0), 1.f);
  EXPECT_EQ(at<float>(b, 4), -2.f);
  EXPECT_EQ(at<float>(b, 8), 3.5f);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(at<float>(b, 12 + 4 * static_cast<std::size_t>(a)), 0.02f, 1e-7f);
  EXPECT_EQ(static_cast<unsigned char>(b[24]), 255);
  EXPECT_EQ(static_cast<unsigned char>(b[25]), 128);  // 127.5 rounds half away from zero
  EXPECT_EQ(static_cast<unsigned char>(b[26]), 0);
  EXPECT_EQ(static_cast<unsigned char>(b[27]), 128);  // sigmoid(0) = ½
  EXPECT_EQ(static_cast<unsigned char>(b[28]), 255);  // w = 1 → 1·128 + 128 clamps to 255
  for (int a = 1; a < 4; ++a) EXPECT_EQ(static_cast<unsigned char>(b[28 + static_cast<std::size_t>(a)]), 128);
  EXPECT_EQ(static_cast<unsigned char>(b[32 + 24]), 51);
  EXPECT_EQ(static_cast<unsigned char>(b[32 + 25]), 255);
  EXPECT_EQ(static_cast<unsigned char>(b[32 + 26]), 0);
  EXPECT_EQ(static_cast<unsigned char>(b[32 + 27]), std::lround(255.0 / (1.0 + std::exp(-3.0))));
  // Anisotropic: three scales and the rotation normalised before quantisation.
  GaussianMap an(true);
  an.add(Vec3f(0.f, 0.f, 0.f), 0.f, 0.f, Vec3f(0.f, 0.f, 0.f));
  an.log_scales = {std::log(0.5f), std::log(1.f), std::log(2.f)};
  an.rotations = {0.f, 0.f, 0.f, 2.f};  // (w, x, y, z) = (0, 0, 0, 2): 180° about z
  const std::string c = splatBytes(an);
  EXPECT_NEAR(at<float>(c, 12), 0.5f, 1e-6f);
  EXPECT_NEAR(at<float>(c, 16), 1.f, 1e-6f);
  EXPECT_NEAR(at<float>(c, 20), 2.f, 1e-6f);
  EXPECT_EQ(static_cast<unsigned char>(c[28]), 128);
  EXPECT_EQ(static_cast<unsigned char>(c[31]), 255);
}

Mesh finePlane(int n) {
  Mesh m;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const float s = 1.f / static_cast<float>(n);
      const Vec3f a(i * s, j * s, 0.f), b((i + 1) * s, j * s, 0.f), c((i + 1) * s, (j + 1) * s, 0.f), d(i * s, (j + 1) * s, 0.f);
      m.addQuad(a, b, c, d, Rgb8{{200, 10, 10}}, 3);
    }
  return m;
}

TEST(ViewerExport, VertexClusteringMergesCellsAndKeepsTheShape) {
  const Mesh m = finePlane(60);
  // Cells finer than the vertex spacing: shared corners merge (they are duplicated per quad), no
  // triangle is lost and the area is the same.
  const Mesh same = simplifyByClustering(m, 0.001);
  EXPECT_EQ(same.numTriangles(), m.numTriangles());
  EXPECT_EQ(same.numVertices(), 61u * 61u);
  EXPECT_NEAR(same.area(), m.area(), 1e-4);
  // 10 cm cells: far fewer triangles, none degenerate, the area and bounds within a cell.
  const Mesh coarse = simplifyByClustering(m, 0.1);
  EXPECT_LT(coarse.numTriangles(), m.numTriangles() / 10);
  EXPECT_GT(coarse.numTriangles(), 0u);
  for (auto d : coarse.degenerateTriangles()) EXPECT_EQ(d, 0);
  EXPECT_NEAR(coarse.area(), 1.0, 0.25);
  EXPECT_LT((coarse.bounds().min - m.bounds().min).cwiseAbs().maxCoeff(), 0.1f);
  EXPECT_LT((coarse.bounds().max - m.bounds().max).cwiseAbs().maxCoeff(), 0.1f);
  for (const auto& c : coarse.vertex_colors) EXPECT_EQ(c, (Rgb8{{200, 10, 10}}));
  for (auto i : coarse.face_instance) EXPECT_EQ(i, 3);
  EXPECT_THROW(simplifyByClustering(m, 0.0), ConfigError);
}

// Two short episodes of the box room (geometric, OccamView with the oracle) and their viewer.
// The episodes are run once for the suite.
struct ViewerFixture : ::testing::Test {
  static inline std::unique_ptr<test::TempDir> shared;
  const test::TempDir& dir = *shared;
  std::string bundle = shared->str("bundle.js");
  static void SetUpTestSuite() {
    shared = std::make_unique<test::TempDir>();
    const test::TempDir& dir = *shared;
    Scene s = makeBoxRoom(BoxRoomConfig{Vec3f(5.f, 4.f, 2.5f), true, Vec3f(3.f, 1.5f, 0.f), 0.6f});
    s.start_T_W_C = lookAt(Vec3f(1.0f, 1.0f, 1.4f), (Vec3f(3.3f, 1.8f, 0.3f) - Vec3f(1.0f, 1.0f, 1.4f)).normalized());
    writeSceneDir(s, dir.str("box"));
    for (const char* method : {"geometric", "occamview"}) {
      EpisodeConfig c;
      c.method = method;
      c.budgets = {6, 12};
      c.eval.gt_density_per_m2 = 0;
      c.eval.gt_points = 4000;
      c.eval.render_views = 1;
      c.detection_every = 2;
      Episode(readSceneDir(dir.str("box")), c, dir.str(method), dir.str("box")).run();
    }
    std::ofstream(dir.str("bundle.js")) << "/* a stand-in for the bundled viewer */\n";
  }
  static void TearDownTestSuite() { shared.reset(); }
  nlohmann::json pageData(const std::string& viewer) const {
    std::string js = slurp(fs::path(viewer) / "data" / "viewer_data.js");
    const std::string prefix = "window.OCCAMVIEW_VIEWER = ";
    EXPECT_EQ(js.rfind(prefix, 0), 0u);
    js = js.substr(prefix.size());
    while (!js.empty() && (js.back() == '\n' || js.back() == ';')) js.pop_back();
    return nlohmann::json::parse(js);
  }
};

std::vector<nlohmann::json> lines(const std::string& path) {
  std::vector<nlohmann::json> out;
  std::ifstream in(path);
  std::string l;
  while (std::getline(in, l))
    if (!l.empty()) out.push_back(nlohmann::json::parse(l));
  return out;
}

// One test (one process, one pair of episodes): planning_scene.jsonl against the planning log, then
// the viewer of the two runs.
TEST_F(ViewerFixture, PlanningSceneAgreesWithTheLogAndTheViewerHoldsTheRuns) {
  {
    const auto plan = lines(dir.str("occamview/planning.jsonl"));
    const auto scene = lines(dir.str("occamview/planning_scene.jsonl"));
    ASSERT_FALSE(scene.empty());
    int planned = 0;
    std::size_t any_voxels = 0;
    for (const auto& p : plan) planned += p["status"] == "planned";
    EXPECT_EQ(static_cast<int>(scene.size()), planned);
    for (const auto& s : scene) {
      const auto& p = plan.at(s["step"].get<std::size_t>());
      EXPECT_EQ(p["frame"], s["frame"]);
      const auto& cands = s["candidates"];
      const std::size_t chosen = s["chosen"].get<std::size_t>(), geo = s["geometric_choice"].get<std::size_t>();
      ASSERT_LT(chosen, cands.size());
      EXPECT_EQ(cands[chosen]["key"], p["chosen"]["key"]);
      EXPECT_EQ(cands[geo]["key"], p["geometric_choice_key"]);
      for (const auto& f : s["floor"]) EXPECT_LT(f.get<std::size_t>(), cands.size());
      std::size_t voxels = 0;
      for (const auto& x : s["proxies"]) voxels += x["voxels"].size();
      any_voxels += voxels;
      EXPECT_EQ(static_cast<double>(voxels), p["selection"]["proxy_voxels"].get<double>()) << s["step"];
      EXPECT_EQ(s["objects"].size(), p["selection"]["objects_used"].get<std::size_t>());
      // The occupancy layer covers the grid's x·y cells once, in valid states, at the chosen
      // height.
      std::size_t cells = 0;
      for (const auto& r : s["slice"]["states_rle"]) {
        EXPECT_GE(r[0].get<int>(), 0);
        EXPECT_LE(r[0].get<int>(), 3);
        cells += r[1].get<std::size_t>();
      }
      EXPECT_EQ(cells, s["grid"]["dims"][0].get<std::size_t>() * s["grid"]["dims"][1].get<std::size_t>());
      const Pose T = parsePoseTum(cands[chosen]["pose_tum"].get<std::string>(), "test");
      EXPECT_NEAR(s["slice"]["z_m"].get<double>(), T.translation().z(), s["grid"]["voxel_size"].get<double>());
      // Its top-down figure is drawn.
      stepFigure(s, 90.0, "test", dir.str("fig_" + std::to_string(s["step"].get<int>())), "test");
      EXPECT_GT(fs::file_size(dir.str("fig_" + std::to_string(s["step"].get<int>()) + ".png")), 2000u);
    }
    EXPECT_GT(any_voxels, 0u) << "the oracle saw the cube: some step has proxies";
  }
  {
    ViewerOptions o;
    o.bundle_path = bundle;
    const ViewerSummary s = writeViewer({dir.str("geometric"), dir.str("occamview")}, dir.str("view"), o);
    EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
    EXPECT_TRUE(fs::exists(dir.str("view/index.html")));
    EXPECT_EQ(slurp(dir.str("view/viewer.js")), slurp(bundle));
    const nlohmann::json page = pageData(dir.str("view"));
    ASSERT_EQ(page["runs"].size(), 2u);
    EXPECT_EQ(page["scenes"].size(), 1u) << "both runs share one scene record";
    EXPECT_GT(page["scenes"][0]["mesh"]["triangles"].get<int>(), 0);
    for (int r = 0; r < 2; ++r) {
      const std::string run = r == 0 ? "geometric" : "occamview";
      const auto& jr = page["runs"][r];
      EXPECT_EQ(jr["method"], run);
      EXPECT_EQ(jr["trajectory"].size(), 7u * 12u);
      const auto plan = lines(dir.str(run + "/planning.jsonl"));
      ASSERT_EQ(jr["steps"].size(), plan.size());
      for (std::size_t k = 0; k < plan.size(); ++k) {
        EXPECT_EQ(jr["steps"][k]["pool_size"], plan[k]["pool_size"]);
        EXPECT_EQ(jr["steps"][k]["frame"], plan[k]["frame"]);
        if (plan[k].contains("chosen")) {
          EXPECT_EQ(jr["steps"][k]["chosen_key"], plan[k]["chosen"]["key"]);
        }
      }
      // Each step's proxies script holds as many voxels as planning_scene.jsonl lists for it.
      for (const auto& sl : lines(dir.str(run + "/planning_scene.jsonl"))) {
        std::size_t voxels = 0;
        for (const auto& x : sl["proxies"]) voxels += x["voxels"].size();
        const auto& st = jr["steps"][sl["step"].get<std::size_t>()];
        ASSERT_EQ(st.contains("proxies"), voxels > 0) << run << " step " << sl["step"];
        if (voxels == 0) continue;
        EXPECT_EQ(st["proxies"]["count"].get<std::size_t>(), voxels);
        const std::string js = slurp(dir.str("view/" + st["proxies"]["file"].get<std::string>()));
        const auto q = js.find("\"coords\":\"") + 10;
        EXPECT_EQ(decodeBase64(js.substr(q, js.find('"', q) - q)).size(), 6 * voxels);
      }
      const nlohmann::json metrics = nlohmann::json::parse(slurp(dir.str(run + "/metrics.json")));
      ASSERT_EQ(jr["budgets"].size(), 2u);
      for (std::size_t b = 0; b < 2; ++b) {
        const auto& jb = jr["budgets"][b];
        EXPECT_EQ(jb["completion_ratio_pct"], metrics["budgets"][b]["all"]["completion_ratio_pct"]);
        // The map script holds the map in the 32-byte layout: its size gives the Gaussian count.
        const std::string js = slurp(dir.str("view/" + jb["map"].get<std::string>()));
        const auto q1 = js.find("= \"") + 3, q2 = js.rfind('"');
        EXPECT_EQ(decodeBase64(js.substr(q1, q2 - q1)).size(), 32u * metrics["budgets"][b]["gaussians"].get<std::size_t>());
        EXPECT_EQ(jb["splats"], metrics["budgets"][b]["gaussians"]);
      }
    }
    // Written again over itself: replaced. Over a directory of other files: refused, left as it
    // was.
    EXPECT_NO_THROW(writeViewer({dir.str("occamview")}, dir.str("view"), o));
    EXPECT_EQ(pageData(dir.str("view"))["runs"].size(), 1u);
    fs::create_directories(dir.str("mine"));
    std::ofstream(dir.str("mine/notes.txt")) << "keep me";
    EXPECT_THROW(writeViewer({dir.str("occamview")}, dir.str("mine"), o), ConfigError);
    EXPECT_EQ(slurp(dir.str("mine/notes.txt")), "keep me");
    EXPECT_FALSE(fs::exists(dir.str("mine/index.html")));
    // Bad input names what is wrong and leaves nothing behind.
    EXPECT_THROW(writeViewer({dir.str("box")}, dir.str("v2"), o),
                 FormatError);  // a scene, not a run
    EXPECT_FALSE(fs::exists(dir.str("v2")));
    ViewerOptions nob = o;
    nob.bundle_path = dir.str("missing.js");
    EXPECT_THROW(writeViewer({dir.str("occamview")}, dir.str("v3"), nob), ConfigError);
  }
}

}  // namespace
}  // namespace occamview
