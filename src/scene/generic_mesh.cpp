#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "occamview/core/angles.h"
#include "occamview/core/error.h"
#include "occamview/core/ply_io.h"
#include "occamview/scene/dataset_loaders.h"
#include "occamview/scene/scene_io.h"

#ifndef OCCAMVIEW_DATA_DIR
#define OCCAMVIEW_DATA_DIR ".data"
#endif

namespace occamview {

namespace {

namespace fs = std::filesystem;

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
      for (unsigned c = 0; c < 3; ++c) {
        if (face.mIndices[c] >= am->mNumVertices) {
          throw FormatError("face " + std::to_string(f) + " of mesh " + std::to_string(node->mMeshes[0]) + " has vertex index " +
                            std::to_string(face.mIndices[c]) + " >= vertex count " + std::to_string(am->mNumVertices));
        }
      }
      out.triangles.push_back({base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]});
      out.face_colors.push_back(vc ? out.vertex_colors[base + face.mIndices[0]] : mat_color);
      out.face_instance.push_back(0);
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) addNode(sc, node->mChildren[c], T, out);
}

/// assimp in this process. Its errors are exceptions; a crash or a hang would take the caller with
/// it, so loadMeshFile runs this in a child process.
Mesh importWithAssimp(const std::string& path) {
  Assimp::Importer importer;
  const aiScene* sc = importer.ReadFile(
      path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_SortByPType | aiProcess_ValidateDataStructure);
  if (!sc || !sc->mRootNode || (sc->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
    throw FormatError("cannot read mesh " + path + ": " + importer.GetErrorString());
  }
  Mesh m;
  try {
    addNode(sc, sc->mRootNode, aiMatrix4x4(), m);
  } catch (const FormatError& e) {
    throw FormatError(path + ": " + e.what());
  }
  if (m.numTriangles() == 0) throw FormatError("mesh " + path + " has no triangles");
  for (std::size_t i = 0; i < m.positions_W.size(); ++i) {
    if (!m.positions_W[i].allFinite()) {
      std::ostringstream v;
      v << m.positions_W[i].transpose();
      throw FormatError(path + ": vertex " + std::to_string(i) + " is not finite (" + v.str() + ")");
    }
  }
  bool any_color = false;
  for (const auto& c : m.vertex_colors) any_color |= (c != Rgb8{200, 200, 200});
  if (!any_color) m.vertex_colors.clear();
  return m;
}

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

/// The child's address-space limit: `share` of the physical memory.
rlim_t childMemoryLimit(double share) {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return RLIM_INFINITY;
  return static_cast<rlim_t>(share * static_cast<double>(pages) * static_cast<double>(page));
}

std::string gigabytes(double bytes) {
  std::ostringstream s;
  s.precision(3);
  s << bytes / double(1 << 30) << " GB";
  return s.str();
}

/// importWithAssimp in a forked child that hands the mesh back as a native PLY: a crash (a
/// segfault, an assertion's abort) or a hang of the third-party importer becomes a FormatError
/// naming the file, and the import is stopped after `timeout_s`. The child's address space is
/// limited to `memory_share` of the physical memory, so a file that makes the importer allocate
/// without bound fails in the child instead of taking the machine's memory from every process.
Mesh importInChild(const std::string& path, double timeout_s, double memory_share) {
  const rlim_t limit = childMemoryLimit(memory_share);
  static std::atomic<int> counter{0};
  const fs::path out =
      fs::temp_directory_path() / ("occamview-import-" + std::to_string(getpid()) + "-" + std::to_string(counter++) + ".ply");
  int err[2];
  if (pipe(err) != 0) throw IoError("cannot create a pipe to import " + path);
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid < 0) {
    close(err[0]);
    close(err[1]);
    throw IoError("cannot fork to import " + path);
  }
  if (pid == 0) {
    close(err[0]);
    int code = 0;
    std::string msg;
    if (!kAddressSanitizer) {  // ASan's shadow memory is address space reserved before the fork
      const rlimit rl{limit, limit};
      setrlimit(RLIMIT_AS, &rl);
    }
    try {
      writeMeshPly(importWithAssimp(path), out.string());
    } catch (const std::bad_alloc&) {
      msg = "importing mesh " + path + " needs more memory than the importer's limit of " +
            gigabytes(static_cast<double>(limit)) + " (" + std::to_string(static_cast<int>(memory_share * 100 + 0.5)) +
            " % of the physical memory; scene import mesh --memory-share raises it)";
      code = 2;
    } catch (const std::exception& e) {
      msg = e.what();
      code = 2;
    }
    for (std::size_t off = 0; off < msg.size();) {
      const ssize_t n = write(err[1], msg.data() + off, msg.size() - off);
      if (n <= 0) break;
      off += static_cast<std::size_t>(n);
    }
    _exit(code);  // no atexit handlers, no destructors of the parent's objects
  }
  close(err[1]);
  std::string msg;
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  bool timed_out = false;
  while (true) {
    pollfd pfd{err[0], POLLIN, 0};
    if (poll(&pfd, 1, 5) > 0) {
      char buf[1024];
      const ssize_t n = read(err[0], buf, sizeof buf);
      if (n > 0) msg.append(buf, static_cast<std::size_t>(n));
    }
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) break;
    if (std::chrono::steady_clock::now() >= deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      timed_out = true;
      break;
    }
  }
  for (char buf[1024];;) {
    const ssize_t n = read(err[0], buf, sizeof buf);
    if (n <= 0) break;
    msg.append(buf, static_cast<std::size_t>(n));
  }
  close(err[0]);
  std::error_code ec;
  const auto cleanup = [&] { fs::remove(out, ec); };
  if (timed_out) {
    cleanup();
    throw FormatError("importing mesh " + path + " took more than " + std::to_string(timeout_s) +
                      " s and was stopped (a malformed file?)");
  }
  if (WIFSIGNALED(status)) {
    cleanup();
    throw FormatError("the mesh importer (assimp) crashed reading " + path + " (" + strsignal(WTERMSIG(status)) +
                      "): the file is malformed or not supported, or needed more than its memory limit of " +
                      gigabytes(static_cast<double>(limit)));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    cleanup();
    throw FormatError(msg.empty() ? "cannot read mesh " + path : msg);
  }
  try {
    Mesh m = readMeshPly(out.string());
    cleanup();
    return m;
  } catch (const Error& e) {  // the hand-over file's name means nothing to the user: name theirs
    cleanup();
    std::string what = e.what();
    for (std::size_t at; (at = what.find(out.string())) != std::string::npos;) what.replace(at, out.string().size(), path);
    throw FormatError("cannot read mesh " + path + ": " + what);
  }
}

