// Map update (paper section 2.6): the search structures updated in place agree with rebuilt
// ones; point integration de-duplicates and keeps NaN out; the occupancy updater clears what
// has gone away and keeps the static map, inside a Localizer tracking a dynamic room.

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <drl/adapters/yaml_occupancy_grid.hpp>
#include <drl/io/map_server_writer.hpp>
#include <drl/mapping/occupancy_grid_updater.hpp>
#include <drl/mapping/point_integration.hpp>
#include <drl/pipeline/planar_localizer.hpp>
#include <drl/replay/dataset.hpp>
#include <drl/search/kdtree.hpp>
#include <drl/search/lookup_grid.hpp>
#include <drl/search/voxel_hash.hpp>
#include <drl/sim/dataset_simulator.hpp>
#include <drl/sim/synthetic_map.hpp>
#include <drl/sim/trajectory_generator.hpp>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "circling_room_program.hpp"
#include "planar_scene.hpp"
#include "pose_error_tally.hpp"
#include "test_support.hpp"

namespace test_map_update {

namespace {

/// Every query's answer against the exact nearest map point: found when the exact nearest is
/// well inside max_distance, and never further than `slack` beyond it; counts the queries
/// whose answer differs from a freshly built structure's.
template <class Search, class Vec, class Rng>
std::size_t checkAgainstExact(const Search& updated, const Search& rebuilt,
                              const std::vector<Vec>& points, float max_distance, float slack,
                              const Vec& lo, const Vec& hi, Rng& rng, int queries) {
  constexpr int kDim = Vec::RowsAtCompileTime;
  drl::KdTree<kDim> tree;
  tree.build(points, 10.0f);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::size_t differ = 0;
  for (int n = 0; n < queries; ++n) {
    Vec q;
    for (int a = 0; a < kDim; ++a) q[a] = lo[a] + (hi[a] - lo[a]) * u(rng);
    const drl::Nearest exact = tree.nearest(q);
    const drl::Nearest got = updated.nearest(q);
    const float exact_d = exact.found() ? std::sqrt(exact.squared_distance) : INFINITY;
    if (exact_d < max_distance - slack) {
      REQUIRE(got.found());
    }
    if (got.found()) {
      REQUIRE(got.index < static_cast<std::int32_t>(points.size()));
      // The distance returned is the exact distance to the point it names.
      REQUIRE(std::abs(std::sqrt(got.squared_distance) -
                       (points[static_cast<std::size_t>(got.index)] - q).norm()) < 1e-4f);
      REQUIRE(std::sqrt(got.squared_distance) <= exact_d + slack);
    }
    const drl::Nearest ref = rebuilt.nearest(q);
    if (ref.found() != got.found() ||
        (got.found() && std::abs(ref.squared_distance - got.squared_distance) > 1e-6f))
      ++differ;
  }
  return differ;
}

/// Points on a jittered lattice of `spacing` (at least a cell and a half apart, as the map
/// updaters keep them: see the limit in drl/search/dynamic_brushfire.hpp).
template <class Vec, class Rng>
std::vector<Vec> jitteredLattice(const Vec& lo, const Vec& hi, float spacing, float keep,
                                 Rng& rng) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<Vec> out;
  constexpr int kDim = Vec::RowsAtCompileTime;
  Eigen::Matrix<int, kDim, 1> n, i = Eigen::Matrix<int, kDim, 1>::Zero();
  for (int a = 0; a < kDim; ++a) n[a] = static_cast<int>((hi[a] - lo[a]) / spacing);
  while (true) {
    if (u(rng) < keep) {
      Vec p;
      for (int a = 0; a < kDim; ++a)
        p[a] = lo[a] + spacing * (static_cast<float>(i[a]) + 0.5f + 0.2f * (u(rng) - 0.5f));
      out.push_back(p);
    }
    int a = 0;
    while (a < kDim && ++i[a] == n[a]) i[a++] = 0;
    if (a == kDim) return out;
  }
}

enum class Churn { InsertRemove, Move };

/// Random insertions (from `pool`, not yet in the map) and removals mirrored on a plain
/// point list (removal = swap with last); or, with Churn::Move, random points moved to where
/// a pool point is (anywhere in the lattice: the old and the new place both change).
template <class Search, class Vec, class Rng>
void churn(Search& s, std::vector<Vec>& points, std::vector<Vec> pool, Rng& rng, int n, Churn how) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int k = 0; k < n && !pool.empty(); ++k) {
    if (how == Churn::Move) {
      const auto r = static_cast<std::size_t>(u(rng) * static_cast<float>(points.size() - 1));
      s.move(static_cast<std::int32_t>(r), pool.back());
      points[r] = pool.back();
      pool.pop_back();
      continue;
    }
    s.insert(pool.back());
    points.push_back(pool.back());
    pool.pop_back();
    const auto r = static_cast<std::size_t>(u(rng) * static_cast<float>(points.size() - 1));
    s.remove(static_cast<std::int32_t>(r));
    points[r] = points.back();
    points.pop_back();
  }
}

