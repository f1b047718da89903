// The robot's true motion: a route of waypoints turned into a time-parametrised path a
// differential-drive robot can follow (straight legs, optional circular corners, in-place turns,
// trapezoidal speed profiles), evaluated exactly at any time.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "common/pose2d.h"
#include "common/result.h"
#include "sim/world.h"

namespace doa::sim {

struct MotionLimits {
  double speed_mps = 0.3;  // cruise speed (the paper drives at 0.3 m/s)
  double linear_accel_mps2 = 0.5;
  double angular_speed_radps = 0.6;  // in-place turns and the cap for corner arcs
  double angular_accel_radps2 = 1.5;
  // 0: stop and turn in place at every waypoint; > 0: round corners with arcs of this radius
  // (a corner sharper than 120° or too short a leg still stops and turns).
  double corner_radius_m = 0.0;
};

struct RouteSpec {
  std::vector<Vec2> waypoints;          // at least two; the robot starts on the first
  std::optional<double> start_yaw_rad;  // default: facing the first leg
  std::optional<double> final_yaw_rad;  // default: the heading of the last leg
  int laps = 1;                         // > 1 repeats a closed route (last waypoint == first)
  double start_dwell_s = 1.0;           // standing still before moving (the filter maps the start)
  double end_dwell_s = 1.0;
  MotionLimits limits;
};

struct KinematicState {
  Pose2D pose;  // base frame in the world
  double linear_velocity_mps = 0.0;
  double angular_velocity_radps = 0.0;
  // Integrals since the start: path length and signed heading change (not wrapped). Wheel
  // odometers follow from them exactly: s_left,right = distance_m ∓ turned_rad · track / 2.
  double distance_m = 0.0;
  double turned_rad = 0.0;
};

class Route {
 public:
  // Validates the spec (field names in messages) and plans the motion.
  static Result<Route> Plan(const RouteSpec& spec);

  KinematicState StateAt(double t_s) const;  // clamped to [0, duration]
  double duration_s() const { return duration_s_; }
  double length_m() const { return length_m_; }

 private:
  // Trapezoidal profile over `length` (metres or radians), from rest to rest.
  struct Profile {
    double length = 0.0;
    double peak = 0.0;
    double accel = 0.0;
    double t_accel = 0.0;
    double t_cruise = 0.0;
    double duration() const { return 2.0 * t_accel + t_cruise; }
    void At(double t, double& position, double& velocity) const;
    static Profile Make(double length, double max_velocity, double accel);
  };
  // A line or a circular arc of one run, at arc length [s_begin, s_end) inside the run.
  struct Primitive {
    Pose2D start;
    double curvature_1pm = 0.0;  // 0 for a line, ±1/R for an arc (positive turns left)
    double s_begin_m = 0.0;
    double s_end_m = 0.0;
    double turned_at_start_rad = 0.0;
  };
  enum class Kind { kDwell, kRotate, kRun };
  struct Piece {
    Kind kind = Kind::kDwell;
    double t_begin_s = 0.0;
    double t_end_s = 0.0;
    Pose2D start;
    double rotate_rad = 0.0;  // kRotate: signed angle turned
    Profile profile;          // kRotate (radians) and kRun (metres)
    std::size_t first_primitive = 0;
    std::size_t end_primitive = 0;
    double distance_at_start_m = 0.0;
    double turned_at_start_rad = 0.0;
  };

  KinematicState RunStateAt(const Piece& piece, double t_s) const;

  std::vector<Piece> pieces_;
  std::vector<Primitive> primitives_;
  double duration_s_ = 0.0;
  double length_m_ = 0.0;

  friend class RoutePlanner;
};

}  // namespace doa::sim
