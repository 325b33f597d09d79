#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <drl/core/voxel_mark_set.hpp>
#include <drl/core/voxel_table.hpp>
#include <drl/filters/crop_box.hpp>
#include <drl/filters/neighbour_grid.hpp>
#include <drl/filters/normal_estimation.hpp>
#include <drl/filters/pca_normal.hpp>
#include <drl/filters/radius_outlier_removal.hpp>
#include <drl/filters/statistical_outlier_removal.hpp>
#include <drl/filters/stride_sample.hpp>
#include <drl/sim/random.hpp>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <vector>
#ifdef DRL_HAVE_PCL
#include "../examples/shared/map_smoothing.hpp"
#endif

namespace test_filters_3d {

using V3 = Eigen::Vector3f;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

float uniform(std::mt19937_64& rng, float lo, float hi) {
  return lo + (hi - lo) * static_cast<float>(drl::sim::uniformOpen01(rng));
}

/// Grid of points on the plane z = 0 over [0, size]^2.
std::vector<V3> plane(float size, float spacing) {
  std::vector<V3> out;
  const int n = static_cast<int>(std::round(size / spacing));
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) out.emplace_back(i * spacing, j * spacing, 0.0f);
  }
  return out;
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

TEST_CASE("stride sample keeps every n-th point") {
  std::vector<V3> in;
  for (int i = 0; i < 10; ++i) in.emplace_back(static_cast<float>(i), 0, 0);
  std::vector<V3> out;
  drl::StrideSample(3).filter(in, out);
  REQUIRE(out.size() == 4);
  CHECK(out[1].x() == 3.0f);
  CHECK(out[3].x() == 9.0f);
  drl::StrideSample(4, 2).filter(in, out);
  REQUIRE(out.size() == 2);
  CHECK(out[0].x() == 2.0f);
  CHECK(out[1].x() == 6.0f);
  drl::StrideSample(1).filter(in, out);
  CHECK(out == in);
  drl::StrideSample(3, 20).filter(in, out);
  CHECK(out.empty());
  CHECK_THROWS_AS(drl::StrideSample(0), drl::Error);
}

TEST_CASE("crop box keeps the inside, or the outside when negative") {
  const std::vector<V3> in = {{0, 0, 0}, {1, 1, 1}, {-1, 0.5f, 0}, {0.5f, 0.5f, 2}, {kNaN, 0, 0}};
  std::vector<V3> out;
  const drl::CropBox box(V3(0, 0, 0), V3(1, 1, 1));
  box.filter(in, out);
  REQUIRE(out.size() == 2);  // bounds included
  CHECK(out[1] == V3(1, 1, 1));
  drl::CropBox(V3(0, 0, 0), V3(1, 1, 1), true).filter(in, out);
  REQUIRE(out.size() == 2);  // NaN dropped in both modes
  CHECK(out[0] == V3(-1, 0.5f, 0));
  drl::CropBox().filter(in, out);  // unbounded: only drops non-finite points
  CHECK(out.size() == 4);
  CHECK_THROWS_AS(drl::CropBox(V3(0, 0, 0), V3(1, -1, 1)), drl::Error);
}

