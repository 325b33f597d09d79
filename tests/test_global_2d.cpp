// Global 3 DoF localization from a single scan: likelihood and precomputation grids
// (Olson 2009; Hess et al. 2016), branch and bound over (x, y, yaw) with distinct hypotheses,
// refinement + validation + ranking against the best distinct rival, on simulated rooms and
// on the real Jarvis recording.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <ctime>
#include <drl/adapters/yaml_occupancy_grid.hpp>
#include <drl/eval/trajectory_evaluation.hpp>
#include <drl/global/branch_and_bound_2d.hpp>
#include <drl/global/hypothesis_ranking.hpp>
#include <drl/pipeline/planar_localizer.hpp>
#include <drl/replay/dataset.hpp>
#include <drl/replay/scan_replay.hpp>
#include <drl/sim/ray_caster.hpp>
#include <drl/sim/synthetic_map.hpp>
#include <limits>
#include <optional>
#include <random>

#include "jarvis_recording.hpp"
#include "test_support.hpp"

namespace test_global_2d {

namespace {

using Map = drl::PlanarMap<drl::LookupGrid2>;

Map makeMap(const drl::OccupancyGrid& grid) {
  drl::LookupGrid2 search;
  search.resolution = static_cast<float>(grid.resolution);
  return Map::fromCloud(drl::planarMapFromGrid(grid, 0.05), 0.5f, search);
}

// A 360-degree scan of `grid` from `pose`, in the robot frame, with Gaussian range noise.
std::vector<Eigen::Vector2f> simulate(const drl::OccupancyGrid& grid, const drl::Pose2& pose,
                                      int beams = 720, double noise = 0.01, unsigned seed = 7) {
  const drl::sim::RayCaster caster(grid);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise);
  std::vector<Eigen::Vector2f> out;
  for (int i = 0; i < beams; ++i) {
    const double a = 2.0 * std::numbers::pi * i / beams;
    const double r = caster.cast(pose.translation(), drl::yawOf(pose) + a, 30.0);
    if (!std::isfinite(r) || r < 0.1) continue;
    const double rn = r + (noise > 0.0 ? n(rng) : 0.0);
    out.emplace_back(static_cast<float>(rn * std::cos(a)), static_cast<float>(rn * std::sin(a)));
  }
  return out;
}

double translationError(const drl::Pose3& a, const drl::Pose2& b) {
  return (drl::toPose2(a).translation() - b.translation()).norm();
}
double rotationError(const drl::Pose3& a, const drl::Pose2& b) {
  return std::abs(drl::normalizeAngle(drl::yawOf(a) - drl::yawOf(b)));
}

const drl::OccupancyGrid& syntheticRoom() {
  static const drl::OccupancyGrid g = drl::sim::makeSyntheticRoom(0.02);
  return g;
}
const Map& syntheticMap() {
  static const Map m = makeMap(syntheticRoom());
  return m;
}

// An 8 x 5 m rectangle with two pillars placed point-symmetrically about its centre: the
// 180-degree turn about the centre maps the room onto itself, so every scan fits two poses.
drl::OccupancyGrid symmetricRoom() {
  drl::OccupancyGrid g;
  g.resolution = 0.02;
  g.origin = drl::makePose2(-0.5, -0.5, 0.0);
  g.width = static_cast<int>(std::lround(9.0 / g.resolution));
  g.height = static_cast<int>(std::lround(6.0 / g.resolution));
  g.cells.assign(static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.height),
                 drl::OccupancyGrid::kUnknown);
  const Eigen::Vector2d c(4.0, 2.5);
  for (int j = 0; j < g.height; ++j) {
    for (int i = 0; i < g.width; ++i) {
      const Eigen::Vector2d p = g.cellCenter(i, j);
      const bool interior = p.x() > 0.0 && p.x() < 8.0 && p.y() > 0.0 && p.y() < 5.0;
      const bool wall = !interior && p.x() > -0.1 && p.x() < 8.1 && p.y() > -0.1 && p.y() < 5.1;
      // The pillars are the same square about p and about 2c - p: symmetric by construction.
      auto pillar = [](const Eigen::Vector2d& q) {
        return (q - Eigen::Vector2d(2.0, 1.5)).cwiseAbs().maxCoeff() < 0.2;
      };
      const bool obstacle = interior && (pillar(p) || pillar(2.0 * c - p));
      g.at(i, j) = wall || obstacle ? drl::OccupancyGrid::kOccupied
                   : interior       ? drl::OccupancyGrid::kFree
                                    : drl::OccupancyGrid::kUnknown;
    }
  }
  return g;
}

