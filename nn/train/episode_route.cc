#include "nn/train/episode_route.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace doa::train {
namespace {

std::vector<sim::Vec2> Unrolled(const sim::RouteSpec& route) {
  std::vector<sim::Vec2> points = route.waypoints;
  for (int lap = 1; lap < route.laps; ++lap) {
    points.insert(points.end(), route.waypoints.begin() + 1, route.waypoints.end());
  }
  return points;
}

double Length(sim::Vec2 a, sim::Vec2 b) { return std::hypot(b.x - a.x, b.y - a.y); }

// The point `s` metres along the polyline and the index of the leg that holds it.
sim::Vec2 PointAt(const std::vector<sim::Vec2>& points, double s, std::size_t* leg) {
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    const double l = Length(points[i], points[i + 1]);
    if (s <= l || i + 2 == points.size()) {
      *leg = i;
      const double f = l > 0.0 ? std::clamp(s / l, 0.0, 1.0) : 0.0;
      return points[i] + f * (points[i + 1] - points[i]);
    }
    s -= l;
  }
  *leg = 0;
  return points.empty() ? sim::Vec2{} : points.front();
}

}  // namespace

double RoutePolylineLength(const sim::RouteSpec& route) {
  const std::vector<sim::Vec2> points = Unrolled(route);
  double total = 0.0;
  for (std::size_t i = 0; i + 1 < points.size(); ++i) total += Length(points[i], points[i + 1]);
  return total;
}

Result<sim::RouteSpec> SliceRoute(const sim::RouteSpec& route, double start_m, double length_m) {
  const std::vector<sim::Vec2> points = Unrolled(route);
  const double total = RoutePolylineLength(route);
  if (points.size() < 2) return Error{"route: needs at least two waypoints to cut a piece"};
  if (!(start_m >= 0.0) || !(start_m < total)) {
    return Error{
        fmt::format("episode start {:.3f} m is outside the route (0 .. {:.3f} m)", start_m, total)};
  }
  const double end_m = std::min(total, start_m + length_m);
  if (!(end_m - start_m >= 0.01)) {
    return Error{fmt::format("episode piece from {:.3f} m is shorter than 1 cm", start_m)};
  }
  std::size_t first_leg = 0;
  std::size_t last_leg = 0;
  const sim::Vec2 begin = PointAt(points, start_m, &first_leg);
  const sim::Vec2 end = PointAt(points, end_m, &last_leg);

  sim::RouteSpec piece = route;
  piece.laps = 1;
  piece.start_yaw_rad.reset();
  piece.final_yaw_rad.reset();
  piece.waypoints.clear();
  piece.waypoints.push_back(begin);
  for (std::size_t i = first_leg + 1; i <= last_leg; ++i) {
    // Skip a waypoint that coincides with the cut point (legs must be longer than 1 mm).
    if (Length(piece.waypoints.back(), points[i]) > 0.005) piece.waypoints.push_back(points[i]);
  }
  if (Length(piece.waypoints.back(), end) > 0.005) {
    piece.waypoints.push_back(end);
  } else if (piece.waypoints.size() == 1) {
    piece.waypoints.push_back(end);
  }
  if (piece.waypoints.size() < 2) {
    return Error{fmt::format("episode piece from {:.3f} m has no leg", start_m)};
  }
  return piece;
}

}  // namespace doa::train
