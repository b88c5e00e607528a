// Restitution measured with the engine itself: a head-on collision simulated by World with the
// scene's laws and dt, no gravity, no friction effect (head-on, no spin), so it checks the same
// code that runs the scene.
#pragma once
#include <string>

#include "physics/world.hpp"
#include "scene/scene.hpp"

namespace granflow::physics {

struct CollisionResult {
    double restitution = 0;  // |v_n after| / |v_n before|
    double duration = 0;     // s, first to last step in contact
    double max_overlap = 0;  // m
    // The bodies separated, and their centres never passed each other (grain-grain: the overlap
    // stayed below r_i + r_j; grain-wall: below r, the centre never reached the wall line). When
    // false the collision is beyond what the laws' stiffness stops at this speed, and the
    // restitution above means nothing.
    bool resolved = false;
};

// Two grains of the reference diameter approaching at relative speed `speed`.
CollisionResult grain_collision(const scene::Scene& s, const Config& cfg, double speed);
// One grain hitting a long flat wall at `speed`.
CollisionResult wall_collision(const scene::Scene& s, const Config& cfg, double speed);

// The largest overlap, as a fraction of the reference diameter d, up to which the contact laws
// are taken as valid. Hertz's law assumes a contact much smaller than the bodies (Johnson,
// Contact Mechanics, 1985, sections 4.2 and 11.2): two disks of radius R overlapping by delta
// meet along a chord of half-length sqrt(R delta - delta^2 / 4), which at delta = 0.1 d is already
// 0.44 R. DEM practice keeps overlaps far smaller (e.g. below 1% of d for realistic stiffness);
// the paper's soft laws give 0.05 d at 1 m/s, inside, and its largest expected impacts
// (Derived::impact_speed, 1.1-1.8 m/s in its scenes) 0.05-0.08 d. Beyond 0.1 d the restitution and
// contact times reported are those of the model, not of grains.
constexpr double kValidOverlap = 0.1;

// The impact speeds (m/s) at which a head-on collision reaches kValidOverlap d: grain on grain of
// the reference diameter, and grain on a flat wall. Found by bisection on the engine's own
// collisions (max overlap grows monotonically with speed); +inf when even 1e3 m/s stays inside.
struct ValidSpeeds {
    double grain = 0;
    double wall = 0;
};
ValidSpeeds valid_speeds(const scene::Scene& s, const Config& cfg);

// Empty when collisions at `speed` stay within kValidOverlap d (grain-grain and grain-wall);
// otherwise one line naming the overlaps reached and the speeds up to which the scene's laws stay
// within it (for `granflow restitution` and the run's start, at Derived::impact_speed).
std::string overlap_warning(const scene::Scene& s, const Config& cfg, double speed);

}  // namespace granflow::physics