drl::Icp2<drl::PointToLine> refinement() {
  return drl::Icp2<drl::PointToLine>(
      drl::Icp2Config{.max_correspondence_distance = 0.3f, .max_iterations = 30});
}

double threadSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace

TEST_CASE("likelihood grid: Gaussian of the distance to the nearest map point, quantised") {
  drl::LikelihoodGrid grid(
      drl::LikelihoodGridConfig{.resolution = 0.1f, .sigma = 0.1f, .truncation_sigmas = 3.0f});
  // One map point at the centre of a cell.
  grid.build({Eigen::Vector2f(1.05f, 2.05f)});
  REQUIRE_FALSE(grid.empty());
  CHECK(grid.score(Eigen::Vector2f(1.05f, 2.05f)) == Approx(1.0));
  // Two cells away (0.2 m = 2 sigma): exp(-2).
  CHECK(grid.score(Eigen::Vector2f(1.25f, 2.05f)) == Approx(std::exp(-2.0)).margin(0.5 / 255.0));
  // One cell diagonally: exp(-1).
  CHECK(grid.score(Eigen::Vector2f(1.15f, 2.15f)) == Approx(std::exp(-1.0)).margin(0.5 / 255.0));
  // Beyond 3 sigma, and outside the grid: 0.
  CHECK(grid.score(Eigen::Vector2f(1.45f, 2.05f)) == 0.0);
  CHECK(grid.score(Eigen::Vector2f(50.0f, 50.0f)) == 0.0);
  CHECK(grid.score(Eigen::Vector2f(NAN, 0.0f)) == 0.0);
  // Monotone along a ray away from the point.
  double previous = 2.0;
  for (int k = 0; k < 6; ++k) {
    const double s = grid.score(Eigen::Vector2f(1.05f + 0.1f * k, 2.05f));
    CHECK(s <= previous);
    previous = s;
  }
  // No finite point: an empty grid.
  drl::LikelihoodGrid none;
  none.build({Eigen::Vector2f(NAN, NAN)});
  CHECK(none.empty());
}

TEST_CASE("precomputation grids: a coarse node bounds every finer translation under it") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0.0f, 3.0f);
  std::vector<Eigen::Vector2f> pts;
  for (int k = 0; k < 60; ++k) pts.emplace_back(u(rng), 0.6f * u(rng));
  drl::LikelihoodGrid grid(drl::LikelihoodGridConfig{.resolution = 0.05f});
  grid.build(pts);
  drl::PrecomputationGrids pyramid;
  pyramid.build(grid, 6);
  REQUIRE(pyramid.levels() == 6);

  SECTION("each level is the max over its 2^h window, and bounds its four children") {
    for (int h = 1; h < pyramid.levels(); ++h) {
      const int w = 1 << h, s = w / 2;
      for (int y = -w; y < grid.height() + 2; y += 3) {
        for (int x = -w; x < grid.width() + 2; x += 3) {
          int brute = 0;
          for (int b = 0; b < w; ++b)
            for (int a = 0; a < w; ++a) brute = std::max<int>(brute, grid.at(x + a, y + b));
          REQUIRE(pyramid.at(h, x, y) == brute);
          for (int c = 0; c < 4; ++c) {
            REQUIRE(pyramid.at(h, x, y) >=
                    pyramid.at(h - 1, x + ((c & 1) ? s : 0), y + ((c & 2) ? s : 0)));
          }
        }
      }
    }
  }
  SECTION("a scan's node score bounds the score of every leaf translation under it") {
    std::vector<Eigen::Vector2i> scan;
    for (int k = 0; k < 40; ++k)
      scan.emplace_back(static_cast<int>(u(rng) * 10), static_cast<int>(u(rng) * 4));
    auto score = [&](int h, int tx, int ty) {
      int sum = 0;
      for (const auto& c : scan) sum += pyramid.at(h, c.x() + tx, c.y() + ty);
      return sum;
    };
    for (int h = 1; h < pyramid.levels(); ++h) {
      for (int ty = -10; ty < 12; ty += 5) {
        for (int tx = -10; tx < 40; tx += 7) {
          int best_leaf = 0;
          for (int b = 0; b < (1 << h); ++b)
            for (int a = 0; a < (1 << h); ++a)
              best_leaf = std::max(best_leaf, score(0, tx + a, ty + b));
          REQUIRE(score(h, tx, ty) >= best_leaf);
        }
      }
    }
  }
}