/// Builds `Search` on half of a jittered lattice, churns it in place with the other half and
/// returns how many of `queries` random queries it answers unlike a structure rebuilt on the
/// same points (after checking every answer against the exact nearest point).
template <class Search, class Vec, class Rng>
std::size_t churnAgainstRebuilt(const Vec& lo, const Vec& hi, float spacing, float keep,
                                float resolution, float max_distance, int churns, Rng& rng,
                                Churn how = Churn::InsertRemove) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<Vec> points, pool;
  for (const auto& p : jitteredLattice(lo, hi, spacing, keep, rng))
    (u(rng) < 0.5f ? points : pool).push_back(p);
  Search updated;
  updated.resolution = resolution;
  updated.build(points, max_distance);
  std::shuffle(pool.begin(), pool.end(), rng);
  churn(updated, points, pool, rng, churns, how);
  REQUIRE(updated.points() == points);
  Search rebuilt;
  rebuilt.resolution = resolution;
  rebuilt.build(points, max_distance);
  // One cell diagonal: both quantise the choice of point to the cell.
  const float slack = resolution * std::sqrt(static_cast<float>(Vec::RowsAtCompileTime));
  return checkAgainstExact(updated, rebuilt, points, max_distance, slack, lo, hi, rng, 20000);
}

}  // namespace

TEST_CASE("lookup grid and voxel hash updated in place answer like rebuilt ones") {
  std::mt19937 rng(7);
  SECTION("2D lookup grid") {
    // Half the lattice is the map, the other half is inserted while map points are removed.
    const std::size_t differ = churnAgainstRebuilt<drl::LookupGrid2>(
        Eigen::Vector2f(0, 0), Eigen::Vector2f(6, 4), 0.04f, 0.3f, 0.02f, 0.3f, 1500, rng);
    CHECK(differ < 200);  // < 1 %: both quantise the choice of point to the cell
  }
  SECTION("2D lookup grid grows for points beyond it") {
    drl::LookupGrid2 grid;
    grid.resolution = 0.05f;
    grid.build({{0.0f, 0.0f}, {1.0f, 1.0f}}, 0.5f);
    const std::uint64_t before = grid.revision();
    grid.insert({25.0f, -7.0f});
    CHECK(grid.revision() != before);
    const drl::Nearest n = grid.nearest({25.1f, -7.1f});
    REQUIRE(n.found());
    CHECK(n.index == 2);
    CHECK(grid.nearest({0.1f, 0.1f}).index == 0);  // old cells kept their place
    CHECK_THROWS_WITH(grid.insert({NAN, 0.0f}), Catch::Contains("non-finite"));
    CHECK_THROWS_WITH(grid.remove(3), Catch::Contains("no point 3"));
    CHECK_THROWS_WITH(grid.move(3, {0.0f, 0.0f}), Catch::Contains("no point 3"));
    CHECK_THROWS_WITH(grid.move(0, {0.0f, NAN}), Catch::Contains("non-finite"));
    CHECK(grid.size() == 3u);
    grid.move(0, {-30.0f, 12.0f});  // beyond the grid: it grows
    CHECK(grid.nearest({-30.1f, 12.1f}).index == 0);
    CHECK_FALSE(grid.nearest({0.1f, 0.1f}).found());  // nothing left near the old place
  }
  SECTION("2D lookup grid, points moved") {
    const std::size_t differ =
        churnAgainstRebuilt<drl::LookupGrid2>(Eigen::Vector2f(0, 0), Eigen::Vector2f(6, 4), 0.04f,
                                              0.3f, 0.02f, 0.3f, 1500, rng, Churn::Move);
    CHECK(differ < 200);  // the same bar as insertions and removals
  }
  SECTION("3D voxel hash, points moved") {
    const std::size_t differ =
        churnAgainstRebuilt<drl::VoxelHash3>(Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(3, 2, 1.5f),
                                             0.1f, 0.5f, 0.05f, 0.2f, 500, rng, Churn::Move);
    CHECK(differ < 400);
    drl::VoxelHash3 hash;
    hash.build({{0.0f, 0.0f, 0.0f}}, 0.2f);
    CHECK_THROWS_WITH(hash.move(1, {0.0f, 0.0f, 0.0f}), Catch::Contains("no point 1"));
    CHECK_THROWS_WITH(hash.move(0, {INFINITY, 0.0f, 0.0f}), Catch::Contains("non-finite"));
    CHECK(hash.nearest({0.01f, 0.0f, 0.0f}).index == 0);
  }
  SECTION("3D voxel hash") {
    const std::size_t differ = churnAgainstRebuilt<drl::VoxelHash3>(
        Eigen::Vector3f(0, 0, 0), Eigen::Vector3f(3, 2, 1.5f), 0.1f, 0.5f, 0.05f, 0.2f, 500, rng);
    CHECK(differ < 400);  // < 2 %: the rebuild is exact per voxel, the update a wavefront
  }
}

