#pragma once
// Ground-truth robot motion for the simulator: a differential-drive robot driving forward along
// a planar curve (circle, figure-eight, waypoint polyline with rounded corners) with a speed
// profile, queried as pose and velocity at any time.
//
// Why this construction:
//  * The curve is reparametrised by arc length (numerically, with Newton refinement), so the
//    heading is the exact tangent direction and the robot is non-holonomic like a real one.
//  * The speed profile obeys a cruise speed, an angular-speed limit (v <= omega_max / |curvature|)
//    and an acceleration limit (forward/backward passes over nodes 1 cm apart), starting from
//    rest. Between nodes the acceleration is constant, so position and speed are exact closed
//    forms of time (s = s0 + v0 tau + a tau^2 / 2) and the velocity is the true derivative of
//    the pose: odometry and ground truth cannot disagree by construction.
//  * Closed curves are repeated for as many laps as the duration needs; open curves end at rest.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "drl/core/error.hpp"
#include "drl/core/pose.hpp"

namespace drl::sim {

/// A planar curve p(u), u in [0, u_end], with analytic derivatives. The robot drives along
/// increasing u; tangent(u) must never vanish.
struct PlanarCurve {
  std::function<Eigen::Vector2d(double)> point;    // p(u)
  std::function<Eigen::Vector2d(double)> tangent;  // dp/du
  std::function<Eigen::Vector2d(double)> second;   // d2p/du2
  double u_end = 0.0;
  bool closed = true;  // p(u_end) == p(0) with the same tangent direction: the path loops

