#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <drl/replay/dataset.hpp>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace test_dataset {

namespace fs = std::filesystem;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

drl::LaserScan makeScan(double stamp, const std::string& frame, std::vector<float> ranges,
                        std::vector<float> intensities) {
  drl::LaserScan s;
  s.stamp = stamp;
  s.receive_time = stamp + 0.000635611;
  s.frame_id = frame;
  s.angle_min = -1.65806282f;
  s.angle_max = 1.65806282f;
  s.angle_increment = 0.0043633231f;
  s.time_increment = 8.68658826e-05f;
  s.scan_time = 0.125f;
  s.range_min = 0.1f;
  s.range_max = 50.0f;
  s.ranges = std::move(ranges);
  s.intensities = std::move(intensities);
  return s;
}

// Values chosen to stress the text format: NaN / +-inf ranges, float32 values that need all 9
// digits, denormals, ROS-sized stamps with nanosecond digits, a static transform.
drl::Dataset makeSynthetic() {
  drl::Dataset ds;
  ds.source = "synthetic test dataset  (two lasers)";
  ds.scans["/front/scan"] = {
      makeScan(1411657682.042859022, "laser_front", {1.0f, kNaN, kInf, -kInf, 0.1f},
               {100.0f, 0.0f, 1e-7f, 3.4e38f, 7.25f}),
      makeScan(1411657682.167484310, "laser_front",
               {14.7270002f, 1.17549435e-38f, 1e-45f, 123.456f, 0.0f}, {1, 2, 3, 4, 5}),
      makeScan(1411657682.293474600, "laser_front", {}, {}),
  };
  ds.scans["rear_scan"] = {
      makeScan(5.000000001, "laser_rear", {2.5f, 2.6f, kNaN, 2.8f, 2.9f}, {}),
      makeScan(5.100000002, "", {0.3333333f, kInf, 1e10f, 2.0f, 3.0f}, {}),
  };
  ds.scans["rear_scan"][1].time_increment = 0.0f;  // drivers that report no beam timing

  ds.transforms.push_back(
      {0.0, "base_footprint", "laser_front", drl::makePose3(0.194, 0.0, 2.0, 0.0, 0.0, 0.1), true});
  for (int k = 0; k < 5; ++k) {
    const double t = 1411657682.0 + 0.04 * k;
    ds.transforms.push_back({t, "odom", "base_footprint",
                             drl::makePose3(0.1 * k, -0.05 * k, 0.0, 0.0, 0.0, 0.2 * k), false});
  }
  ds.transforms.push_back({1411657682.1, "/odom", "/map",
                           drl::makePose3(1.0 / 3.0, 2.0, 0.0, 0.01, -0.02, 3.0), false});

  for (int k = 0; k < 3; ++k) {
    drl::OdometrySample o;
    o.stamp = 100.25 + 0.05 * k;
    o.frame_id = "odom";
    o.child_frame_id = "base_footprint";
    o.pose = drl::makePose3(k, 2.0 * k, 0.5, 0.1, 0.2, -0.3 * k);
    o.twist << 0.5, -0.1, 0.0, 0.0, 0.0, 0.3 + k;
    for (int i = 0; i < 36; ++i) {
      o.pose_covariance(i / 6, i % 6) = 0.001 * i + k;
      o.twist_covariance(i / 6, i % 6) = (i % 7 == 0) ? 1e6 : -1.0 / (i + 1);
    }
    ds.odometry["/robot/odom"].push_back(o);
  }

  for (int k = 0; k < 4; ++k) {
    ds.ground_truth.push_back({1411657682.042859022 + 0.125 * k,
                               drl::makePose3(0.22 + k, 2.73, 0.0, 0.0, 0.0, 3.13 + k)});
  }
  ds.ground_truth_frame = "map";
  return ds;
}

bool sameFloat(float a, float b) {
  return (std::isnan(a) && std::isnan(b)) || (a == b && std::signbit(a) == std::signbit(b));
}

void checkSameScans(const std::vector<drl::LaserScan>& a, const std::vector<drl::LaserScan>& b) {
  REQUIRE(a.size() == b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    INFO("scan " << k);
    CHECK(std::abs(a[k].stamp - b[k].stamp) <= 1e-9);
    CHECK(std::abs(a[k].receive_time - b[k].receive_time) <= 1e-9);
    CHECK(a[k].frame_id == b[k].frame_id);
    CHECK(a[k].angle_min == b[k].angle_min);
    CHECK(a[k].angle_max == b[k].angle_max);
    CHECK(a[k].angle_increment == b[k].angle_increment);
    CHECK(a[k].time_increment == b[k].time_increment);
    CHECK(a[k].scan_time == b[k].scan_time);
    CHECK(a[k].range_min == b[k].range_min);
    CHECK(a[k].range_max == b[k].range_max);
    REQUIRE(a[k].ranges.size() == b[k].ranges.size());
    for (std::size_t i = 0; i < a[k].ranges.size(); ++i) {
      INFO("range " << i << ": " << a[k].ranges[i] << " vs " << b[k].ranges[i]);
      CHECK(sameFloat(a[k].ranges[i], b[k].ranges[i]));
    }
    REQUIRE(a[k].intensities.size() == b[k].intensities.size());
    for (std::size_t i = 0; i < a[k].intensities.size(); ++i) {
      CHECK(sameFloat(a[k].intensities[i], b[k].intensities[i]));
    }
  }
}