TEST_CASE("point integration adds each voxel once and never a non-finite point") {
  drl::PlanarMap<> map;
  // Coordinates at voxel centres, so that no point sits on a voxel boundary.
  for (int k = 0; k <= 100; ++k) map.points.emplace_back(0.05f * k + 0.025f, 0.025f);  // 5 m wall
  map.build(0.5f);
  drl::PointIntegrationConfig c;
  c.voxel_size = 0.05f;
  std::vector<Eigen::Vector2f> cloud;
  for (int k = 0; k <= 40; ++k) cloud.emplace_back(0.05f * k + 0.03f, 0.02f);    // on the wall
  for (int k = 0; k <= 20; ++k) cloud.emplace_back(1.025f, 1.025f + 0.05f * k);  // a new wall
  cloud.emplace_back(NAN, 1.0f);
  drl::MapUpdate<Eigen::Vector2f> u;
  u.cloud = cloud;

  SECTION("outliers only: the new wall, once") {
    drl::PointIntegration<2> up(c);
    CHECK(up.update(map, u));
    CHECK(map.points.size() == 101u + 21u);
    CHECK_FALSE(up.update(map, u));  // the same scan again adds nothing
    CHECK(map.points.size() == 101u + 21u);
    CHECK(map.search.nearest({1.0f, 1.5f}).found());
    for (const auto& p : map.points) CHECK(p.allFinite());
  }
  SECTION("inliers only: nothing new where the wall already has a point per voxel") {
    c.mode = drl::MapUpdateMode::PointsInliers;
    drl::PointIntegration<2> up(c);
    up.update(map, u);
    CHECK(map.points.size() == 101u);
  }
  SECTION("full: both, each voxel once") {
    c.mode = drl::MapUpdateMode::PointsFull;
    drl::PointIntegration<2> up(c);
    up.update(map, u);
    CHECK(map.points.size() == 101u + 21u);
  }
  SECTION("a map with normals gets no point without a normal") {
    map.normals.assign(map.points.size(), Eigen::Vector2f(0.0f, 1.0f));
    cloud.emplace_back(3.0f, 2.0f);  // alone: no neighbour within normal_radius
    u.cloud = cloud;
    u.sensor_origin = Eigen::Vector3d(0.5, 1.5, 0.0);
    drl::PointIntegration<2> up(c);
    CHECK(up.update(map, u));
    REQUIRE(map.hasNormals());
    CHECK(map.points.size() == 101u + 21u);  // the new wall, not the lone point
    for (std::size_t k = 101; k < map.points.size(); ++k) {
      CHECK(map.normals[k].x() < -0.99f);  // the wall runs along y; the sensor is at -x
    }
  }
  SECTION("bad parameters are refused by name") {
    c.voxel_size = 0.0f;
    CHECK_THROWS_WITH(drl::PointIntegration<2>(c), Catch::Contains("voxel_size"));
  }
}

namespace {

/// Merging (merge_limit): a wall whose map points carry range noise, seen again and again with
/// new noise. Returns near a point are averaged into it, so the points converge to the wall
/// and none is added (points-outliers). Returns the mean distance of the map points from the
/// wall before and after 60 scans, and checks the search structure still answers with the map's
/// own points at their exact distances.
template <class Map>
std::pair<double, double> mergedWall(Map& map, std::uint32_t merge_limit, std::mt19937& rng) {
  using Vec = typename Map::Vec;
  constexpr int kDim = Vec::RowsAtCompileTime;
  std::normal_distribution<float> noise(0.0f, 0.01f);  // 1 cm across the wall
  const auto point = [&](int k) {
    Vec p = Vec::Zero();
    p[0] = 0.04f * static_cast<float>(k) + 0.02f;
    if constexpr (kDim == 3) p[2] = 0.5f;
    p[1] = 1.0f + noise(rng);  // the wall is y = 1
    return p;
  };
  for (int k = 0; k < 100; ++k) map.points.push_back(point(k));
  map.build(0.3f);
  const auto wall_error = [&] {
    double e = 0.0;
    for (const Vec& p : map.points) e += std::abs(p[1] - 1.0f);
    return e / static_cast<double>(map.points.size());
  };
  const double before = wall_error();
  drl::PointIntegrationConfig c;
  c.voxel_size = 0.02f;
  c.inlier_distance = 0.1f;  // every return is near the wall's points (none is added)
  c.merge_limit = merge_limit;
  drl::PointIntegration<kDim> up(c);
  std::vector<Vec> scan;
  drl::MapUpdate<Vec> u;
  for (int s = 0; s < 60; ++s) {
    scan.clear();
    for (int k = 0; k < 100; ++k) scan.push_back(point(k));
    u.cloud = scan;
    up.update(map, u);
  }
  CHECK(map.points.size() == 100u);  // averaged in, never added
  for (const Vec& p : map.points) {
    const Vec q = p + Vec::Constant(0.004f);
    const drl::Nearest n = map.search.nearest(q);
    REQUIRE(n.found());
    CHECK(n.squared_distance ==
          Approx((map.points[static_cast<std::size_t>(n.index)] - q).squaredNorm()).epsilon(1e-4));
    CHECK(n.squared_distance <= (q - p).squaredNorm() * 1.0001f);
  }
  return {before, wall_error()};
}

}  // namespace

