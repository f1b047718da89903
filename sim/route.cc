#include "sim/route.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace doa::sim {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kMinLegLength_m = 1e-3;
// Corners sharper than this stop and turn in place: an arc would need a tangent point far
// down each leg (R·tan(turn/2) grows without bound towards 180°).
constexpr double kMaxArcTurn_rad = 120.0 * kPi / 180.0;

Status CheckPositive(double value, const char* field) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    return Error{std::string("route: ") + field + " must be > 0, got " + std::to_string(value)};
  }
  return Status::Ok();
}

Pose2D Advance(const Pose2D& start, double curvature_1pm, double s_m) {
  if (curvature_1pm == 0.0) {
    return {start.x_m + s_m * std::cos(start.yaw_rad), start.y_m + s_m * std::sin(start.yaw_rad),
            start.yaw_rad};
  }
  // Exact arc: the chord of an arc of angle φ = κ·s has length 2·sin(φ/2)/κ along yaw + φ/2.
  const double phi = curvature_1pm * s_m;
  const double chord = 2.0 * std::sin(0.5 * phi) / curvature_1pm;
  const double mid = start.yaw_rad + 0.5 * phi;
  return {start.x_m + chord * std::cos(mid), start.y_m + chord * std::sin(mid),
          NormalizeAngleRad(start.yaw_rad + phi)};
}

}  // namespace

Route::Profile Route::Profile::Make(double length, double max_velocity, double accel) {
  Profile p;
  p.length = length;
  p.accel = accel;
  if (length <= 0.0) return p;
  if (length >= max_velocity * max_velocity / accel) {
    p.peak = max_velocity;
    p.t_accel = max_velocity / accel;
    p.t_cruise = (length - max_velocity * max_velocity / accel) / max_velocity;
  } else {  // triangular: never reaches cruise speed
    p.peak = std::sqrt(accel * length);
    p.t_accel = p.peak / accel;
    p.t_cruise = 0.0;
  }
  return p;
}

void Route::Profile::At(double t, double& position, double& velocity) const {
  t = std::clamp(t, 0.0, duration());
  const double d_accel = 0.5 * accel * t_accel * t_accel;
  if (t < t_accel) {
    position = 0.5 * accel * t * t;
    velocity = accel * t;
  } else if (t < t_accel + t_cruise) {
    position = d_accel + peak * (t - t_accel);
    velocity = peak;
  } else {
    const double remaining = duration() - t;
    position = length - 0.5 * accel * remaining * remaining;
    velocity = accel * remaining;
  }
}

// Builds the pieces in time order; owns the "current pose and time" while planning.
class RoutePlanner {
 public:
  RoutePlanner(Route& route, const MotionLimits& limits) : route_(route), limits_(limits) {}

  void Dwell(double duration_s) {
    if (duration_s <= 0.0) return;
    Route::Piece piece;
    piece.kind = Route::Kind::kDwell;
    piece.start = pose_;
    Push(piece, duration_s);
  }

  void RotateTo(double yaw_rad) {
    const double delta = NormalizeAngleRad(yaw_rad - pose_.yaw_rad);
    if (std::abs(delta) < 1e-9) return;
    Route::Piece piece;
    piece.kind = Route::Kind::kRotate;
    piece.start = pose_;
    piece.rotate_rad = delta;
    piece.profile = Route::Profile::Make(std::abs(delta), limits_.angular_speed_radps,
                                         limits_.angular_accel_radps2);
    Push(piece, piece.profile.duration());
    pose_.yaw_rad = NormalizeAngleRad(pose_.yaw_rad + delta);
    turned_rad_ += delta;
  }

  // Appends a line or arc of length s_m to the open run.
  void Extend(double curvature_1pm, double s_m) {
    if (s_m <= 0.0) return;
    Route::Primitive primitive;
    primitive.start = pose_;
    primitive.curvature_1pm = curvature_1pm;
    primitive.s_begin_m = run_length_m_;
    primitive.s_end_m = run_length_m_ + s_m;
    primitive.turned_at_start_rad = turned_rad_;
    route_.primitives_.push_back(primitive);
    run_length_m_ += s_m;
    turned_rad_ += curvature_1pm * s_m;
    pose_ = Advance(pose_, curvature_1pm, s_m);
  }