bool samePose(const drl::Pose3& a, const drl::Pose3& b) {
  // A pose is stored as translation + quaternion, so the rotation matrix comes back within
  // rounding of the quaternion conversion, not bit-identical.
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff() < 1e-14;
}

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void writeText(const fs::path& p, const std::string& text) {
  std::ofstream out(p);
  out << text;
}

std::vector<std::string> readLines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

void writeLines(const fs::path& p, const std::vector<std::string>& lines) {
  std::ofstream out(p);
  for (const auto& l : lines) out << l << '\n';
}

std::vector<std::string> split(const std::string& line) {
  std::istringstream ss(line);
  std::vector<std::string> t;
  for (std::string s; ss >> s;) t.push_back(s);
  return t;
}

std::string join(const std::vector<std::string>& t) {
  std::string out;
  for (const auto& s : t) out += (out.empty() ? "" : " ") + s;
  return out;
}

/// Drops the last line of a text file.
void dropLastLine(const fs::path& p) {
  auto lines = readLines(p);
  REQUIRE(!lines.empty());
  lines.pop_back();
  writeLines(p, lines);
}

/// Rewrites line `line` (0-based, comment lines included) of a text file with `edit` applied
/// to its whitespace-separated fields.
void editFields(const fs::path& p, std::size_t line,
                const std::function<void(std::vector<std::string>&)>& edit) {
  auto lines = readLines(p);
  REQUIRE(line < lines.size());
  auto t = split(lines[line]);
  edit(t);
  lines[line] = join(t);
  writeLines(p, lines);
}

const std::string kConverter = DRL_SOURCE_DIR "/tools/rosbag_to_dataset";

bool haveRosbag() {
  return std::system("/usr/bin/python3 -c 'import rosbag' > /dev/null 2>&1") == 0;
}

