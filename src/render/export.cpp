// VTK XML PolyData, ParaView time series and the contacts table (see export.hpp).
#include "render/export.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>

#include "render/util.hpp"

namespace granflow::render {

namespace {

std::string num(double v) {
    return shortest(v);
}

// Writes path via path.part: body(out) fills it; a failed write removes the .part and throws.
void write_file(const std::string& path, const char* what,
                const std::function<void(std::ostream&)>& body) {
    const std::string part = path + ".part";
    {
        std::ofstream out(part, std::ios::binary | std::ios::trunc);
        if (!out)
            throw std::runtime_error(std::string(what) + ": cannot open " + part + " for writing");
        body(out);
        out.flush();
        if (!out) {
            out.close();
            std::error_code ec;
            std::filesystem::remove(part, ec);
            throw std::runtime_error(std::string(what) + ": error writing " + part);
        }
    }
    rename_part(part, path);
}

// One ASCII DataArray of n tuples of `comps` components, value(k, c) as text.
template <class F>
void array(std::ostream& out, const char* type, const char* name, int comps, std::size_t n,
           F&& value) {
    out << "        <DataArray type=\"" << type << "\"";
    if (name) out << " Name=\"" << name << "\"";
    if (comps > 1) out << " NumberOfComponents=\"" << comps << "\"";
    out << " format=\"ascii\">\n";
    for (std::size_t k = 0; k < n; ++k) {
        out << "          ";
        for (int c = 0; c < comps; ++c) out << (c ? " " : "") << value(k, c);
        out << "\n";
    }
    out << "        </DataArray>\n";
}

void header(std::ostream& out) {
    out << "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
           "  <PolyData>\n";
}

void footer(std::ostream& out) {
    out << "    </Piece>\n  </PolyData>\n</VTKFile>\n";
}

void time_value(std::ostream& out, double t) {
    out << "    <FieldData>\n"
           "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
           "format=\"ascii\">"
        << num(t) << "</DataArray>\n    </FieldData>\n";
}

// A cell block (Verts or Lines) of cells of `size` consecutive points each.
void cells(std::ostream& out, const char* block, std::size_t n, int size) {
    out << "      <" << block << ">\n";
    array(out, "Int64", "connectivity", 1, n * static_cast<std::size_t>(size),
          [](std::size_t k, int) { return std::to_string(k); });
    array(out, "Int64", "offsets", 1, n, [size](std::size_t k, int) {
        return std::to_string((k + 1) * static_cast<std::size_t>(size));
    });
    out << "      </" << block << ">\n";
}

std::uint64_t id_of(const Frame& f, std::int32_t i) {
    const auto u = static_cast<std::size_t>(i);
    return f.id.size() == f.x.size() ? f.id[u] : static_cast<std::uint64_t>(u);
}

void check_forces(const Frame& f, const char* what, const std::string& path) {
    if (!f.has_forces)
        throw std::invalid_argument(std::string(what) + " " + path +
                                    ": the frame has no contact forces");
    for (const Contact& c : f.contact_forces)
        if (c.a < 0 || static_cast<std::size_t>(c.a) >= f.x.size() || c.b < -1 ||
            (c.b >= 0 && static_cast<std::size_t>(c.b) >= f.x.size()))
            throw std::invalid_argument(std::string(what) + " " + path + ": contact out of range");
}

}  // namespace

void write_vtk_grains(const std::string& path, const Frame& f) {
    const std::size_t n = f.x.size();
    if (f.y.size() != n || f.radius.size() != n)
        throw std::invalid_argument("write_vtk_grains " + path + ": x, y, radius differ in length");
    auto get = [n](const auto& v, std::size_t i) {
        return v.size() == n ? v[i] : typename std::decay_t<decltype(v)>::value_type{};
    };
    write_file(path, "write_vtk_grains", [&](std::ostream& out) {
        header(out);
        time_value(out, f.time);
        out << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"" << n
            << "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
            << "      <PointData Scalars=\"radius\" Vectors=\"velocity\">\n";
        array(out, "Int64", "id", 1, n, [&](std::size_t i, int) {
            return std::to_string(id_of(f, static_cast<std::int32_t>(i)));
        });
        array(out, "Float64", "radius", 1, n, [&](std::size_t i, int) { return num(f.radius[i]); });
        array(out, "Float64", "velocity", 3, n, [&](std::size_t i, int c) {
            return c == 0 ? num(get(f.vx, i)) : c == 1 ? num(get(f.vy, i)) : std::string("0");
        });
        array(out, "Float64", "spin", 1, n,
              [&](std::size_t i, int) { return num(get(f.omega, i)); });
        array(out, "Int32", "contacts", 1, n,
              [&](std::size_t i, int) { return std::to_string(get(f.contacts, i)); });
        array(out, "Float64", "mean_sin2", 1, n,
              [&](std::size_t i, int) { return num(get(f.mean_sin2, i)); });
        out << "      </PointData>\n      <Points>\n";
        array(out, "Float64", nullptr, 3, n, [&](std::size_t i, int c) {
            return c == 0 ? num(f.x[i]) : c == 1 ? num(f.y[i]) : std::string("0");
        });
        out << "      </Points>\n";
        cells(out, "Verts", n, 1);
        footer(out);
    });
}

void write_vtk_contacts(const std::string& path, const Frame& f) {
    check_forces(f, "write_vtk_contacts", path);
    const auto& cs = f.contact_forces;
    const std::size_t m = cs.size();
    // Point 2k is grain i's centre, 2k + 1 grain j's centre or the touched wall point.
    auto end_x = [&](const Contact& c) {
        return c.b >= 0 ? f.x[static_cast<std::size_t>(c.b)] : c.x;
    };
    auto end_y = [&](const Contact& c) {
        return c.b >= 0 ? f.y[static_cast<std::size_t>(c.b)] : c.y;
    };
    write_file(path, "write_vtk_contacts", [&](std::ostream& out) {
        header(out);
        time_value(out, f.time);
        out << "    <Piece NumberOfPoints=\"" << 2 * m << "\" NumberOfVerts=\"0\" NumberOfLines=\""
            << m << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
            << "      <PointData Scalars=\"normal_force\">\n";
        array(out, "Float64", "normal_force", 1, 2 * m,
              [&](std::size_t p, int) { return num(cs[p / 2].fn); });
        out << "      </PointData>\n      <CellData Scalars=\"normal_force\" Vectors=\"force\">\n";
        array(out, "Int64", "id_i", 1, m,
              [&](std::size_t k, int) { return std::to_string(id_of(f, cs[k].a)); });
        array(out, "Int64", "id_j", 1, m, [&](std::size_t k, int) {
            return cs[k].b >= 0 ? std::to_string(id_of(f, cs[k].b)) : std::string("-1");
        });
        array(out, "Int32", "wall", 1, m,
              [&](std::size_t k, int) { return std::to_string(cs[k].b >= 0 ? -1 : cs[k].wall); });
        array(out, "Float64", "contact_point", 3, m, [&](std::size_t k, int c) {
            return c == 0 ? num(cs[k].x) : c == 1 ? num(cs[k].y) : std::string("0");
        });
        array(out, "Float64", "normal", 3, m, [&](std::size_t k, int c) {
            return c == 0 ? num(cs[k].nx) : c == 1 ? num(cs[k].ny) : std::string("0");
        });
        array(out, "Float64", "overlap", 1, m,
              [&](std::size_t k, int) { return num(cs[k].overlap); });
        array(out, "Float64", "normal_force", 1, m,
              [&](std::size_t k, int) { return num(cs[k].fn); });
        array(out, "Float64", "tangential_force", 1, m,
              [&](std::size_t k, int) { return num(cs[k].ft); });
        array(out, "Float64", "force", 3, m, [&](std::size_t k, int c) {
            const Contact& q = cs[k];
            // fn n + ft t with t = (-ny, nx), in the force loop's order of operations.
            return c == 0   ? num(q.fn * q.nx + q.ft * -q.ny)
                   : c == 1 ? num(q.fn * q.ny + q.ft * q.nx)
                            : std::string("0");
        });
        out << "      </CellData>\n      <Points>\n";
        array(out, "Float64", nullptr, 3, 2 * m, [&](std::size_t p, int c) {
            const Contact& q = cs[p / 2];
            const auto a = static_cast<std::size_t>(q.a);
            const double x = p % 2 ? end_x(q) : f.x[a], y = p % 2 ? end_y(q) : f.y[a];
            return c == 0 ? num(x) : c == 1 ? num(y) : std::string("0");
        });
        out << "      </Points>\n";
        cells(out, "Lines", m, 2);
        footer(out);
    });
}

void write_vtk_walls(const std::string& path, const Frame& f) {
    // One line cell per wall present: a segment's two ends, or a disk obstacle's outline as a
    // closed polyline of kDiskSides sides (its first point repeated at the end).
    constexpr int kDiskSides = 48;
    std::vector<std::size_t> wall;           // per cell, its index in Frame::walls
    std::vector<std::array<double, 2>> pts;  // every cell's points in order
    std::vector<std::size_t> ends;           // per cell, one past its last point
    for (std::size_t k = 0; k < f.walls.size(); ++k) {
        if (!f.wall_shown(k)) continue;
        const Segment& s = f.walls[k];
        const double r = f.wall_r(k);
        if (r > 0 && s.x0 == s.x1 && s.y0 == s.y1) {
            for (int i = 0; i <= kDiskSides; ++i) {
                const double a = 2 * M_PI * (i % kDiskSides) / kDiskSides;
                pts.push_back({s.x0 + r * std::cos(a), s.y0 + r * std::sin(a)});
            }
        } else {
            pts.push_back({s.x0, s.y0});
            pts.push_back({s.x1, s.y1});
        }
        wall.push_back(k);
        ends.push_back(pts.size());
    }
    const std::size_t m = wall.size();
    write_file(path, "write_vtk_walls", [&](std::ostream& out) {
        header(out);
        out << "    <Piece NumberOfPoints=\"" << pts.size()
            << "\" NumberOfVerts=\"0\" NumberOfLines=\"" << m
            << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n"
            << "      <CellData Scalars=\"wall\">\n";
        array(out, "Int32", "wall", 1, m,
              [&](std::size_t c, int) { return std::to_string(wall[c]); });
        array(out, "Float64", "radius", 1, m,
              [&](std::size_t c, int) { return num(f.wall_r(wall[c])); });
        out << "      </CellData>\n      <Points>\n";
        array(out, "Float64", nullptr, 3, pts.size(), [&](std::size_t p, int c) {
            return c < 2 ? num(pts[p][static_cast<std::size_t>(c)]) : std::string("0");
        });
        out << "      </Points>\n      <Lines>\n";
        array(out, "Int64", "connectivity", 1, pts.size(),
              [](std::size_t p, int) { return std::to_string(p); });
        array(out, "Int64", "offsets", 1, m,
              [&](std::size_t c, int) { return std::to_string(ends[c]); });
        out << "      </Lines>\n";
        footer(out);
    });
}

void write_contacts_csv(const std::string& path, const Frame& f) {
    check_forces(f, "write_contacts_csv", path);
    write_file(path, "write_contacts_csv", [&](std::ostream& out) {
        out << "t,id_i,id_j,wall,x,y,nx,ny,overlap,fn,ft\n";
        const std::string t = num(f.time);
        for (const Contact& c : f.contact_forces) {
            out << t << ',' << id_of(f, c.a) << ',';
            if (c.b >= 0) {
                out << id_of(f, c.b) << ',';
            } else {
                const auto w = static_cast<std::size_t>(c.wall);
                out << "-1,"
                    << (c.wall >= 0 && w < f.wall_names.size() ? f.wall_names[w]
                                                               : "wall" + std::to_string(c.wall));
            }
            out << ',' << num(c.x) << ',' << num(c.y) << ',' << num(c.nx) << ',' << num(c.ny) << ','
                << num(c.overlap) << ',' << num(c.fn) << ',' << num(c.ft) << '\n';
        }
    });
}

void PvdSeries::add(double time, const std::vector<std::pair<std::string, std::string>>& parts) {
    for (std::size_t p = 0; p < parts.size(); ++p)
        body_ += "    <DataSet timestep=\"" + num(time) + "\" group=\"\" part=\"" +
                 std::to_string(p) + "\" file=\"" + parts[p].first + "\" name=\"" +
                 parts[p].second + "\"/>\n";
    ++steps_;
    write_file(path_, "PvdSeries", [&](std::ostream& out) {
        out << "<?xml version=\"1.0\"?>\n"
               "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
               "  <Collection>\n"
            << body_ << "  </Collection>\n</VTKFile>\n";
    });
}

}  // namespace granflow::render
