// Compositor: see compositor.h.
#include "bake/runtime/compositor.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>


#include <glm/gtc/matrix_inverse.hpp>

#include "bake/runtime/box_index.h"
#include "bake/runtime/parallel.h"
#include "bake/runtime/tclip.h"

namespace aobake {

Box3 transformBox(const Box3& b, const glm::dmat4& m) {
  Box3 out;
  if (b.empty()) return out;
  for (int c = 0; c < 8; ++c) {
    glm::dvec3 p((c & 1) ? b.hi.x : b.lo.x, (c & 2) ? b.hi.y : b.lo.y, (c & 4) ? b.hi.z : b.lo.z);
    glm::dvec3 w = glm::dvec3(m * glm::dvec4(p, 1.0));
    // Round outward so float boxes still contain every point computed in double.
    out.extend(glm::vec3(w));
    out.lo = glm::min(out.lo, glm::vec3(w) - glm::abs(glm::vec3(w)) * 1e-6f);
    out.hi = glm::max(out.hi, glm::vec3(w) + glm::abs(glm::vec3(w)) * 1e-6f);
  }
  return out;
}

const char* occlusionModelName(OcclusionModel m) { return m == OcclusionModel::Simple ? "simple" : "cone"; }
const char* gridLookupName(GridLookup l) { return l == GridLookup::Plain ? "plain" : "plane"; }

namespace {

constexpr int kTile = 8;  // texels per side of the tiles whose neighbours are found together

// A surface texel of a tile, as the lookups read it: index, block-space position and normal, the world
// normal (unit) and 1 / |normalToWorld n|, and the visibility its neighbours multiply so far.
struct TileTexel {
  size_t t;
  glm::dvec3 p, n, nw;
  double inl, v;
};

// One neighbour as seen from a receiver: the relative transform (receiver block space -> neighbour
// block space) and the matrices that carry normals and directions to world space.
struct Neighbour {
  uint32_t instance;
  const AoGrid* grid;
  const GridFrame* frame;   // grid's lookup constants and packed points (one per block)
  glm::dmat4 toNeighbour;   // inverse(T_j) * T_i
  glm::dmat3 normalToNeighbour;  // inverse-transpose of its linear part: receiver normals into j's block space
  glm::dmat3 dirToWorld;    // linear(T_j)
  double offset;            // plane lookup offset along n, metres of j's block space
  const uint8_t* owner;     // GridOwners::slot of j's grid points (null: none), and the receiver's slot
  uint8_t self;
  double similarity;        // s > 0 when linear(T_j) is s times a rotation (or reflection): then n_w . d_w =
                            // (linear(T_j)^T n_w / s) . d for a unit d, one product per texel instead of one
                            // per sample; 0 otherwise (non-uniform scale or shear)
  glm::dmat3 normalInJ;     // with s > 0: linear(T_j)^T / s * normalToWorld, so n_w in j's block space is
                            // normalInJ * n / |normalToWorld * n| for the receiver's block-space normal n
};

// Whether a block-space box, placed by m, can overlap `bounds` (conservative: the box's centre and
// half extents through m and |m| in double, grown by a relative 1e-7 against rounding; the texels of the
// box that pass are tested exactly by the lookup).
bool mayReach(const Box3& b, const glm::dmat4& m, const Box3& bounds) {
  const glm::dvec3 lo(b.lo), hi(b.hi);
  const glm::dvec3 c = glm::dvec3(m * glm::dvec4(0.5 * (lo + hi), 1.0)), h = 0.5 * (hi - lo);
  for (int a = 0; a < 3; ++a) {
    const double e = std::fabs(m[0][a]) * h.x + std::fabs(m[1][a]) * h.y + std::fabs(m[2][a]) * h.z;
    const double margin = 1e-7 * (std::fabs(c[a]) + e) + 1e-30;
    if (c[a] - e - margin > double(bounds.hi[a]) || c[a] + e + margin < double(bounds.lo[a])) return false;
  }
  return true;
}

// s when the columns of m are orthogonal and of one length s (to 1e-9), else 0.
double similarityScale(const glm::dmat3& m) {
  const double s0 = glm::length(m[0]), s1 = glm::length(m[1]), s2 = glm::length(m[2]);
  const double s = (s0 + s1 + s2) / 3.0, tol = 1e-9 * s;
  if (!(s > 0) || std::fabs(s0 - s) > tol || std::fabs(s1 - s) > tol || std::fabs(s2 - s) > tol) return 0.0;
  if (std::fabs(glm::dot(m[0], m[1])) > tol * s || std::fabs(glm::dot(m[0], m[2])) > tol * s ||
      std::fabs(glm::dot(m[1], m[2])) > tol * s)
    return 0.0;
  return s;
}

// For every instance with a grid (and directions) that `need` marks, which other instance's solid each of its grid points
// lies in: that instance's nearest grid point is an interior point (filled: A > 0, no direction, DESIGN.md
// 3.4), or, for a block that is its box (BlockPrep::solidBox), the point lies strictly inside that box.
// Stored compactly, one byte per point (the lookups read it beside A and d): 0 = none, s = the
// instance list[s - 1]. Only the grid points inside the box of another block's interior points (or its
// solid box) are tested. In parallel over instances; deterministic (the lowest such instance wins). An instance whose
// grid box holds the interiors of more than 255 others gets no owners (the lookups then use every corner).

// With a cache, the tables it holds are used as they are and the ones made here are added to it.
using OwnerTables = std::vector<std::shared_ptr<const GridOwners>>;
OwnerTables gridPointOwners(const std::vector<CompositeBlock>& blocks, const std::vector<const BlockPrep*>& preps,
                            const std::vector<CompositeInstance>& instances, const std::vector<Box3>& gridBoxes,
                            const BoxIndex& index, const std::vector<char>& need, OwnerCache* cache,
                            const ParallelFor& parallel) {
  std::vector<glm::dmat4> inverse(instances.size());
  for (size_t i = 0; i < instances.size(); ++i) inverse[i] = glm::inverse(instances[i].transform);
  if (cache && cache->tables.size() != instances.size()) cache->tables.assign(instances.size(), nullptr);
  OwnerTables owners(instances.size());
  auto fill = [&](size_t j, GridOwners& o) {
    const AoGrid* g = blocks[instances[j].block].grid;
    if (!g || !g->hasDirection || gridBoxes[j].empty()) return;
    std::vector<uint32_t> owner;  // per grid point: the instance, UINT32_MAX = none
    for (uint32_t k : index.overlapping(gridBoxes[j])) {
      const int kb = instances[k].block;
      const AoGrid* h = blocks[kb].grid;
      const Box3 &interiorK = preps[kb]->interiorBox, &sb = preps[kb]->solidBox;
      if (k == j || !h || !h->hasDirection || (interiorK.empty() && sb.empty())) continue;
      const glm::dmat4 rel = inverse[k] * instances[j].transform;  // j's block space -> k's
      // The grid points of j that can lie in k's interior: k's interior box (and solid box) in j's block space.
      Box3 inK = interiorK;
      if (!sb.empty()) inK.extend(sb.lo), inK.extend(sb.hi);
      const Box3 box = transformBox(inK, inverse[j] * instances[k].transform);
      int from[3], to[3];
      bool none = false;
      for (int a = 0; a < 3; ++a) {
        const double lo = double(g->bounds.lo[a]), ext = double(g->bounds.hi[a]) - lo;
        if (g->res[a] < 2 || !(ext > 0)) {
          from[a] = to[a] = 0;
          continue;
        }
        const double step = ext / double(g->res[a] - 1);
        from[a] = std::max(0, int(std::ceil((double(box.lo[a]) - lo) / step)));
        to[a] = std::min(g->res[a] - 1, int(std::floor((double(box.hi[a]) - lo) / step)));
        none |= from[a] > to[a];
      }
      if (none) continue;
      if (owner.empty()) owner.assign(g->points(), UINT32_MAX);
      for (int kk = from[2]; kk <= to[2]; ++kk)
        for (int jj = from[1]; jj <= to[1]; ++jj)
          for (int ii = from[0]; ii <= to[0]; ++ii) {
            const size_t m = g->index(ii, jj, kk);
            if (owner[m] != UINT32_MAX) continue;  // a lower instance owns it already
            const glm::dvec3 q = glm::dvec3(rel * glm::dvec4(g->position(ii, jj, kk), 1.0));
            if (!sb.empty() && q.x > sb.lo.x && q.x < sb.hi.x && q.y > sb.lo.y && q.y < sb.hi.y && q.z > sb.lo.z &&
                q.z < sb.hi.z) {
              owner[m] = k;  // inside a block that is its box
              continue;
            }
            if (interiorK.empty() || !h->contains(q)) continue;
            int c[3];
            for (int a = 0; a < 3; ++a) {
              const double lo = double(h->bounds.lo[a]), ext = double(h->bounds.hi[a]) - lo;
              const int r = h->res[a];
              c[a] = r > 1 && ext > 0 ? std::clamp(int(std::lround((q[a] - lo) / ext * double(r - 1))), 0, r - 1) : 0;
            }
            const size_t n = h->index(c[0], c[1], c[2]);
            if (h->A[n] > 0.0f && h->d[n] == glm::vec3(0.0f)) owner[m] = k;
          }
    }
    if (owner.empty()) return;
    for (uint32_t k : owner)
      if (k != UINT32_MAX) o.list.push_back(k);
    std::sort(o.list.begin(), o.list.end());
    o.list.erase(std::unique(o.list.begin(), o.list.end()), o.list.end());
    if (o.list.size() > 255) {
      o.list.clear();
      return;
    }
    o.slot.resize(owner.size());
    for (size_t m = 0; m < owner.size(); ++m) o.slot[m] = owner[m] == UINT32_MAX ? 0 : o.slotOf(owner[m]);
  };
  auto ownersOf = [&](size_t j) {
    if (!need[j]) return;
    if (cache && cache->tables[j]) {
      owners[j] = cache->tables[j];
      return;
    }
    auto made = std::make_shared<GridOwners>();
    fill(j, *made);
    owners[j] = made;
    if (cache) cache->tables[j] = made;  // only once complete: a call that throws leaves no partial table
  };
  parallelFor(parallel, instances.size(), 1, [&](size_t b, size_t e) {
    for (size_t j = b; j < e; ++j) ownersOf(j);
  });
  return owners;
}

constexpr size_t kBatchTexels = size_t(1) << 20;  // texels of maps per batch of instances (4 MB of results)
constexpr size_t kBatchInstances = 256;           // and at most this many instances

// What every instance's setup reads: the call's inputs and what it derived from them.
struct CallContext {
  const std::vector<CompositeBlock>& blocks;
  const std::vector<CompositeInstance>& instances;
  const std::vector<Box3>& gridBoxes;
  const BoxIndex& index;
  const OwnerTables& owners;
  const std::vector<const GridFrame*>& frames;
  const CompositeOptions& opt;
};

// One instance of a batch: its neighbours, its tiles with work and their counts, its result.
struct InstanceJob {
  const CompositeBlock* B = nullptr;
  const BlockPrep* prep = nullptr;
  glm::dmat3 normalToWorld{1.0};
  std::vector<Neighbour> nbs;
  std::vector<uint32_t> work;  // tiles with a surface texel (none without neighbours)
  std::vector<uint64_t> evaluations, fallbacks, facing, behind;  // per tile of `work`
  std::vector<uint8_t> reachedBy;  // per tile of `work` and neighbour: AO_j > 0 at one of its texels
  InstanceComposite out;
};

// A thread's buffers for the tiles it composites.
struct TileScratch {
  std::vector<uint32_t> active;   // the tile's neighbours (indices into nbs)
  std::vector<TileTexel> texels;  // the tile's surface texels
};

void prepareJob(InstanceJob& job, size_t i, const BlockPrep& prep, const CallContext& c) {
  static const GridOwners kNoOwners;
  const CompositeInstance& inst = c.instances[i];
  const CompositeBlock& B = c.blocks[inst.block];
  const CompositeOptions& opt = c.opt;
  const size_t N = size_t(B.width) * B.height;
  job.B = &B, job.prep = &prep;
  InstanceComposite& out = job.out;
  out.instance = i;
  out.visibility.assign(B.visibility, B.visibility + N);
  if (opt.diagnostics) out.facing.assign(N, 0), out.occluders.assign(N, 0);
  job.normalToWorld = glm::inverseTranspose(glm::dmat3(inst.transform));
  std::vector<Neighbour>& nbs = job.nbs;
  if (!prep.texelBounds.empty())
    for (uint32_t j : c.index.overlapping(transformBox(prep.texelBounds, inst.transform))) {
      if (j == i || c.gridBoxes[j].empty()) continue;
      const CompositeInstance& other = c.instances[j];
      const AoGrid* g = c.blocks[other.block].grid;
      const glm::dmat4 rel = glm::inverse(other.transform) * inst.transform;
      const double sim = similarityScale(glm::dmat3(other.transform));
      const GridOwners& ow = c.owners[j] ? *c.owners[j] : kNoOwners;
      nbs.push_back({j, g, c.frames[size_t(other.block)], rel, glm::inverseTranspose(glm::dmat3(rel)), glm::dmat3(other.transform),
                     opt.lookupOffset * g->minSpacing(), ow.slot.empty() ? nullptr : ow.slot.data(), ow.slotOf(uint32_t(i)), sim,
                     sim > 0 ? glm::transpose(glm::dmat3(other.transform)) / sim * job.normalToWorld : glm::dmat3(0.0)});
    }
  // Tiles of kTile x kTile texels: each is looked up in the neighbours whose grid box its texels can
  // reach (most texel-neighbour pairs of a level lie outside the neighbour's box).
  for (size_t tile = 0; tile < prep.tileBoxes.size() && !nbs.empty(); ++tile)
    if (!prep.tileBoxes[tile].empty()) job.work.push_back(uint32_t(tile));
  const size_t W = job.work.size();
  job.evaluations.assign(W, 0), job.fallbacks.assign(W, 0), job.facing.assign(W, 0), job.behind.assign(W, 0);
  job.reachedBy.assign(W * nbs.size(), 0);
}

// Tile job.work[w]: its surface texels, then the neighbours one at a time over all of them, so every
// texel's product still runs over its neighbours in index order, with one neighbour's constants at hand.
void compositeTile(InstanceJob& job, size_t w, const CompositeOptions& opt, TileScratch& scratch) {
  const CompositeBlock& B = *job.B;
  const std::vector<Neighbour>& nbs = job.nbs;
  const int tilesX = (B.width + kTile - 1) / kTile;
  const uint32_t tile = job.work[w];
  const int tx = int(tile % uint32_t(tilesX)), ty = int(tile / uint32_t(tilesX));
  std::vector<uint32_t>& active = scratch.active;
  std::vector<TileTexel>& texels = scratch.texels;
  active.clear();
  for (size_t k = 0; k < nbs.size(); ++k)
    if (mayReach(job.prep->tileBoxes[tile], nbs[k].toNeighbour, nbs[k].grid->bounds)) active.push_back(uint32_t(k));
  if (active.empty()) return;
  uint64_t evals = 0, fallbacks = 0, facing = 0, behind = 0;
  const glm::dmat3& normalToWorld = job.normalToWorld;
  texels.clear();
  for (int y = ty * kTile; y < std::min(B.height, (ty + 1) * kTile); ++y)
    for (int x = tx * kTile; x < std::min(B.width, (tx + 1) * kTile); ++x) {
      const size_t t = size_t(y) * B.width + x;
      if (!B.surface[t]) continue;
      TileTexel T;
      T.t = t, T.p = glm::dvec3(B.position[t]), T.n = glm::dvec3(B.normal[t]);
      T.nw = normalToWorld * T.n;
      const double nl = glm::length(T.nw);
      T.inl = nl > 0 ? 1.0 / nl : 0.0;
      T.nw *= T.inl;
      T.v = B.visibility[t];
      texels.push_back(T);
    }
  for (const uint32_t k : active) {
    const Neighbour& nb = nbs[k];
    // AO_j of a grid sample: T_clip(n_w . d_w, A) (cone), or A (simple, or a grid without d).
    const bool cone = opt.model == OcclusionModel::Cone && nb.grid->hasDirection;
    PlaneLookupCache cell;  // what the tile's texels in one grid cell with one normal share
    bool reached = false;   // AO_j > 0 at one of the tile's texels
    for (TileTexel& T : texels) {
      // toNeighbour * (p, 1) without its last row, summed as glm sums a matrix-vector product.
      const glm::dmat4& m = nb.toNeighbour;
      const glm::dvec3 q = (glm::dvec3(m[0]) * T.p.x + glm::dvec3(m[1]) * T.p.y) + (glm::dvec3(m[2]) * T.p.z + glm::dvec3(m[3]));
      glm::dvec3 nInJ(0.0);  // with a similarity: n_w in j's block space (set once q is known to be in j's box)
      auto cosine = [&](const GridSample& g) {
        if (nb.similarity > 0) return glm::dot(nInJ, glm::dvec3(g.d));
        const glm::dvec3 dw = nb.dirToWorld * glm::dvec3(g.d);
        const double dl = glm::length(dw);
        return dl > 0 ? glm::dot(T.nw, dw / dl) : 0.0;
      };
      auto occlusion = [&](float A, double c) -> double {
        if (!(A > 0.0f)) return 0.0;
        if (!cone) return A;
        return opt.tclipTable ? tclipTableBilinear(*opt.tclipTable, opt.tclipSize, c, A) : tclipFast(c, A);
      };
      GridSample plain;
      double ao;
      if (opt.lookup == GridLookup::Plain) {
        if (!nb.grid->sample(q, plain.A, plain.d)) continue;
        if (nb.similarity > 0) nInJ = (nb.normalInJ * T.n) * T.inl;
        ao = occlusion(plain.A, cone ? cosine(plain) : 0.0);
      } else {
        const GridFrame& F = *nb.frame;
        if (!(q.x >= F.lo[0] && q.x <= F.hi[0] && q.y >= F.lo[1] && q.y <= F.hi[1] && q.z >= F.lo[2] &&
              q.z <= F.hi[2]))
          continue;
        // The receiver's normal in j's block space: with a similarity, n_w rotated back (unit).
        glm::dvec3 nj;
        if (nb.similarity > 0) {
          nj = nInJ = (nb.normalInJ * T.n) * T.inl;
        } else {
          nj = nb.normalToNeighbour * T.n;
          const double njl = glm::length(nj);
          nj = njl > 0 ? nj / njl : glm::dvec3(0.0);
        }
        // j's geometry wholly behind the receiver's tangent plane (or in it) occludes nothing of its
        // hemisphere: AO_j = 0 exactly, without a lookup (the largest (x - q) . n over j's block box).
        // Counted as an evaluation only inside j's grid box, as a lookup would be.
        if (F.hasBlockBox &&
            (F.blockCentre[0] - q.x) * nj.x + (F.blockCentre[1] - q.y) * nj.y + (F.blockCentre[2] - q.z) * nj.z +
                    F.blockHalf[0] * std::fabs(nj.x) + F.blockHalf[1] * std::fabs(nj.y) + F.blockHalf[2] * std::fabs(nj.z) <=
                0.0) {
          ++evals, ++behind;
          continue;
        }
        GridSample plane;
        const PlaneLookup how = nb.grid->samplePlane(*nb.frame, q, nj, nb.offset, plane, plain, nb.owner, nb.self, &cell);
        if (how == PlaneLookup::Outside) continue;
        const double cPlain = cone ? cosine(plain) : 0.0;
        if (how == PlaneLookup::Plane) {
          // Leaving out the corners behind the plane may only take away occlusion (that of the
          // half-space the receiver cannot see): where the corners in front are darker than the
          // plain lookup (nearer an occluder the receiver faces, e.g. a table's underside over a
          // floor), the plain value is the better estimate. T_clip grows with A and with c, so
          // one evaluation decides when both grow or both shrink.
          const double cPlane = cone ? cosine(plane) : 0.0;
          if (plane.A >= plain.A && cPlane >= cPlain) ao = occlusion(plain.A, cPlain);
          else if (plane.A <= plain.A && cPlane <= cPlain) ao = occlusion(plane.A, cPlane);
          else {
            // Both are needed unless the first is 0 (its cone lies wholly below the receiver's horizon).
            const double first = occlusion(plane.A, cPlane);
            ao = first > 0.0 ? std::min(first, occlusion(plain.A, cPlain)) : first;
          }
        } else {
          ao = occlusion(plain.A, cPlain);
          if (how == PlaneLookup::Facing) {
            ++facing;
            if (opt.diagnostics) job.out.facing[T.t] = uint8_t(std::min(255, job.out.facing[T.t] + 1));
          } else {
            ++fallbacks;
          }
        }
      }
      ++evals;
      if (ao > 0) {
        T.v *= 1.0 - std::min(ao, 1.0);
        reached = true;
        if (opt.diagnostics) job.out.occluders[T.t] = uint8_t(std::min(255, job.out.occluders[T.t] + 1));
      }
    }
    if (reached) job.reachedBy[w * nbs.size() + k] = 1;
  }
  for (const TileTexel& T : texels) job.out.visibility[T.t] = float(T.v);
  job.evaluations[w] = evals, job.fallbacks[w] = fallbacks, job.facing[w] = facing, job.behind[w] = behind;
}

// The instance's totals, the neighbours that reached it, its changed texels and darkest covered texel.
void finishJob(InstanceJob& job) {
  InstanceComposite& out = job.out;
  const CompositeBlock& B = *job.B;
  const size_t K = job.nbs.size();
  std::vector<uint8_t> reached(K, 0);
  for (size_t w = 0; w < job.work.size(); ++w) {
    out.evaluations += job.evaluations[w];
    out.planeFallbacks += job.fallbacks[w];
    out.facingLookups += job.facing[w];
    out.behindPlane += job.behind[w];
    for (size_t k = 0; k < K; ++k) reached[k] |= job.reachedBy[w * K + k];
  }
  for (size_t k = 0; k < K; ++k)
    if (reached[k]) out.neighbours.push_back(job.nbs[k].instance);
  const size_t N = size_t(B.width) * B.height;
  for (size_t t = 0; t < N; ++t) {
    out.changedTexels += out.visibility[t] != B.visibility[t];
    if (B.covered[t]) out.minV = std::min(out.minV, out.visibility[t]);
  }
}

}  // namespace

BlockPrep::BlockPrep(const CompositeBlock& B) {
  const size_t N = size_t(B.width) * size_t(B.height);
  const int tilesX = (B.width + kTile - 1) / kTile, tilesY = (B.height + kTile - 1) / kTile;
  tileBoxes.resize(size_t(tilesX) * size_t(tilesY));
  for (int y = 0; y < B.height; ++y)
    for (int x = 0; x < B.width; ++x) {
      const size_t t = size_t(y) * B.width + x;
      if (!B.surface[t]) continue;
      texelBounds.extend(B.position[t]);
      tileBoxes[size_t(y / kTile) * size_t(tilesX) + size_t(x / kTile)].extend(B.position[t]);
    }
  const AoGrid* g = B.grid;
  if (!g || !g->hasDirection) return;  // only a directional grid's block can own points
  // The block-space box of its grid's interior points, grown by half a cell (the nearest grid point of a
  // position within it may be interior).
  for (int k = 0; k < g->res.z; ++k)
    for (int j = 0; j < g->res.y; ++j)
      for (int i = 0; i < g->res.x; ++i) {
        const size_t n = g->index(i, j, k);
        if (g->A[n] > 0.0f && g->d[n] == glm::vec3(0.0f)) interiorBox.extend(glm::vec3(g->position(i, j, k)));
      }
  if (!interiorBox.empty()) {
    const glm::vec3 half = 0.5f * g->bounds.size() / glm::max(glm::vec3(g->res - 1), glm::vec3(1.0f));
    interiorBox.lo -= half, interiorBox.hi += half;
  }
  // Whether the block is its bounding box (every covered texel lies on a face of the box of the covered
  // texels, to 1e-4 of its largest extent: a floor tile, a wall panel, a crate), and that box. Such a
  // block's solid is the inside of its box, which its grid cannot show where the block is thinner than a
  // grid cell (a floor slab's grid layers fall on its faces and none inside it): then a point strictly
  // inside the box is inside the solid.
  if (!B.position || !B.covered) return;
  Box3 box;
  for (size_t t = 0; t < N; ++t)
    if (B.covered[t]) box.extend(B.position[t]);
  if (box.empty()) return;
  const glm::vec3 size = box.size();
  const float tol = 1e-4f * std::max(size.x, std::max(size.y, size.z));
  bool onFaces = tol > 0.0f;
  for (size_t t = 0; t < N && onFaces; ++t) {
    if (!B.covered[t]) continue;
    const glm::vec3& q = B.position[t];
    bool on = false;
    for (int a = 0; a < 3; ++a) on = on || std::fabs(q[a] - box.lo[a]) <= tol || std::fabs(q[a] - box.hi[a]) <= tol;
    onFaces = on;
  }
  if (!onFaces) return;
  // Shrunk by the tolerance: a point on a face (a neighbour's grid layer on a floor's top) is outside.
  box.lo += tol, box.hi -= tol;
  if (box.lo.x < box.hi.x && box.lo.y < box.hi.y && box.lo.z < box.hi.z) solidBox = box;
}

void compositeLevel(const std::vector<CompositeBlock>& blocks, const std::vector<CompositeInstance>& instances,
                    const CompositeOptions& opt, const std::function<void(InstanceComposite&&)>& sink,
                    const ProgressFn& progress) {
  // Per block: its BlockPrep, the caller's or made here once.
  std::vector<const BlockPrep*> preps(blocks.size(), nullptr);
  std::vector<std::unique_ptr<BlockPrep>> madePreps(blocks.size());
  parallelFor(opt.parallel, blocks.size(), 1, [&](size_t b, size_t e) {
    for (size_t k = b; k < e; ++k) {
      if (!blocks[k].prep) madePreps[k] = std::make_unique<BlockPrep>(blocks[k]);
      preps[k] = blocks[k].prep ? blocks[k].prep : madePreps[k].get();
    }
  });
  // World grid boxes of the instances that cast occlusion.
  std::vector<Box3> gridBoxes(instances.size());
  for (size_t i = 0; i < instances.size(); ++i) {
    const AoGrid* g = blocks[instances[i].block].grid;
    if (g) gridBoxes[i] = transformBox(g->bounds, instances[i].transform);
  }
  BoxIndex index(gridBoxes);
  std::vector<size_t> order;
  if (opt.only) {
    order = *opt.only;
    std::sort(order.begin(), order.end());
    order.erase(std::unique(order.begin(), order.end()), order.end());
    if (!order.empty() && order.back() >= instances.size()) throw std::out_of_range("compositeLevel: instance out of range");
  } else {
    order.resize(instances.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  }
  // Owner tables only for the grids that the instances composited here read (all of them for a whole level).
  std::vector<char> need(instances.size(), opt.only ? 0 : 1);
  if (opt.only)
    for (size_t i : order)
      if (!preps[size_t(instances[i].block)]->texelBounds.empty())
        for (uint32_t j : index.overlapping(transformBox(preps[size_t(instances[i].block)]->texelBounds, instances[i].transform))) need[j] = 1;
  const OwnerTables owners = opt.lookup == GridLookup::Plane
                                 ? gridPointOwners(blocks, preps, instances, gridBoxes, index, need, opt.ownerCache, opt.parallel)
                                 : OwnerTables(instances.size());
  // Per block grid that the composited instances can read: its lookup frame (packed points), the
  // caller's or made here once.
  std::vector<const GridFrame*> frames(blocks.size(), nullptr);
  std::vector<std::unique_ptr<GridFrame>> madeFrames(blocks.size());
  if (opt.lookup == GridLookup::Plane) {
    std::vector<char> read(blocks.size(), 0);
    for (size_t j = 0; j < instances.size(); ++j)
      if (need[j] && blocks[instances[j].block].grid) read[size_t(instances[j].block)] = 1;
    parallelFor(opt.parallel, blocks.size(), 1, [&](size_t b, size_t e) {
      for (size_t k = b; k < e; ++k) {
        if (!read[k]) continue;
        if (!blocks[k].frame) madeFrames[k] = std::make_unique<GridFrame>(*blocks[k].grid);
        frames[k] = blocks[k].frame ? blocks[k].frame : madeFrames[k].get();
      }
    });
  }
  // Instances are composited in batches (about kBatchTexels texels of maps): each batch's setup, then all
  // of its tiles in one parallel loop (no fork and join per instance: a level of small maps kept the
  // threads waiting between instances), then its results go to the sink in ascending order. Memory stays
  // at one batch of maps.
  size_t totalTiles = 0;  // progress counts tiles
  for (size_t i : order) totalTiles += preps[size_t(instances[i].block)]->tileBoxes.size();
  ProgressTracker tracker(progress, "assembly", totalTiles);
  const CallContext context{blocks, instances, gridBoxes, index, owners, frames, opt};
  std::vector<InstanceJob> jobs;
  std::vector<size_t> firstWork;  // per job of the batch, the index of its first tile in the batch's loop
  for (size_t next = 0; next < order.size();) {
    size_t batchEnd = next, texels = 0;
    while (batchEnd < order.size() && (batchEnd == next || (texels < kBatchTexels && batchEnd - next < kBatchInstances))) {
      const CompositeBlock& B = blocks[instances[order[batchEnd]].block];
      texels += size_t(B.width) * size_t(B.height);
      ++batchEnd;
    }
    jobs.clear();
    jobs.resize(batchEnd - next);
    parallelFor(opt.parallel, jobs.size(), 1, [&](size_t b, size_t e) {
      for (size_t k = b; k < e; ++k) prepareJob(jobs[k], order[next + k], *preps[size_t(instances[order[next + k]].block)], context);
    });
    firstWork.assign(jobs.size() + 1, 0);
    for (size_t k = 0; k < jobs.size(); ++k) firstWork[k + 1] = firstWork[k] + jobs[k].work.size();
    parallelFor(opt.parallel, firstWork.back(), 1, [&](size_t workBegin, size_t workEnd) {
      TileScratch scratch;
      size_t k = size_t(std::upper_bound(firstWork.begin(), firstWork.end(), workBegin) - firstWork.begin()) - 1;
      for (size_t f = workBegin; f != workEnd; ++f) {
        while (f >= firstWork[k + 1]) ++k;
        compositeTile(jobs[k], f - firstWork[k], opt, scratch);
      }
      tracker.add(workEnd - workBegin);
    });
    parallelFor(opt.parallel, jobs.size(), 1, [&](size_t b, size_t e) {
      for (size_t k = b; k < e; ++k) finishJob(jobs[k]);
    });
    for (InstanceJob& job : jobs) {
      tracker.add(job.prep->tileBoxes.size() - job.work.size());
      sink(std::move(job.out));
    }
    next = batchEnd;
  }
}

}  // namespace aobake
