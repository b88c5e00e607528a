// The Frame's other file formats: VTK XML PolyData for ParaView, and the per-contact table.
//
// VTK (ASCII XML, read by ParaView and by VTK's vtkXMLPolyDataReader):
//   grains .vtp: one point per grain (x, y, 0), one vertex cell each; point data id, radius (m),
//     velocity (m/s, 3 components, z = 0), spin (rad/s, counter-clockwise), contacts (grain-grain
//     contacts), mean_sin2; field data TimeValue (s).
//   contacts .vtp: one line per contact of Frame::contact_forces (grain pairs, then wall
//     contacts), from the centre of grain i to the centre of grain j or to the touched wall point,
//     each line with its own two points; cell data id_i, id_j (-1 for a wall), wall (the wall's
//     index for the whole run, a `wall` cell value of the walls .vtp; -1 for a pair),
//     contact_point, normal (unit, from j or the wall towards i; 3 components), overlap (m),
//     normal_force and tangential_force (N: the force on i is normal_force n + tangential_force t,
//     t = (-n_y, n_x)), force (that vector, 3 components); point data normal_force (each line's
//     value at both its points, for a tube of varying radius); field data TimeValue.
//   walls .vtp: one line cell per wall present (Frame::wall_shown: an opened gate is not), a
//     segment's two ends or a disk obstacle's outline (a closed polyline); cell data wall (its
//     index in Frame::walls, the same for the whole run) and radius (m, a disk's; 0 a line).
//   series .pvd: the time series, each time step with its grains (part 0), contacts (part 1) and
//     walls (part 2); ParaView opens it as one multiblock source over time.
// Contacts CSV, one row per contact (pairs, then wall contacts), as LAMMPS's dump local of
// compute pair/local: t,id_i,id_j,wall,x,y,nx,ny,overlap,fn,ft with id_j -1 and wall the wall's
// name (Frame::wall_names) for a wall contact, wall empty for a grain pair; conventions as above.
// Numbers in shortest round-trip form. Every file is written as <path>.part and renamed.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "render/frame.hpp"

namespace granflow::render {

void write_vtk_grains(const std::string& path, const Frame& frame);
void write_vtk_contacts(const std::string& path, const Frame& frame);
void write_vtk_walls(const std::string& path, const Frame& frame);
// The contacts table; throws std::invalid_argument when the frame has no forces.
void write_contacts_csv(const std::string& path, const Frame& frame);

// A ParaView time series (.pvd): the data sets of each time step, written whole at each add(),
// so that the file on disk is always a complete series of the steps so far.
class PvdSeries {
  public:
    explicit PvdSeries(std::string path) : path_(std::move(path)) {}
    // Adds a time step: (file relative to the .pvd's folder, block name) for each part, in order.
    void add(double time, const std::vector<std::pair<std::string, std::string>>& parts);
    int steps() const { return steps_; }

  private:
    std::string path_;
    std::string body_;  // the <DataSet> lines so far
    int steps_ = 0;
};

}  // namespace granflow::render
