// Where a training episode drives: a piece of a scenario's route, so that episodes start at
// different places of the training worlds (and each one starts with an empty map, as the filter
// does on a robot). The route is cut along its waypoint polyline; corners are planned again by
// sim::Route from the cut waypoints.
#pragma once

#include <vector>

#include "common/result.h"
#include "sim/route.h"

namespace doa::train {

// Length of the route's polyline over all its laps, metres.
double RoutePolylineLength(const sim::RouteSpec& route);

// A copy of `route` (laps unrolled) that starts `start_m` along its polyline and ends
// `length_m` later or at the route's end, whichever comes first. The start heading faces the
// first leg of the piece; the dwell times and motion limits are kept. An error when start_m is
// outside [0, length) or the remaining piece is shorter than 1 cm.
Result<sim::RouteSpec> SliceRoute(const sim::RouteSpec& route, double start_m, double length_m);

}  // namespace doa::train