  Pose2 startPose() const {
    const Eigen::Vector2d p = point(0.0), d = tangent(0.0);
    return makePose2(p.x(), p.y(), std::atan2(d.y(), d.x()));
  }
  /// Signed curvature (positive = turning left).
  double curvature(double u) const {
    const Eigen::Vector2d d = tangent(u), dd = second(u);
    const double n = d.norm();
    return (d.x() * dd.y() - d.y() * dd.x()) / (n * n * n);
  }
};

/// Circle of radius R centred at the origin, driven counter-clockwise, starting at (0, -R)
/// heading +x.
inline PlanarCurve circleCurve(double radius) {
  if (!(radius > 0.0) || !std::isfinite(radius)) throw Error("circle path: radius must be > 0");
  PlanarCurve c;
  c.point = [radius](double u) {
    return Eigen::Vector2d(radius * std::sin(u), -radius * std::cos(u));
  };
  c.tangent = [radius](double u) {
    return Eigen::Vector2d(radius * std::cos(u), radius * std::sin(u));
  };
  c.second = [radius](double u) {
    return Eigen::Vector2d(-radius * std::sin(u), radius * std::cos(u));
  };
  c.u_end = 2.0 * std::numbers::pi;
  return c;
}

/// Figure-eight (lemniscate of Gerono) x = 2R sin u, y = R sin 2u centred at the origin: two
/// lobes, 4R wide and 2R tall overall, each roughly a circle of radius R. Starts at the
/// crossing heading +45 deg (first lobe, x > 0, clockwise; second counter-clockwise). Its
/// curvature varies smoothly, unlike two tangent circles whose curvature flips sign at once.
inline PlanarCurve figureEightCurve(double radius) {
  if (!(radius > 0.0) || !std::isfinite(radius)) throw Error("figure8 path: radius must be > 0");
  PlanarCurve c;
  const double r = radius;
  c.point = [r](double u) { return Eigen::Vector2d(2.0 * r * std::sin(u), r * std::sin(2.0 * u)); };
  c.tangent = [r](double u) {
    return Eigen::Vector2d(2.0 * r * std::cos(u), 2.0 * r * std::cos(2.0 * u));
  };
  c.second = [r](double u) {
    return Eigen::Vector2d(-2.0 * r * std::sin(u), -4.0 * r * std::sin(2.0 * u));
  };
  c.u_end = 2.0 * std::numbers::pi;
  return c;
}

namespace detail {
struct PathPiece {
  double s0 = 0.0, length = 0.0;
  bool arc = false;
  Eigen::Vector2d a = Eigen::Vector2d::Zero();    // line: start point; arc: centre
  Eigen::Vector2d dir = Eigen::Vector2d::Zero();  // line: unit direction
  double radius = 0.0, alpha0 = 0.0, sign = 1.0;  // arc: angle of the start point, turn sign
};

inline const PathPiece& pieceAt(const std::vector<PathPiece>& pieces, double u) {
  auto it = std::upper_bound(pieces.begin(), pieces.end(), u,
                             [](double v, const PathPiece& p) { return v < p.s0; });
  return it == pieces.begin() ? pieces.front() : *(it - 1);
}
}  // namespace detail

/// Polyline through `waypoints` driven at constant curvature 1 / turn_radius around each
/// corner (line + circular arc, the path a robot turning in place-free arcs follows). The arc
/// is shrunk where two corners would otherwise overlap. closed: the path returns to the first
/// waypoint and loops (it starts just after the first corner, on the way to waypoint 1);
/// open: it starts at waypoint 0 heading to waypoint 1 and ends at the last one.
/// Parametrised by arc length (|tangent| = 1).
inline PlanarCurve waypointCurve(const std::vector<Eigen::Vector2d>& waypoints, double turn_radius,
                                 bool closed) {
  const std::size_t n = waypoints.size();
  if (n < (closed ? 3u : 2u)) {
    throw Error(std::string("waypoint path: need at least ") + (closed ? "3" : "2") + " waypoints");
  }
  if (!(turn_radius >= 0.0) || !std::isfinite(turn_radius)) {
    throw Error("waypoint path: turn radius must be >= 0");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!waypoints[i].allFinite())
      throw Error("waypoint path: waypoint " + std::to_string(i) + " is not finite");
    if (!closed && i + 1 == n) break;
    if ((waypoints[(i + 1) % n] - waypoints[i]).norm() < 1e-6) {
      throw Error("waypoint path: waypoints " + std::to_string(i) + " and " +
                  std::to_string((i + 1) % n) + " coincide");
    }
  }
  auto seg = [&](std::size_t i) { return waypoints[(i + 1) % n] - waypoints[i]; };  // i -> i+1
  // Corner i: tangent points A (on the incoming segment) and B (outgoing), arc between.
  struct Corner {
    Eigen::Vector2d A, B;
    detail::PathPiece arc;
    bool has_arc = false;
  };
  std::vector<Corner> corners(n);
  for (std::size_t i = 0; i < n; ++i) {
    const bool interior = closed || (i > 0 && i + 1 < n);
    corners[i].A = corners[i].B = waypoints[i];
    if (!interior) continue;
    const Eigen::Vector2d in = seg((i + n - 1) % n), out = seg(i);
    const Eigen::Vector2d a = in.normalized(), b = out.normalized();
    const double phi = std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b));
    if (std::abs(phi) > radians(179.0)) {
      throw Error("waypoint path: waypoint " + std::to_string(i) +
                  " reverses the direction (the robot only drives forward)");
    }
    if (std::abs(phi) < 1e-9 || turn_radius == 0.0) continue;
    const double half_tan = std::tan(0.5 * std::abs(phi));
    // Each corner may use at most half of each adjacent segment, so arcs never overlap.
    const double d = std::min(turn_radius * half_tan, 0.5 * std::min(in.norm(), out.norm()));
    const double r = d / half_tan;
    const double sign = phi > 0.0 ? 1.0 : -1.0;
    Corner& c = corners[i];
    c.A = waypoints[i] - a * d;
    c.B = waypoints[i] + b * d;
    c.has_arc = true;
    c.arc.arc = true;
    c.arc.radius = r;
    c.arc.sign = sign;
    c.arc.a = c.A + r * sign * Eigen::Vector2d(-a.y(), a.x());
    const Eigen::Vector2d e = c.A - c.arc.a;
    c.arc.alpha0 = std::atan2(e.y(), e.x());
    c.arc.length = r * std::abs(phi);
  }
  std::vector<detail::PathPiece> pieces;
  double s = 0.0;
  auto addLine = [&](const Eigen::Vector2d& from, const Eigen::Vector2d& to) {
    const double len = (to - from).norm();
    if (len < 1e-12) return;
    detail::PathPiece p;
    p.s0 = s;
    p.length = len;
    p.a = from;
    p.dir = (to - from) / len;
    pieces.push_back(p);
    s += len;
  };
  auto addArc = [&](const Corner& c) {
    if (!c.has_arc) return;
    detail::PathPiece p = c.arc;
    p.s0 = s;
    pieces.push_back(p);
    s += p.length;
  };
  if (closed) {
    for (std::size_t k = 1; k <= n; ++k) {
      const std::size_t i = k % n;
      addLine(corners[k - 1].B, corners[i].A);
      addArc(corners[i]);
    }
  } else {
    for (std::size_t i = 1; i < n; ++i) {
      addLine(corners[i - 1].B, corners[i].A);
      addArc(corners[i]);
    }
  }
  PlanarCurve c;
  c.u_end = s;
  c.closed = closed;
  auto shared = std::make_shared<const std::vector<detail::PathPiece>>(std::move(pieces));
  c.point = [shared](double u) -> Eigen::Vector2d {
    const detail::PathPiece& p = detail::pieceAt(*shared, u);
    const double ds = u - p.s0;
    if (!p.arc) return p.a + ds * p.dir;
    const double al = p.alpha0 + p.sign * ds / p.radius;
    return p.a + p.radius * Eigen::Vector2d(std::cos(al), std::sin(al));
  };
  c.tangent = [shared](double u) -> Eigen::Vector2d {
    const detail::PathPiece& p = detail::pieceAt(*shared, u);
    if (!p.arc) return p.dir;
    const double al = p.alpha0 + p.sign * (u - p.s0) / p.radius;
    return p.sign * Eigen::Vector2d(-std::sin(al), std::cos(al));
  };
  c.second = [shared](double u) -> Eigen::Vector2d {
    const detail::PathPiece& p = detail::pieceAt(*shared, u);
    if (!p.arc) return Eigen::Vector2d::Zero();
    const double al = p.alpha0 + p.sign * (u - p.s0) / p.radius;
    return -Eigen::Vector2d(std::cos(al), std::sin(al)) / p.radius;
  };
  return c;
}

