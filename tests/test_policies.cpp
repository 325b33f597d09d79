// The policy concepts (docs/architecture.md, "Policies"): one minimal custom policy of each
// kind, checked against its concept and run through a Localizer. The code between the
// "doc:" markers is quoted in docs/architecture.md; the last test case fails when the two
// differ, so the documentation cannot drift from code that compiles.
#include <catch2/catch.hpp>
#include <cstdint>
#include <drl/core/point_traits.hpp>
#include <drl/pipeline/localizer.hpp>
#include <drl/pipeline/planar_localizer.hpp>
#include <drl/pipeline/spatial_localizer.hpp>
#include <drl/search/kdtree.hpp>
#include <drl/search/spatial_map.hpp>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

// doc:begin point
struct LidarPoint {
  double x, y, z;
  float intensity;
};

template <>
struct drl::PointTraits<LidarPoint> {
  using Scalar = double;
  static constexpr int kDimension = 3;
  static Eigen::Vector3d position(const LidarPoint& p) { return {p.x, p.y, p.z}; }
  static float intensity(const LidarPoint& p) { return p.intensity; }
};
// doc:end

namespace {

// doc:begin preprocessor
struct PassThrough {
  template <drl::Cloud C>
  void apply(const C& in, std::vector<Eigen::Vector3f>& out) {
    out.clear();  // the Localizer's buffer: keeps its capacity
    for (std::size_t i = 0; i < drl::cloudSize(in); ++i) out.push_back(drl::cloudPoint(in, i));
  }
};
// doc:end

// doc:begin registration
struct StayPut {  // trusts the guess
  template <class Map>
  drl::RegistrationResult align(const Map&, const std::vector<typename Map::Vec>& source,
                                const drl::Pose3& guess) const {
    drl::RegistrationResult r;
    r.pose = guess;
    r.termination = drl::Termination::Converged;
    r.correspondences = static_cast<std::uint32_t>(source.size());
    return r;
  }
};
// doc:end

// doc:begin validator
struct EnoughCorrespondences {
  double min_ratio = 0.5;
  template <class Map>
  drl::Validation validate(const drl::ValidationConfig&, const drl::RegistrationResult& r,
                           const Map&, const std::vector<typename Map::Vec>& source,
                           const drl::Pose3&, const std::optional<drl::Pose3>&) const {
    drl::Validation v;
    v.points = static_cast<std::uint32_t>(source.size());
    v.inliers = r.correspondences;
    v.inlier_ratio = v.points ? static_cast<double>(v.inliers) / v.points : 0.0;
    if (!r.usable()) v.reasons |= drl::kRejectRegistrationFailed;
    if (v.inlier_ratio < min_ratio) v.reasons |= drl::kRejectInlierRatio;
    v.accepted = v.reasons == drl::kRejectNone;
    return v;
  }
};
// doc:end

// doc:begin global
struct StartAtOrigin {
  template <class Map>
  std::vector<drl::PoseHypothesis> estimate(const Map&, const std::vector<typename Map::Vec>&) {
    return {drl::PoseHypothesis{drl::Pose3::Identity(), 1.0}};
  }
};
// doc:end

// doc:begin map_updater
struct CountUpdates {
  int updates = 0;
  template <class Map>
  bool update(Map&, const drl::MapUpdate<typename Map::Vec>&) {
    ++updates;
    return false;  // the map did not change
  }
};
// doc:end

// doc:begin observer
struct CountAccepted {
  int updates = 0, accepted = 0;
  void onUpdate(const drl::UpdateReport& r) {
    ++updates;
    accepted += r.accepted();
  }
};
// doc:end

// doc:begin bundle
struct MyPolicies : drl::DefaultPolicies {
  using Map = drl::SpatialMap<drl::KdTree3>;
  using Preprocessor = PassThrough;
  using Tracking = StayPut;
  using Global = StartAtOrigin;
  using Validator = EnoughCorrespondences;
  using MapUpdater = CountUpdates;
  using Observer = CountAccepted;
};
using MyLocalizer = drl::Localizer<MyPolicies>;

// The same with named overrides, and a ready-made bundle with one slot changed.
using Inline = drl::Localizer<
    drl::Policies<drl::WithMap<drl::SpatialMap<drl::KdTree3>>, drl::WithPreprocessor<PassThrough>,
                  drl::WithTracking<StayPut>, drl::WithValidator<EnoughCorrespondences>>>;
using Observed =
    drl::Localizer<drl::Override<drl::SpatialPolicies<>, drl::WithObserver<CountAccepted>>>;
// doc:end

using Map = drl::SpatialMap<drl::KdTree3>;
using Vec = Eigen::Vector3f;

// Every minimal policy satisfies its concept; the placeholders satisfy theirs.
static_assert(drl::Point3<LidarPoint> && drl::PointWithIntensity<LidarPoint>);
static_assert(!drl::PointWithNormal<LidarPoint>);
static_assert(drl::CloudWithIntensity<std::vector<LidarPoint>>);
static_assert(drl::Preprocessor<PassThrough, std::vector<LidarPoint>, Vec>);
static_assert(drl::Registration<StayPut, Map>);
static_assert(drl::Registration<drl::Icp3<drl::PointToPlane>, Map>);
static_assert(!drl::Registration<PassThrough, Map>);
static_assert(drl::Validator<EnoughCorrespondences, Map>);
static_assert(drl::Validator<drl::EuclideanValidator, Map>);
static_assert(drl::GlobalEstimator<StartAtOrigin, Map>);
static_assert(drl::GlobalEstimator<drl::OrientationSearch, Map>);
static_assert(drl::GlobalEstimatorWithPrior<drl::OrientationSearch, Map>);
static_assert(drl::MapUpdater<CountUpdates, Map>);
static_assert(drl::MapUpdater<drl::NoMapUpdate, Map>);
static_assert(drl::Observer<CountAccepted> && drl::Observer<drl::NoObserver>);
static_assert(drl::SearchMap<Map> && drl::SearchMap<drl::PlanarMap<>>);
// The bundle's slots, defaults included.
static_assert(std::is_same_v<MyLocalizer::TrackingType, StayPut>);
static_assert(std::is_same_v<Inline::GlobalType, drl::NoStage> && !Inline::kHasGlobal);
static_assert(std::is_same_v<Inline::ObserverType, drl::NoObserver>);
static_assert(std::is_same_v<Observed::ObserverType, CountAccepted>);
static_assert(std::is_same_v<Observed::TrackingType, drl::Icp3<drl::PointToPlane>>);
static_assert(std::is_same_v<drl::SpatialLocalizer<>::ValidatorType, drl::EuclideanValidator>);
static_assert(std::is_same_v<drl::PlanarLocalizer<>::MapUpdaterType, drl::NoMapUpdate>);
static_assert(!drl::PlanarLocalizer<>::kHasMapUpdate);

Map boxMap() {
  Map m;
  for (int i = -5; i <= 5; ++i)
    for (int j = -5; j <= 5; ++j) m.points.emplace_back(0.2f * i, 0.2f * j, 0.0f);
  m.build(0.5f);
  return m;
}

std::vector<LidarPoint> lidarScan() {
  std::vector<LidarPoint> scan;
  for (int i = 0; i < 50; ++i) scan.push_back({0.05 * i, 0.1, 0.0, 0.5f});
  return scan;
}

}  // namespace

