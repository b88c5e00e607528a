// The section readers of a scene (private to src/scene): each reads its section's keys through
// the Reader (reader_core.hpp) into the Scene; read_steps (reader.cpp) calls them in order.
#pragma once
#include <toml++/toml.h>

#include <string>

#include "scene/reader_core.hpp"
#include "scene/scene.hpp"

namespace granflow::scene::detail {

// [grains] and gravity.g.
void read_grains(Reader& r, Scene& s);
// geometry.shape alone, before [contact]: the default tangential law depends on it.
void read_shape(Reader& r, Scene& s);
// [contact]: the grain-grain law, its tangential law and rolling resistance.
void read_contact(Reader& r, Scene& s);
// [wall]: the grain-wall law, damped by wall.gamma or by wall.restitution (not both).
void read_wall_law(Reader& r, toml::table& root, Scene& s);
// The keys of geometry.shape (read_shape): [channel] for the plain channel, else the shape's
// geometry.* keys.
void read_frame(Reader& r, toml::table& root, Scene& s, double d_max);
// After the shape: the listed walls and obstacles; with geometry.shape = "none" the walls'
// bounding box becomes the frame (geometry.x0, y0 and channel.width, length).
void read_walls(Reader& r, toml::table& root, Scene& s);
// Room for the largest grain between the floor and channel.length: "[d_max, L] m", or why none.
std::string grain_room(const Reader& r, const Scene& s, double d_max);
// [inflow]; `room` is grain_room.
void read_inflow(Reader& r, Scene& s, double d_max, const std::string& room);
// [fill]: the kind and its keys, then the room a lattice or random fill needs; `room` is
// grain_room.
void read_fill(Reader& r, toml::table& root, Scene& s, double d_max, const std::string& room);
// [window]: the observation window, inside the channel's frame.
void read_window(Reader& r, Scene& s);
// [checkpoint], [onset] and [neighbours].
void read_run_settings(Reader& r, Scene& s);
// [numerics]: the pair arithmetic and the integrator.
void read_numerics(Reader& r, toml::table& root, Scene& s);
// [time], run.seed and [output].
void read_time(Reader& r, toml::table& root, Scene& s);
// Gates must open within the run: a gate time after time.until never happens. When time.until
// comes from the command line (--until, --set: a shortened trial run), it is a warning.
void check_gate_times(Reader& r, toml::table& root, Scene& s);
// [clog]: read only where a clog can happen (Scene::clog_detection).
void read_clog(Reader& r, toml::table& root, Scene& s);
// [render], [movie], [snapshots], [frames], [dump]: pictures, movies and per-grain dumps.
void read_outputs(Reader& r, toml::table& root, Scene& s);

}  // namespace granflow::scene::detail