/// An OFF file checked before any importer allocates for it: the counts its header declares must
/// fit the file (an ASCII vertex takes at least 6 bytes, "0 0 0\n", a face at least 8), and every
/// face's vertex indices must be below the vertex count (assimp would clamp them silently).
void checkOffFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot read mesh " + path);
  const auto bytes = static_cast<double>(fs::file_size(path));
  std::string line;
  int line_no = 0;
  auto nextLine = [&](std::istringstream& ls) {
    while (std::getline(in, line)) {
      ++line_no;
      const auto hash = line.find('#');
      if (hash != std::string::npos) line.resize(hash);
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      ls = std::istringstream(line);
      return true;
    }
    return false;
  };
  std::istringstream ls;
  if (!nextLine(ls)) throw FormatError(path + ": an empty OFF file");
  std::string magic;
  ls >> magic;
  if (magic.size() < 3 || magic.compare(magic.size() - 3, 3, "OFF") != 0) return;  // not ours to judge: assimp decides
  const bool four_d = magic.find('4') != std::string::npos;
  if (magic.find('n') != std::string::npos) return;  // nOFF: a dimension of its own; assimp decides
  std::string rest;
  if (ls >> rest && rest == "BINARY") return;
  long long nv = -1, nf = -1;
  std::istringstream counts(rest.empty() ? std::string() : rest + " " + std::string(std::istreambuf_iterator<char>(ls), {}));
  if (!(counts >> nv >> nf)) {
    std::istringstream cl;
    if (!nextLine(cl) || !(cl >> nv >> nf))
      throw FormatError(path + ": line " + std::to_string(line_no) + ": no vertex and face counts after " + magic);
  }
  if (nv < 0 || nf < 0)
    throw FormatError(path + ": negative counts (" + std::to_string(nv) + " vertices, " + std::to_string(nf) + " faces)");
  if (6.0 * static_cast<double>(nv) + 8.0 * static_cast<double>(nf) > bytes) {
    throw FormatError(path + ": declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                      " faces, more than its " + std::to_string(static_cast<long long>(bytes)) +
                      " bytes can hold; nothing was allocated for them");
  }
  const int dims = four_d ? 4 : 3;
  for (long long v = 0; v < nv; ++v) {
    std::istringstream vl;
    if (!nextLine(vl)) throw FormatError(path + ": ends after " + std::to_string(v) + " of " + std::to_string(nv) + " vertices");
    for (int d = 0; d < dims; ++d) {
      double x;
      if (!(vl >> x))
        throw FormatError(path + ": line " + std::to_string(line_no) + ": vertex " + std::to_string(v) + " has fewer than " +
                          std::to_string(dims) + " coordinates");
    }
  }
  for (long long f = 0; f < nf; ++f) {
    std::istringstream fl;
    if (!nextLine(fl)) throw FormatError(path + ": ends after " + std::to_string(f) + " of " + std::to_string(nf) + " faces");
    long long n = 0;
    if (!(fl >> n) || n < 0)
      throw FormatError(path + ": line " + std::to_string(line_no) + ": face " + std::to_string(f) + " has no vertex count");
    for (long long k = 0; k < n; ++k) {
      long long idx;
      if (!(fl >> idx))
        throw FormatError(path + ": line " + std::to_string(line_no) + ": face " + std::to_string(f) + " lists fewer than " +
                          std::to_string(n) + " vertex indices");
      if (idx < 0 || idx >= nv) {
        throw FormatError(path + ": line " + std::to_string(line_no) + ": face " + std::to_string(f) + " has vertex index " +
                          std::to_string(idx) + ", the file has " + std::to_string(nv) + " vertices");
      }
    }
  }
}

}  // namespace

