// The run's picture and dump outputs: movie.mp4, snapshot_t<time>.png, frames/, dumps/, vtk/
// (ParaView), contacts/ (the contacts' forces).
// This is where the physics state becomes a render::Frame (the renderer never sees the World and
// measure never sees the renderer): RunOutputs registers measure::Capture callbacks, each on its
// own simulated-time schedule, and draws or dumps the state when they are called.
#pragma once
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/output_set.hpp"
#include "measure/run.hpp"
#include "render/export.hpp"
#include "render/frame.hpp"
#include "render/picture_queue.hpp"
#include "render/renderer.hpp"
#include "render/sink.hpp"
#include "scene/scene.hpp"

namespace granflow::app {

// The world as the renderer and the dump see it: positions, velocities, spins, radii, contacts
// (pairs, count and mean sin^2 per grain, and every contact's force: World::contact_forces),
// walls and their names, the channel as the domain, the observation window, the overlay values
// from the sample taken at this step, and the reference grain's mass and gravity (m g).
render::Frame make_frame(const physics::World& w, const scene::Scene& s,
                         const measure::Sample& smp);
// Each grain's contact count and mean sin^2 of its contact angles (Frame::contacts, mean_sin2)
// from Frame::contact_pairs, as make_frame fills them.
void count_contacts(render::Frame& f);

// Image size for a region: a given size is kept; with one side 0 it follows the region's aspect;
// both 0 gives height default_height. The computed side is rounded to an even number (the MP4
// needs even sizes) and kept within [16, 8192].
void fit_size(const render::Rect& region, int& width, int& height, int default_height = 1280);

// The region the camera shows: the given one, or the domain plus render::kDomainMargin.
render::Rect view_region(const render::Rect& domain, const std::optional<render::Rect>& camera);

// The scene's [render] section as renderer options, with the size resolved.
render::RenderOptions render_options(const scene::Scene& s);

// The region the clog pictures show: the opening the clog detector watches (measure::opening_of,
// the floor gap of the scene's shape), grown by 6 d to the sides, 3 d below (grains leaving) and
// the gap's width plus 8 d above (where an arch forms). The shape's frame when the scene has no
// opening (a closed container).
render::Rect opening_region(const scene::Scene& s);

// The region the onset pictures show: the observation window grown by 6 d to the sides and
// above, and down to 3 d below the floor (grains leaving through the opening).
render::Rect onset_region(const scene::Scene& s);

// The grains of f whose centres lie in r (grown by two diameters d, so grains cut by the edge are
// drawn whole), with their contacts and marks; walls, window and overlay values kept.
render::Frame crop(const render::Frame& f, const render::Rect& r, double d);

// The pictures of a clog (measure's clog detector gives, at each clog, its arch grains' ids) are
// scene::EventPictures (the [clog] keys): drawn over the region of opening_region with the arch
// grains marked (render::Frame::marked), in the scene's [render] colour mode with the overlay.

class RunOutputs : public OutputSet {
  public:
    // Makes the output folders and, only when the scene asks for pictures, the picture worker
    // (render::PictureQueue: a thread with its Renderer, an OSMesa context) and the movie sink.
    // Throws std::runtime_error if the renderer cannot start.
    //
    // The movie's frames, the PNG frames and the snapshots are drawn, encoded and written on that
    // worker, in order, while the simulation goes on: a capture only builds the Frame (make_frame,
    // the state copied) and queues it (waiting only when the queue is full). The onset and clog
    // pictures are drawn on the simulation thread as before (their own Renderers; rare). A
    // picture that cannot be written fails the run at the next capture or at the end, with the
    // file named; finish() and abandon() first wait for every queued picture.
    RunOutputs(const scene::Scene& s, std::string dir);
    ~RunOutputs() override;

    // Adds this object's captures to opt; it must outlive the run.
    void attach(measure::RunOptions& opt) override;

    // After the run: closes the movie (flush, trailer, rename). Throws on an encoder error.
    void finish() override;
    // After a failed run: closes the movie up to its last frame, so that movie.mp4 plays and no
    // movie.mp4.part is left; if even that fails, the .part file is removed. Never throws.
    // Returns a line for the user, empty when there was no movie.
    std::string abandon() override;

    // The files and folders written, relative to the output folder (for the final message).
    std::vector<std::string> written() const override;
    // Whether a Renderer (an OSMesa context) was made: only when a picture is asked for.
    bool has_renderer() const { return pictures_ != nullptr; }
    // Snapshot times that lie after the end of the run (never reached; the app says so).
    std::vector<double> unreachable_snapshots() const override;
    // The clog pictures to draw; call before attach() (the movie's frames come from a capture).
    void set_clog_pictures(const scene::EventPictures& o) { clog_opt_ = o; }
    // At a clog found at this step (w, smp: the run's state and sample there), with its arch
    // grains by grain id (physics::Grains::id, as in state.csv; ids no longer in the world are
    // skipped): writes clog_<clog_index>.png (with EventPictures::snapshot), the region grown
    // to hold every arch grain; at the first clog (with ::movie) begins clog_movie.mp4 with the
    // kept frames of the last `before` seconds, and the captures add frames until `after`
    // seconds past it. Every movie frame marks the same ids, so the arch is seen forming.
    void clog(const physics::World& w, const measure::Sample& smp,
              const std::vector<std::uint64_t>& arch_ids, int clog_index);

