// Checkpoints of the physics state: everything a World and its Sources need to continue a run
// bit-identically (grain arrays in their current order, forces of the last step, the neighbour
// list's reference positions, random-number streams, arrival schedule, counters and exits).
//
// Bit-identical continuation needs the same neighbour list, not just the same grains: the list
// fixes the order in which forces are summed. The list is rebuilt at load from the reference
// positions it was built from; since the grains are already in that build's cell order, the
// rebuild's sort is the identity and the pairs come out the same.
#pragma once
#include <istream>
#include <ostream>

#include "physics/sources.hpp"
#include "physics/world.hpp"

namespace granflow::physics {

struct Checkpoint {
    static void save(std::ostream& out, const World& w, const Sources& src);
    // w and src must be freshly made from the same scene; throws std::runtime_error on a damaged
    // or foreign stream.
    static void load(std::istream& in, World& w, Sources& src);
};

}  // namespace granflow::physics