namespace {

std::string lowerExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

UpAxis upAxisOf(const std::string& path) {
  const std::string ext = lowerExtension(path);
  for (const char* y_up : {".gltf", ".glb", ".fbx", ".dae", ".ifc", ".ifczip"}) {
    if (ext == y_up) return UpAxis::kY;
  }
  return UpAxis::kZ;
}

Mesh loadMeshFile(const std::string& path, double timeout_s, UpAxis up, double memory_share) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw IoError("mesh file " + path + " does not exist or is not a file");
  if (!(memory_share > 0 && memory_share <= 1)) {
    throw ConfigError("the importer's memory share " + std::to_string(memory_share) + " is not in (0, 1]");
  }
  // PLY through the project's own reader (strict: counts, indices, truncation); the rest through assimp.
  const std::string ext = lowerExtension(path);
  if (ext == ".off") checkOffFile(path);
  Mesh m = ext == ".ply" ? meshFromPly(readPly(path), path, nullptr) : importInChild(path, timeout_s, memory_share);
  if (up == UpAxis::kAuto) up = upAxisOf(path);
  if (up == UpAxis::kY) {
    Eigen::Affine3f T = Eigen::Affine3f::Identity();
    T.linear() = Eigen::AngleAxisf(static_cast<float>(kPi / 2), Vec3f::UnitX()).toRotationMatrix();  // +y → +z
    m.transform(T);
  }
  if (m.numTriangles() == 0) throw FormatError("mesh " + path + " has no triangles");
  m.validate(path);
  for (std::size_t i = 0; i < m.positions_W.size(); ++i) {
    if (!(m.positions_W[i].cwiseAbs().maxCoeff() <= kMaxCoordinateM)) {
      throw FormatError(path + ": vertex " + std::to_string(i) + " lies " +
                        std::to_string(m.positions_W[i].cwiseAbs().maxCoeff()) + " m from the origin (more than " +
                        std::to_string(kMaxCoordinateM) + " m: wrong units, or garbage)");
    }
  }
  if (!(m.area() > 0)) throw FormatError("mesh " + path + " has no area (every triangle is degenerate)");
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
  if (pl.y_up) T.linear() = Eigen::AngleAxisf(static_cast<float>(kPi / 2), Vec3f::UnitX()).toRotationMatrix();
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
  return scene.addLabelledMesh(std::move(prop), pl.class_name, isStructuralClass(pl.class_name), pl.class_name);
}

std::string cgalPropPath(const std::string& name) {
  std::string dir = OCCAMVIEW_DATA_DIR;
  if (const char* env = std::getenv("OCCAMVIEW_DATA_DIR"); env && *env) dir = env;
  dir += "/cgal-meshes/";
  static const std::pair<const char*, const char*> kProps[] = {{"bunny", "bunny00.off"},
                                                               {"armadillo", "armadillo.off"},
                                                               {"dragon", "ChineseDragon-10kv.off"},
                                                               {"elephant", "elephant.off"}};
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