TEST_CASE("scan lattice: a rotation group's bound is at least every leaf under it") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<Eigen::Vector2f> map_points;
  for (int k = 0; k < 200; ++k) map_points.emplace_back(4.0f * u(rng), 3.0f * u(rng));
  drl::LikelihoodGrid grid(drl::LikelihoodGridConfig{.resolution = 0.05f});
  grid.build(map_points);
  drl::PrecomputationGrids pyramid;
  pyramid.build(grid, 5);
  // Scan points from 0.1 m to 2.5 m away, 40 rotations 1 degree apart (groups of up to 16).
  std::vector<Eigen::Vector2f> scan;
  for (int k = 0; k < 30; ++k) {
    const float range = 0.1f + 2.4f * u(rng), bearing = 6.2832f * u(rng);
    scan.emplace_back(range * std::cos(bearing), range * std::sin(bearing));
  }
  std::vector<double> angles;
  for (int a = 0; a < 40; ++a) angles.push_back(0.3 + drl::radians(1.0) * a);
  drl::ScanLattice lattice;
  lattice.build(scan, angles, drl::radians(1.0), grid, pyramid, 4);
  REQUIRE(lattice.groupLevels() == 4);
  const auto full = static_cast<std::uint32_t>(30 * drl::LikelihoodGrid::kMaxValue);
  int below_full = 0;
  for (int g = 1; g <= lattice.groupLevels(); ++g) {
    for (int h = g; h < pyramid.levels(); ++h) {
      for (std::uint32_t lo = 0; lo < 40; lo += 1u << g) {
        for (int ty = 20; ty <= 60; ty += 20) {
          for (int tx = 30; tx <= 80; tx += 25) {
            std::uint32_t best_leaf = 0;
            for (std::uint32_t a = lo; a < std::min(lo + (1u << g), 40u); ++a)
              for (int b = 0; b < (1 << h); ++b)
                for (int c = 0; c < (1 << h); ++c)
                  best_leaf = std::max(best_leaf, lattice.bound(a, 0, tx + c, ty + b, 0));
            const std::uint32_t bound = lattice.bound(lo, g, tx, ty, h);
            INFO("g " << g << " h " << h << " rotations from " << lo << " at " << tx << ", " << ty);
            REQUIRE(bound >= best_leaf);
            below_full += bound < full;
          }
        }
      }
    }
  }
  // Not the trivial bound: most nodes bound below a perfect score.
  CHECK(below_full > 50);
}

TEST_CASE("branch and bound finds the same best pose with and without rotation groups") {
  const Map& map = syntheticMap();
  drl::BranchAndBoundConfig single;
  single.rotation_group_levels = 0;
  drl::BranchAndBound2D grouped_search, single_search(single);
  REQUIRE(grouped_search.config.rotation_group_levels > 0);
  for (const drl::Pose2& truth : {drl::makePose2(4.0, 3.0, 0.7), drl::makePose2(8.3, 5.2, -2.4),
                                  drl::makePose2(2.5, 6.0, 1.6)}) {
    const std::vector<Eigen::Vector2f> source = simulate(syntheticRoom(), truth, 360, 0.01);
    const drl::BranchAndBoundResult grouped = grouped_search.search(map, source);
    const drl::BranchAndBoundResult each = single_search.search(map, source);
    INFO("nodes scored " << grouped.nodes_scored << " grouped, " << each.nodes_scored
                         << " one rotation per root");
    REQUIRE_FALSE(grouped.hypotheses.empty());
    REQUIRE_FALSE(each.hypotheses.empty());
    // The bound is exact on the lattice: the same best score, found at the same pose.
    CHECK(grouped.hypotheses[0].score == each.hypotheses[0].score);
    CHECK(translationError(grouped.hypotheses[0].pose, drl::toPose2(each.hypotheses[0].pose)) <
          1e-9);
    CHECK(rotationError(grouped.hypotheses[0].pose, drl::toPose2(each.hypotheses[0].pose)) < 1e-9);
    CHECK(translationError(grouped.hypotheses[0].pose, truth) < 0.08);
  }
}