TEST_CASE("voxel table: insert, find, erase in place and O(1) clear, against std::map") {
  using Key = Eigen::Vector3i;
  const auto less = [](const Key& a, const Key& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  drl::VoxelTable<Key> table;
  std::map<Key, std::uint32_t, decltype(less)> ref(less);
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> coord(-6, 6);  // small range: long probe runs, many hits
  std::size_t mismatches = 0;
  for (int step = 0; step < 20000; ++step) {
    const Key k(coord(rng), coord(rng), coord(rng));
    const int op = static_cast<int>(rng() % 3);
    if (op == 0) {
      const auto [value, inserted] = table.insert(k, static_cast<std::uint32_t>(step));
      const auto [it, ref_inserted] = ref.emplace(k, static_cast<std::uint32_t>(step));
      if (inserted != ref_inserted || value != it->second) ++mismatches;
    } else if (op == 1) {
      if (table.erase(k) != (ref.erase(k) == 1)) ++mismatches;
    } else {
      const auto it = ref.find(k);
      if (table.find(k) != (it == ref.end() ? drl::VoxelTable<Key>::kNone : it->second))
        ++mismatches;
    }
  }
  CHECK(mismatches == 0);
  CHECK(table.size() == ref.size());
  std::size_t visited = 0;
  table.forEach([&](const Key& k, std::uint32_t v) {
    ++visited;
    const auto it = ref.find(k);
    if (it == ref.end() || it->second != v) ++mismatches;
  });
  CHECK(visited == ref.size());
  CHECK(mismatches == 0);

  const std::size_t capacity = table.capacity();
  table.clear();
  CHECK(table.empty());
  CHECK(table.capacity() == capacity);  // cleared in place, nothing freed or allocated
  CHECK(table.find(ref.begin()->first) == drl::VoxelTable<Key>::kNone);
  CHECK(table.insert(ref.begin()->first, 3).second);

  // Packed 64-bit keys (VoxelHash3's blocks) go through the same table.
  drl::VoxelTable<std::uint64_t> packed;
  packed.reserve(1000);
  const std::size_t reserved = packed.capacity();
  for (std::uint64_t i = 0; i < 1000; ++i) packed.insert(i << 21, static_cast<std::uint32_t>(i));
  CHECK(packed.capacity() == reserved);  // reserve(n) holds n keys without growing
  CHECK(packed.find(999u << 21) == 999u);
  CHECK(packed.erase(5u << 21));
  CHECK(packed.find(5u << 21) == drl::VoxelTable<std::uint64_t>::kNone);
  CHECK(packed.find(6u << 21) == 6u);
}

TEST_CASE("voxel mark set: dense and block representations against std::set") {
  using Key = drl::VoxelMarkSet::Key;
  const auto less = [](const Key& a, const Key& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  };
  const Key lo(-9, -3, -17), hi(6, 11, -2);  // negative keys: floor division into blocks
  std::uniform_int_distribution<int> x(lo[0], hi[0]), y(lo[1], hi[1]), z(lo[2], hi[2]);
  for (const bool dense : {true, false}) {
    drl::VoxelMarkSet marks;
    std::mt19937 rng(3);
    for (int round = 0; round < 3; ++round) {  // reused: emptied each round
      marks.reset(lo, hi, dense ? 1000 : 1);   // the box has 16 * 15 * 16 voxels, 60 words
      CHECK(marks.dense() == dense);
      std::set<Key, decltype(less)> ref(less);
      std::size_t mismatches = 0;
      Key walk(0, 4, -9);  // a random walk, as a ray's voxels, and random jumps
      for (int step = 0; step < 4000; ++step) {
        if (step % 50 == 0) walk = Key(x(rng), y(rng), z(rng));
        const int axis = static_cast<int>(rng() % 3);
        walk[axis] = std::clamp(walk[axis] + (rng() % 2 ? 1 : -1), lo[axis], hi[axis]);
        const Key k = step % 3 == 0 ? Key(x(rng), y(rng), z(rng)) : walk;
        if (step % 7 == 0) {
          if (marks.erase(k) != (ref.erase(k) == 1)) ++mismatches;
        } else if (marks.insert(k) != ref.insert(k).second) {
          ++mismatches;
        }
      }
      for (int i = lo[0]; i <= hi[0]; ++i)
        for (int j = lo[1]; j <= hi[1]; ++j)
          for (int k = lo[2]; k <= hi[2]; ++k)
            mismatches += marks.contains(Key(i, j, k)) != (ref.count(Key(i, j, k)) == 1);
      CHECK(mismatches == 0);
      CHECK(marks.size() == ref.size());
    }
  }
  drl::VoxelMarkSet marks;
  marks.reset(Key(0, 0, 0), Key(1000, 1000, 1000), 1000);  // too large for 1000 words: blocks
  CHECK_FALSE(marks.dense());
  CHECK(marks.insert(Key(1000, 0, 5)));
  CHECK(marks.contains(Key(1000, 0, 5)));
  CHECK_FALSE(marks.contains(Key(1000, 0, 4)));
  marks.reset(Key(2, 2, 2), Key(1, 5, 5), 1000);  // an empty box: blocks, keys anywhere
  CHECK_FALSE(marks.dense());
  CHECK(marks.size() == 0);
  CHECK_FALSE(marks.contains(Key(1000, 0, 5)));
}

TEST_CASE("PCA normals in 2D and 3D: the direction of least spread") {
  drl::PcaAccumulator<2> line;
  for (int i = -5; i <= 5; ++i) line.add(Eigen::Vector2d(i, 0.5 * i + 0.01 * (i % 2)));
  const auto n2 = drl::pcaNormal<2>(line.covariance());
  CHECK(std::abs(n2.normal.dot(Eigen::Vector2d(1.0, 0.5).normalized())) < 1e-2);
  CHECK(n2.normal.norm() == Approx(1.0));
  CHECK(n2.eigenvalues(0) <= n2.eigenvalues(1));

  drl::PcaAccumulator<3> disc;
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j) disc.add(Eigen::Vector3d(i, j, 0.0));
  const auto n3 = drl::pcaNormal<3>(disc.covariance());
  CHECK(std::abs(n3.normal.z()) == Approx(1.0));
  CHECK(n3.eigenvalues(0) == Approx(0.0).margin(1e-12));
  CHECK(n3.eigenvalues(1) == Approx(4.0));  // variance of -3..3
}