    // The frame onset_snapshot.png was drawn from (cropped to the region above the opening), or
    // null when none was drawn. It is the state of the timeseries row at the onset time, so its
    // time and overlay values are that row's.
    const render::Frame* onset_snapshot_frame() const {
        return onset_snapshot_frame_ ? &*onset_snapshot_frame_ : nullptr;
    }

  private:
    const render::Frame& frame(const physics::World& w, const measure::Sample& smp);
    // Queues this step's Frame (drawn once for all the outputs of the step) for `out`.
    void queue_picture(const physics::World& w, const measure::Sample& smp,
                       render::PictureQueue::Output out);
    void movie_frame(const render::Image& img, double t);  // on the worker
    void stop_pictures() noexcept;  // waits for the queued pictures, ignoring a failure

    // The onset pictures (scene [onset]): frames of the region above the opening kept while the
    // onset is not yet known, then the snapshot and the movie. The movie's frames come from the
    // onset capture (the step nearest each multiple of onset.movie_interval); the snapshot's
    // from onset_row, called with every timeseries row (RunOptions::on_sample), because the
    // onset time is a row's time and a capture near it can be a step away from that row.
    void onset_frame(const physics::World& w, const measure::Sample& smp);
    void onset_row(const physics::World& w, const measure::Sample& smp);
    void close_onset_movie();
    bool onset_outputs_ = false, onset_done_ = false;
    render::Rect onset_region_{};
    std::deque<render::Frame> onset_buffer_;  // onset-capture frames, for the movie
    std::deque<render::Frame> onset_rows_;    // timeseries-row frames, for the snapshot
    std::optional<render::Frame> onset_snapshot_frame_;
    std::unique_ptr<render::Renderer> onset_renderer_;
    std::unique_ptr<render::Mp4Sink> onset_movie_;
    double onset_time_ = 0;
    bool onset_snapshot_written_ = false;

    // The clog pictures (see clog()): frames of the opening region kept until the first clog,
    // then the movie up to `after` past it.
    void clog_frame(const physics::World& w, const measure::Sample& smp);
    void clog_movie_frame(render::Frame f);
    render::RenderOptions clog_render_options() const;
    void close_clog_movie();
    scene::EventPictures clog_opt_{false, false};  // off unless the scene detects clogs
    std::optional<render::Rect> clog_region_;      // opening_region, at the first clog capture
    std::deque<render::Frame> clog_buffer_;        // cropped frames before the first clog
    std::unique_ptr<render::Renderer> clog_renderer_;
    std::unique_ptr<render::Mp4Sink> clog_movie_;
    std::vector<std::uint64_t> clog_ids_;  // the first clog's arch, marked in the movie
    double clog_time_ = 0, clog_last_frame_t_ = 0;
    bool clog_movie_begun_ = false, clog_movie_done_ = false;
    int clog_snapshots_ = 0;

    const scene::Scene& s_;
    std::string dir_;
    render::RenderOptions ropt_;
    std::unique_ptr<render::PictureQueue> pictures_;
    std::unique_ptr<render::Mp4Sink> movie_;
    std::unique_ptr<render::PngSequenceSink> frames_;
    // movie_, frames_, movie_begun_, frames_begun_, movie_last_t_ and snapshots_ are used by the
    // picture worker's outputs, and by this thread only once the worker has stopped.
    bool movie_begun_ = false, frames_begun_ = false;
    double movie_last_t_ = 0;
    int snapshots_ = 0, dumps_ = 0, contact_files_ = 0;
    std::unique_ptr<render::PvdSeries> vtk_series_;  // vtk/series.pvd, with vtk.enabled
    std::string vtk_walls_file_;                     // the walls .vtp of the walls present now
    std::vector<std::uint8_t> vtk_walls_present_;    // Frame::wall_present when it was written
    void vtk_capture(const physics::World& w, const measure::Sample& smp);
    // The frame of the last step asked for, shared with the picture worker (never changed once
    // made: a new step makes a new one). A step where movie, frames and a snapshot are all due is
    // built once and drawn once (the worker reuses a picture for jobs of the same step).
    std::uint64_t frame_step_ = ~std::uint64_t{0};
    std::shared_ptr<const render::Frame> frame_;
};

}  // namespace granflow::app