TEST_CASE("branch and bound finds a known pose in the synthetic room from one simulated scan") {
  const Map& map = syntheticMap();
  drl::BranchAndBound2D bnb;
  bnb.prepare(map);
  auto pre = drl::makePlanarPreprocessor();
  for (const drl::Pose2& truth : {drl::makePose2(4.0, 3.0, 0.7), drl::makePose2(8.3, 5.2, -2.4),
                                  drl::makePose2(6.0, 2.0, 3.1)}) {
    std::vector<Eigen::Vector3f> cloud;
    for (const auto& p : simulate(syntheticRoom(), truth)) cloud.emplace_back(p.x(), p.y(), 0.0f);
    std::vector<Eigen::Vector2f> source;
    pre.apply(cloud, source);
    const drl::BranchAndBoundResult r = bnb.search(map, source);
    INFO("truth " << truth.translation().transpose() << " " << drl::yawOf(truth) << ", "
                  << r.hypotheses.size() << " hypotheses, " << r.nodes_scored << " nodes, "
                  << r.angles << " angles, " << r.time * 1e3 << " ms");
    REQUIRE_FALSE(r.hypotheses.empty());
    // On the lattice: within a cell and an angular step (plus the scan noise).
    CHECK(translationError(r.hypotheses[0].pose, truth) < 0.08);
    CHECK(rotationError(r.hypotheses[0].pose, truth) < drl::radians(1.0));
    CHECK_FALSE(r.ambiguous);
    CHECK(r.angular_step > 0.0);
    CHECK(r.points <= bnb.config.max_points);
    for (std::size_t i = 0; i < r.hypotheses.size(); ++i) {
      CHECK(r.hypotheses[i].score >= 0.0);
      CHECK(r.hypotheses[i].score <= 1.0);
      if (i > 0) CHECK(r.hypotheses[i].score <= r.hypotheses[i - 1].score);
      for (std::size_t j = 0; j < i; ++j) {  // mutually distinct
        const drl::Pose3 d = r.hypotheses[j].pose.inverse() * r.hypotheses[i].pose;
        const bool near = d.translation().head<2>().norm() <= bnb.config.nms_translation &&
                          std::abs(drl::yawOf(d)) <= bnb.config.nms_rotation;
        CHECK_FALSE(near);
      }
    }
    // Refined, validated, ranked: accepted and accurate.
    const auto ranking = drl::refineAndRank(r.hypotheses, refinement(), map, source,
                                            drl::LocalizerConfig{}.global_validation);
    REQUIRE(ranking.accepted);
    CHECK(translationError(ranking.acceptedHypothesis()->pose(), truth) < 0.02);
    CHECK(rotationError(ranking.acceptedHypothesis()->pose(), truth) < drl::radians(0.3));
  }
}

TEST_CASE("branch and bound returns the exact lattice optimum (same as brute force)") {
  const Map& map = syntheticMap();
  const drl::Pose2 truth = drl::makePose2(4.03, 3.02, 0.71);
  std::vector<Eigen::Vector2f> source = simulate(syntheticRoom(), truth, 180, 0.01);
  drl::BranchAndBoundConfig c;
  c.angular_step = drl::radians(0.5);
  c.max_points = 1000;  // every point: the brute force below uses them all
  c.region = drl::SearchRegion{.center = {4.0, 3.0},
                               .half_extent = {0.6, 0.4},
                               .yaw_center = 0.7,
                               .yaw_half_range = drl::radians(4.0)};
  c.relative_score = 1.0;
  c.max_hypotheses = 1;
  drl::BranchAndBound2D bnb(c);
  bnb.prepare(map);
  const auto r = bnb.search(map, source);
  REQUIRE(r.hypotheses.size() == 1);

  const drl::LikelihoodGrid& g = bnb.likelihoodGrid();
  const float r_inv = 1.0f / g.resolution();
  const int tx0 = static_cast<int>(std::ceil(3.4 / g.resolution() - 1e-9)),
            tx1 = static_cast<int>(std::floor(4.6 / g.resolution() + 1e-9));
  const int ty0 = static_cast<int>(std::ceil(2.6 / g.resolution() - 1e-9)),
            ty1 = static_cast<int>(std::floor(3.4 / g.resolution() + 1e-9));
  int best = -1;
  for (int k = -8; k <= 8; ++k) {
    const float yaw = static_cast<float>(drl::normalizeAngle(0.7 + k * c.angular_step));
    const Eigen::Matrix2f R = Eigen::Rotation2Df(yaw).toRotationMatrix();
    std::vector<Eigen::Vector2i> cells;
    for (const auto& p : source) {
      const Eigen::Vector2f q = R * p * r_inv;
      cells.emplace_back(static_cast<int>(std::floor(q.x())) - g.originX(),
                         static_cast<int>(std::floor(q.y())) - g.originY());
    }
    for (int ty = ty0; ty <= ty1; ++ty) {
      for (int tx = tx0; tx <= tx1; ++tx) {
        int s = 0;
        for (const auto& cell : cells) s += g.at(cell.x() + tx, cell.y() + ty);
        best = std::max(best, s);
      }
    }
  }
  CHECK(r.hypotheses[0].score ==
        Approx(best / (255.0 * static_cast<double>(source.size()))).epsilon(1e-12));
  // The pruning skipped most of the lattice.
  const double lattice = 17.0 * (tx1 - tx0 + 1) * (ty1 - ty0 + 1);
  INFO("nodes scored " << r.nodes_scored << " of " << lattice << " lattice poses");
  CHECK(static_cast<double>(r.nodes_scored) < 0.5 * lattice);
}