TEST_CASE("neighbour grid answers k-nearest and radius queries exactly") {
  auto rng = drl::sim::makeRng(5, 0);
  std::vector<V3> pts;
  for (int i = 0; i < 3000; ++i) {
    // Clustered and spread, so rings of several sizes are exercised.
    const float s = i % 3 == 0 ? 0.1f : 2.0f;
    pts.emplace_back(uniform(rng, -s, s), uniform(rng, -s, s), uniform(rng, -s, 0.3f * s));
  }
  pts.emplace_back(kNaN, 0, 0);
  drl::NeighbourGrid grid;
  const float cell = grid.suggestCellSize(pts, 8);
  CHECK(cell > 0.0f);
  grid.build(pts, cell);
  CHECK(grid.size() == 3000);
  std::vector<drl::NeighbourGrid::Neighbour> knn;
  for (int q = 0; q < 200; ++q) {
    const V3 query(uniform(rng, -2.5f, 2.5f), uniform(rng, -2.5f, 2.5f), uniform(rng, -1, 1));
    for (std::size_t k : {1u, 5u, 17u}) {
      grid.knn(query, k, knn);
      std::vector<float> d;
      for (std::size_t i = 0; i < 3000; ++i) d.push_back((pts[i] - query).squaredNorm());
      std::sort(d.begin(), d.end());
      REQUIRE(knn.size() == k);
      for (std::size_t j = 0; j < k; ++j) CHECK(knn[j].first == Approx(d[j]));
    }
    std::size_t brute = 0, found = 0;
    for (std::size_t i = 0; i < 3000; ++i) brute += (pts[i] - query).norm() <= 0.3f;
    grid.forEachInRadius(query, 0.3f, [&](std::uint32_t i, float d2) {
      CHECK(d2 == Approx((pts[i] - query).squaredNorm()));
      ++found;
    });
    CHECK(found == brute);
  }
  // Cell-by-cell queries give the same neighbours as one query per point.
  std::size_t visited = 0;
  std::vector<drl::NeighbourGrid::Neighbour> each, single;
  grid.forEachKnn(6, each, [&](std::uint32_t i, const auto& nb) {
    ++visited;
    grid.knn(pts[i], 6, single, i);
    REQUIRE(nb.size() == single.size());
    for (std::size_t j = 0; j < nb.size(); ++j) CHECK(nb[j].first == single[j].first);
  });
  CHECK(visited == 3000u);
  // Skipping the query's own index, and fewer points than k.
  grid.knn(pts[7], 1, knn, 7);
  REQUIRE(knn.size() == 1);
  CHECK(knn[0].second != 7u);
  drl::NeighbourGrid small;
  small.build({V3(0, 0, 0), V3(5, 5, 5)}, 0.1f);
  small.knn(V3(0, 0, 0), 4, knn);
  CHECK(knn.size() == 2);
  small.knn(V3(0, 0, 0), 4, knn, -1, 1.0f);
  CHECK(knn.size() == 1);
}