/// The default waypoint loop, centred near the origin: an irregular pentagon 5 x 3.5 (x R/2)
/// m, so a waypoint run is not just a rounded rectangle.
inline std::vector<Eigen::Vector2d> defaultWaypointLoop(double radius) {
  const double k = radius / 2.0;
  return {Eigen::Vector2d(-2.5, -1.5) * k, Eigen::Vector2d(2.5, -1.5) * k,
          Eigen::Vector2d(2.5, 1.0) * k, Eigen::Vector2d(0.5, 2.0) * k,
          Eigen::Vector2d(-2.5, 1.5) * k};
}

struct SpeedLimits {
  double linear = 0.5;        // cruise speed (m/s); 0 = the robot stays at the start
  double angular = 0.8;       // maximum |angular velocity| (rad/s), may be +inf
  double acceleration = 0.5;  // along the path (m/s^2); +inf = start at cruise speed at t = 0
};

/// Ground-truth state at one time.
struct MotionState {
  Pose2 pose = Pose2::Identity();
  double linear_velocity = 0.0;   // m/s along the robot's x axis
  double angular_velocity = 0.0;  // rad/s
  double distance = 0.0;          // m travelled since t = 0
};

class TrajectoryGenerator {
 public:
  /// Drives `curve`, placed in the map by `placement` (map <- curve frame), for `duration`
  /// seconds from t = 0. Queries outside [0, duration] are answered (held before 0; after,
  /// only as long as the precomputed profile lasts, then held).
  TrajectoryGenerator(PlanarCurve curve, const Pose2& placement, SpeedLimits limits,
                      double duration)
      : curve_(std::move(curve)), placement_(placement), limits_(limits), duration_(duration) {
    if (!curve_.point || !curve_.tangent || !curve_.second || !(curve_.u_end > 0.0)) {
      throw Error("trajectory: empty curve");
    }
    if (!(limits_.linear >= 0.0) || !std::isfinite(limits_.linear)) {
      throw Error("trajectory: speed must be >= 0 and finite");
    }
    if (!(limits_.angular > 0.0)) throw Error("trajectory: angular speed limit must be > 0");
    if (!(limits_.acceleration > 0.0)) throw Error("trajectory: acceleration must be > 0");
    if (!(duration_ >= 0.0) || !std::isfinite(duration_))
      throw Error("trajectory: duration must be >= 0");
    if (!isFinite(placement_)) throw Error("trajectory: placement must be finite");
    buildArcLength();
    buildProfile();
  }

