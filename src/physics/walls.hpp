// The scene's walls as segments: the ready-made shapes (channel, silo, hopper) expanded into
// named segments, the listed [[walls]] and [[obstacles]] (polylines and disks), each wall's
// contact law and removal time (a gate), and the checks of the geometry as a whole.
//
// Rules (docs/SCENE.md, "Geometry"):
//  - every segment runs so that its left normal points into the container (the side a centre
//    found exactly on the wall line is pushed to);
//  - a disk obstacle is a zero-length segment with the disk's radius: the same linear wall law,
//    its normal from the disk's centre;
//  - inside the walls: a point whose horizontal rays to the left and to the right both meet a
//    container wall, outside every closed obstacle and disk; the fill and the inflow place a grain
//    only there and only where it touches no wall;
//  - the sink line is sink.depth below the lowest point of the container's walls;
//  - a gate (remove_at, geometry.gate) is removed at the end of the first step whose end time is
//    at or after its time, so every later step runs without it.
#pragma once
#include <string>
#include <vector>

#include "physics/world.hpp"
#include "scene/scene.hpp"

namespace granflow::physics {

// Expands the scene's geometry into c.walls (and, unless it is the plain channel, c.wall_props),
// and sets c.bounds, c.container and c.sink_y. The wall laws default to c.laws (set before) and
// wall.mu; a wall's restitution is solved for its dashpot on grains.mass. Throws SceneError
// for an unreachable restitution.
void build_walls(const scene::Scene& s, Config& c);

// The geometric checks (exit 2, one error naming the key): a zero-length segment, no opening for
// the sink, an obstacle overlapping a wall, the window or the inflow band outside the walls.
// Nothing to check for the plain channel (the reader checks it).
void check_walls(const scene::Scene& s, const Config& c);

// Whether (x, y) is inside the container's walls (rule above, obstacles ignored; gates count as
// walls), and whether it is also outside every obstacle.
bool inside_container(const Config& c, double x, double y);
bool inside_walls(const Config& c, double x, double y);
// Whether a grain of radius r at (x, y) is inside and touches no wall or obstacle.
bool fits_walls(const Config& c, double x, double y, double r);

// One line per wall for the run's summary and messages: "name: (x0, y0) - (x1, y1) m"
// (disks "name: disk at (x, y) m, diameter D m"; a gate adds "removed at T s").
std::vector<std::string> describe_walls(const Config& c);

}  // namespace granflow::physics
