// The rasteriser's backward stage: each pixel's list walked from the back, T recovered by division
// (as the reference 3DGS rasteriser does), one gradient record per (tile, entry) reduced per
// Gaussian in tile order (deterministic), then the chain rule through the projection.
#include "occamview/core/error.h"
#include "occamview/splat/rasterizer.h"
#include "raster_tile.h"

namespace occamview {

using namespace raster;

namespace {

// The gradient of the loss by one list entry's screen terms, as one (tile, entry) pair gives it
// and, summed over the pairs in tile order, per Gaussian.
template <typename T>
struct PairGrad {
  T mean2d[2];  ///< dL/d(mx, my)
  T conic[3];   ///< dL/d(a, b, c)
  T opacity;    ///< dL/do
  T rgb[3];     ///< dL/d(r, g, b)
  T depth;      ///< dL/dz (the depth image)
  PairGrad& operator+=(const PairGrad& o) {
    // Field by field in this order: the sums are those of the flat record this replaced.
    for (int c = 0; c < 2; ++c) mean2d[c] += o.mean2d[c];
    for (int c = 0; c < 3; ++c) conic[c] += o.conic[c];
    opacity += o.opacity;
    for (int c = 0; c < 3; ++c) rgb[c] += o.rgb[c];
    depth += o.depth;
    return *this;
  }
};

// What the backward kernel of one tile reads: the tile's list, its place in the image, and the
// tile's pixels (row-major in the tile, kTileSize a row) of the forward pass (final T, number of
// contributors) and of the loss gradients (dL_ddepth and dL_dsil may be null: zero).
template <typename T>
struct BackwardTileInput {
  const TileList<T>& list;
  int px0, py, nx, ny;  ///< the tile's first pixel, and its size inside the image
  const RasterConfig& cfg;
  const T* final_T;
  const std::uint32_t* n_contrib;
  const T* dL_dcolor;  ///< 3 per pixel
  const T* dL_ddepth;
  const T* dL_dsil;
};

// Backward of one tile; writes one record per list entry, rec[j]. The 3DGS recursion
// walks each pixel's list from its last contributor to the front, recovering T by division. What
// lies behind entry j enters dL/dα_j only through B = Σ_ch A_ch · dL/dch, where A_ch is the
// colour, depth or silhouette composited behind j (normalised by the transmittance at j) and the
// silhouette's "colour" is 1: dL/dα_j = T_j · (Σ_ch c_ch · dL/dch − B). A_ch ← A_ch + α(c_ch − A_ch)
// is linear, so B follows the same recursion with Σ_ch c_ch · dL/dch, and one value a pixel
// replaces the five A_ch.
// Longer than 80 lines: the hot loop of mapping (half of an episode's time). Each entry's ten
// lane accumulators live in registers across the tile's rows; cut into functions, they would
// cross the calls as ten by-reference outputs.
template <typename T, int W>
[[gnu::always_inline]] inline std::uint64_t backwardTile(const BackwardTileInput<T>& tile, PairGrad<T>* rec) {
  const TileList<T>& L = tile.list;
  const int px0 = tile.px0, py = tile.py, nx = tile.nx, ny = tile.ny;
  const RasterConfig& cfg = tile.cfg;
  const T *finT = tile.final_T, *dLc = tile.dL_dcolor, *dLd = tile.dL_ddepth, *dLs = tile.dL_dsil;
  const std::uint32_t* ncon = tile.n_contrib;
  using Ln = Lanes<T, W>;
  using V = typename Ln::V;
  using I = typename Ln::I;
  using Int = std::remove_cvref_t<decltype(I{}[0])>;
  alignas(64) T Tr[kRow], B[kRow], X[kTileSize], G0[kRow], G1[kRow], G2[kRow], GD[kRow], GS[kRow];
  alignas(64) Int NC[kRow];
  std::uint32_t maxn = 0;
  for (int k = 0; k < kRow; ++k) {
    const bool in = inTile(k, nx, ny);
    Tr[k] = in ? finT[k] : T(1);
    B[k] = 0;
    NC[k] = in ? static_cast<Int>(ncon[k]) : Int(0);
    G0[k] = in ? dLc[3 * k] : T(0);
    G1[k] = in ? dLc[3 * k + 1] : T(0);
    G2[k] = in ? dLc[3 * k + 2] : T(0);
    GD[k] = in && dLd ? dLd[k] : T(0);
    GS[k] = in && dLs ? dLs[k] : T(0);
    if (in) maxn = std::max(maxn, ncon[k]);
  }
  for (int c = 0; c < kTileSize; ++c) X[c] = static_cast<T>(px0 + c);
  const T amax = static_cast<T>(cfg.alpha_max), amin = static_cast<T>(cfg.alpha_min);
  const V zero{}, one = zero + T(1), lo = zero + static_cast<T>(kMinPower2);
  const I amin_bits = std::bit_cast<I>(zero + amin), amax_bits = std::bit_cast<I>(zero + amax);
  I evaluated{};  // evaluated pairs, per lane
  for (std::int64_t j = static_cast<std::int64_t>(maxn) - 1; j >= 0; --j) {
    PairGrad<T>& out = rec[j];  // each (tile, entry) record is written exactly once
    // The rows the forward pass evaluated, and on them the vectors holding a column the entry
    // reaches: elsewhere α < alpha_min, so the entry changes nothing there and its gradient is 0
    // (skipping them is exact).
    if (j >= static_cast<std::int64_t>(kPrefetchAhead)) L.prefetch(static_cast<std::size_t>(j) - kPrefetchAhead, true);
    const typename TileList<T>::Entry e = L[static_cast<std::size_t>(j)];
    int k0, k1, h0, h1;
    if (!reachRows(e.my, e.reach, py, ny, k0, k1) || !reachVecs<W>(e.mx, e.reach_x, px0, nx, h0, h1)) {
      out = PairGrad<T>{};
      continue;
    }
    const T mx = e.mx, my = e.my, a = e.ca, b = e.cb, c = e.cc, lo2 = e.log2_o;
    const T cr = e.r, cg = e.g, cbl = e.b, zz = e.z;
    const T qa = static_cast<T>(-0.5 * kLog2e) * a, qb = static_cast<T>(-kLog2e) * b, qc = static_cast<T>(-0.5 * kLog2e) * c;
    const I jv = I{} + static_cast<Int>(j);
    const ColumnTerms<T, W> col(X, mx, qa, qb);
    // Σ over pixels of dL/dpower times dx, dy, dx², dx·dy and dy² give the conic and mean terms:
    // dpower/dmx = a·dx + b·dy, dpower/dmy = b·dx + c·dy, dpower/da = −½dx², /db = −dx·dy, /dc = −½dy².
    // And dL/do = Σ G·dL/dα = Σ (dL/dpower) / o, as dL/dpower = o·G·dL/dα.
    V s_p{}, s_x{}, s_y{}, s_xx{}, s_xy{}, s_yy{}, s_r{}, s_g{}, s_bl{}, s_z{};
    for (int row = k0 / kTileSize; row < k1 / kTileSize; ++row) {
      const T dy = static_cast<T>(py + row) - my, cy = mulAdd(qc * dy, dy, lo2);
      V row_p{}, row_px{};  // this row's Σ dL/dpower and Σ dL/dpower · dx
      for (int h = h0; h <= h1; ++h) {
        const int k = row * kTileSize + h * W;
        const V t = mulAdd(col.bx[h], zero + dy, col.ax[h] + cy);
        const V raw = Ln::exp2(Ln::max(t, lo));     // o·G
        const V alpha = Ln::min(raw, zero + amax);  // as in the forward pass
        // Pixel k is evaluated for the entries j < ncon[k]. (Integer compare, and the masks as
        // nested selects: GCC 12 splits some 16-lane float-compare masks into scalar compares.)
        I nc;
        std::memcpy(&nc, NC + k, sizeof nc);
        const I live = nc > jv;
        // α ≥ alpha_min and α < alpha_max as integer compares of the bit patterns (the same order
        // for alpha_min ≥ 0: a negative α is a negative integer).
        const I abits = std::bit_cast<I>(alpha);
        const I use = live & (abits >= amin_bits);
        const V ua = Ln::keep(use, alpha);  // α where used, else 0
        const V Tj = Ln::load(Tr + k) / (one - ua);
        const V g0 = Ln::load(G0 + k), g1 = Ln::load(G1 + k), g2 = Ln::load(G2 + k), gd = Ln::load(GD + k);
        const V cgs =
            mulAdd(zero + zz, gd, mulAdd(zero + cbl, g2, mulAdd(zero + cg, g1, mulAdd(zero + cr, g0, Ln::load(GS + k)))));
        const V bk = Ln::load(B + k);
        const V diff = cgs - bk;
        // dL/dα, where α is not clamped at alpha_max (there it does not depend on o or power).
        // (α < alpha_max ⇔ o·G < alpha_max where α is used.)
        const V dA = Ln::keep(use & (abits < amax_bits), Tj * diff);
        const V w = ua * Tj;
        const V dpw = raw * dA;  // dL/dpower
        s_r = mulAdd(w, g0, s_r);
        s_g = mulAdd(w, g1, s_g);
        s_bl = mulAdd(w, g2, s_bl);
        s_z = mulAdd(w, gd, s_z);
        row_p += dpw;
        row_px = mulAdd(dpw, col.dx[h], row_px);
        s_xx = mulAdd(dpw, col.dx[h] * col.dx[h], s_xx);
        Ln::store(B + k, mulAdd(ua, diff, bk));
        Ln::store(Tr + k, Tj);
        evaluated -= live;
      }
      s_p += row_p;
      s_x += row_px;
      s_y = mulAdd(row_p, zero + dy, s_y);
      s_xy = mulAdd(row_px, zero + dy, s_xy);
      s_yy = mulAdd(row_p, zero + dy * dy, s_yy);
    }
    T sum[10];
    if constexpr (W == 8) {
      const V first[8] = {s_x, s_y, s_xx, s_xy, s_yy, s_p, s_r, s_g};
      Ln::sums(first, sum);
    } else {
      sum[0] = Ln::sum(s_x), sum[1] = Ln::sum(s_y), sum[2] = Ln::sum(s_xx), sum[3] = Ln::sum(s_xy);
      sum[4] = Ln::sum(s_yy), sum[5] = Ln::sum(s_p), sum[6] = Ln::sum(s_r), sum[7] = Ln::sum(s_g);
    }
    sum[8] = Ln::sum(s_bl);
    sum[9] = Ln::sum(s_z);
    out.mean2d[0] = a * sum[0] + b * sum[1];
    out.mean2d[1] = b * sum[0] + c * sum[1];
    out.conic[0] = T(-0.5) * sum[2];
    out.conic[1] = -sum[3];
    out.conic[2] = T(-0.5) * sum[4];
    out.opacity = sum[5] * exp2Scalar(-lo2);  // 1 / o as the kernels' own 2^(−log2 o)
    out.rgb[0] = sum[6];
    out.rgb[1] = sum[7];
    out.rgb[2] = sum[8];
    out.depth = sum[9];
  }
  return static_cast<std::uint64_t>(Ln::sum(evaluated));
}

std::uint64_t backwardTileF8(const BackwardTileInput<float>& in, PairGrad<float>* rec) {
  return backwardTile<float, kBackwardLanes>(in, rec);
}
// (The AVX-512 build of the 8-lane kernel: its 16-lane form was not faster.)
OCCAMVIEW_TARGET_AVX512 std::uint64_t backwardTileF16(const BackwardTileInput<float>& in, PairGrad<float>* rec) {
  return backwardTile<float, kBackwardLanes>(in, rec);
}

template <typename T>
std::uint64_t backwardTileAny(const BackwardTileInput<T>& in, PairGrad<T>* rec) {
  if constexpr (std::is_same_v<T, float>) {
    return simdLevel() == SimdLevel::kAvx512 ? backwardTileF16(in, rec) : backwardTileF8(in, rec);
  } else
    return backwardTile<T, 1>(in, rec);
}

// The image gradients of the render, per pixel: colour (3), depth and silhouette.
template <typename T>
struct PixelGrads {
  const std::vector<T>& color;
  const std::vector<T>& depth;  // empty: none
  const std::vector<T>& sil;    // empty: none
};

// Every tile's backward pass, writing one record per (tile, list entry) into `rec`; entries a tile
// never reaches are zeroed. Returns the (pixel, Gaussian) pairs evaluated.
template <typename T>
std::uint64_t pairRecords(const GaussianParams<T>& g, const CamT& K, const RenderOutput<T>& fwd, const PixelGrads<T>& dL,
                          const RasterConfig& config, int threads, PairGrad<T>* rec) {
  const int tiles = K.tiles_x * K.tiles_y;
  std::uint64_t pairs = 0;
#pragma omp parallel num_threads(threads) reduction(+ : pairs)
  {
    std::vector<T> buf(6 * kRow, T(0));
    T *gc = buf.data(), *gd = gc + 3 * kRow, *gs = gd + kRow, *fin = gs + kRow;
    std::vector<std::uint32_t> nc(kRow, 0);
#pragma omp for schedule(dynamic, 1)
    for (int tile = 0; tile < tiles; ++tile) {
      const std::uint32_t b = fwd.tile_offsets[tile], e = fwd.tile_offsets[tile + 1];
      if (b == e) continue;
      const TileList<T> L(fwd.proj, g, fwd.tile_ids.data() + b);
      std::fill(nc.begin(), nc.end(), 0u);
      const int tx = tile % K.tiles_x, ty = tile / K.tiles_x;
      const int x0 = tx * kTileSize, y0 = ty * kTileSize;
      const int nx = std::min(kTileSize, K.W - x0), ny = std::min(kTileSize, K.H - y0);
      for (int yy = 0; yy < ny; ++yy) {
        for (int xx = 0; xx < nx; ++xx) {
          const int k = yy * kTileSize + xx;
          const std::size_t pi = static_cast<std::size_t>(y0 + yy) * K.W + x0 + xx;
          for (int ch = 0; ch < 3; ++ch) gc[3 * k + ch] = dL.color[3 * pi + ch];
          gd[k] = dL.depth.empty() ? T(0) : dL.depth[pi];
          gs[k] = dL.sil.empty() ? T(0) : dL.sil[pi];
          fin[k] = fwd.final_T[pi];
          nc[k] = fwd.n_contrib[pi];
        }
      }
      pairs += backwardTileAny<T>({L, x0, y0, nx, ny, config, fin, nc.data(), gc, gd, gs}, rec + b);
      std::uint32_t reached = 0;
      for (int k = 0; k < kRow; ++k) reached = std::max(reached, inTile(k, nx, ny) ? nc[k] : 0u);
      std::fill(rec + b + reached, rec + e, PairGrad<T>{});
    }
  }
  return pairs;
}

// dL/dΣ (world covariance, symmetric) → the log-scales and, for anisotropic Gaussians, the
// quaternion of Gaussian i, through Σ = M Mᵀ with M = R(q̂) diag(s) and q̂ = q / |q|.
template <typename T>
void covarianceBackward(const GaussianParams<T>& g, std::size_t i, const M3<T>& dL_dSig, GaussianGrads<T>& gr) {
  if (g.scale_dims == 1) {
    const T s = expClamped(g.log_scales[i]);  // as the projection computed it
    gr.log_scales[i] = T(2) * s * s * dL_dSig.trace();
    return;
  }
  const T* q = g.rotations + 4 * i;
  const M3<T> R = quatToMat(q);
  V3<T> s;
  for (int k = 0; k < 3; ++k) s[k] = std::exp(g.log_scales[3 * i + k]);
  const M3<T> M = R * s.asDiagonal();
  const M3<T> dL_dM = T(2) * dL_dSig * M;  // Σ = M Mᵀ, dL/dΣ symmetric
  for (int k = 0; k < 3; ++k) gr.log_scales[3 * i + k] = s[k] * dL_dM.col(k).dot(R.col(k));
  const M3<T> dL_dR = dL_dM * s.asDiagonal();
  // R(q̂): derivatives of the matrix entries by (w, x, y, z).
  const T nq = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  const T w = q[0] / nq, x = q[1] / nq, y = q[2] / nq, z = q[3] / nq;
  M3<T> dw, dx, dy, dz;
  dw << 0, -2 * z, 2 * y, 2 * z, 0, -2 * x, -2 * y, 2 * x, 0;
  dx << 0, 2 * y, 2 * z, 2 * y, -4 * x, -2 * w, 2 * z, 2 * w, -4 * x;
  dy << -4 * y, 2 * x, 2 * w, 2 * x, 0, 2 * z, -2 * w, 2 * z, -4 * y;
  dz << -4 * z, -2 * w, 2 * x, 2 * w, -4 * z, 2 * y, 2 * x, 2 * y, 0;
  const Eigen::Matrix<T, 4, 1> gqh((dL_dR.cwiseProduct(dw)).sum(), (dL_dR.cwiseProduct(dx)).sum(), (dL_dR.cwiseProduct(dy)).sum(),
                                   (dL_dR.cwiseProduct(dz)).sum());
  const Eigen::Matrix<T, 4, 1> qh(w, x, y, z);
  const Eigen::Matrix<T, 4, 1> gq = (gqh - qh * qh.dot(gqh)) / nq;  // through the normalisation
  for (int k = 0; k < 4; ++k) gr.rotations[4 * i + k] = gq[k];
}

// Gaussians [i0, i1)'s gradients that need no chain rule, opacity logit and colour, from their
// summed records: one loop for all of them, in lanes.
template <typename T>
void directGrads(const Projection<T>& p, std::size_t i0, std::size_t i1, const PairGrad<T>* acc, GaussianGrads<T>& gr) {
  for (std::size_t i = i0; i < i1; ++i) {
    const T o = p.opacity[i];
    gr.opacity_logits[i] = acc[i].opacity * o * (T(1) - o);
    for (int c = 0; c < 3; ++c) gr.rgb[3 * i + c] = acc[i].rgb[c];
  }
}

// A culled Gaussian's geometry gradients: zero.
template <typename T>
void zeroGeometryGrads(const GaussianParams<T>& g, std::size_t i, GaussianGrads<T>& gr) {
  for (int c = 0; c < 3; ++c) gr.means[3 * i + c] = 0;
  for (int k = 0; k < g.scale_dims; ++k) gr.log_scales[static_cast<std::size_t>(g.scale_dims) * i + k] = 0;
  if (g.rotations)
    for (int k = 0; k < 4; ++k) gr.rotations[4 * i + k] = 0;
}

// Gaussian i's summed screen-space record `a` → its mean and covariance gradients, through the
// projection (EWA Jacobian J at the camera-frame centre, W the world → camera rotation), for a
// Gaussian that is not culled.
template <typename T>
void gaussianBackward(const GaussianParams<T>& g, const Projection<T>& p, const M3<T>& W, T fx, T fy, std::size_t i,
                      const PairGrad<T>& a, GaussianGrads<T>& gr) {
  const V3<T> pc(p.p_C[3 * i], p.p_C[3 * i + 1], p.p_C[3 * i + 2]);
  const T iz = T(1) / pc.z(), iz2 = iz * iz;
  // conic (a, b, c) → cov2d (A, B, C): dL/dΣ' = −M Gm M with Gm = [[ga, gb/2], [gb/2, gc]].
  Eigen::Matrix<T, 2, 2> Mc, Gm;
  Mc << p.conic[3 * i], p.conic[3 * i + 1], p.conic[3 * i + 1], p.conic[3 * i + 2];
  Gm << a.conic[0], a.conic[1] / 2, a.conic[1] / 2, a.conic[2];
  const Eigen::Matrix<T, 2, 2> Gs = -Mc * Gm * Mc;  // symmetric dL/dΣ'
  Eigen::Matrix<T, 2, 3> J;
  J << fx * iz, 0, -fx * pc.x() * iz2, 0, fy * iz, -fy * pc.y() * iz2;
  const M3<T> Sig = worldCov(g, i);
  const M3<T> V = W * Sig * W.transpose();
  const M3<T> dL_dV = J.transpose() * Gs * J;
  const Eigen::Matrix<T, 2, 3> dL_dJ = T(2) * Gs * J * V;
  V3<T> dL_dpc = V3<T>::Zero();
  // J's dependence on the camera-frame centre.
  dL_dpc.x() += dL_dJ(0, 2) * (-fx * iz2);
  dL_dpc.y() += dL_dJ(1, 2) * (-fy * iz2);
  dL_dpc.z() += dL_dJ(0, 0) * (-fx * iz2) + dL_dJ(0, 2) * (T(2) * fx * pc.x() * iz2 * iz) + dL_dJ(1, 1) * (-fy * iz2) +
                dL_dJ(1, 2) * (T(2) * fy * pc.y() * iz2 * iz);
  // mean2d and depth.
  dL_dpc.x() += a.mean2d[0] * fx * iz;
  dL_dpc.y() += a.mean2d[1] * fy * iz;
  dL_dpc.z() += a.mean2d[0] * (-fx * pc.x() * iz2) + a.mean2d[1] * (-fy * pc.y() * iz2) + a.depth;
  const V3<T> dL_dmu = W.transpose() * dL_dpc;
  for (int c = 0; c < 3; ++c) gr.means[3 * i + c] = dL_dmu[c];
  const M3<T> dL_dSig = W.transpose() * dL_dV * W;
  covarianceBackward(g, i, dL_dSig, gr);
}

}  // namespace

template <typename T>
GaussianGrads<T> Rasterizer<T>::backward(const GaussianParams<T>& g, const PinholeCamera& camera, const Pose& T_W_C,
                                         const RenderOutput<T>& fwd, const std::vector<T>& dL_dcolor,
                                         const std::vector<T>& dL_ddepth, const std::vector<T>& dL_dsil,
                                         std::uint64_t* pairs_evaluated, std::uint64_t* pairs_listed) const {
  GaussianGrads<T> gr;
  backward(g, camera, T_W_C, fwd, dL_dcolor, dL_ddepth, dL_dsil, gr, pairs_evaluated, pairs_listed);
  return gr;
}

template <typename T>
void Rasterizer<T>::backward(const GaussianParams<T>& g, const PinholeCamera& camera, const Pose& T_W_C,
                             const RenderOutput<T>& fwd, const std::vector<T>& dL_dcolor, const std::vector<T>& dL_ddepth,
                             const std::vector<T>& dL_dsil, GaussianGrads<T>& gr, std::uint64_t* pairs_evaluated,
                             std::uint64_t* pairs_listed) const {
  const CamT K = camOf(camera);
  const std::size_t np = static_cast<std::size_t>(K.W) * K.H;
  if (dL_dcolor.size() != 3 * np || (!dL_ddepth.empty() && dL_ddepth.size() != np) ||
      (!dL_dsil.empty() && dL_dsil.size() != np) || fwd.width != K.W || fwd.height != K.H) {
    throw ConfigError("rasterizer backward: gradient images do not match the render");
  }
  const int threads = threadsFor(config_);
  // One record per (tile, list entry), reduced afterwards in tile order: deterministic. The
  // buffer is reused between calls (no page faults).
  thread_local std::vector<PairGrad<T>> rec_buffer;  // the caller's thread: OpenMP workers use the pointer
  rec_buffer.resize(fwd.tile_ids.size());
  PairGrad<T>* const rec = rec_buffer.data();
  const std::uint64_t pairs = pairRecords<T>(g, K, fwd, {dL_dcolor, dL_ddepth, dL_dsil}, config_, threads, rec);
  if (pairs_evaluated) *pairs_evaluated = pairs;
  if (pairs_listed) {
    *pairs_listed = 0;
    for (const std::uint32_t c : fwd.n_contrib) *pairs_listed += c;
  }
  // Reduce per Gaussian in tile order.
  const std::size_t n = g.n;
  thread_local std::vector<PairGrad<T>> acc_buffer;
  acc_buffer.assign(n, PairGrad<T>{});
  PairGrad<T>* const acc = acc_buffer.data();
  for (std::size_t k = 0; k < fwd.tile_ids.size(); ++k) acc[fwd.tile_ids[k]] += rec[k];
  gr.means.resize(3 * n);  // gaussianBackward writes every entry
  gr.log_scales.resize(static_cast<std::size_t>(g.scale_dims) * n);
  gr.rotations.resize(g.rotations ? 4 * n : 0);
  gr.opacity_logits.resize(n);
  gr.rgb.resize(3 * n);
  const Eigen::Matrix3d Rd = T_W_C.linear().cast<double>().transpose();
  const M3<T> W = Rd.cast<T>();
  const T fx = static_cast<T>(K.fx), fy = static_cast<T>(K.fy);
  const std::int32_t* rect = fwd.proj.tile_rect.data();
  constexpr std::size_t kChunk = 1024;
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::size_t c = 0; c < chunks; ++c) {
    const std::size_t i0 = c * kChunk, i1 = std::min(n, i0 + kChunk);
    directGrads(fwd.proj, i0, i1, acc, gr);
    for (std::size_t i = i0; i < i1; ++i) {
      if (rect[4 * i] < rect[4 * i + 2])
        gaussianBackward(g, fwd.proj, W, fx, fy, i, acc[i], gr);
      else
        zeroGeometryGrads(g, i, gr);  // culled (most of a room map in a view): no chain rule
    }
  }
}

template class Rasterizer<float>;
template class Rasterizer<double>;

}  // namespace occamview