/// Runs the converter; returns its exit code, output in `log`.
int runConverter(const std::string& args, const fs::path& log_file, std::string& log) {
  const std::string cmd = "'" + kConverter + "' " + args + " > '" + log_file.string() + "' 2>&1";
  const int status = std::system(cmd.c_str());
  log = readText(log_file);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

TEST_CASE("dataset round trip keeps every value") {
  const auto dir = drl::test::scratchDir("dataset_round_trip");
  const drl::Dataset in = makeSynthetic();
  drl::writeDataset(in, (dir / "ds").string());
  CHECK(fs::exists(dir / "ds" / "scans" / "front.scan.txt"));
  CHECK(fs::exists(dir / "ds" / "scans" / "rear_scan.txt"));
  CHECK(fs::exists(dir / "ds" / "odometry" / "robot.odom.txt"));
  CHECK(readLines(dir / "ds" / "dataset.txt").front() == "drl-dataset 1");

  const drl::Dataset out = drl::readDataset((dir / "ds").string());
  CHECK(out.source == in.source);
  REQUIRE(out.scans.size() == 2);
  for (const auto& [topic, scans] : in.scans) {
    INFO("topic " << topic);
    REQUIRE(out.scans.count(topic) == 1);
    checkSameScans(scans, out.scans.at(topic));
  }

  REQUIRE(out.transforms.size() == in.transforms.size());
  for (std::size_t k = 0; k < in.transforms.size(); ++k) {
    INFO("transform " << k);
    const auto& a = in.transforms[k];
    const auto& b = out.transforms[k];
    CHECK(std::abs(a.stamp - b.stamp) <= 1e-9);
    // Leading '/' are dropped on write, as the converter does for ROS 1 frame names.
    CHECK(drl::TransformBuffer::normalize(a.parent) == b.parent);
    CHECK(drl::TransformBuffer::normalize(a.child) == b.child);
    CHECK(a.is_static == b.is_static);
    CHECK(samePose(a.transform, b.transform));
  }

  REQUIRE(out.odometry.size() == 1);
  const auto& oa = in.odometry.at("/robot/odom");
  const auto& ob = out.odometry.at("/robot/odom");
  REQUIRE(ob.size() == oa.size());
  for (std::size_t k = 0; k < oa.size(); ++k) {
    CHECK(std::abs(oa[k].stamp - ob[k].stamp) <= 1e-9);
    CHECK(oa[k].frame_id == ob[k].frame_id);
    CHECK(oa[k].child_frame_id == ob[k].child_frame_id);
    CHECK(samePose(oa[k].pose, ob[k].pose));
    CHECK(oa[k].twist == ob[k].twist);
    CHECK(oa[k].pose_covariance == ob[k].pose_covariance);
    CHECK(oa[k].twist_covariance == ob[k].twist_covariance);
  }

  CHECK(out.ground_truth_frame == "map");
  REQUIRE(out.ground_truth.size() == in.ground_truth.size());
  for (std::size_t k = 0; k < in.ground_truth.size(); ++k) {
    CHECK(std::abs(in.ground_truth[k].stamp - out.ground_truth[k].stamp) <= 1e-9);
    CHECK(samePose(in.ground_truth[k].pose, out.ground_truth[k].pose));
  }

  // Writing what was read gives the same scan files: floats and stamps are a fixed point of
  // the format. (Poses are not: quaternion -> matrix -> quaternion changes the last digit.)
  drl::writeDataset(out, (dir / "again").string());
  for (const char* f : {"dataset.txt", "scans/front.scan.txt", "scans/rear_scan.txt"}) {
    INFO(f);
    CHECK(readText(dir / "again" / f) == readText(dir / "ds" / f));
  }
}

TEST_CASE("dataset text uses the documented spellings") {
  const auto dir = drl::test::scratchDir("dataset_spelling");
  drl::writeDataset(makeSynthetic(), dir.string());
  const auto front = readLines(dir / "scans" / "front.scan.txt");
  REQUIRE(front.size() == 4);
  CHECK(front[0].front() == '#');
  const auto t = split(front[1]);
  // %d.%09d; the digits are those of the nearest double (ulp ~2.4e-7 s at this epoch).
  CHECK(t[0].size() == 20);
  CHECK(t[0][10] == '.');
  CHECK_THAT(t[0], Catch::StartsWith("1411657682.0428590"));
  CHECK(split(readLines(dir / "scans" / "rear_scan.txt")[1])[0] == "5.000000001");
  CHECK(t[3] == "laser_front");
  CHECK(t[11] == "5");
  CHECK(t[12] == "1");
  CHECK(t[13] == "nan");
  CHECK(t[14] == "inf");
  CHECK(t[15] == "-inf");
  CHECK(t[16] == "0.100000001");  // %.9g of 0.1f
  CHECK(t[17] == "5");
  CHECK(split(readLines(dir / "scans" / "rear_scan.txt")[2])[3] == "-");  // empty frame
  const auto manifest = readText(dir / "dataset.txt");
  CHECK_THAT(manifest, Catch::Contains("scans /front/scan scans/front.scan.txt 3 laser_front\n"));
  CHECK_THAT(manifest, Catch::Contains("scans rear_scan scans/rear_scan.txt 2 laser_rear\n"));
  CHECK_THAT(manifest, Catch::Contains("odometry /robot/odom odometry/robot.odom.txt 3\n"));
  CHECK_THAT(manifest, Catch::Contains("transforms tf.txt 7\n"));
  CHECK_THAT(manifest, Catch::Contains("ground_truth ground_truth.tum 4 map\n"));
  const auto tf = readLines(dir / "tf.txt");
  CHECK(split(tf[1]).back() == "1");
  CHECK(split(tf[2]).back() == "0");
  CHECK(split(tf.back())[1] == "odom");
}

TEST_CASE("fillTransformBuffer adds static and timed transforms") {
  const drl::Dataset ds = makeSynthetic();
  drl::TransformBuffer buffer;
  ds.fillTransformBuffer(buffer);
  CHECK(buffer.timeRange("laser_front").first == -INFINITY);
  const auto range = buffer.timeRange("base_footprint");
  CHECK(range.first == Approx(1411657682.0));
  CHECK(range.second == Approx(1411657682.16));
  const drl::Pose3 p = buffer.lookup("odom", "laser_front", 1411657682.02);
  // Halfway between samples 0 and 1: base at x 0.05, yaw 0.1; laser at +0.194 x, yaw +0.1.
  CHECK(p.translation().x() == Approx(0.05 + 0.194 * std::cos(0.1)));
  CHECK(p.translation().z() == Approx(2.0));
  CHECK(drl::yawOf(p) == Approx(0.2));
  CHECK_THROWS_AS(buffer.lookup("odom", "laser_front", 1411657683.0), drl::TransformError);
}

TEST_CASE("writeDataset refuses what it could not read back") {
  const auto dir = drl::test::scratchDir("dataset_write_errors");
  drl::Dataset ds = makeSynthetic();
  SECTION("frame with a space") {
    ds.transforms[0].child = "laser front";
    CHECK_THROWS_WITH(drl::writeDataset(ds, dir.string()), Catch::Contains("laser front"));
  }
  SECTION("scans out of stamp order") {
    std::swap(ds.scans["/front/scan"][0], ds.scans["/front/scan"][1]);
    CHECK_THROWS_WITH(drl::writeDataset(ds, dir.string()), Catch::Contains("stamp order"));
  }
  SECTION("intensity count") {
    ds.scans["rear_scan"][0].intensities = {1.0f};
    CHECK_THROWS_WITH(drl::writeDataset(ds, dir.string()), Catch::Contains("intensities"));
  }
  SECTION("two topics, one file") {
    ds.scans["/rear/scan"] = ds.scans["rear_scan"];
    ds.scans["/rear.scan"] = ds.scans["rear_scan"];
    CHECK_THROWS_WITH(drl::writeDataset(ds, dir.string()), Catch::Contains("rear.scan.txt"));
  }
}

TEST_CASE("readDataset reports corrupt input with file and line") {
  using Catch::Contains;
  const auto root = drl::test::scratchDir("dataset_corrupt");
  const fs::path dir = root / "ds";
  drl::writeDataset(makeSynthetic(), dir.string());
  REQUIRE_NOTHROW(drl::readDataset(dir.string()));
  const fs::path manifest = dir / "dataset.txt";
  const fs::path front = dir / "scans" / "front.scan.txt";
  const fs::path rear = dir / "scans" / "rear_scan.txt";
  const auto read = [&] { return drl::readDataset(dir.string()); };

  SECTION("missing directory") {
    CHECK_THROWS_WITH(drl::readDataset((root / "no_such_dataset").string()),
                      Contains("no_such_dataset") && Contains("does not exist"));
  }
  SECTION("missing manifest") {
    fs::remove(manifest);
    CHECK_THROWS_WITH(read(), Contains("dataset.txt") && Contains("manifest"));
  }
  SECTION("bad first line") {
    auto lines = readLines(manifest);
    lines[0] = "drl-dataset 2";
    writeLines(manifest, lines);
    CHECK_THROWS_WITH(read(), Contains("dataset.txt' line 1") && Contains("drl-dataset 2"));
  }
  SECTION("unknown manifest key") {
    auto lines = readLines(manifest);
    lines.insert(lines.begin() + 2, "# a comment is fine");
    lines.insert(lines.begin() + 3, "imu /imu imu.txt 3");
    writeLines(manifest, lines);
    CHECK_THROWS_WITH(read(), Contains("dataset.txt' line 4") && Contains("unknown key 'imu'"));
  }
  SECTION("non-numeric count in the manifest") {
    writeText(manifest, readText(manifest) + "odometry /imu/odom odometry/imu.odom.txt many\n");
    CHECK_THROWS_WITH(read(), Contains("dataset.txt") && Contains("many"));
  }
  SECTION("file named by the manifest is missing") {
    fs::remove(rear);
    CHECK_THROWS_WITH(read(), Contains("rear_scan.txt") && Contains("cannot open"));
  }
  SECTION("truncated scans file") {
    dropLastLine(front);
    CHECK_THROWS_WITH(
        read(), Contains("front.scan.txt") && Contains("expected 3 scans") && Contains("found 2"));
  }
  SECTION("more scans than the manifest says") {
    auto lines = readLines(rear);
    lines.push_back(lines.back());
    writeLines(rear, lines);
    CHECK_THROWS_WITH(read(), Contains("rear_scan.txt") && Contains("expected 2 scans"));
  }
  SECTION("fewer ranges than N") {
    editFields(rear, 2, [](auto& t) { t.erase(t.begin() + 13); });  // drop one of the 5 ranges
    CHECK_THROWS_WITH(read(), Contains("rear_scan.txt' line 3") && Contains("N = 5"));
  }
  SECTION("more values than N and M announce") {
    auto lines = readLines(rear);
    lines[1] += " 7";
    writeLines(rear, lines);
    CHECK_THROWS_WITH(read(), Contains("rear_scan.txt' line 2"));
  }
  SECTION("non-numeric range") {
    editFields(front, 2, [](auto& t) { t[14] = "abc"; });
    CHECK_THROWS_WITH(read(), Contains("front.scan.txt' line 3") && Contains("'abc'"));
  }
  SECTION("number with trailing garbage") {
    editFields(front, 1, [](auto& t) { t[4] = "-1.5x"; });
    CHECK_THROWS_WITH(read(), Contains("front.scan.txt' line 2") && Contains("angle_min"));
  }
  SECTION("bad transform line") {
    auto lines = readLines(dir / "tf.txt");
    lines[3] = lines[3].substr(0, lines[3].rfind(' ')) + " yes";
    writeLines(dir / "tf.txt", lines);
    CHECK_THROWS_WITH(read(), Contains("tf.txt' line 4") && Contains("is_static"));
  }
  SECTION("truncated odometry") {
    auto lines = readLines(dir / "odometry" / "robot.odom.txt");
    lines[2] = lines[2].substr(0, lines[2].size() / 2);
    writeLines(dir / "odometry" / "robot.odom.txt", lines);
    CHECK_THROWS_WITH(read(), Contains("robot.odom.txt' line 3"));
  }
  SECTION("truncated ground truth") {
    dropLastLine(dir / "ground_truth.tum");
    CHECK_THROWS_WITH(read(), Contains("ground_truth.tum") && Contains("expected 4"));
  }
  SECTION("a file outside the dataset directory") {
    // The same scans, reached through '..': a manifest must not read files elsewhere.
    fs::copy_file(rear, root / "rear_scan.txt", fs::copy_options::overwrite_existing);
    auto text = readText(manifest);
    const auto at = text.find("scans/rear_scan.txt");
    REQUIRE(at != std::string::npos);
    text.replace(at, std::string("scans/rear_scan.txt").size(), "../rear_scan.txt");
    writeText(manifest, text);
    CHECK_THROWS_WITH(read(), Contains("dataset.txt") && Contains("../rear_scan.txt") &&
                                  Contains("inside the dataset directory"));
  }
}

TEST_CASE("rosbag_to_dataset converts the jarvis bag") {
  DRL_REQUIRE_SHARED(bag, "datasets/jarvis/jarvis_circular_path_fast.bag");
  if (!haveRosbag()) {
    WARN("SKIPPED: /usr/bin/python3 cannot import rosbag (apt-get install python3-rosbag)");
    return;
  }
  const auto dir = drl::test::scratchDir("dataset_jarvis");
  const fs::path out = dir / "jarvis";
  std::string log;
  const auto t0 = std::chrono::steady_clock::now();
  const int rc =
      runConverter("'" + bag + "' '" + out.string() + "' --ground-truth-topic /pose_ground_truth",
                   dir / "convert.log", log);
  const double convert_s = secondsSince(t0);
  INFO(log);
  REQUIRE(rc == 0);
  WARN("jarvis bag converted in " << convert_s << " s");
  CHECK_THAT(log, Catch::Contains("/driver_laser_navigation/laser_scan") && Catch::Contains("204"));

  const auto t1 = std::chrono::steady_clock::now();
  const drl::Dataset ds = drl::readDataset(out.string());
  const double read_s = secondsSince(t1);
  WARN("jarvis dataset read in " << read_s << " s");  // reported, not asserted: a shared machine

  CHECK_THAT(ds.source, Catch::Contains("jarvis_circular_path_fast.bag"));
  REQUIRE(ds.scans.count("/driver_laser_navigation/laser_scan") == 1);
  const auto& nav = ds.scans.at("/driver_laser_navigation/laser_scan");
  REQUIRE(nav.size() == 204);
  for (const auto& s : nav) {
    REQUIRE(s.ranges.size() == 1440);
    CHECK(s.frame_id == "base_laser_navigation_link");
    CHECK(s.angle_increment == Approx(drl::radians(0.25)).epsilon(1e-6));
    CHECK(s.time_increment == Approx(86.9e-6).epsilon(1e-3));
  }
  REQUIRE(ds.scans.count("/driver_laser_security/laser_scan") == 1);
  const auto& security = ds.scans.at("/driver_laser_security/laser_scan");
  CHECK(security.size() == 213);
  CHECK(security.front().ranges.size() == 761);
  CHECK(security.front().time_increment == 0.0f);  // the S3000 driver reports no beam timing
  CHECK(ds.odometry.empty());

  CHECK(ds.ground_truth.size() == 204);
  CHECK(ds.ground_truth_frame == "map");

  std::size_t odom_base = 0;
  bool found_laser = false;
  for (const auto& t : ds.transforms) {
    if (t.parent == "odom" && t.child == "base_footprint") ++odom_base;
    if (t.parent == "base_footprint" && t.child == "base_laser_navigation_link") {
      found_laser = true;
      CHECK(t.transform.translation().x() == Approx(0.194));
      CHECK(t.transform.translation().y() == Approx(0.0).margin(1e-12));
      CHECK(t.transform.translation().z() == Approx(2.0));
    }
  }
  CHECK(odom_base > 500);
  CHECK(found_laser);

  drl::TransformBuffer buffer;
  ds.fillTransformBuffer(buffer);
  const double t = nav.front().stamp + 0.06;
  drl::Pose3 odom_laser;
  REQUIRE_NOTHROW(odom_laser = buffer.lookup("odom", "base_laser_navigation_link", t));
  CHECK(odom_laser.translation().z() == Approx(2.0));
  const drl::Pose3 odom_base_pose = buffer.lookup("odom", "base_footprint", t);
  CHECK((odom_base_pose.inverse() * odom_laser).translation().x() == Approx(0.194));
}

TEST_CASE("rosbag_to_dataset converts the guardian and ship bags") {
  DRL_REQUIRE_SHARED(guardian, "datasets/guardian/guardian_3.bag");
  DRL_REQUIRE_SHARED(ship,
                     "datasets/ship_interior_corner/climbing_up_and_down_palette_facing_door.bag");
  if (!haveRosbag()) {
    WARN("SKIPPED: /usr/bin/python3 cannot import rosbag (apt-get install python3-rosbag)");
    return;
  }
  struct Case {
    std::string bag, name;
    std::vector<std::string> scan_topics;
    std::string odometry_topic;
  };
  const std::vector<Case> cases = {
      {guardian, "guardian", {"/scan", "/hokuyo_back_scan"}, "/guardian_node/odom"},
      {ship,
       "ship",
       {"/guardian/laser_tilt_front", "/guardian/laser_horizontal_back"},
       "/guardian/odom"},
  };
  const auto dir = drl::test::scratchDir("dataset_other_bags");
  for (const auto& c : cases) {
    INFO(c.name);
    const fs::path out = dir / c.name;
    std::string log;
    const auto t0 = std::chrono::steady_clock::now();
    const int rc =
        runConverter("'" + c.bag + "' '" + out.string() + "'", dir / (c.name + ".log"), log);
    INFO(log);
    REQUIRE(rc == 0);
    WARN(c.name << " bag converted in " << secondsSince(t0) << " s");
    const drl::Dataset ds = drl::readDataset(out.string());
    CHECK(ds.scans.size() == c.scan_topics.size());
    for (const auto& topic : c.scan_topics) {
      INFO(topic);
      REQUIRE(ds.scans.count(topic) == 1);
      CHECK(ds.scans.at(topic).size() > 1000);
      CHECK(ds.scans.at(topic).front().ranges.size() == 681);
    }
    REQUIRE(ds.odometry.count(c.odometry_topic) == 1);
    CHECK(ds.odometry.at(c.odometry_topic).size() > 2000);
    CHECK(ds.odometry.at(c.odometry_topic).front().child_frame_id == "base_footprint");
    CHECK(ds.transforms.size() > 10000);
    CHECK(ds.ground_truth.empty());
    drl::TransformBuffer buffer;
    REQUIRE_NOTHROW(ds.fillTransformBuffer(buffer));
    CHECK(buffer.hasFrame("laser_tilt_link"));
  }
}

TEST_CASE("rosbag_to_dataset options and errors") {
  DRL_REQUIRE_SHARED(bag, "datasets/jarvis/jarvis_circular_path_fast.bag");
  if (!haveRosbag()) {
    WARN("SKIPPED: /usr/bin/python3 cannot import rosbag (apt-get install python3-rosbag)");
    return;
  }
  using Catch::Contains;
  const auto dir = drl::test::scratchDir("dataset_converter_cli");
  const fs::path out = dir / "out";
  const fs::path log_file = dir / "log.txt";
  const std::string io = "'" + bag + "' '" + out.string() + "' ";
  std::string log;

  SECTION("window and topic selection") {
    REQUIRE(runConverter(io + "--scan-topic /driver_laser_navigation/laser_scan --start 5 "
                              "--duration 10",
                         log_file, log) == 0);
    const drl::Dataset ds = drl::readDataset(out.string());
    REQUIRE(ds.scans.size() == 1);
    const auto& nav = ds.scans.at("/driver_laser_navigation/laser_scan");
    // 8 Hz for 10 s.
    CHECK(nav.size() >= 78);
    CHECK(nav.size() <= 82);
    CHECK(ds.ground_truth.empty());
    const double bag_start = 1411657682.0026228;
    CHECK(nav.front().receive_time >= bag_start + 5.0);
    CHECK(nav.back().receive_time <= bag_start + 15.0);
    CHECK_THAT(ds.source, Contains("from 5.000 s"));
  }
  SECTION("missing bag") {
    CHECK(runConverter("'" + (dir / "nope.bag").string() + "' '" + out.string() + "'", log_file,
                       log) == 2);
    CHECK_THAT(log, Contains("nope.bag") && Contains("does not exist"));
  }
  SECTION("not a bag") {
    writeText(dir / "garbage.bag", "this is not a ROS bag\n");
    CHECK(runConverter("'" + (dir / "garbage.bag").string() + "' '" + out.string() + "'", log_file,
                       log) == 2);
    CHECK_THAT(log, Contains("garbage.bag") && Contains("error"));
    CHECK_THAT(log, !Contains("Traceback"));
  }
  SECTION("unknown topic") {
    CHECK(runConverter(io + "--scan-topic /no_such_scan", log_file, log) == 2);
    CHECK_THAT(log, Contains("/no_such_scan") && Contains("not in the bag"));
  }
  SECTION("ground truth of the wrong type") {
    CHECK(runConverter(io + "--ground-truth-topic /cmd_vel", log_file, log) == 2);
    CHECK_THAT(log, Contains("/cmd_vel") && Contains("geometry_msgs/Twist"));
  }
  // A failed conversion must not leave a readable dataset behind.
  const bool failed = log.find("error:") != std::string::npos;
  CHECK(fs::exists(out / "dataset.txt") == !failed);
}

// ---------------------------------------------------------------------------------------------
// Cloud streams.

namespace {

drl::PointCloud makeCloud(std::size_t n, bool normals, bool intensities, float seed) {
  drl::PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    const float f = static_cast<float>(i);
    c.points.emplace_back(seed + 0.001f * f, -1.0f / (f + 1.0f), 1e-7f * f + 3.4e38f * (i == 2));
    if (normals) c.normals.emplace_back(0.0f, std::sin(f), std::cos(f));
    if (intensities) c.intensities.push_back(f * 0.5f);
  }
  if (n > 3) c.points[3].x() = kNaN;  // stored as they are: a cloud file is not filtered
  return c;
}

bool sameCloud(const drl::PointCloud& a, const drl::PointCloud& b) {
  const auto same3 = [](const Eigen::Vector3f& p, const Eigen::Vector3f& q) {
    return sameFloat(p.x(), q.x()) && sameFloat(p.y(), q.y()) && sameFloat(p.z(), q.z());
  };
  if (a.points.size() != b.points.size() || a.normals.size() != b.normals.size() ||
      a.intensities.size() != b.intensities.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    if (!same3(a.points[i], b.points[i])) return false;
  }
  for (std::size_t i = 0; i < a.normals.size(); ++i) {
    if (!same3(a.normals[i], b.normals[i])) return false;
  }
  for (std::size_t i = 0; i < a.intensities.size(); ++i) {
    if (!sameFloat(a.intensities[i], b.intensities[i])) return false;
  }
  return true;
}

/// The synthetic dataset plus two cloud streams written into `dir`.
drl::Dataset makeWithClouds(const fs::path& dir, std::vector<drl::PointCloud>& written) {
  drl::Dataset ds = makeSynthetic();
  written = {makeCloud(1000, false, false, 1.0f), makeCloud(0, false, false, 0.0f),
             makeCloud(17, true, true, 2.0f)};
  for (std::size_t k = 0; k < written.size(); ++k) {
    ds.appendCloud(dir.string(), "/camera/depth/points", 1411657682.042859022 + 0.0333 * k,
                   "camera_depth_optical_frame", written[k]);
  }
  ds.appendCloud(dir.string(), "map_cloud", 5.0, "", makeCloud(5, true, false, 3.0f));
  drl::writeDataset(ds, dir.string());
  return ds;
}

}  // namespace