TEST_CASE("point integration with merge_limit averages returns into the map's points") {
  std::mt19937 rng(7);
  SECTION("3D voxel hash: small moves are nudges") {
    drl::ReferenceMap<3, drl::VoxelHash3> map;
    map.search.resolution = 0.02f;
    const auto [before, after] = mergedWall(map, 100, rng);
    INFO("wall error " << before * 1e3 << " -> " << after * 1e3 << " mm");
    CHECK(before > 0.006);
    CHECK(after < 0.3 * before);
  }
  SECTION("2D lookup grid: points re-inserted") {
    drl::PlanarMap<> map;
    const auto [before, after] = mergedWall(map, 100, rng);
    INFO("wall error " << before * 1e3 << " -> " << after * 1e3 << " mm");
    CHECK(after < 0.3 * before);
  }
  SECTION("off (DRL's integration): the points stay where their first return put them") {
    drl::ReferenceMap<3, drl::VoxelHash3> map;
    map.search.resolution = 0.02f;
    const auto [before, after] = mergedWall(map, 0, rng);
    CHECK(after == Approx(before));
  }
  SECTION("merge_limit is checked by name") {
    drl::PointIntegrationConfig c;
    c.merge_limit = 70000;
    CHECK_THROWS_WITH(drl::PointIntegration<3>(c), Catch::Contains("merge_limit"));
  }
}

namespace {

/// The dynamic room: the map was drawn with the box at (2..3, 1..1.6), which has since been
/// taken away; a cabinet was brought in at (8..8.6, 1.5..2.1); a person (0.3 m square) walks
/// across at 1 m/s.
std::vector<drl::test::Segment> worldAt(double t, bool with_person) {
  std::vector<drl::test::Segment> s;
  auto poly = [&](std::vector<Eigen::Vector2d> p) {
    for (std::size_t i = 0; i < p.size(); ++i) s.push_back({p[i], p[(i + 1) % p.size()]});
  };
  poly({{0, 0}, {10, 0}, {10, 6}, {0, 6}});
  poly({{7, 4}, {7.4, 4}, {7.4, 4.4}, {7, 4.4}});  // pillar
  s.push_back({{5, 6}, {5, 4.5}});                 // L-shaped wall
  s.push_back({{5, 4.5}, {6.5, 4.5}});
  poly({{8, 1.5}, {8.6, 1.5}, {8.6, 2.1}, {8, 2.1}});  // cabinet, not in the map
  if (with_person) {
    const double x = 1.0 + std::fmod(t, 8.0);  // walks along y = 4.5 .. 4.8
    poly({{x, 4.5}, {x + 0.3, 4.5}, {x + 0.3, 4.8}, {x, 4.8}});
  }
  return s;
}

drl::OccupancyGrid rasterize5cm(const std::vector<drl::test::Segment>& s) {
  return drl::test::rasterize(s, 0.05);
}

struct DynamicRun : drl::test::PoseErrorTally {
  int wrong = 0;
  // Of the removed box's cells whose free space a beam crossed: cleared within 5 scans of
  // that, and at the end; of the cells in both maps: still occupied at the end.
  double removed_cleared_within5 = 0.0, removed_cleared = 0.0, static_kept = 0.0;
  double added_found = 0.0;
  int removed_seen = 0;
};

/// Whether a beam from `o` to `e` (world frame) shows the free space of the removed box's
/// cell at `centre` (resolution `res`): it passes within half a cell of the centre, on the
/// segment, crossing the box face through the cell at 30 degrees or more (a beam running
/// along the face does not show what is inside the cell).
bool showsFree(const Eigen::Vector2d& o, const Eigen::Vector2d& e, const Eigen::Vector2d& centre,
               double res) {
  const Eigen::Vector2d d = e - o;
  const double len = d.norm();
  const Eigen::Vector2d u = d / len;
  const double along = u.dot(centre - o);
  if (along < 0.0 || along > len - res) return false;
  const Eigen::Vector2d off = centre - o - along * u;
  if (off.norm() > 0.5 * res) return false;
  // The box's faces are axis-aligned: horizontal faces at y = 1 and 1.6, vertical at x = 2, 3.
  const bool horizontal = std::abs(centre.y() - 1.0) < res || std::abs(centre.y() - 1.6) < res;
  const bool vertical = std::abs(centre.x() - 2.0) < res || std::abs(centre.x() - 3.0) < res;
  const double sin_h = std::abs(u.y()), sin_v = std::abs(u.x());
  return (horizontal && sin_h >= 0.5) || (vertical && sin_v >= 0.5);
}

using Updating =
    drl::Override<drl::PlanarPolicies<>, drl::WithMapUpdater<drl::OccupancyGridUpdater>>;

/// Drives an ellipse around the room centre; tracks with `Localizer` on `map_grid`.
template <class Localizer, class Make>
DynamicRun drive(const drl::OccupancyGrid& map_grid, Make make, bool with_person) {
  auto cfg = drl::test::withoutWallTimeLimits(drl::PlanarPipelineConfig{});
  Localizer loc = make(map_grid, cfg);
  std::mt19937 rng(3);
  std::normal_distribution<double> odo_noise(0.0, 0.005);
  auto truth = [](double t) {
    const double a = 0.25 * t;
    return drl::makePose2(5.0 + 2.5 * std::cos(a), 2.7 + 1.2 * std::sin(a), a + M_PI / 2);
  };
  const drl::OccupancyGrid given = rasterize5cm(drl::test::roomSegments());
  const drl::OccupancyGrid now = rasterize5cm(worldAt(0.0, false));
  // The box's cells: occupied in the given map, free in the world.
  std::vector<Eigen::Vector2i> removed;
  for (int j = 0; j < given.height; ++j)
    for (int i = 0; i < given.width; ++i)
      if (given.at(i, j) == drl::OccupancyGrid::kOccupied &&
          now.at(i, j) != drl::OccupancyGrid::kOccupied)
        removed.emplace_back(i, j);
  std::vector<int> first_seen(removed.size(), -1), cleared_at(removed.size(), -1);
  DynamicRun r;
  loc.setPose(drl::toPose3(truth(0.0)), 0.0);
  drl::Pose2 odometry = truth(0.0);
  const int scans = 250;  // 25 s at 10 Hz, most of a lap
  for (int k = 0; k < scans; ++k) {
    const double t = 0.1 * k;
    const drl::Pose2 gt = truth(t);
    if (k > 0) {  // odometry: the true step with noise
      const drl::Pose2 step = truth(t - 0.1).inverse(Eigen::Isometry) * gt;
      odometry =
          odometry * step * drl::makePose2(odo_noise(rng), odo_noise(rng), 0.2 * odo_noise(rng));
    }
    const auto scan = drl::test::scanFrom(worldAt(t, with_person), gt, 720, 0.01, 100 + k);
    const auto err = r.add(loc.update(scan, drl::toPose3(odometry), t), gt.translation());
    if (!err) continue;
    r.wrong += *err > 0.10;
    if constexpr (Localizer::kHasMapUpdate) {
      const drl::OccupancyGrid& g = loc.map_updater.grid();
      for (std::size_t b = 0; b < removed.size(); ++b) {
        const Eigen::Vector2d c = given.cellCenter(removed[b].x(), removed[b].y());
        if (first_seen[b] < 0)
          for (const auto& p : scan)
            if (showsFree(gt.translation(), gt * p.head<2>().cast<double>(), c, given.resolution)) {
              first_seen[b] = k;
              break;
            }
        if (cleared_at[b] < 0 &&
            g.at(removed[b].x(), removed[b].y()) != drl::OccupancyGrid::kOccupied)
          cleared_at[b] = k;
      }
      if (k == scans - 1) {
        std::size_t cleared = 0, kept_total = 0, kept = 0, added = 0, found = 0;
        int seen = 0, within5 = 0;
        for (std::size_t b = 0; b < removed.size(); ++b) {
          cleared += g.at(removed[b].x(), removed[b].y()) != drl::OccupancyGrid::kOccupied;
          if (first_seen[b] < 0) continue;
          ++seen;
          within5 += cleared_at[b] >= 0 && cleared_at[b] - first_seen[b] <= 4;
        }
        for (int j = 0; j < given.height; ++j)
          for (int i = 0; i < given.width; ++i) {
            const bool was = given.at(i, j) == drl::OccupancyGrid::kOccupied;
            const bool is = now.at(i, j) == drl::OccupancyGrid::kOccupied;
            const bool occupied = g.at(i, j) == drl::OccupancyGrid::kOccupied;
            if (was && is) kept_total += 1, kept += occupied;
            if (!was && is) added += 1, found += occupied;
          }
        r.removed_seen = seen;
        r.removed_cleared_within5 = seen ? static_cast<double>(within5) / seen : 0.0;
        r.removed_cleared = static_cast<double>(cleared) / static_cast<double>(removed.size());
        r.static_kept = static_cast<double>(kept) / static_cast<double>(kept_total);
        r.added_found = static_cast<double>(found) / static_cast<double>(added);
      }
    }
  }
  return r;
}

}  // namespace