TEST_CASE("statistical and radius outlier removal drop isolated points") {
  std::vector<V3> in = plane(1.0f, 0.01f);  // 10 201 points, 1 cm apart
  const std::size_t n_plane = in.size();
  auto rng = drl::sim::makeRng(9, 0);
  for (int i = 0; i < 50; ++i) {
    in.emplace_back(uniform(rng, 0, 1), uniform(rng, 0, 1), uniform(rng, 0.1f, 1.0f));
  }
  in.emplace_back(kNaN, 0, 0);
  std::vector<V3> out;

  drl::StatisticalOutlierRemoval sor(16, 1.0f);
  sor.filter(in, out);
  std::size_t plane_kept = 0, outliers_kept = 0;
  for (const auto& p : out) (p.z() == 0.0f ? plane_kept : outliers_kept) += 1;
  CHECK(outliers_kept == 0u);
  CHECK(plane_kept >= n_plane * 99 / 100);  // edges and corners have farther neighbours
  REQUIRE(sor.keptIndices().size() == out.size());
  CHECK(in[sor.keptIndices()[5]] == out[5]);
  CHECK(sor.threshold() > 0.01f);

  drl::StatisticalOutlierRemoval(16, 1.0f, true).filter(in, out);
  CHECK(out.size() >= 50u);  // the outliers, and a few plane border points
  CHECK(out.size() < 50u + n_plane / 100);

  drl::RadiusOutlierRemoval ror(0.03f, 5);
  ror.filter(in, out);
  CHECK(out.size() == n_plane);  // on a 1 cm grid every point has >= 5 neighbours in 3 cm
  drl::RadiusOutlierRemoval(0.03f, 5, true).filter(in, out);
  CHECK(out.size() == 50u);
  CHECK_THROWS_AS(drl::RadiusOutlierRemoval(0.0f, 5), drl::Error);
  CHECK_THROWS_AS(drl::StatisticalOutlierRemoval(0), drl::Error);
}

TEST_CASE("normal estimation: planes, spheres, orientation, curvature") {
  SECTION("tilted plane, normals towards the viewpoint") {
    const Eigen::Matrix3f r = Eigen::AngleAxisf(0.4f, V3(1, 2, 3).normalized()).toRotationMatrix();
    std::vector<V3> pts;
    for (const auto& p : plane(0.5f, 0.01f)) pts.push_back(r * p + V3(0.2f, 0.1f, 1.0f));
    pts.emplace_back(kNaN, 0, 0);
    const V3 normal = r.col(2);
    for (const V3& viewpoint : {V3(0.4f, 0.4f, 5.0f), V3(0.4f, 0.4f, -5.0f)}) {
      drl::NormalEstimation est(12, 0.0f, viewpoint);
      std::vector<V3> out;
      est.filter(pts, out);
      REQUIRE(out.size() == pts.size() - 1);
      REQUIRE(est.normals().size() == out.size());
      const float sign = normal.dot(viewpoint - out[0]) > 0 ? 1.0f : -1.0f;
      for (std::size_t i = 0; i < out.size(); ++i) {
        CHECK(est.normals()[i].dot(sign * normal) > 0.9999f);
        CHECK(est.curvatures()[i] < 1e-5f);
      }
    }
    // Radius neighbourhoods give the same.
    drl::NormalEstimation by_radius(0, 0.025f, V3(0, 0, 10));
    std::vector<V3> normals;
    std::vector<float> curvature;
    by_radius.compute(pts, normals, curvature);
    CHECK(std::isnan(normals.back().x()));  // the NaN point
    CHECK(std::abs(normals[100].dot(normal)) > 0.9999f);
  }
  SECTION("sphere: radial normals, curvature grows with the neighbourhood") {
    std::vector<V3> pts;
    auto rng = drl::sim::makeRng(2, 0);
    for (int i = 0; i < 20000; ++i) {
      V3 d(uniform(rng, -1, 1), uniform(rng, -1, 1), uniform(rng, -1, 1));
      if (d.norm() > 1.0f || d.norm() < 0.1f) continue;
      pts.push_back(0.5f * d.normalized());
    }
    drl::NormalEstimation est(20, 0.0f, V3::Zero());  // viewpoint inside: normals inwards
    std::vector<V3> out;
    est.filter(pts, out);
    REQUIRE(out.size() == pts.size());
    double mean_c = 0.0;
    for (std::size_t i = 0; i < out.size(); ++i) {
      CHECK(est.normals()[i].dot(-out[i].normalized()) > 0.99f);
      mean_c += est.curvatures()[i];
    }
    mean_c /= static_cast<double>(out.size());
    CHECK(mean_c > 1e-4);
    CHECK(mean_c < 0.02);
  }
  SECTION("collinear points get no normal") {
    std::vector<V3> line;
    for (int i = 0; i < 50; ++i) line.emplace_back(0.01f * i, 0, 0);
    drl::NormalEstimation est(8);
    std::vector<V3> out;
    est.filter(line, out);
    CHECK(out.empty());
  }
  CHECK_THROWS_AS(drl::NormalEstimation(2), drl::Error);
  CHECK_THROWS_AS(drl::NormalEstimation(0, 0.0f), drl::Error);
}