TEST_CASE("cloud streams round trip bit-identical and load lazily") {
  const auto dir = drl::test::scratchDir("dataset_clouds");
  std::vector<drl::PointCloud> written;
  makeWithClouds(dir / "ds", written);
  CHECK(fs::exists(dir / "ds" / "clouds" / "camera.depth.points" / "000002.bin"));
  CHECK(fs::file_size(dir / "ds" / "clouds" / "camera.depth.points" / "000000.bin") ==
        32 + 1000 * 12);
  const auto manifest = readText(dir / "ds" / "dataset.txt");
  CHECK_THAT(manifest, Catch::Contains("clouds /camera/depth/points clouds/camera.depth.points 3 "
                                       "camera_depth_optical_frame\n"));
  CHECK_THAT(manifest, Catch::Contains("clouds map_cloud clouds/map_cloud 1 -\n"));
  const auto index = readLines(dir / "ds" / "clouds" / "camera.depth.points" / "index.txt");
  REQUIRE(index.size() == 4);
  CHECK(index[3] == split(index[3])[0] + " camera_depth_optical_frame 000002.bin 17 1 1");

  const drl::Dataset ds = drl::readDataset((dir / "ds").string());
  REQUIRE(ds.clouds.size() == 2);
  const auto& frames = ds.clouds.at("/camera/depth/points");
  REQUIRE(frames.size() == 3);
  CHECK(frames[0].points == 1000);
  CHECK(!frames[0].has_normals);
  CHECK(frames[2].has_normals);
  CHECK(frames[2].has_intensities);
  CHECK(frames[1].stamp == Approx(1411657682.042859022 + 0.0333).margin(1e-6));
  drl::StampedCloud frame;
  for (std::size_t k = 0; k < 3; ++k) {
    INFO("frame " << k);
    ds.loadCloud("/camera/depth/points", k, frame);
    CHECK(frame.frame_id == "camera_depth_optical_frame");
    CHECK(std::abs(frame.stamp - frames[k].stamp) < 1e-9);
    CHECK(sameCloud(frame.cloud, written[k]));
  }
  CHECK(ds.loadCloud("map_cloud", 0).frame_id.empty());
  CHECK(ds.loadCloud("map_cloud", 0).cloud.hasNormals());
  CHECK_THROWS_WITH(ds.loadCloud("/camera/depth/points", 3), Catch::Contains("3 frames"));
  CHECK_THROWS_WITH(ds.loadCloud("/nope", 0), Catch::Contains("/nope"));
  // The rest of the dataset is untouched by the clouds.
  CHECK(ds.scans.size() == 2);
  CHECK(ds.ground_truth.size() == 4);

  // Writing what was read elsewhere copies the frames.
  drl::writeDataset(ds, (dir / "copy").string());
  const drl::Dataset copy = drl::readDataset((dir / "copy").string());
  CHECK(readText(dir / "copy" / "dataset.txt") == readText(dir / "ds" / "dataset.txt"));
  CHECK(sameCloud(copy.loadCloud("/camera/depth/points", 2).cloud, written[2]));
  CHECK_THAT(copy.clouds.at("/camera/depth/points")[2].file, Catch::Contains("copy"));
}