  // Closes the open run (rest to rest) and gives it its time span.
  void EndRun() {
    if (run_length_m_ <= 0.0) return;
    Route::Piece piece;
    piece.kind = Route::Kind::kRun;
    piece.start = route_.primitives_[run_first_].start;
    piece.first_primitive = run_first_;
    piece.end_primitive = route_.primitives_.size();
    piece.profile =
        Route::Profile::Make(run_length_m_, limits_.speed_mps, limits_.linear_accel_mps2);
    piece.distance_at_start_m = route_.length_m_;
    Push(piece, piece.profile.duration());
    route_.length_m_ += run_length_m_;
    run_length_m_ = 0.0;
    run_first_ = route_.primitives_.size();
  }

  void SetPose(const Pose2D& pose) { pose_ = pose; }
  const Pose2D& pose() const { return pose_; }
  double time_s() const { return t_s_; }

 private:
  void Push(Route::Piece piece, double duration_s) {
    if (piece.kind != Route::Kind::kRun) {
      piece.distance_at_start_m = route_.length_m_;
      piece.turned_at_start_rad = turned_rad_;
    }
    piece.t_begin_s = t_s_;
    t_s_ += duration_s;
    piece.t_end_s = t_s_;
    route_.pieces_.push_back(piece);
  }

  Route& route_;
  const MotionLimits& limits_;
  Pose2D pose_;
  double t_s_ = 0.0;
  double run_length_m_ = 0.0;
  std::size_t run_first_ = 0;
  double turned_rad_ = 0.0;
};

Result<Route> Route::Plan(const RouteSpec& spec) {
  const MotionLimits& lim = spec.limits;
  for (const auto& [value, field] : {std::pair{lim.speed_mps, "speed_mps"},
                                     std::pair{lim.linear_accel_mps2, "linear_accel_mps2"},
                                     std::pair{lim.angular_speed_radps, "angular_speed_radps"},
                                     std::pair{lim.angular_accel_radps2, "angular_accel_radps2"}}) {
    if (Status s = CheckPositive(value, field); !s) return s.error();
  }
  if (lim.corner_radius_m < 0.0) return Error{"route: corner_radius_m must be >= 0"};
  if (lim.corner_radius_m > 0.0 && lim.speed_mps / lim.corner_radius_m > lim.angular_speed_radps) {
    return Error{"route: corner_radius_m " + std::to_string(lim.corner_radius_m) +
                 " needs an angular speed of speed_mps / corner_radius_m = " +
                 std::to_string(lim.speed_mps / lim.corner_radius_m) +
                 " rad/s, above angular_speed_radps"};
  }
  if (spec.start_dwell_s < 0.0 || spec.end_dwell_s < 0.0) {
    return Error{"route: start_dwell_s and end_dwell_s must be >= 0"};
  }
  if (spec.waypoints.size() < 2) return Error{"route: waypoints needs at least two points"};
  if (spec.laps < 1) return Error{"route: laps must be >= 1"};
  if (spec.laps > 1 && std::hypot(spec.waypoints.front().x - spec.waypoints.back().x,
                                  spec.waypoints.front().y - spec.waypoints.back().y) > 1e-6) {
    return Error{"route: laps > 1 needs a closed route (last waypoint equal to the first)"};
  }
  std::vector<Vec2> points = spec.waypoints;
  for (int lap = 1; lap < spec.laps; ++lap) {
    points.insert(points.end(), spec.waypoints.begin() + 1, spec.waypoints.end());
  }
  std::vector<double> heading, length;
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    const Vec2 d = points[i + 1] - points[i];
    length.push_back(std::hypot(d.x, d.y));
    heading.push_back(std::atan2(d.y, d.x));
    if (length.back() < kMinLegLength_m) {
      return Error{"route: waypoints " + std::to_string(i) + " and " + std::to_string(i + 1) +
                   " coincide (legs must be longer than 1 mm)"};
    }
  }
  // Tangent distance of each interior corner's arc; 0 where the robot stops and turns.
  const std::size_t legs = length.size();
  std::vector<double> tangent(legs + 1, 0.0);
  std::vector<double> turn(legs + 1, 0.0);
  for (std::size_t j = 1; j < legs; ++j) {
    turn[j] = NormalizeAngleRad(heading[j] - heading[j - 1]);
    if (lim.corner_radius_m <= 0.0 || std::abs(turn[j]) > kMaxArcTurn_rad) continue;
    const double d = lim.corner_radius_m * std::tan(0.5 * std::abs(turn[j]));
    if (d <= 0.5 * std::min(length[j - 1], length[j])) tangent[j] = d;
  }

  Route route;
  RoutePlanner planner(route, lim);
  planner.SetPose({points[0].x, points[0].y, spec.start_yaw_rad.value_or(heading[0])});
  planner.Dwell(spec.start_dwell_s);
  planner.RotateTo(heading[0]);
  for (std::size_t i = 0; i < legs; ++i) {
    // Re-anchor on the exact waypoint geometry so rounding never accumulates along legs.
    Pose2D pose = planner.pose();
    pose.yaw_rad = heading[i];
    planner.SetPose(pose);
    planner.Extend(0.0, length[i] - tangent[i] - tangent[i + 1]);
    if (i + 1 == legs) break;
    if (tangent[i + 1] > 0.0) {
      const double curvature = (turn[i + 1] > 0.0 ? 1.0 : -1.0) / lim.corner_radius_m;
      planner.Extend(curvature, std::abs(turn[i + 1]) * lim.corner_radius_m);
    } else {
      planner.EndRun();
      planner.SetPose({points[i + 1].x, points[i + 1].y, planner.pose().yaw_rad});
      planner.RotateTo(heading[i + 1]);
    }
  }
  planner.EndRun();
  planner.SetPose({points.back().x, points.back().y, planner.pose().yaw_rad});
  if (spec.final_yaw_rad) planner.RotateTo(*spec.final_yaw_rad);
  planner.Dwell(spec.end_dwell_s);
  route.duration_s_ = planner.time_s();
  if (route.pieces_.empty()) return Error{"route: nothing to do"};
  return route;
}

