#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "occamview/core/error.h"
#include "occamview/scene/dataset_loaders.h"

#ifndef OCCAMVIEW_DATA_DIR
#define OCCAMVIEW_DATA_DIR ".data"
#endif

namespace occamview {

namespace {

void addNode(const aiScene* sc, const aiNode* node, const aiMatrix4x4& parent, Mesh& out) {
  const aiMatrix4x4 T = parent * node->mTransformation;
  for (unsigned k = 0; k < node->mNumMeshes; ++k) {
    const aiMesh* am = sc->mMeshes[node->mMeshes[k]];
    if (!(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    Rgb8 mat_color{200, 200, 200};
    if (am->mMaterialIndex < sc->mNumMaterials) {
      aiColor4D c;
      if (sc->mMaterials[am->mMaterialIndex]->Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS) {
        mat_color = {static_cast<std::uint8_t>(std::clamp(c.r, 0.f, 1.f) * 255.f),
                     static_cast<std::uint8_t>(std::clamp(c.g, 0.f, 1.f) * 255.f),
                     static_cast<std::uint8_t>(std::clamp(c.b, 0.f, 1.f) * 255.f)};
      }
    }
    const auto base = static_cast<std::uint32_t>(out.positions_W.size());
    const bool vc = am->HasVertexColors(0);
    for (unsigned i = 0; i < am->mNumVertices; ++i) {
      const aiVector3D p = T * am->mVertices[i];
      out.positions_W.emplace_back(p.x, p.y, p.z);
      if (vc) {
        const aiColor4D& c = am->mColors[0][i];
        out.vertex_colors.push_back({static_cast<std::uint8_t>(std::clamp(c.r, 0.f, 1.f) * 255.f),
                                     static_cast<std::uint8_t>(std::clamp(c.g, 0.f, 1.f) * 255.f),
                                     static_cast<std::uint8_t>(std::clamp(c.b, 0.f, 1.f) * 255.f)});
      } else {
        out.vertex_colors.push_back(mat_color);
      }
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& face = am->mFaces[f];
      if (face.mNumIndices != 3) continue;
      out.triangles.push_back({base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]});
      out.face_colors.push_back(vc ? out.vertex_colors[base + face.mIndices[0]] : mat_color);
      out.face_instance.push_back(0);
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) addNode(sc, node->mChildren[c], T, out);
}

}  // namespace

Mesh loadMeshFile(const std::string& path) {
  if (!std::filesystem::exists(path)) throw IoError("mesh file " + path + " does not exist");
  Assimp::Importer importer;
  const aiScene* sc = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (!sc || !sc->mRootNode || (sc->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
    throw FormatError("cannot read mesh " + path + ": " + importer.GetErrorString());
  }
  Mesh m;
  addNode(sc, sc->mRootNode, aiMatrix4x4(), m);
  if (m.numTriangles() == 0) throw FormatError("mesh " + path + " has no triangles");
  bool any_color = false;
  for (const auto& c : m.vertex_colors) any_color |= (c != Rgb8{200, 200, 200});
  if (!any_color) m.vertex_colors.clear();
  m.validate(path);
  return m;
}

Scene sceneFromMesh(Mesh mesh, const std::string& name, const std::string& source) {
  Scene s;
  s.name = name;
  s.addLabelledMesh(std::move(mesh), "unlabeled", true, name);
  s.bounds_W = s.mesh.bounds();
  s.start_T_W_C = defaultStartPose(s);
  s.source = source;
  s.licence = "as the source mesh";
  s.validate(source);
  return s;
}

std::int32_t placeProp(Scene& scene, Mesh prop, const PropPlacement& pl) {
  if (!(pl.size_m > 0.f)) throw ConfigError("prop size_m " + std::to_string(pl.size_m) + " must be positive");
  Eigen::Affine3f T = Eigen::Affine3f::Identity();
  if (pl.y_up) T.linear() = Eigen::AngleAxisf(static_cast<float>(M_PI / 2), Vec3f::UnitX()).toRotationMatrix();
  prop.transform(T);
  const Aabb b = prop.bounds();
  const float s = pl.size_m / std::max(1e-9f, b.size().maxCoeff());
  Eigen::Affine3f P = Eigen::Affine3f::Identity();
  P.translate(pl.base_center_W);
  P.rotate(Eigen::AngleAxisf(pl.yaw_rad, Vec3f::UnitZ()));
  P.scale(s);
  P.translate(-Vec3f(b.center().x(), b.center().y(), b.min.z()));
  prop.transform(P);
  if (prop.vertex_colors.empty()) {
    std::fill(prop.face_colors.begin(), prop.face_colors.end(), pl.color);
  }
  // Mesh::append keeps vertex colours only if both meshes have them: make the prop match.
  if (prop.vertex_colors.empty() && !scene.mesh.vertex_colors.empty()) {
    prop.vertex_colors.assign(prop.numVertices(), pl.color);
  }
  if (!prop.vertex_colors.empty() && scene.mesh.vertex_colors.empty() && scene.mesh.numVertices() > 0) {
    prop.vertex_colors.clear();
  }
  return scene.addLabelledMesh(std::move(prop), pl.class_name, isStructuralClass(pl.class_name),
                               pl.class_name);
}

std::string cgalPropPath(const std::string& name) {
  std::string dir = OCCAMVIEW_DATA_DIR;
  if (const char* env = std::getenv("OCCAMVIEW_DATA_DIR"); env && *env) dir = env;
  dir += "/cgal-meshes/";
  static const std::pair<const char*, const char*> kProps[] = {
      {"bunny", "bunny00.off"}, {"armadillo", "armadillo.off"},
      {"dragon", "ChineseDragon-10kv.off"}, {"elephant", "elephant.off"}};
  for (const auto& [n, f] : kProps) {
    if (name == n) {
      const std::string p = dir + f;
      if (!std::filesystem::exists(p)) {
        throw IoError("prop '" + name + "': " + p + " is missing (run scripts/setup)");
      }
      return p;
    }
  }
  throw NotFoundError("unknown prop '" + name + "' (known: bunny, armadillo, dragon, elephant)");
}

}  // namespace occamview