TEST_CASE("cloud streams: corrupt frames are reported naming the file") {
  using Catch::Contains;
  const auto root = drl::test::scratchDir("dataset_clouds_corrupt");
  const fs::path dir = root / "ds";
  std::vector<drl::PointCloud> written;
  makeWithClouds(dir, written);
  const fs::path stream = dir / "clouds" / "camera.depth.points";
  const auto read = [&] { return drl::readDataset(dir.string()); };
  REQUIRE_NOTHROW(read());

  SECTION("truncated frame file") {
    fs::resize_file(stream / "000000.bin", 32 + 999 * 12);
    CHECK_THROWS_WITH(read(), Contains("000000.bin") && Contains("truncated"));
  }
  SECTION("missing frame file") {
    fs::remove(stream / "000002.bin");
    CHECK_THROWS_WITH(read(), Contains("000002.bin") && Contains("cannot open"));
  }
  SECTION("missing index") {
    fs::remove(stream / "index.txt");
    CHECK_THROWS_WITH(read(), Contains("index.txt") && Contains("cannot open"));
  }
  SECTION("fewer frames than the manifest says") {
    dropLastLine(stream / "index.txt");
    CHECK_THROWS_WITH(read(), Contains("index.txt") && Contains("expected 3 cloud frames"));
  }
  SECTION("bad index line") {
    auto lines = readLines(stream / "index.txt");
    lines[2] += " extra";
    writeLines(stream / "index.txt", lines);
    CHECK_THROWS_WITH(read(), Contains("index.txt' line 3") && Contains("6 fields"));
  }
  SECTION("file outside the stream directory") {
    editFields(stream / "index.txt", 1, [](auto& t) { t[2] = "../x.bin"; });
    CHECK_THROWS_WITH(read(), Contains("index.txt' line 2") && Contains("plain file name"));
  }
  SECTION("frames swapped after opening") {
    const drl::Dataset ds = read();
    fs::copy_file(stream / "000002.bin", stream / "000000.bin",
                  fs::copy_options::overwrite_existing);
    CHECK_THROWS_WITH(ds.loadCloud("/camera/depth/points", 0),
                      Contains("000000.bin") && Contains("does not match"));
  }
  SECTION("not a cloud file") {
    const drl::Dataset ds = read();
    std::string bytes = readText(stream / "000001.bin");
    bytes[0] = 'X';
    writeText(stream / "000001.bin", bytes);
    CHECK_THROWS_WITH(ds.loadCloud("/camera/depth/points", 1),
                      Contains("000001.bin") && Contains("magic"));
  }
  SECTION("frames out of order are refused on writing") {
    drl::Dataset ds = read();
    CHECK_THROWS_WITH(
        ds.appendCloud((root / "other").string(), "/camera/depth/points", 1.0, "f", written[0]),
        Contains("stamp order"));
  }
}