TEST_CASE("3D filters on a 200 000-point frame: timings, and no growth once warm") {
  // A depth-frame-sized cloud: a 0.45 x 0.45 m grid at 1 mm seen as 200 000 points.
  std::vector<V3> frame;
  auto rng = drl::sim::makeRng(3, 0);
  for (int i = 0; i < 200000; ++i) {
    frame.emplace_back(uniform(rng, -1.2f, 1.2f), uniform(rng, -0.9f, 0.9f),
                       2.0f + 0.003f * static_cast<float>(drl::sim::standardNormal(rng)));
  }
  std::vector<V3> strided, out;
  auto t0 = std::chrono::steady_clock::now();
  drl::StrideSample(7).filter(frame, strided);
  const double stride_ms = secondsSince(t0) * 1e3;
  drl::StatisticalOutlierRemoval sor(8, 2.0f);
  drl::RadiusOutlierRemoval ror(0.02f, 3);
  drl::NormalEstimation normals(10);
  sor.filter(strided, out);  // warm-up: buffers get their capacity
  t0 = std::chrono::steady_clock::now();
  sor.filter(strided, out);
  const double sor_ms = secondsSince(t0) * 1e3;
  t0 = std::chrono::steady_clock::now();
  ror.filter(strided, out);
  const double ror_ms = secondsSince(t0) * 1e3;
  normals.filter(strided, out);
  const V3* data = out.data();
  const std::size_t capacity = out.capacity();
  t0 = std::chrono::steady_clock::now();
  normals.filter(strided, out);
  const double normals_ms = secondsSince(t0) * 1e3;
  CHECK(out.data() == data);  // reused, not reallocated
  CHECK(out.capacity() == capacity);
  t0 = std::chrono::steady_clock::now();
  sor.filter(frame, out);
  const double sor_full_ms = secondsSince(t0) * 1e3;
  WARN("200k points: stride 7 " << stride_ms << " ms; on the " << strided.size()
                                << " strided points: statistical outlier removal " << sor_ms
                                << " ms, radius outlier removal " << ror_ms
                                << " ms, normals (k = 10) " << normals_ms
                                << " ms; statistical outlier removal on all 200k " << sor_full_ms
                                << " ms");
  CHECK(strided.size() == (200000 + 6) / 7);
}

#ifdef DRL_HAVE_PCL
TEST_CASE("MLS smoothing flattens a noisy plane") {
  drl::PointCloud map;
  auto rng = drl::sim::makeRng(4, 0);
  for (const auto& p : plane(0.6f, 0.01f)) {
    map.points.push_back(p + V3(0, 0, 0.004f * static_cast<float>(drl::sim::standardNormal(rng))));
    map.normals.emplace_back(0, 0, -1);  // the smoothed normals must follow this orientation
  }
  // Through the programs' map smoothing (map.mls_radius), the one unit that compiles PCL's MLS.
  drl::SpatialMapConfig options;
  options.mls_radius = 0.04;
  const drl::PointCloud smooth = drl::examples::smoothMap(map, options);
  REQUIRE(smooth.size() > map.size() * 95 / 100);
  REQUIRE(smooth.hasNormals());
  double before = 0.0, after = 0.0;
  std::size_t tilted = 0;
  for (const auto& p : map.points) before += static_cast<double>(p.z()) * p.z();
  for (std::size_t i = 0; i < smooth.size(); ++i) {
    after += static_cast<double>(smooth.points[i].z()) * smooth.points[i].z();
    CHECK(smooth.normals[i].z() < 0.0f);  // oriented like the input normals
    tilted += smooth.normals[i].z() > -0.95f;
  }
  CHECK(tilted < smooth.size() / 20);  // a quadratic fit tilts at the borders only
  before = std::sqrt(before / static_cast<double>(map.size()));
  after = std::sqrt(after / static_cast<double>(smooth.size()));
  INFO("rms height before " << before << ", after " << after);
  CHECK(after < 0.4 * before);
  options.mls_radius = 0.0;
  CHECK_THROWS_AS(drl::examples::smoothMap(map, options), drl::Error);
  options.mls_radius = 0.04;
  options.mls_polynomial_order = 7;
  CHECK_THROWS_AS(drl::examples::smoothMap(map, options), drl::Error);
}
#endif

}  // namespace test_filters_3d