TEST_CASE("region-limited search only returns poses inside the region") {
  const Map& map = syntheticMap();
  const drl::Pose2 truth = drl::makePose2(4.0, 3.0, 0.7);
  const auto source = simulate(syntheticRoom(), truth);
  double truth_score = 0.0;
  for (const bool contains_truth : {true, false}) {
    drl::BranchAndBoundConfig c;
    // The second region holds the 180-degree twin of the truth in the 12 x 8 m rectangle:
    // the walls match there, the obstacles do not.
    c.region = contains_truth ? drl::SearchRegion{.center = {4.5, 2.8},
                                                  .half_extent = {1.0, 0.6},
                                                  .yaw_center = 1.0,
                                                  .yaw_half_range = drl::radians(30.0)}
                              : drl::SearchRegion{.center = {8.0, 5.0},
                                                  .half_extent = {1.5, 1.0},
                                                  .yaw_center = -2.0,
                                                  .yaw_half_range = drl::radians(45.0)};
    c.min_score = 0.05;  // let the wrong region produce (poorer) hypotheses too
    drl::BranchAndBound2D bnb(c);
    const auto r = bnb.search(map, source);  // prepares on first use
    INFO("region " << (contains_truth ? "with" : "without") << " the truth: " << r.hypotheses.size()
                   << " hypotheses, best " << (r.hypotheses.empty() ? 0.0 : r.hypotheses[0].score));
    REQUIRE_FALSE(r.hypotheses.empty());
    for (const auto& h : r.hypotheses) {
      const Eigen::Vector2d t = h.pose.translation().head<2>();
      CHECK(std::abs(t.x() - c.region->center.x()) <= c.region->half_extent.x() + 1e-6);
      CHECK(std::abs(t.y() - c.region->center.y()) <= c.region->half_extent.y() + 1e-6);
      CHECK(std::abs(drl::normalizeAngle(drl::yawOf(h.pose) - c.region->yaw_center)) <=
            c.region->yaw_half_range + 1e-6);
    }
    if (contains_truth) {
      CHECK(translationError(r.hypotheses[0].pose, truth) < 0.08);
      truth_score = r.hypotheses[0].score;
    } else {
      CHECK(r.hypotheses[0].score < 0.95 * truth_score);
    }
  }
}

TEST_CASE("empty, NaN and tiny sources give no hypothesis and no crash") {
  const Map& map = syntheticMap();
  drl::BranchAndBound2D bnb;
  CHECK(bnb.search(std::vector<Eigen::Vector2f>{}).hypotheses.empty());  // not prepared
  bnb.prepare(map);
  CHECK(bnb.estimate(map, {}).empty());
  const std::vector<Eigen::Vector2f> nans(300, Eigen::Vector2f(NAN, NAN));
  CHECK(bnb.estimate(map, nans).empty());
  const std::vector<Eigen::Vector2f> infs(300, Eigen::Vector2f(INFINITY, 1.0f));
  CHECK(bnb.estimate(map, infs).empty());
  CHECK(bnb.estimate(map, {Eigen::Vector2f(1.0f, 0.0f), Eigen::Vector2f(0.0f, 1.0f)}).empty());
  // NaNs mixed into a good scan are ignored.
  const drl::Pose2 truth = drl::makePose2(4.0, 3.0, 0.7);
  auto source = simulate(syntheticRoom(), truth);
  for (std::size_t k = 0; k < source.size(); k += 3) source[k] = Eigen::Vector2f(NAN, 2.0f);
  const auto h = bnb.estimate(map, source);
  REQUIRE_FALSE(h.empty());
  CHECK(translationError(h[0].pose, truth) < 0.08);
  // Degenerate regions: non-finite ones search nothing, a huge one is clipped to the map.
  drl::BranchAndBound2D regional;
  regional.prepare(map);
  regional.config.region = drl::SearchRegion{.center = {NAN, 3.0}};
  CHECK(regional.search(source).hypotheses.empty());
  regional.config.region = drl::SearchRegion{.center = {4.0, 3.0}, .yaw_center = NAN};
  CHECK(regional.search(source).hypotheses.empty());
  regional.config.region = drl::SearchRegion{.center = {0.0, 0.0}, .half_extent = {1e12, 1e12}};
  const auto huge = regional.search(source);
  REQUIRE_FALSE(huge.hypotheses.empty());
  CHECK(translationError(huge.hypotheses[0].pose, truth) < 0.08);
  // An empty map: nothing to match against.
  drl::BranchAndBound2D empty_map;
  empty_map.prepare(std::vector<Eigen::Vector2f>{});
  CHECK(empty_map.search(source).hypotheses.empty());
  // Ranking nothing accepts nothing.
  const auto ranking = drl::rankHypotheses({});
  CHECK_FALSE(ranking.accepted);
  CHECK_FALSE(ranking.ambiguous);
  CHECK(ranking.acceptedHypothesis() == nullptr);
}

