// Restitution measured with the engine itself: a head-on collision simulated by World with the
// scene's laws and dt, no gravity, no friction effect (head-on, no spin), so it checks the same
// code that runs the scene.
#pragma once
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

}  // namespace granflow::physics