TEST_CASE("200 000-point cloud frames load into reused buffers (load time reported)") {
  const auto dir = drl::test::scratchDir("dataset_clouds_speed");
  drl::Dataset ds;
  drl::PointCloud big = makeCloud(200000, false, false, 1.0f);
  for (int k = 0; k < 5; ++k) ds.appendCloud(dir.string(), "/points", 10.0 + k, "cam", big);
  drl::writeDataset(ds, dir.string());
  const auto t0 = std::chrono::steady_clock::now();
  const drl::Dataset back = drl::readDataset(dir.string());
  const double open_s = secondsSince(t0);
  drl::StampedCloud frame;
  back.loadCloud("/points", 0, frame);  // warm: the buffers now have their capacity
  const auto t1 = std::chrono::steady_clock::now();
  for (std::size_t k = 1; k < 5; ++k) back.loadCloud("/points", k, frame);
  const double per_frame_ms = secondsSince(t1) * 1000.0 / 4.0;
  WARN("dataset with 5 x 200k-point frames opened in " << open_s * 1000.0 << " ms, one frame "
                                                       << per_frame_ms << " ms");
  // The times are reported, not asserted: on a machine shared by several builds they measure
  // the load of the others.
  CHECK(sameCloud(frame.cloud, big));
}

TEST_CASE("rosbag_to_dataset converts PointCloud2 topics into cloud streams") {
  if (!haveRosbag()) {
    WARN("SKIPPED: /usr/bin/python3 cannot import rosbag (apt-get install python3-rosbag)");
    return;
  }
  const auto dir = drl::test::scratchDir("dataset_converter_clouds");
  // No recording here has a PointCloud2 topic: write a small bag with the message class
  // generated from its definition (an organized 3 x 2 cloud with a NaN pixel, padding bytes
  // and normals; the third message is older than the second).
  writeText(dir / "make_bag.py", R"PY(import sys, struct, math
import rosbag, genpy
from genpy.dynamic import generate_dynamic
SEP = "=" * 80 + "\n"
DEF = ("std_msgs/Header header\nuint32 height\nuint32 width\nPointField[] fields\nbool is_bigendian\n"
       "uint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n" + SEP +
       "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n" + SEP +
       "MSG: sensor_msgs/PointField\nuint8 INT8=1\nuint8 UINT8=2\nuint8 INT16=3\nuint8 UINT16=4\n"
       "uint8 INT32=5\nuint8 UINT32=6\nuint8 FLOAT32=7\nuint8 FLOAT64=8\nstring name\n"
       "uint32 offset\nuint8 datatype\nuint32 count\n")
types = generate_dynamic("sensor_msgs/PointCloud2", DEF)
PC2, PF = types["sensor_msgs/PointCloud2"], types["sensor_msgs/PointField"]
out = sys.argv[1]
with rosbag.Bag(out, "w") as bag:
    for k, stamp in enumerate([10.0, 10.1, 10.05]):  # the last one out of order
        msg = PC2()
        msg.header.stamp = genpy.Time.from_sec(stamp)
        msg.header.frame_id = "/camera_depth_optical_frame"
        msg.height, msg.width = 2, 3  # organized, with padding bytes in each point
        names = [("x", 0), ("y", 4), ("z", 8), ("normal_x", 16), ("normal_y", 20), ("normal_z", 24)]
        msg.fields = [PF(name=n, offset=o, datatype=7, count=1) for n, o in names]
        msg.fields.append(PF(name="rgb", offset=12, datatype=7, count=1))
        msg.point_step, msg.row_step = 32, 32 * 3
        data = b""
        for i in range(6):
            x = float("nan") if i == 4 else k + 0.5 * i
            data += struct.pack("<ffff", x, -i, 2.0 + i, 0.0) + struct.pack("<fff4x", 0, 0, -1)
        msg.data = data
        msg.is_dense = False
        bag.write("/camera/depth/points", msg, genpy.Time.from_sec(20.0 + k))  # record order
print("ok")
)PY");
  const fs::path bag = dir / "clouds.bag";
  REQUIRE(std::system(("/usr/bin/python3 '" + (dir / "make_bag.py").string() + "' '" +
                       bag.string() + "' > /dev/null 2>&1")
                          .c_str()) == 0);
  const fs::path out = dir / "out";
  std::string log;
  REQUIRE(runConverter(
              "'" + bag.string() + "' '" + out.string() + "' --cloud-topic camera/depth/points",
              dir / "log.txt", log) == 0);
  INFO(log);
  CHECK_THAT(log, Catch::Contains("sorted"));
  const drl::Dataset ds = drl::readDataset(out.string());
  REQUIRE(ds.clouds.count("/camera/depth/points") == 1);
  const auto& frames = ds.clouds.at("/camera/depth/points");
  REQUIRE(frames.size() == 3);
  CHECK(frames[1].stamp == Approx(10.05));
  CHECK(frames[2].stamp == Approx(10.1));
  const drl::StampedCloud c = ds.loadCloud("/camera/depth/points", 2);
  CHECK(c.frame_id == "camera_depth_optical_frame");
  REQUIRE(c.cloud.size() == 5);  // the NaN pixel is dropped
  REQUIRE(c.cloud.hasNormals());
  CHECK(c.cloud.points[0] == Eigen::Vector3f(1.0f, 0.0f, 2.0f));  // message 1 (k = 1)
  CHECK(c.cloud.points[4] == Eigen::Vector3f(3.5f, -5.0f, 7.0f));
  CHECK(c.cloud.normals[3] == Eigen::Vector3f(0.0f, 0.0f, -1.0f));
  CHECK(c.cloud.intensities.empty());
  CHECK(ds.loadCloud("/camera/depth/points", 1).cloud.points[0].x() == 2.0f);  // message 2

  SECTION("a topic of another type is refused") {
    CHECK(runConverter("'" + bag.string() + "' '" + (dir / "bad").string() +
                           "' --scan-topic /camera/depth/points",
                       dir / "bad.txt", log) == 2);
    CHECK_THAT(log, Catch::Contains("sensor_msgs/PointCloud2"));
  }
}

}  // namespace test_dataset