TEST_CASE("symmetric room: several hypotheses, flagged ambiguous, no pose accepted") {
  const drl::OccupancyGrid grid = symmetricRoom();
  const Map map = makeMap(grid);
  drl::BranchAndBound2D bnb;
  bnb.prepare(map);
  const drl::Pose2 truth = drl::makePose2(2.6, 1.9, 0.4);
  const drl::Pose2 twin = drl::makePose2(8.0 - 2.6, 5.0 - 1.9, 0.4 + std::numbers::pi);
  const auto source = simulate(grid, truth, 720, 0.01);
  const auto r = bnb.search(map, source);
  INFO(r.hypotheses.size() << " hypotheses, best / second " << r.best_over_second);
  REQUIRE(r.hypotheses.size() >= 2);
  CHECK(r.ambiguous);
  CHECK(r.best_over_second < bnb.config.ambiguity_ratio);
  auto found = [&](const drl::Pose2& p) {
    return std::any_of(r.hypotheses.begin(), r.hypotheses.end(), [&](const drl::PoseHypothesis& h) {
      return translationError(h.pose, p) < 0.1 && rotationError(h.pose, p) < drl::radians(1.0);
    });
  };
  CHECK(found(truth));
  CHECK(found(twin));

  const auto ranking = drl::refineAndRank(r.hypotheses, refinement(), map, source,
                                          drl::LocalizerConfig{}.global_validation);
  INFO("ranked best / rival " << ranking.best_over_rival);
  CHECK(ranking.hypotheses.size() >= 2);
  REQUIRE(ranking.best.has_value());
  CHECK(ranking.ambiguous);
  CHECK_FALSE(ranking.accepted);
  CHECK(ranking.acceptedHypothesis() == nullptr);
  CHECK(ranking.best_over_rival < 1.02);
}

TEST_CASE("hypothesis ranking: accept only with a clear margin over the best distinct rival") {
  auto make = [](double x, double yaw, double inliers, bool valid) {
    drl::RefinedHypothesis h;
    h.registration.pose = drl::toPose3(drl::makePose2(x, 1.0, yaw));
    h.registration.termination = drl::Termination::Converged;
    h.validation.accepted = valid;
    h.validation.inlier_ratio = inliers;
    h.validation.inlier_rmse = 0.01;
    return h;
  };
  SECTION("clear winner") {
    const auto r = drl::rankHypotheses({make(1.0, 0.0, 0.60, false), make(4.0, 0.0, 0.90, true)});
    REQUIRE(r.accepted);
    CHECK(r.acceptedHypothesis()->score == 0.90);
    CHECK(r.best_over_rival == Approx(1.5));
    CHECK_FALSE(r.ambiguous);
  }
  SECTION("a distinct rival scores alike: ambiguous, even when the rival failed validation") {
    const auto r = drl::rankHypotheses({make(4.0, 0.0, 0.90, true), make(7.0, 0.0, 0.86, false)});
    CHECK(r.ambiguous);
    CHECK_FALSE(r.accepted);
    REQUIRE(r.rival.has_value());
    CHECK(r.hypotheses[*r.rival].score == 0.86);
    drl::HypothesisRankingConfig lenient;
    lenient.rivals_must_validate = true;
    CHECK(drl::rankHypotheses({make(4.0, 0.0, 0.90, true), make(7.0, 0.0, 0.86, false)}, lenient)
              .accepted);
    drl::HypothesisRankingConfig loose;
    loose.min_ratio_over_rival = 1.02;
    CHECK(drl::rankHypotheses({make(4.0, 0.0, 0.90, true), make(7.0, 0.0, 0.86, false)}, loose)
              .accepted);
  }
  SECTION("a rejected hypothesis scoring higher than the validated best makes it ambiguous") {
    const auto r = drl::rankHypotheses({make(4.0, 0.0, 0.80, true), make(7.0, 3.0, 0.95, false)});
    REQUIRE(r.best.has_value());
    CHECK(r.hypotheses[*r.best].score == 0.80);
    CHECK(r.best_over_rival < 1.0);
    CHECK_FALSE(r.accepted);
  }
  SECTION("hypotheses that converged to the same pose are one, not rivals") {
    const auto r = drl::rankHypotheses(
        {make(4.0, 0.0, 0.90, true), make(4.03, 0.01, 0.89, true), make(4.0, 0.02, 0.90, true)});
    CHECK(r.hypotheses.size() == 1);
    CHECK(r.accepted);
  }
  SECTION("same place, other heading is distinct") {
    const auto r = drl::rankHypotheses({make(4.0, 0.0, 0.90, true), make(4.0, 3.1, 0.89, true)});
    CHECK(r.hypotheses.size() == 2);
    CHECK(r.ambiguous);
  }
  SECTION("nothing validated: no best, not ambiguous, not accepted") {
    const auto r = drl::rankHypotheses({make(4.0, 0.0, 0.50, false), make(1.0, 0.0, 0.40, false)});
    CHECK_FALSE(r.best.has_value());
    CHECK_FALSE(r.accepted);
    CHECK_FALSE(r.ambiguous);
  }
}

