#pragma once
// Updating a precomputed nearest-site grid in place when sites are added or removed, instead of
// rebuilding it: the incremental brushfire of Lau, Sprunk and Burgard, "Efficient grid-based
// spatial representations for robot navigation in dynamic environments" (RAS 2013), on the
// grids of LookupGrid2 (2D, dense) and VoxelHash3 (3D, hashed blocks). The cost of an update
// follows the cells whose nearest site changes, never the size of the map.
//
//  - insertSite: the cells where the new site is nearer than their stored one (within reach)
//    form one region around it; a wavefront from the site's cell claims them.
//  - removeSite: the cells of the removed site (all within its reach) are cleared, then each
//    is given the nearest of the sites of the cells bordering them.
//  - relabelSite: the cells of one site are given another index (after a swap-remove).
//  - moveSite: a site moved (a map point refined by averaging): its cells are re-assigned
//    as in removeSite, with the site at its new place among the candidates, then its
//    wavefront runs as in insertSite.
// As in the build's brushfire, "nearest" is decided cell by cell over grid neighbours, so a
// cell may keep a site slightly further than the true nearest (well under a cell); the
// distance a query returns is always exact (storedNearest).
// Limit: a point that is nearest to no cell centre (a second point within the same cell as a
// nearer one) owns no cell, so removing the point that shadows it does not bring it back.
// The map updaters add at most one point per cell or voxel (drl/mapping/), so the maps they
// change have no such points; a map denser than its search resolution should be thinned to
// it before points are removed.
//
// The grid is any type with this interface (Cell is a flat cell index):
//   using Vec;                                      Eigen vector of the grid's dimension
//   bool cellOf(const Vec& p, std::size_t& cell) const;    false outside the grid
//   template <class F> void forNeighbours(std::size_t cell, F f) const;  8 / 26 neighbours
//   template <class F> void forCellsWithinReach(const Vec& p, F f) const;  every cell that
//                                                  can hold a site at p (a box of reach)
//   std::int32_t site(std::size_t cell) const;     stored point index or -1
//   void setSite(std::size_t cell, std::int32_t k);
//   Vec centre(std::size_t cell) const;
//   const Vec& sitePoint(std::int32_t k) const;
//   float reachSquared() const;                    cells further from their site stay -1
// and optionally, where the grid keeps bounds of each site's cells (VoxelHash3):
//   template <class F> void takeCellsOfSite(std::int32_t k, F f);  every cell that may hold
//                                                  site k, instead of forCellsWithinReach
// The scratch vectors are reused between calls (no allocation once they have grown).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/search/nearest.hpp"