TEST_CASE("dynamic room, 3 DoF: the occupancy updater clears what was taken away") {
  const drl::OccupancyGrid stale = rasterize5cm(drl::test::roomSegments());  // has the box
  const drl::OccupancyGrid correct = rasterize5cm(worldAt(0.0, false));      // has the cabinet
  using Static = drl::PlanarLocalizer<>;
  auto make_static = [](const drl::OccupancyGrid& g, const drl::PlanarPipelineConfig& c) {
    return drl::makePlanarLocalizer<Static>(g, c);
  };
  // The factory gives the updater the grid and c.map_update.occupancy (DRL's values).
  auto make_updating = [](const drl::OccupancyGrid& g, const drl::PlanarPipelineConfig& c) {
    return drl::makePlanarLocalizer<drl::Localizer<Updating>>(g, c);
  };
  const DynamicRun with_correct_map = drive<Static>(correct, make_static, true);
  const DynamicRun without_update = drive<Static>(stale, make_static, true);
  const DynamicRun with_update = drive<drl::Localizer<Updating>>(stale, make_updating, true);
  WARN("correct map: " << with_correct_map.accepted << "/" << with_correct_map.scans
                       << " accepted, mean error " << with_correct_map.meanError() * 1e3 << " mm");
  WARN("stale map, no update: " << without_update.accepted << "/" << without_update.scans
                                << " accepted, mean error " << without_update.meanError() * 1e3
                                << " mm");
  WARN("stale map, occupancy update: "
       << with_update.accepted << "/" << with_update.scans << " accepted, mean error "
       << with_update.meanError() * 1e3 << " mm; of the box cells seen free ("
       << with_update.removed_seen << "), cleared within 5 scans "
       << with_update.removed_cleared_within5 * 100 << " %; box cells cleared at the end "
       << with_update.removed_cleared * 100 << " %; static cells kept "
       << with_update.static_kept * 100 << " %; cabinet cells added "
       << with_update.added_found * 100 << " %");
  CHECK(with_update.wrong == 0);
  CHECK(without_update.wrong == 0);
  CHECK(with_update.accepted >= with_correct_map.accepted - 2);
  CHECK(with_update.removed_seen > 0);
  CHECK(with_update.removed_cleared_within5 >= 0.95);
  CHECK(with_update.removed_cleared >= 0.95);
  CHECK(with_update.static_kept >= 0.99);
  CHECK(with_update.meanError() <= 1.10 * with_correct_map.meanError());
}