TEST_CASE("minimal custom policies of every kind run through the Localizer") {
  MyLocalizer loc(boxMap(), PassThrough{}, StayPut{}, drl::NoStage{}, StartAtOrigin{});
  const std::vector<LidarPoint> scan = lidarScan();
  // No pose: the global stage's hypothesis is refined, validated and accepted.
  const drl::UpdateReport first = loc.update(scan, drl::Pose3::Identity(), 0.0);
  CHECK(first.status == drl::Status::Relocalized);
  CHECK(first.global.ran);
  CHECK(first.global.searched == 1);
  CHECK(first.points_in == 50);
  CHECK(first.points_filtered == 50);
  CHECK(first.pose.isApprox(drl::Pose3::Identity()));
  // Then tracking.
  const drl::UpdateReport second = loc.update(scan, drl::Pose3::Identity(), 0.1);
  CHECK(second.status == drl::Status::Tracking);
  CHECK(loc.observer.updates == 2);
  CHECK(loc.observer.accepted == 2);
  CHECK(loc.map_updater.updates == 2);  // the update step runs after every accepted pose
  // An empty cloud fails the validator: no correspondences.
  const drl::UpdateReport empty =
      loc.update(std::vector<LidarPoint>{}, drl::Pose3::Identity(), 0.2);
  CHECK_FALSE(empty.accepted());
  CHECK(loc.observer.updates == 3);
  CHECK(loc.map_updater.updates == 2);  // a rejected pose never updates the map
}