KinematicState Route::RunStateAt(const Piece& piece, double t_s) const {
  double s = 0.0;
  double v = 0.0;
  piece.profile.At(t_s - piece.t_begin_s, s, v);
  // Primitives of a run are few (one per leg and corner): a linear scan is fine.
  std::size_t k = piece.first_primitive;
  while (k + 1 < piece.end_primitive && s >= primitives_[k].s_end_m) ++k;
  const Primitive& p = primitives_[k];
  KinematicState state;
  state.pose = Advance(p.start, p.curvature_1pm, std::min(s, p.s_end_m) - p.s_begin_m);
  state.linear_velocity_mps = v;
  state.angular_velocity_radps = p.curvature_1pm * v;
  state.distance_m = piece.distance_at_start_m + s;
  state.turned_rad =
      p.turned_at_start_rad + p.curvature_1pm * (std::min(s, p.s_end_m) - p.s_begin_m);
  return state;
}

KinematicState Route::StateAt(double t_s) const {
  t_s = std::clamp(t_s, 0.0, duration_s_);
  // Binary search for the piece containing t (the last piece also owns t == duration).
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), t_s,
                             [](double t, const Piece& p) { return t < p.t_end_s; });
  if (it == pieces_.end()) it = std::prev(pieces_.end());
  const Piece& piece = *it;
  switch (piece.kind) {
    case Kind::kDwell:
      return {piece.start, 0.0, 0.0, piece.distance_at_start_m, piece.turned_at_start_rad};
    case Kind::kRotate: {
      double angle = 0.0;
      double rate = 0.0;
      piece.profile.At(t_s - piece.t_begin_s, angle, rate);
      const double sign = piece.rotate_rad > 0.0 ? 1.0 : -1.0;
      Pose2D pose = piece.start;
      pose.yaw_rad = NormalizeAngleRad(pose.yaw_rad + sign * angle);
      return {pose, 0.0, sign * rate, piece.distance_at_start_m,
              piece.turned_at_start_rad + sign * angle};
    }
    case Kind::kRun:
      return RunStateAt(piece, t_s);
  }
  return {};
}

}  // namespace doa::sim