namespace {

/// The room without furniture but for a pillar and an L-shaped wall; its right wall has a
/// 1.5 m doorway (y 2.25 .. 3.75), closed by a door in the map and open in the world, onto
/// space with nothing within the laser's range.
std::vector<drl::test::Segment> doorRoom(bool door_closed) {
  std::vector<drl::test::Segment> s = {
      {{0, 0}, {10, 0}},     {{0, 0}, {0, 6}},   {{0, 6}, {10, 6}},     {{10, 0}, {10, 2.25}},
      {{10, 3.75}, {10, 6}}, {{5, 6}, {5, 4.5}}, {{5, 4.5}, {6.5, 4.5}}};
  for (const auto& [a, b] : {std::pair{Eigen::Vector2d(7, 4), Eigen::Vector2d(7.4, 4)},
                             {{7.4, 4}, {7.4, 4.4}},
                             {{7.4, 4.4}, {7, 4.4}},
                             {{7, 4.4}, {7, 4}}})
    s.push_back({a, b});
  if (door_closed) s.push_back({{10, 2.25}, {10, 3.75}});
  return s;
}

struct DoorRun : drl::test::PoseErrorTally {
  int wrong = 0;
  double door_cleared = 0.0, static_kept = 0.0;
};

/// Drives the dynamic room's ellipse with an 8 m laser against the map with the door closed;
/// beams with no return within 8 m give their ends at 8 m (as ScanAssembler does with
/// no_return_range 8), handed to the updater before each update.
DoorRun driveThroughDoorway(double no_return_range) {
  const drl::OccupancyGrid given = rasterize5cm(doorRoom(true));
  const drl::OccupancyGrid now = rasterize5cm(doorRoom(false));
  auto cfg = drl::test::withoutWallTimeLimits(drl::PlanarPipelineConfig{});
  cfg.map_update.occupancy.no_return_range = no_return_range;
  auto loc = drl::makePlanarLocalizer<drl::Localizer<Updating>>(given, cfg);
  const std::vector<drl::test::Segment> world = doorRoom(false);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  auto truth = [](double t) {
    const double a = 0.25 * t;
    return drl::makePose2(5.0 + 2.5 * std::cos(a), 2.7 + 1.2 * std::sin(a), a + M_PI / 2);
  };
  loc.setPose(drl::toPose3(truth(0.0)), 0.0);
  DoorRun r;
  std::vector<Eigen::Vector3f> scan, ends;
  for (int k = 0; k < 120; ++k) {
    const double t = 0.1 * k;
    const drl::Pose2 gt = truth(t);
    scan.clear();
    ends.clear();
    for (int i = 0; i < 720; ++i) {
      const double a = 2.0 * M_PI * i / 720;
      const Eigen::Vector2d d = gt.linear() * Eigen::Vector2d(std::cos(a), std::sin(a));
      const double range = drl::test::castRay(world, gt.translation(), d);
      const Eigen::Vector3f beam(static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)),
                                 0.0f);
      if (range <= 8.0)
        scan.push_back(static_cast<float>(range + noise(rng)) * beam);
      else
        ends.push_back(8.0f * beam);
    }
    loc.map_updater.setNoReturnBeams(ends);
    const auto err =
        r.add(loc.update(scan, drl::toPose3(gt), t), gt.translation());  // exact odometry
    r.wrong += err && *err > 0.05;
  }
  std::size_t door = 0, cleared = 0, kept_cells = 0, kept = 0;
  const drl::OccupancyGrid& g = loc.map_updater.grid();
  for (int j = 0; j < given.height; ++j)
    for (int i = 0; i < given.width; ++i) {
      if (given.at(i, j) != drl::OccupancyGrid::kOccupied) continue;
      const bool occupied_now = g.at(i, j) == drl::OccupancyGrid::kOccupied;
      if (now.at(i, j) != drl::OccupancyGrid::kOccupied) {
        ++door;
        cleared += !occupied_now;
      } else {
        ++kept_cells;
        kept += occupied_now;
      }
    }
  REQUIRE(door > 20);  // the door: 1.5 m of 5 cm cells
  r.door_cleared = static_cast<double>(cleared) / static_cast<double>(door);
  r.static_kept = static_cast<double>(kept) / static_cast<double>(kept_cells);
  return r;
}

}  // namespace

TEST_CASE("a door opened onto space beyond the laser's range: beams with no return clear it") {
  // Every beam through the open doorway returns nothing: only no_return_range clears the door.
  const DoorRun with = driveThroughDoorway(8.0), without = driveThroughDoorway(0.0);
  WARN("no_return_range 8 m: " << with.accepted << "/" << with.scans << " accepted, door "
                               << with.door_cleared * 100 << " % cleared, static cells kept "
                               << with.static_kept * 100 << " %; off: door "
                               << without.door_cleared * 100 << " % cleared, static kept "
                               << without.static_kept * 100 << " %");
  CHECK(with.wrong == 0);
  CHECK(without.wrong == 0);
  CHECK(with.accepted >= with.scans - 2);
  CHECK(with.door_cleared >= 0.95);
  CHECK(without.door_cleared <= 0.05);
  CHECK(with.static_kept >= 0.99);
  CHECK(without.static_kept >= 0.99);
}