TEST_CASE("the global stage ranks its hypotheses as refineAndRank does") {
  // One refinement loop serves both (drl/global/hypothesis_ranking.hpp): the Localizer's
  // ranking equals refineAndRank's on the same hypotheses, registration and validator.
  MyLocalizer loc(boxMap(), PassThrough{}, StayPut{}, drl::NoStage{}, StartAtOrigin{});
  const std::vector<LidarPoint> scan = lidarScan();
  loc.update(scan, drl::Pose3::Identity(), 0.0);
  StartAtOrigin search;
  const Map map = boxMap();
  const auto direct = drl::refineAndRank(search.estimate(map, loc.filteredCloud()), StayPut{}, map,
                                         loc.filteredCloud(), loc.config.global_validation,
                                         loc.config.global_ranking, EnoughCorrespondences{});
  const drl::HypothesisRanking& staged = loc.lastGlobalRanking();
  REQUIRE(direct.hypotheses.size() == staged.hypotheses.size());
  CHECK(direct.accepted == staged.accepted);
  CHECK(direct.hypotheses[0].score == staged.hypotheses[0].score);
  CHECK(direct.hypotheses[0].pose().isApprox(staged.hypotheses[0].pose()));
}

TEST_CASE("a map origin moves every pose crossing the API, and only those") {
  Inline loc(boxMap(), PassThrough{}, StayPut{});
  const Eigen::Vector3d origin(500000.0, 4000000.0, 10.0);
  loc.setMapOrigin(origin);
  const drl::Pose3 start(Eigen::Translation3d(origin + Eigen::Vector3d(0.1, 0.2, 0.0)));
  loc.setPose(start, 0.0);
  CHECK(loc.pose()->isApprox(start));
  const drl::UpdateReport r = loc.update(lidarScan(), drl::Pose3::Identity(), 0.1);
  CHECK(r.status == drl::Status::Tracking);
  CHECK((r.pose.translation() - start.translation()).norm() < 1e-9);
  CHECK((r.guess.translation() - start.translation()).norm() < 1e-9);
  CHECK((loc.pose()->translation() - start.translation()).norm() < 1e-9);
  // Moving the origin keeps the pose in the map frame.
  loc.setMapOrigin(Eigen::Vector3d::Zero());
  CHECK((loc.pose()->translation() - start.translation()).norm() < 1e-6);
}

TEST_CASE("docs/architecture.md quotes the minimal policies exactly as they compile here") {
  auto read = [](const std::string& path) {
    std::ifstream in(path);
    REQUIRE(in.good());
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  // Literal concatenation: GCC 12 at -O3 reports a false -Warray-bounds for std::string + here.
  const std::string source = read(DRL_SOURCE_DIR "/tests/test_policies.cpp");
  const std::string doc = read(DRL_SOURCE_DIR "/docs/architecture.md");
  int blocks = 0;
  const std::string begin = "\n// doc:begin ", finish = "\n// doc:end";
  for (std::size_t at = source.find(begin); at != std::string::npos;
       at = source.find(begin, at + 1)) {
    const std::size_t body = source.find('\n', at + 1) + 1;
    const std::size_t end = source.find(finish, body);
    REQUIRE(end != std::string::npos);
    const std::string code = source.substr(body, end + 1 - body);
    INFO(source.substr(at + 1, body - at - 1) << code);
    CHECK(doc.find("```cpp\n" + code + "```\n") != std::string::npos);
    ++blocks;
  }
  CHECK(blocks == 8);
}
