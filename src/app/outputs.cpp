#include "app/outputs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "measure/logs.hpp"
#include "measure/observables.hpp"
#include "render/camera.hpp"
#include "render/dump.hpp"
#include "render/image.hpp"

namespace granflow::app {

namespace fs = std::filesystem;

namespace {
// The picture worker (render::PictureQueue): at most this many pictures waiting (a Frame of a
// few thousand grains is under a megabyte), and its priority left as the simulation thread's:
// the default run's pictures take more CPU than its simulation, so the worker is the slower side
// and a lower priority would make the simulation wait on a full queue.
constexpr std::size_t kPictureQueue = 3;
constexpr int kPictureNice = 0;
}  // namespace

void count_contacts(render::Frame& f) {
    const std::size_t n = f.x.size();
    f.contacts.assign(n, 0);
    f.mean_sin2.assign(n, 0.0);
    for (const auto& p : f.contact_pairs) {
        const double dx = f.x[p[1]] - f.x[p[0]], dy = f.y[p[1]] - f.y[p[0]];
        const double d2 = dx * dx + dy * dy;
        const double s2 = d2 > 0 ? dy * dy / d2 : 0.0;
        for (int e : p) {
            ++f.contacts[e];
            f.mean_sin2[e] += s2;
        }
    }
    for (std::size_t i = 0; i < n; ++i)
        if (f.contacts[i] > 0) f.mean_sin2[i] /= f.contacts[i];
}

render::Frame make_frame(const physics::World& w, const scene::Scene& s,
                         const measure::Sample& smp) {
    const auto& g = w.grains;
    render::Frame f;
    f.time = w.time;
    f.x.assign(g.x.begin(), g.x.end());
    f.y.assign(g.y.begin(), g.y.end());
    f.radius.assign(g.r.begin(), g.r.end());
    f.id.assign(g.id.begin(), g.id.end());
    f.vx.assign(g.vx.begin(), g.vx.end());
    f.vy.assign(g.vy.begin(), g.vy.end());
    f.omega.assign(g.w.begin(), g.w.end());
    // Contacts by geometry (overlap > 0), as the observables count them, with the forces of the
    // last force evaluation: the pairs in the order of measure::contact_pairs (the same cell list).
    f.has_forces = true;
    for (const physics::ContactForce& c : w.contact_forces()) {
        render::Contact k;
        k.a = c.i;
        k.b = c.j;
        // The wall's index for the whole run (World::run_walls), not among those present now.
        k.wall = c.wall >= 0
                     ? static_cast<std::int32_t>(w.wall_index(static_cast<std::size_t>(c.wall)))
                     : -1;
        k.x = c.x;
        k.y = c.y;
        k.nx = c.nx;
        k.ny = c.ny;
        k.overlap = c.overlap;
        k.fn = c.fn;
        k.ft = c.ft;
        f.contact_forces.push_back(k);
        if (c.j >= 0) f.contact_pairs.push_back({c.i, c.j});
    }
    count_contacts(f);
    // Every wall of the run with its name, radius (a disk obstacle's) and whether it is still
    // there (an opened gate is not), so that a wall's index and name hold for the whole run.
    for (std::size_t k = 0; k < w.run_walls().size(); ++k) {
        const auto& seg = w.run_walls()[k];
        f.walls.push_back({seg.x0, seg.y0, seg.x1, seg.y1});
        f.wall_names.push_back(w.run_wall_name(k));
        f.wall_radius.push_back(w.run_wall_props().empty() ? 0.0 : w.run_wall_props()[k].radius);
        f.wall_present.push_back(w.run_wall_present(k) ? 1 : 0);
    }
    f.grain_mass = s.grains.mass;
    f.gravity = s.gravity;
    const double gx = s.geometry.x0, gy = s.geometry.y0;
    f.domain = {gx, gy, gx + s.channel.width, gy + s.channel.length};
    f.has_window = s.window.enabled;  // no outline for a window the scene turned off
    const physics::Rect win = measure::window_rect(s);
    f.window = {win.x0, win.y0, win.x1, win.y1};
    f.geometry = scene::to_string(s.geometry.shape);
    f.channel_width = s.channel.width;
    f.grain_diameter = s.grains.diameter;
    f.n_channel = smp.n_channel;
    f.outflow_rate = smp.outflow_rate;
    f.window_contacts = smp.window.contacts;
    return f;
}

render::Rect view_region(const render::Rect& domain, const std::optional<render::Rect>& camera) {
    if (camera) return *camera;
    const double m = render::kDomainMargin * std::max(domain.x1 - domain.x0, domain.y1 - domain.y0);
    return {domain.x0 - m, domain.y0 - m, domain.x1 + m, domain.y1 + m};
}

void fit_size(const render::Rect& region, int& width, int& height, int default_height) {
    const double rw = region.x1 - region.x0, rh = region.y1 - region.y0;
    const double aspect = rw > 0 && rh > 0 ? rw / rh : 1.0;
    auto even = [](double v) {
        return std::clamp(2 * static_cast<int>(std::lround(v / 2)), 16, 8192);
    };
    if (width <= 0 && height <= 0) height = default_height;
    if (width <= 0) width = even(height * aspect);
    if (height <= 0) height = even(width / aspect);
}

render::RenderOptions render_options(const scene::Scene& s) {
    const auto& r = s.render;
    render::RenderOptions o;
    o.mode = render::parse_colour_mode(scene::to_string(r.color));
    o.background = {static_cast<std::uint8_t>(r.background[0]),
                    static_cast<std::uint8_t>(r.background[1]),
                    static_cast<std::uint8_t>(r.background[2])};
    if (!r.camera_channel)
        o.camera = render::Rect{r.camera_x0, r.camera_y0, r.camera_x1, r.camera_y1};
    o.show_contacts = r.contacts;
    o.show_window = r.window;
    o.show_overlay = r.overlay;
    o.show_legend = r.legend;
    o.speed_max = r.speed_max;
    o.force_max = r.force_max;
    o.force_unit = r.force_unit == scene::ForceUnit::newton
                       ? render::RenderOptions::ForceUnit::newton
                       : render::RenderOptions::ForceUnit::mg;
    o.width = r.width;
    o.height = r.height;
    fit_size(view_region({s.geometry.x0, s.geometry.y0, s.geometry.x0 + s.channel.width,
                          s.geometry.y0 + s.channel.length},
                         o.camera),
             o.width, o.height);
    return o;
}

render::Rect opening_region(const scene::Scene& s) {
    // The clog detector's opening (measure::opening_of), so that the pictures frame the gap the
    // detector watches.
    const std::optional<measure::Opening> o = measure::opening_of(s);
    if (!o)
        return {s.geometry.x0, s.geometry.y0, s.geometry.x0 + s.channel.width,
                s.geometry.y0 + s.channel.length};
    const double d = s.grains.diameter, w = o->x_hi - o->x_lo;
    return {o->x_lo - 6 * d, o->y - 3 * d, o->x_hi + 6 * d, o->y + w + 8 * d};
}

render::Rect onset_region(const scene::Scene& s) {
    const double d = s.grains.diameter;
    const physics::Rect win = measure::window_rect(s);
    return {win.x0 - 6 * d, -3 * d, win.x1 + 6 * d, win.y1 + 6 * d};
}

render::Frame crop(const render::Frame& f, const render::Rect& r, double d) {
    render::Frame c = f;
    c.x.clear();
    c.y.clear();
    c.radius.clear();
    c.id.clear();
    c.vx.clear();
    c.vy.clear();
    c.contacts.clear();
    c.mean_sin2.clear();
    c.omega.clear();
    c.contact_pairs.clear();
    c.contact_forces.clear();
    c.marked.clear();
    std::vector<std::int32_t> at(f.x.size(), -1);
    for (std::size_t i = 0; i < f.x.size(); ++i) {
        if (f.x[i] < r.x0 - 2 * d || f.x[i] > r.x1 + 2 * d || f.y[i] < r.y0 - 2 * d ||
            f.y[i] > r.y1 + 2 * d)
            continue;
        at[i] = static_cast<std::int32_t>(c.x.size());
        c.x.push_back(f.x[i]);
        c.y.push_back(f.y[i]);
        c.radius.push_back(f.radius[i]);
        if (f.id.size() == f.x.size()) c.id.push_back(f.id[i]);
        c.vx.push_back(f.vx[i]);
        c.vy.push_back(f.vy[i]);
        c.contacts.push_back(f.contacts[i]);
        c.mean_sin2.push_back(f.mean_sin2[i]);
        if (f.omega.size() == f.x.size()) c.omega.push_back(f.omega[i]);
    }
    for (const auto& p : f.contact_pairs)
        if (at[p[0]] >= 0 && at[p[1]] >= 0) c.contact_pairs.push_back({at[p[0]], at[p[1]]});
    for (render::Contact k : f.contact_forces) {
        if (at[k.a] < 0 || (k.b >= 0 && at[k.b] < 0)) continue;
        k.a = at[k.a];
        if (k.b >= 0) k.b = at[k.b];
        c.contact_forces.push_back(k);
    }
    for (const std::int32_t m : f.marked)
        if (at[m] >= 0) c.marked.push_back(at[m]);
    return c;
}

RunOutputs::RunOutputs(const scene::Scene& s, std::string dir) : s_(s), dir_(std::move(dir)) {
    if (s_.dump.enabled) fs::create_directories(fs::path(dir_) / "dumps");
    if (s_.contact_list.enabled) fs::create_directories(fs::path(dir_) / "contacts");
    if (s_.vtk.enabled) {
        fs::create_directories(fs::path(dir_) / "vtk");
        vtk_series_ = std::make_unique<render::PvdSeries>(dir_ + "/vtk/series.pvd");
    }
    onset_outputs_ = (s_.onset.pictures.snapshot || s_.onset.pictures.movie) && s_.inflow.rate > 0;
    onset_region_ = onset_region(s_);
    if (s_.clog_detection()) clog_opt_ = s_.clog.pictures;  // their renderer: at the first clog
    if (!s_.renders()) return;  // no OSMesa context unless a picture is asked for
    ropt_ = render_options(s_);
    pictures_ = std::make_unique<render::PictureQueue>(ropt_.width, ropt_.height, kPictureQueue,
                                                       kPictureNice);
    if (s_.movie.enabled) {
        render::Mp4Options mo;
        mo.fps = s_.movie.fps;
        mo.crf = s_.movie.crf;
        mo.preset = s_.movie.preset;
        movie_ = std::make_unique<render::Mp4Sink>(dir_ + "/movie.mp4", mo);
    }
    if (s_.frames.enabled)
        frames_ = std::make_unique<render::PngSequenceSink>(dir_ + "/frames", "frame");
}

RunOutputs::~RunOutputs() {
    abandon();
}

const render::Frame& RunOutputs::frame(const physics::World& w, const measure::Sample& smp) {
    if (frame_step_ != w.steps) {
        frame_ = std::make_shared<const render::Frame>(make_frame(w, s_, smp));
        frame_step_ = w.steps;
    }
    return *frame_;
}

void RunOutputs::queue_picture(const physics::World& w, const measure::Sample& smp,
                               render::PictureQueue::Output out) {
    frame(w, smp);
    pictures_->submit(frame_, ropt_, w.steps, {std::move(out)});
}

void RunOutputs::movie_frame(const render::Image& img, double t) {
    if (!movie_begun_) {
        movie_->begin(img.width, img.height);
        movie_begun_ = true;
    }
    movie_->frame(img, t);
    movie_last_t_ = t;
}

void RunOutputs::stop_pictures() noexcept {
    if (!pictures_) return;
    try {
        pictures_->stop();
    } catch (...) {
        // abandon(): the run has failed already; the movie is closed below as far as it got.
    }
}

void RunOutputs::onset_frame(const physics::World& w, const measure::Sample& smp) {
    if (onset_done_) return;
    const double keep =
        s_.onset.pictures.before + s_.onset.window + 2 * s_.onset.pictures.movie_interval;
    if (std::isnan(smp.onset_time)) {  // not yet: keep the recent past
        onset_buffer_.push_back(crop(frame(w, smp), onset_region_, s_.grains.diameter));
        while (!onset_buffer_.empty() && onset_buffer_.front().time < w.time - keep)
            onset_buffer_.pop_front();
        return;
    }
    if (!onset_renderer_) {  // the onset is known now (found one window after it happened)
        onset_time_ = smp.onset_time;
        int wd = 0, ht = s_.onset.pictures.height;
        fit_size(onset_region_, wd, ht);
        onset_renderer_ = std::make_unique<render::Renderer>(wd, ht);
        onset_buffer_.push_back(crop(frame(w, smp), onset_region_, s_.grains.diameter));
        render::RenderOptions o = ropt_.width > 0 ? ropt_ : render_options(s_);
        o.width = wd;
        o.height = ht;
        o.camera = onset_region_;
        if (s_.onset.pictures.snapshot) {
            // In contact mode, the state of the timeseries row at the onset time (the onset is a
            // row's time, and onset_row kept the rows of the last onset.window and more), so the
            // overlay shows that row's values. The onset capture's frames are on another schedule
            // (the step nearest each multiple of onset.movie_interval, a timeseries row being at
            // the first step at or past each multiple of output.interval), and one of them can lie
            // a step before the row of the same time. Only when the row is missing (a run resumed
            // after it) is the kept frame nearest the onset time drawn.
            const render::Frame* best = nullptr;
            auto nearer = [&](const render::Frame& f) {
                if (!best || std::abs(f.time - onset_time_) < std::abs(best->time - onset_time_))
                    best = &f;
            };
            for (const auto& f : onset_rows_) nearer(f);
            if (!best || best->time != onset_time_)
                for (const auto& f : onset_buffer_) nearer(f);
            o.mode = render::ColourMode::contact;
            o.show_contacts = false;
            o.show_overlay = true;
            render::write_png(dir_ + "/onset_snapshot.png", onset_renderer_->render(*best, o));
            onset_snapshot_frame_ = *best;
            onset_snapshot_written_ = true;
        }
        onset_rows_.clear();
        if (s_.onset.pictures.movie) {
            render::Mp4Options mo;
            mo.fps = s_.movie.fps;
            mo.crf = s_.movie.crf;
            mo.preset = s_.movie.preset;
            onset_movie_ = std::make_unique<render::Mp4Sink>(dir_ + "/onset_movie.mp4", mo);
            onset_movie_->begin(wd, ht);
            o.mode = render::ColourMode::chain;
            o.show_contacts = true;
            // The frames of [onset - before, onset + after]: frames are taken at the step nearest
            // each multiple of movie_interval, the onset is a timeseries row's time (the first step
            // at or past a multiple of output.interval), so the ends are matched to half a frame
            // interval (a frame and the onset row can be a step apart). The onset is found
            // one window after it, so with onset.after <= onset.window the buffer holds the whole
            // movie, and frames past its end.
            const double half = 0.5 * s_.onset.pictures.movie_interval;
            for (const auto& f : onset_buffer_)
                if (f.time >= onset_time_ - s_.onset.pictures.before - half &&
                    f.time <= onset_time_ + s_.onset.pictures.after + half)
                    onset_movie_->frame(onset_renderer_->render(f, o), f.time);
        }
        onset_buffer_.clear();
        if (!onset_movie_) onset_done_ = true;
        return;
    }
    if (w.time > onset_time_ + s_.onset.pictures.after + 0.5 * s_.onset.pictures.movie_interval) {
        close_onset_movie();
        return;
    }
    render::RenderOptions o = ropt_.width > 0 ? ropt_ : render_options(s_);
    o.width = o.height = 0;  // the onset renderer's own size
    o.camera = onset_region_;
    o.mode = render::ColourMode::chain;
    o.show_contacts = true;
    o.show_overlay = true;
    onset_movie_->frame(
        onset_renderer_->render(crop(frame(w, smp), onset_region_, s_.grains.diameter), o), w.time);
}

void RunOutputs::onset_row(const physics::World& w, const measure::Sample& smp) {
    if (onset_done_ || onset_renderer_) return;  // the snapshot is drawn once the onset is known
    onset_rows_.push_back(crop(frame(w, smp), onset_region_, s_.grains.diameter));
    // The onset is found at the row that completes its window (onset.window after it, up to one
    // row later) and drawn at the next onset capture (up to onset.movie_interval later).
    const double keep = s_.onset.window + 2 * s_.output.interval + s_.onset.pictures.movie_interval;
    while (onset_rows_.front().time < w.time - keep) onset_rows_.pop_front();
}

void RunOutputs::close_onset_movie() {
    if (onset_movie_) onset_movie_->end();
    onset_movie_.reset();
    onset_done_ = true;
}

render::RenderOptions RunOutputs::clog_render_options() const {
    render::RenderOptions o = ropt_.width > 0 ? ropt_ : render_options(s_);
    o.show_overlay = true;
    return o;
}

void RunOutputs::clog(const physics::World& w, const measure::Sample& smp,
                      const std::vector<std::uint64_t>& arch_ids, int clog_index) {
    if (!clog_opt_.snapshot && !clog_opt_.movie) return;
    const double d = s_.grains.diameter;
    if (!clog_region_) clog_region_ = opening_region(s_);
    if (clog_opt_.snapshot) {
        render::Frame f = frame(w, smp);
        render::mark_ids(f, arch_ids);
        render::Rect r = *clog_region_;  // grown to hold every arch grain, with a diameter around
        for (const std::int32_t m : f.marked) {
            const auto i = static_cast<std::size_t>(m);
            r = {std::min(r.x0, f.x[i] - d), std::min(r.y0, f.y[i] - d), std::max(r.x1, f.x[i] + d),
                 std::max(r.y1, f.y[i] + d)};
        }
        render::RenderOptions o = clog_render_options();
        o.camera = r;
        o.width = 0;
        o.height = clog_opt_.height;
        fit_size(r, o.width, o.height);
        if (!clog_renderer_) clog_renderer_ = std::make_unique<render::Renderer>(o.width, o.height);
        render::write_png(dir_ + "/clog_" + std::to_string(clog_index) + ".png",
                          clog_renderer_->render(crop(f, r, d), o));
        ++clog_snapshots_;
    }
    if (!clog_opt_.movie || clog_movie_begun_ || clog_movie_done_) return;
    // The first clog: the movie begins with the kept frames of [detection - before, detection],
    // matched to half a frame interval (a frame is the step nearest a multiple of the interval).
    clog_time_ = w.time;
    clog_ids_ = arch_ids;
    render::Mp4Options mo;
    mo.fps = s_.movie.fps;
    mo.crf = s_.movie.crf;
    mo.preset = s_.movie.preset;
    int wd = 0, ht = clog_opt_.height;
    fit_size(*clog_region_, wd, ht);
    clog_movie_ = std::make_unique<render::Mp4Sink>(dir_ + "/clog_movie.mp4", mo);
    clog_movie_->begin(wd, ht);
    clog_movie_begun_ = true;
    const double half = 0.5 * clog_opt_.movie_interval;
    for (render::Frame& f : clog_buffer_)
        if (f.time >= clog_time_ - clog_opt_.before - half) clog_movie_frame(std::move(f));
    clog_buffer_.clear();
}

// A frame of the clog movie: the first clog's arch marked, over the opening region.
void RunOutputs::clog_movie_frame(render::Frame f) {
    render::mark_ids(f, clog_ids_);
    render::RenderOptions o = clog_render_options();
    o.camera = *clog_region_;
    o.width = 0;
    o.height = clog_opt_.height;
    fit_size(*clog_region_, o.width, o.height);
    if (!clog_renderer_) clog_renderer_ = std::make_unique<render::Renderer>(o.width, o.height);
    clog_movie_->frame(clog_renderer_->render(f, o), f.time);
    clog_last_frame_t_ = f.time;
}

// The clog capture (every EventPictures::movie_interval): before the first clog, the recent
// frames of the opening region; after it, the movie's frames up to `after` past it.
void RunOutputs::clog_frame(const physics::World& w, const measure::Sample& smp) {
    if (clog_movie_done_) return;
    if (!clog_region_) clog_region_ = opening_region(s_);
    const double half = 0.5 * clog_opt_.movie_interval;
    if (clog_movie_begun_ && w.time > clog_time_ + clog_opt_.after + half) {
        close_clog_movie();
        return;
    }
    render::Frame c = crop(frame(w, smp), *clog_region_, s_.grains.diameter);
    if (clog_movie_begun_) {
        if (c.time > clog_last_frame_t_) clog_movie_frame(std::move(c));  // not one drawn already
        return;
    }
    clog_buffer_.push_back(std::move(c));
    while (clog_buffer_.front().time < w.time - clog_opt_.before - 2 * half)
        clog_buffer_.pop_front();
}

void RunOutputs::close_clog_movie() {
    if (clog_movie_) clog_movie_->end();
    clog_movie_.reset();
    if (clog_movie_begun_) clog_movie_done_ = true;
}

void RunOutputs::attach(measure::RunOptions& opt) {
    if (clog_opt_.snapshot || clog_opt_.movie) {  // after any on_clog already set
        auto before = std::move(opt.on_clog);
        opt.on_clog = [this, before](const physics::World& w, const measure::Sample& smp,
                                     const measure::ClogRecord& c) {
            if (before) before(w, smp, c);
            clog(w, smp, c.arch, c.index);
        };
    }
    if (clog_opt_.movie)
        opt.captures.push_back(
            {clog_opt_.movie_interval,
             {},
             [this](const physics::World& w, const measure::Sample& smp) { clog_frame(w, smp); }});
    if (onset_outputs_)
        opt.captures.push_back(
            {s_.onset.pictures.movie_interval,
             {},
             [this](const physics::World& w, const measure::Sample& smp) { onset_frame(w, smp); }});
    if (onset_outputs_ && s_.onset.pictures.snapshot) {  // after any on_sample already set
        auto before = std::move(opt.on_sample);
        opt.on_sample = [this, before](const physics::World& w, const measure::Sample& smp) {
            if (before) before(w, smp);
            onset_row(w, smp);
        };
    }
    if (movie_)
        opt.captures.push_back(
            {s_.movie.interval, {}, [this](const physics::World& w, const measure::Sample& smp) {
                 const double t = w.time;
                 queue_picture(w, smp,
                               [this, t](const render::Image& img) { movie_frame(img, t); });
             }});
    if (frames_)
        opt.captures.push_back(
            {s_.frames.interval, {}, [this](const physics::World& w, const measure::Sample& smp) {
                 // Due at the step nearest k interval (interval >= dt), so this is k.
                 const long k = std::lround(w.time / s_.frames.interval);
                 queue_picture(w, smp, [this, k](const render::Image& img) {
                     if (!frames_begun_) {
                         frames_->begin(img.width, img.height);
                         frames_begun_ = true;
                     }
                     frames_->frame_numbered(img, k);
                 });
             }});
    // One capture per snapshot time, so that each knows the name it writes.
    for (double t : s_.snapshots.times) {
        const std::string path = dir_ + "/snapshot_t" + measure::format_double(t) + ".png";
        opt.captures.push_back(
            {0.0, {t}, [this, path](const physics::World& w, const measure::Sample& smp) {
                 queue_picture(w, smp, [this, path](const render::Image& img) {
                     render::write_png(path, img);
                     ++snapshots_;
                 });
             }});
    }
    if (s_.dump.enabled)
        opt.captures.push_back(
            {s_.dump.interval, {}, [this](const physics::World& w, const measure::Sample& smp) {
                 char name[64];
                 std::snprintf(name, sizeof name, "/dumps/dump_%09llu.xyz",
                               static_cast<unsigned long long>(w.steps));
                 render::write_dump(dir_ + name, frame(w, smp));
                 ++dumps_;
             }});
    if (s_.contact_list.enabled)
        opt.captures.push_back({s_.contact_list.interval,
                                {},
                                [this](const physics::World& w, const measure::Sample& smp) {
                                    char name[64];
                                    std::snprintf(name, sizeof name,
                                                  "/contacts/contacts_%09llu.csv",
                                                  static_cast<unsigned long long>(w.steps));
                                    render::write_contacts_csv(dir_ + name, frame(w, smp));
                                    ++contact_files_;
                                }});
    if (vtk_series_)
        opt.captures.push_back(
            {s_.vtk.interval, {}, [this](const physics::World& w, const measure::Sample& smp) {
                 vtk_capture(w, smp);
             }});
}

// vtk/grains_<step>.vtp and vtk/contacts_<step>.vtp of this step, vtk/walls.vtp at the first and
// vtk/walls_<step>.vtp at the first capture after a gate was removed (the walls present change
// only then), then vtk/series.pvd rewritten with this step added: the series on disk is complete
// up to the last capture, also when the run stops early.
void RunOutputs::vtk_capture(const physics::World& w, const measure::Sample& smp) {
    const render::Frame& f = frame(w, smp);
    char grains[64], contacts[64];
    std::snprintf(grains, sizeof grains, "grains_%09llu.vtp",
                  static_cast<unsigned long long>(w.steps));
    std::snprintf(contacts, sizeof contacts, "contacts_%09llu.vtp",
                  static_cast<unsigned long long>(w.steps));
    if (vtk_series_->steps() == 0 || f.wall_present != vtk_walls_present_) {
        char walls[64];
        std::snprintf(walls, sizeof walls, "walls_%09llu.vtp",
                      static_cast<unsigned long long>(w.steps));
        vtk_walls_file_ = vtk_series_->steps() == 0 ? "walls.vtp" : walls;
        render::write_vtk_walls(dir_ + "/vtk/" + vtk_walls_file_, f);
        vtk_walls_present_ = f.wall_present;
    }
    render::write_vtk_grains(dir_ + "/vtk/" + grains, f);
    render::write_vtk_contacts(dir_ + "/vtk/" + contacts, f);
    vtk_series_->add(f.time,
                     {{grains, "grains"}, {contacts, "contacts"}, {vtk_walls_file_, "walls"}});
}

void RunOutputs::finish() {
    if (pictures_) pictures_->stop();  // every queued picture written; a failure throws here
    if (movie_ && movie_begun_) movie_->end();
    movie_.reset();
    close_onset_movie();  // an onset too near the end gets a shorter movie
    close_clog_movie();   // so does a clog
}

std::string RunOutputs::abandon() {
    stop_pictures();  // the pictures queued before the failure are drawn and written first
    try {
        close_onset_movie();
    } catch (const std::exception&) {
        onset_movie_.reset();
        std::error_code ec;
        fs::remove(dir_ + "/onset_movie.mp4.part", ec);
    }
    try {
        close_clog_movie();
    } catch (const std::exception&) {
        clog_movie_.reset();
        std::error_code ec;
        fs::remove(dir_ + "/clog_movie.mp4.part", ec);
    }
    if (!movie_) return {};
    std::string msg;
    const std::string part = dir_ + "/movie.mp4.part";
    if (movie_begun_) {
        try {
            const int n = movie_->frames_written();
            movie_->end();
            char b[160];
            std::snprintf(b, sizeof b, "movie.mp4 closed after %d frames, up to t = %.4g s", n,
                          movie_last_t_);
            msg = b;
        } catch (const std::exception& e) {
            msg = std::string("movie.mp4 could not be closed (") + e.what() +
                  "); removed the partial file";
        }
    }
    movie_.reset();  // an unbegun sink writes nothing
    std::error_code ec;
    fs::remove(part, ec);
    return msg;
}

std::vector<std::string> RunOutputs::written() const {
    std::vector<std::string> out;
    if (s_.movie.enabled) out.push_back("movie.mp4");
    if (snapshots_ > 0) out.push_back(std::to_string(snapshots_) + " snapshot_t*.png");
    if (frames_) out.push_back("frames/ (" + std::to_string(frames_->frames_written()) + " PNGs)");
    if (dumps_ > 0) out.push_back("dumps/ (" + std::to_string(dumps_) + " .xyz)");
    if (contact_files_ > 0)
        out.push_back("contacts/ (" + std::to_string(contact_files_) + " .csv)");
    if (vtk_series_ && vtk_series_->steps() > 0)
        out.push_back("vtk/ (series.pvd, " + std::to_string(vtk_series_->steps()) +
                      " steps of grains and contacts .vtp)");
    if (onset_snapshot_written_) out.push_back("onset_snapshot.png");
    if (onset_renderer_ && s_.onset.pictures.movie) out.push_back("onset_movie.mp4");
    if (clog_snapshots_ > 0) out.push_back(std::to_string(clog_snapshots_) + " clog_*.png");
    if (clog_movie_begun_) out.push_back("clog_movie.mp4");
    return out;
}

std::vector<double> RunOutputs::unreachable_snapshots() const {
    std::vector<double> out;
    for (double t : s_.snapshots.times)
        if (std::llround(t / s_.dt) > static_cast<long long>(measure::total_steps(s_)))
            out.push_back(t);
    return out;
}

void check_outputs(const scene::Scene&) {}

std::unique_ptr<OutputSet> make_output_set(const scene::Scene& s, const std::string& dir) {
    return std::make_unique<RunOutputs>(s, dir);
}

}  // namespace granflow::app