TEST_CASE("bounded map: ten laps of point integration grow the map little after the first") {
  // Localization mode with DRL's point integration (outliers, 2 cm voxel de-duplication):
  // the same ellipse driven ten times in the room whose map lacks the cabinet (720 beams,
  // 1 cm noise, noisy odometry). The first lap adds the cabinet; driving the loop again must
  // not keep growing the map (the bound: 5 % over the nine laps after the first).
  using PointsUpdating =
      drl::Override<drl::PlanarPolicies<>, drl::WithMapUpdater<drl::PointIntegration<2>>>;
  const std::vector<drl::test::Segment> world = worldAt(0.0, false);
  auto cfg = drl::test::withoutWallTimeLimits(drl::PlanarPipelineConfig{});
  cfg.map_update.mode = drl::MapUpdateMode::PointsOutliers;
  auto loc = drl::makePlanarLocalizer<drl::Localizer<PointsUpdating>>(
      rasterize5cm(drl::test::roomSegments()), cfg);
  std::mt19937 rng(11);
  std::normal_distribution<double> odo_noise(0.0, 0.005);
  auto truth = [](double t) {
    const double a = 0.25 * t;
    return drl::makePose2(5.0 + 2.5 * std::cos(a), 2.7 + 1.2 * std::sin(a), a + M_PI / 2);
  };
  constexpr int kScansPerLap = 63;  // 25.1 s a lap at 2.5 Hz
  constexpr double kDt = 2.0 * M_PI / 0.25 / kScansPerLap;
  const std::size_t given_points = loc.map().points.size();
  std::vector<std::size_t> after_lap;
  loc.setPose(drl::toPose3(truth(0.0)), 0.0);
  drl::Pose2 odometry = truth(0.0);
  int accepted = 0, scans = 0;
  for (int lap = 0; lap < 10; ++lap) {
    for (int s = 0; s < kScansPerLap; ++s, ++scans) {
      const double t = kDt * scans;
      const drl::Pose2 gt = truth(t);
      if (scans > 0) {
        const drl::Pose2 step = truth(t - kDt).inverse(Eigen::Isometry) * gt;
        odometry =
            odometry * step * drl::makePose2(odo_noise(rng), odo_noise(rng), 0.2 * odo_noise(rng));
      }
      const auto scan = drl::test::scanFrom(world, gt, 720, 0.01, 5000 + scans);
      const drl::UpdateReport rep = loc.update(scan, drl::toPose3(odometry), t);
      if (!rep.accepted()) continue;
      ++accepted;
      CHECK((drl::toPose2(rep.pose).translation() - gt.translation()).norm() < 0.05);
    }
    after_lap.push_back(loc.map().points.size());
  }
  const double growth = static_cast<double>(after_lap.back() - after_lap.front()) /
                        static_cast<double>(after_lap.front());
  WARN("bounded map: " << accepted << "/" << scans << " accepted; map points: given "
                       << given_points << ", after lap 1 " << after_lap.front() << ", after lap 10 "
                       << after_lap.back() << " (+" << growth * 100 << " % after lap 1)");
  CHECK(accepted >= scans - 2);
  CHECK(after_lap.front() >= given_points + 20);  // the first lap integrated the cabinet
  CHECK(growth <= 0.05);
}