  MotionState at(double t) const {
    double s = 0.0, v = 0.0;
    if (!time_.empty() && t > 0.0) {
      if (t >= time_.back()) {
        s = dist_.back();
        v = speed_.back();
      } else {
        const std::size_t k = static_cast<std::size_t>(
            std::upper_bound(time_.begin(), time_.end(), t) - time_.begin() - 1);
        const double tau = t - time_[k];
        s = std::min(dist_[k] + speed_[k] * tau + 0.5 * accel_[k] * tau * tau, dist_[k + 1]);
        v = std::max(0.0, speed_[k] + accel_[k] * tau);
      }
    }
    MotionState m;
    m.distance = s;
    double s_lap = s;
    if (curve_.closed) {
      s_lap = std::fmod(s, length_);
    } else {
      s_lap = std::min(s, length_);
    }
    const double u = uAt(s_lap);
    const Eigen::Vector2d p = placement_ * curve_.point(u);
    const Eigen::Vector2d d = placement_.linear() * curve_.tangent(u);
    m.pose = makePose2(p.x(), p.y(), std::atan2(d.y(), d.x()));
    m.linear_velocity = v;
    m.angular_velocity = curve_.curvature(u) * v;
    return m;
  }
  Pose2 pose(double t) const { return at(t).pose; }

  double duration() const { return duration_; }
  double lapLength() const { return length_; }  // length of the curve (one lap)
  const Pose2& placement() const { return placement_; }
  const PlanarCurve& curve() const { return curve_; }
  const SpeedLimits& limits() const { return limits_; }
  Pose2 startPose() const { return placement_ * curve_.startPose(); }

  /// Curve parameter at arc length s within one lap (binary search + Newton on the exact
  /// arc-length integral).
  double uAt(double s) const {
    if (s <= 0.0) return 0.0;
    if (s >= length_) return curve_.u_end;
    const std::size_t k = static_cast<std::size_t>(
        std::upper_bound(arc_s_.begin(), arc_s_.end(), s) - arc_s_.begin() - 1);
    const double u0 = k * arc_h_;
    double u = u0 + arc_h_ * (s - arc_s_[k]) / (arc_s_[k + 1] - arc_s_[k]);
    for (int it = 0; it < 2; ++it) {
      u -= (arc_s_[k] + integrateSpeed(u0, u) - s) / curve_.tangent(u).norm();
    }
    return std::clamp(u, u0, u0 + arc_h_);
  }

 private:
  // Arc length of the curve between u = a and u = b (5-point Gauss-Legendre, exact enough for
  // the smooth pieces used here; the piecewise waypoint curves have |p'| = 1 anyway).
  double integrateSpeed(double a, double b) const {
    static constexpr std::array<double, 5> x = {0.0, -0.5384693101056831, 0.5384693101056831,
                                                -0.9061798459386640, 0.9061798459386640};
    static constexpr std::array<double, 5> w = {0.5688888888888889, 0.4786286704993665,
                                                0.4786286704993665, 0.2369268850561891,
                                                0.2369268850561891};
    const double m = 0.5 * (a + b), h = 0.5 * (b - a);
    double sum = 0.0;
    for (int i = 0; i < 5; ++i) sum += w[i] * curve_.tangent(m + h * x[i]).norm();
    return sum * h;
  }