namespace drl::detail {

struct BrushfireScratch {
  std::vector<std::size_t> queue;
  std::vector<std::size_t> region;
  std::vector<std::int32_t> candidates;
};

/// Whether site k is nearer to `cell` than the cell's stored site (and within reach).
template <class Grid>
bool claims(const Grid& g, std::size_t cell, std::int32_t k) {
  const std::int32_t current = g.site(cell);
  if (current == k) return false;
  const auto centre = g.centre(cell);  // once for both distances
  const float d = squaredDistance(centre, g.sitePoint(k));
  if (d > g.reachSquared()) return false;
  return current < 0 || d < squaredDistance(centre, g.sitePoint(current));
}

/// Wavefront from the queued cells: each passes its site on to the neighbours it claims.
template <class Grid>
void propagate(Grid& g, BrushfireScratch& s) {
  for (std::size_t head = 0; head < s.queue.size(); ++head) {
    const std::size_t c = s.queue[head];
    const std::int32_t k = g.site(c);
    if (k < 0) continue;
    g.forNeighbours(c, [&](std::size_t n) {
      if (claims(g, n, k)) {
        g.setSite(n, k);
        s.queue.push_back(n);
      }
    });
  }
  s.queue.clear();
}

/// Cells holding site k, into s.region, each marked -2 (the caller sets what they become).
/// Every cell within reach of the site is looked at, not only those connected to its own
/// cell: the cell-by-cell wavefront can leave a site a few cells cut off from the rest of
/// its region, and a stale index left there would name another point after a swap-remove.
template <class Grid>
void collectRegion(Grid& g, std::int32_t k, BrushfireScratch& s) {
  s.region.clear();
  const auto take = [&](std::size_t c) {
    if (g.site(c) != k) return;
    g.setSite(c, -2);
    s.region.push_back(c);
  };
  if constexpr (requires { g.takeCellsOfSite(k, take); }) {
    g.takeCellsOfSite(k, take);
  } else {
    g.forCellsWithinReach(g.sitePoint(k), take);
  }
}

/// Site k's own cell and its neighbours, where k is nearer than their stored site: given k
/// and queued for the wavefront.
template <class Grid>
void seedSite(Grid& g, std::int32_t k, BrushfireScratch& s) {
  std::size_t c0;
  if (!g.cellOf(g.sitePoint(k), c0)) return;
  auto seed = [&](std::size_t c) {
    if (claims(g, c, k)) {
      g.setSite(c, k);
      s.queue.push_back(c);
    }
  };
  seed(c0);
  g.forNeighbours(c0, seed);
}

template <class Grid>
void insertSite(Grid& g, std::int32_t k, BrushfireScratch& s) {
  seedSite(g, k, s);
  propagate(g, s);
}

/// The sites of the cells bordering s.region (the Voronoi neighbours of the site whose region
/// it was), into s.candidates, each once.
template <class Grid>
void collectBorderSites(const Grid& g, BrushfireScratch& s) {
  s.candidates.clear();
  for (std::size_t c : s.region) {
    g.forNeighbours(c, [&](std::size_t n) {
      const std::int32_t t = g.site(n);
      if (t < 0 || (!s.candidates.empty() && s.candidates.back() == t)) return;
      for (std::int32_t have : s.candidates)
        if (have == t) return;
      s.candidates.push_back(t);
    });
  }
}

/// Gives each cell of s.region the nearest of s.candidates within reach (or none). Each cell
/// picks its best candidate directly rather than through a wavefront: a wavefront from the
/// border can be blocked by a nearer site's cells before it reaches cells it should own.
/// The cells given site `queued` go on the wavefront queue.
template <class Grid>
void assignRegion(Grid& g, BrushfireScratch& s, std::int32_t queued) {
  const float reach2 = g.reachSquared();
  for (std::size_t c : s.region) {
    std::int32_t best = -1;
    float best_d = reach2;
    const auto centre = g.centre(c);
    for (std::int32_t t : s.candidates) {
      const float d = squaredDistance(centre, g.sitePoint(t));
      if (d <= best_d) {
        best_d = d;
        best = t;
      }
    }
    g.setSite(c, best);
    if (best >= 0 && best == queued) s.queue.push_back(c);
  }
}

/// Clears the cells of site k and gives each the nearest of the sites bordering them (the
/// Voronoi neighbours of the removed site, which inherit its region). Site k itself is left
/// in the caller's point list (the caller removes it afterwards).
template <class Grid>
void removeSite(Grid& g, std::int32_t k, BrushfireScratch& s) {
  collectRegion(g, k, s);
  collectBorderSites(g, s);
  assignRegion(g, s, -1);
}

/// The cells of site `from` now name site `to` (the same point under a new index).
template <class Grid>
void relabelSite(Grid& g, std::int32_t from, std::int32_t to, BrushfireScratch& s) {
  collectRegion(g, from, s);
  for (std::size_t c : s.region) g.setSite(c, to);
}

/// Appends `p` to `points` as site size() and gives it the cells it is now nearest to.
template <class Grid, class Vec>
void appendSite(Grid& g, std::vector<Vec>& points, const Vec& p, BrushfireScratch& s) {
  points.push_back(p);
  insertSite(g, static_cast<std::int32_t>(points.size() - 1), s);
}

/// Removes site k of a structure whose sites index `points`, keeping the indices dense as
/// ReferenceMap::removePoint does: the last point takes index k (its cells are relabelled
/// before its position moves). Throws, naming `structure`, when there is no point k (the
/// structure is unchanged).
template <class Grid, class Vec>
void removeSiteMovingLast(Grid& g, std::vector<Vec>& points, std::int32_t k, BrushfireScratch& s,
                          const char* structure) {
  if (k < 0 || static_cast<std::size_t>(k) >= points.size())
    throw Error(std::string(structure) + ": no point " + std::to_string(k) + " to remove");
  removeSite(g, k, s);
  const auto last = static_cast<std::int32_t>(points.size() - 1);
  if (k != last) {
    relabelSite(g, last, k, s);
    points[static_cast<std::size_t>(k)] = points.back();
  }
  points.pop_back();
}

/// Throws, naming `structure`, unless site k exists and `p` is finite: what a move checks
/// before the structure grows to cover p, so that a refused move leaves it unchanged.
template <class Vec>
void checkMove(const std::vector<Vec>& points, std::int32_t k, const Vec& p,
               const char* structure) {
  if (!p.allFinite())
    throw Error(std::string(structure) + ": cannot move a point to a non-finite position");
  if (k < 0 || static_cast<std::size_t>(k) >= points.size())
    throw Error(std::string(structure) + ": no point " + std::to_string(k) + " to move");
}

/// Moves site k of a structure whose sites index `points` to `p` (the grid already covers p):
/// the cells it held go to the nearest of their bordering sites or to k at its new place, and
/// a wavefront from k's cells claims those it is now nearer to. The result of removing and
/// re-inserting the point, in one scan of its old reach instead of two (the removal's and the
/// swap's relabel; the insertion's wavefront runs either way), and the point keeps index k. Throws,
/// naming `structure`, as checkMove does (the structure is unchanged).
template <class Grid, class Vec>
void moveSite(Grid& g, std::vector<Vec>& points, std::int32_t k, const Vec& p, BrushfireScratch& s,
              const char* structure) {
  checkMove(points, k, p, structure);
  collectRegion(g, k, s);  // at the old position
  collectBorderSites(g, s);
  points[static_cast<std::size_t>(k)] = p;
  s.candidates.push_back(k);
  assignRegion(g, s, k);
  seedSite(g, k, s);
  propagate(g, s);
}

}  // namespace drl::detail