TEST_CASE("drl_localize --map-update occupancy clears a stale box and saves the map") {
  // The world: the synthetic room. The robot circles its centre (radius 1.5 m, 12 s at 8 Hz,
  // NAV350-like laser, noisy odometry). The map it is given also holds a 0.4 m box at the
  // centre, which is not there: the saved map must have it cleared and keep the room.
  const drl::test::CirclingRoomRun room = drl::test::circlingRoomRun("map_update_program");
  const drl::OccupancyGrid& world = room.world;
  const auto& dir = room.dir;
  drl::OccupancyGrid stale = world;
  std::vector<std::pair<int, int>> box;
  for (int j = 0; j < stale.height; ++j)
    for (int i = 0; i < stale.width; ++i) {
      const Eigen::Vector2d c = stale.cellCenter(i, j);
      if (std::abs(c.x() - 6.0) < 0.2 && std::abs(c.y() - 4.0) < 0.2) {
        REQUIRE(world.at(i, j) == drl::OccupancyGrid::kFree);
        stale.at(i, j) = drl::OccupancyGrid::kOccupied;
        box.emplace_back(i, j);
      }
    }
  REQUIRE(box.size() == 64u);
  drl::writeOccupancyGrid(stale, (dir / "stale.yaml").string());

  auto run = [&](const std::string& extra) {
    return room.localize("--map '" + (dir / "stale.yaml").string() + "' --initial-pose '" +
                         room.start_pose + "' " + extra);
  };
  const std::string saved = (dir / "updated.yaml").string();
  const std::string trajectory = (dir / "est.tum").string();
  REQUIRE(run("--map-update occupancy --save-map '" + saved + "' --trajectory '" + trajectory +
              "' --diagnostics '" + (dir / "diag.csv").string() + "'") == 0);
  const drl::OccupancyGrid updated = drl::loadOccupancyGrid(saved);
  REQUIRE(updated.width == stale.width);
  REQUIRE(updated.height == stale.height);
  std::size_t cleared = 0;
  for (const auto& [i, j] : box) cleared += updated.at(i, j) != drl::OccupancyGrid::kOccupied;
  std::size_t walls = 0, kept = 0, invented = 0;
  for (int j = 0; j < world.height; ++j)
    for (int i = 0; i < world.width; ++i) {
      const bool wall = world.at(i, j) == drl::OccupancyGrid::kOccupied;
      const bool occupied = updated.at(i, j) == drl::OccupancyGrid::kOccupied;
      walls += wall;
      kept += wall && occupied;
      invented += !wall && occupied;
    }
  // The bar for static geometry: >= 99 % of it kept. What erodes are cells that
  // only partly hold an obstacle (the staircase of the 30-degree box, pillar rims): rays to
  // the true surface pass near their centres. Cells gained are few and next to those.
  WARN("stale box cells cleared " << cleared << " / " << box.size() << "; wall cells kept " << kept
                                  << " / " << walls << "; occupied cells not in the world "
                                  << invented);
  CHECK(cleared >= 60u);
  CHECK(kept >= walls - walls / 100);
  CHECK(invented <= box.size() - cleared + walls / 200);
  // Every scan tracked against the stale map, and the diagnostics name the map update.
  std::ifstream traj(trajectory);
  std::size_t poses = 0;
  for (std::string line; std::getline(traj, line);) poses += !line.empty() && line[0] != '#';
  CHECK(poses + 2 >= room.data.scans.at("/scan").size());
  std::ifstream diag(dir / "diag.csv");
  std::string header;
  std::getline(diag, header);
  CHECK(header.find("map_update_ms,map_updated") != std::string::npos);

  // Bad input: an unknown mode, and --save-map with nothing that updates the map.
  CHECK(run("--map-update octomap") == 2);
  CHECK(run("--save-map '" + saved + "'") == 2);
  // A save that cannot be written is an error (exit 2), not a success without a map.
  CHECK(run("--map-update occupancy --save-map /proc/drl_no_such_dir/updated.yaml") == 2);
  CHECK_FALSE(std::filesystem::exists("/proc/drl_no_such_dir/updated.yaml"));
}

TEST_CASE("drl_localize: map_update.no_return_range clears a door opened onto the outside") {
  // In the world the room's right wall has a doorway (y 1.0 .. 2.2) onto nothing: the beams
  // through it return nothing (+inf). The map has the wall closed. Only with no_return_range
  // does the saved map show the doorway open.
  std::vector<std::pair<int, int>> door;
  const drl::test::CirclingRoomRun room =
      drl::test::circlingRoomRun("map_update_door", [&](drl::OccupancyGrid& world) {
        for (int j = 0; j < world.height; ++j)
          for (int i = 0; i < world.width; ++i) {
            const Eigen::Vector2d c = world.cellCenter(i, j);
            if (c.x() > 12.0 && c.y() > 1.0 && c.y() < 2.2 &&
                world.at(i, j) == drl::OccupancyGrid::kOccupied) {
              world.at(i, j) = drl::OccupancyGrid::kFree;
              door.emplace_back(i, j);
            }
          }
      });
  REQUIRE(door.size() >= 40u);  // 1.2 m of a 3-cell wall
  const auto& dir = room.dir;
  drl::writeOccupancyGrid(drl::sim::makeSyntheticRoom(0.05), (dir / "closed.yaml").string());
  const std::string config = (dir / "no_return.yaml").string();
  std::ofstream(config) << "map_update:\n  no_return_range: 10.0\n";
  auto door_cleared = [&](const std::string& extra, const std::string& saved) {
    REQUIRE(room.localize("--map '" + (dir / "closed.yaml").string() + "' --initial-pose '" +
                          room.start_pose + "' --map-update occupancy --save-map '" +
                          (dir / saved).string() + "' " + extra) == 0);
    const drl::OccupancyGrid updated = drl::loadOccupancyGrid((dir / saved).string());
    std::size_t cleared = 0, walls = 0, kept = 0;
    for (const auto& [i, j] : door) cleared += updated.at(i, j) != drl::OccupancyGrid::kOccupied;
    for (std::size_t c = 0; c < room.world.cells.size(); ++c) {
      const bool wall = room.world.cells[c] == drl::OccupancyGrid::kOccupied;
      walls += wall;
      kept += wall && updated.cells[c] == drl::OccupancyGrid::kOccupied;
    }
    return std::pair{static_cast<double>(cleared) / static_cast<double>(door.size()),
                     static_cast<double>(kept) / static_cast<double>(walls)};
  };
  const auto [with, with_kept] = door_cleared("--config '" + config + "'", "with.yaml");
  const auto [without, without_kept] = door_cleared("", "without.yaml");
  WARN("door cells cleared: " << with * 100 << " % with no_return_range 10 m, " << without * 100
                              << " % without; wall cells kept " << with_kept * 100 << " % / "
                              << without_kept * 100 << " %");
  CHECK(with >= 0.95);
  CHECK(without <= 0.05);
  CHECK(with_kept >= 0.99);  // the bar for static geometry
}

}  // namespace test_map_update