  void buildArcLength() {
    auto table = [this](std::size_t n) {
      arc_h_ = curve_.u_end / static_cast<double>(n);
      arc_s_.assign(n + 1, 0.0);
      for (std::size_t k = 0; k < n; ++k) {
        arc_s_[k + 1] = arc_s_[k] + integrateSpeed(k * arc_h_, (k + 1) * arc_h_);
      }
    };
    table(4096);
    // Finer table for long curves so the linear first guess of uAt stays within a few mm.
    const double len = arc_s_.back();
    if (len / 4096.0 > 0.05) table(static_cast<std::size_t>(std::ceil(len / 0.05)));
    length_ = arc_s_.back();
    if (!(length_ > 0.0) || !std::isfinite(length_)) throw Error("trajectory: curve has no length");
  }

  void buildProfile() {
    time_.clear();
    if (limits_.linear == 0.0) return;  // parked at the start pose
    // Speed limit of one lap, sampled every ~1 cm. A node takes the largest curvature within
    // one node spacing on either side, so both ends of any segment touching a turn are limited
    // and the speed interpolated between them respects the angular limit too.
    const std::size_t lap_nodes =
        std::max<std::size_t>(16, static_cast<std::size_t>(std::ceil(length_ / 0.01)));
    const double ds = length_ / static_cast<double>(lap_nodes);
    std::vector<double> lap_limit(lap_nodes + 1);
    for (std::size_t k = 0; k <= lap_nodes; ++k) {
      double kappa = 0.0;
      for (double off : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
        double s = (static_cast<double>(k) + off) * ds;
        if (curve_.closed) s = std::fmod(s + length_, length_);
        s = std::clamp(s, 0.0, length_);
        kappa = std::max(kappa, std::abs(curve_.curvature(uAt(s))));
      }
      lap_limit[k] =
          std::min(limits_.linear, kappa > 0.0 ? limits_.angular / kappa : limits_.linear);
    }
    // Unrolled distance: one lap for an open curve; for a closed one enough laps to cover the
    // duration at cruise speed, plus a spare lap.
    std::size_t nodes = lap_nodes;
    if (curve_.closed) {
      const double needed = limits_.linear * duration_ + length_;
      nodes = static_cast<std::size_t>(std::ceil(needed / ds));
    }
    dist_.resize(nodes + 1);
    speed_.resize(nodes + 1);
    for (std::size_t k = 0; k <= nodes; ++k) {
      dist_[k] = static_cast<double>(k) * ds;
      speed_[k] = lap_limit[curve_.closed ? k % lap_nodes : k];
    }
    const double a = limits_.acceleration;
    if (std::isfinite(a)) speed_[0] = 0.0;  // start from rest
    for (std::size_t k = 1; k <= nodes; ++k) {
      speed_[k] = std::min(speed_[k], std::sqrt(speed_[k - 1] * speed_[k - 1] + 2.0 * a * ds));
    }
    if (!curve_.closed) speed_[nodes] = 0.0;  // an open path ends at rest
    for (std::size_t k = nodes; k-- > 0;) {
      speed_[k] = std::min(speed_[k], std::sqrt(speed_[k + 1] * speed_[k + 1] + 2.0 * a * ds));
    }
    time_.resize(nodes + 1);
    accel_.assign(nodes + 1, 0.0);
    time_[0] = 0.0;
    for (std::size_t k = 0; k < nodes; ++k) {
      const double v0 = speed_[k], v1 = speed_[k + 1];
      const double tau = 2.0 * ds / (v0 + v1);  // constant acceleration over the segment
      accel_[k] = (v1 - v0) / tau;
      time_[k + 1] = time_[k] + tau;
    }
  }

  PlanarCurve curve_;
  Pose2 placement_;
  SpeedLimits limits_;
  double duration_;
  double length_ = 0.0;
  double arc_h_ = 0.0;
  std::vector<double> arc_s_;  // arc length at u = k * arc_h_
  // Speed profile nodes (unrolled over laps): time, distance, speed, acceleration to the next.
  std::vector<double> time_, dist_, speed_, accel_;
};

}  // namespace drl::sim
