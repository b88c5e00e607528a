// Per-grain dumps: one Frame per file in extended XYZ, readable by OVITO and ParaView.
//   line 1: number of grains N
//   line 2: key=value pairs: Lattice (the domain's size, 3x3 as extended XYZ requires), Origin,
//           Properties=id:I:1:pos:R:2:radius:R:1:velo:R:2:contacts:I:1:mean_sin2:R:1, Time,
//           domain="x0 y0 x1 y1", window (when the frame has one), walls="x0 y0 x1 y1 ...",
//           channel_width, grain_diameter, n_channel, outflow_rate, window_contacts
//   lines 3..N+2: id x y radius vx vy contacts mean_sin2
// Numbers are written in shortest round-trip form, so write then read gives back the same doubles.
// Contact pairs are not stored: read_dump recomputes them from positions and radii, a pair being
// two grains that overlap (distance between centres < sum of radii), with a uniform grid.
// read_dump is strict: a truncated file, a bad number, a wrong column count or anything after the
// last grain line (other than blank lines) throws std::runtime_error naming the file and line.
#pragma once
#include <string>

#include "render/frame.hpp"

namespace granflow::render {

void write_dump(const std::string& path, const Frame& frame);  // via path + ".part"
Frame read_dump(const std::string& path);

// The overlapping pairs (i < j, sorted) of the given grains; used by read_dump.
std::vector<std::array<std::int32_t, 2>> find_contact_pairs(const std::vector<double>& x,
                                                            const std::vector<double>& y,
                                                            const std::vector<double>& radius);

}  // namespace granflow::render