TEST_CASE("the localizer's global stage: BranchAndBound2D relocalizes without an initial pose") {
  using L = drl::PlanarLocalizer<drl::PointToLine, drl::PointToLine, drl::BranchAndBound2D>;
  L loc = drl::makePlanarLocalizer<L>(syntheticRoom(), drl::PlanarPipelineConfig{});
  REQUIRE(loc.global.prepared());  // the Localizer prepared the stage when the map was set
  const drl::Pose2 truth = drl::makePose2(7.2, 4.4, -1.2);
  std::vector<Eigen::Vector3f> cloud;
  for (const auto& p : simulate(syntheticRoom(), truth, 1440))
    cloud.emplace_back(p.x(), p.y(), 0.0f);
  const drl::UpdateReport r = loc.update(cloud, drl::Pose3::Identity(), 1.0);
  CHECK(r.status == drl::Status::Relocalized);
  CHECK(translationError(r.pose, truth) < 0.03);
  CHECK(rotationError(r.pose, truth) < drl::radians(0.5));
}

TEST_CASE("Jarvis: single-scan global localization from every 5th navigation scan, no prior") {
  const auto jarvis = drl::test::loadJarvisCircularPathFast("global_2d");
  if (!jarvis) return;
  const auto& [data, grid] = *jarvis;
  const drl::PlanarPipelineConfig cfg;
  const Map map = drl::makePlanarMap<drl::LookupGrid2>(grid, cfg);
  drl::ScanReplay replay(data, {"/driver_laser_navigation/laser_scan"}, cfg.assembly);
  drl::BranchAndBound2D bnb;
  const auto t_prepare = std::chrono::steady_clock::now();
  bnb.prepare(map);
  const double prepare_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_prepare)
          .count();
  const auto icp = refinement();
  const drl::ValidationConfig validation = cfg.localizer.global_validation;

  const drl::Trajectory gt = drl::eval::sortedByStamp(data.ground_truth);
  const drl::Pose3 correction_inv = drl::test::jarvisGroundTruthCorrection().inverse();

  std::size_t evaluated = 0, success = 0, wrong_accepted = 0, ambiguous = 0, rejected = 0,
              skipped = 0;
  std::vector<double> wall, cpu;
  double worst_margin = std::numeric_limits<double>::infinity();
  std::vector<Eigen::Vector2f> source;
  // Several seeds of the preprocessing's random sample: each run picks other scan points.
  const std::uint64_t seeds[] = {42, 7, 2026};
  for (const std::uint64_t seed : seeds)
    for (std::size_t k = 0; k < replay.size(); k += 5) {
      auto pre = drl::makePlanarPreprocessor(
          cfg.preprocessing.min_range, cfg.preprocessing.max_range, cfg.preprocessing.voxel_size,
          cfg.preprocessing.max_points, seed + k);
      const std::optional<drl::ReplayInput> in = replay.inputIfCovered(k);
      if (!in) {
        ++skipped;  // the last scan ends after the last transform
        continue;
      }
      const auto gt_pose = drl::eval::interpolateAt(gt, in->stamp - 0.135, 0.5);
      if (!gt_pose) {
        ++skipped;  // scan 0: no ground truth yet at t - 0.135 s, nothing to score against
        continue;
      }
      const drl::Pose2 truth = drl::toPose2(correction_inv * *gt_pose);
      pre.apply(*in->cloud, source);

      const auto w0 = std::chrono::steady_clock::now();
      const double c0 = threadSeconds();
      const auto hypotheses = bnb.estimate(map, source);
      const auto ranking = drl::refineAndRank(hypotheses, icp, map, source, validation);
      cpu.push_back(threadSeconds() - c0);
      wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count());

      ++evaluated;
      if (ranking.best) worst_margin = std::min(worst_margin, ranking.best_over_rival);
      if (const auto* a = ranking.acceptedHypothesis()) {
        const double et = translationError(a->pose(), truth), er = rotationError(a->pose(), truth);
        if (et <= 0.10 && er <= drl::radians(3.0)) {
          ++success;
        } else {
          ++wrong_accepted;
          UNSCOPED_INFO("seed " << seed << " scan " << k << ": WRONG pose accepted, error " << et
                                << " m " << drl::degrees(er) << " deg");
        }
      } else if (ranking.ambiguous) {
        ++ambiguous;
        UNSCOPED_INFO("scan " << k << ": ambiguous, best / rival " << ranking.best_over_rival);
      } else {
        ++rejected;
        UNSCOPED_INFO("scan " << k << ": no validated hypothesis (" << hypotheses.size()
                              << " searched)");
      }
    }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
  };
  auto maximum = [](const std::vector<double>& v) {
    return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
  };
  const double rate =
      evaluated ? static_cast<double>(success) / static_cast<double>(evaluated) : 0.0;
  WARN("global localization on Jarvis (3 seeds): "
       << success << "/" << evaluated << " scans (" << 100.0 * rate << " %) within 10 cm / 3 deg, "
       << wrong_accepted << " wrong accepted, " << ambiguous << " ambiguous, " << rejected
       << " rejected, " << skipped << " skipped; search + refinement + validation: median "
       << 1e3 * median(wall) << " ms wall (" << 1e3 * median(cpu) << " ms thread CPU), max "
       << 1e3 * maximum(wall) << " ms; prepare " << prepare_ms << " ms; smallest best/rival ratio "
       << worst_margin);
  CHECK(evaluated >= 3 * 40);
  CHECK(rate >= 0.99);
  CHECK(wrong_accepted == 0);
}

TEST_CASE("the localizer reports the symmetric room as ambiguous and accepts no pose") {
  using L = drl::PlanarLocalizer<drl::PointToLine, drl::PointToLine, drl::BranchAndBound2D>;
  drl::PlanarPipelineConfig cfg;
  cfg.tracking.icp.max_time = 1e9;  // results must not depend on the machine's load
  L loc = drl::makePlanarLocalizer<L>(symmetricRoom(), cfg);
  const drl::Pose2 truth = drl::makePose2(2.6, 1.9, 0.4);
  const drl::Pose2 twin = drl::makePose2(8.0 - 2.6, 5.0 - 1.9, 0.4 + std::numbers::pi);
  std::vector<Eigen::Vector3f> cloud;
  for (const auto& p : simulate(symmetricRoom(), truth, 720, 0.01))
    cloud.emplace_back(p.x(), p.y(), 0.0f);
  for (int k = 0; k < 3; ++k) {  // the same view again: still ambiguous, never a guess
    const drl::UpdateReport r = loc.update(cloud, drl::Pose3::Identity(), 1.0 + 0.1 * k);
    INFO("update " << k << ": " << drl::toString(r.status) << ", " << r.global.distinct
                   << " distinct hypotheses, best / rival " << r.global.best_over_rival);
    CHECK(r.status == drl::Status::NotInitialized);
    CHECK_FALSE(r.accepted());
    CHECK(r.ambiguous());
    CHECK(r.global.distinct >= 2);
    CHECK(r.global.validated >= 2);
    CHECK(r.global.best_over_rival < cfg.localizer.global_ranking.min_ratio_over_rival);
    CHECK_FALSE(loc.hasPose());
    REQUIRE(r.global.reported >= 2);
    auto reported = [&](const drl::Pose2& p) {
      for (std::uint32_t i = 0; i < r.global.reported; ++i) {
        const auto& h = r.global.hypotheses[i];
        if (h.validated && translationError(h.pose, p) < 0.05 &&
            rotationError(h.pose, p) < drl::radians(1.0))
          return true;
      }
      return false;
    };
    CHECK(reported(truth));
    CHECK(reported(twin));
    CHECK(loc.lastGlobalRanking().hypotheses.size() == r.global.distinct);
  }
}

}  // namespace test_global_2d
