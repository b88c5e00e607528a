// Where rendered frames go: one interface, two implementations (numbered PNGs, an H.264 MP4).
// Protocol: begin(w, h) once, then frame() for each image (all w x h), then end() once.
// Files are written under "<path>.part" and renamed onto their final name only when complete.
// Errors are std::runtime_error with the path and the libav/libpng error text.
#pragma once
#include <memory>
#include <string>

#include "render/image.hpp"

namespace granflow::render {

class FrameSink {
  public:
    virtual ~FrameSink() = default;
    virtual void begin(int width, int height) = 0;
    // t is the simulation time of the frame (s); sinks may record it but timing in a movie
    // comes from the frame rate, one frame per call.
    virtual void frame(const Image& image, double t) = 0;
    virtual void end() = 0;
};

// Writes <dir>/<stem>_000000.png, <stem>_000001.png, ... (creates dir if needed).
class PngSequenceSink : public FrameSink {
  public:
    explicit PngSequenceSink(std::string dir, std::string stem = "frame");
    void begin(int width, int height) override;
    void frame(const Image& image, double t) override;  // numbered by the calls so far
    // The same, numbered `index` (a run numbers its frames by their time, k of t = k interval, so
    // that a resumed run's frames continue the interrupted run's numbers).
    void frame_numbered(const Image& image, long index);
    void end() override;
    int frames_written() const { return count_; }
    std::string path_of(long index) const;  // the file name frame `index` gets

  private:
    std::string dir_, stem_;
    int width_ = 0, height_ = 0, count_ = 0;
};

struct Mp4Options {
    double fps = 30.0;              // frames per second of the movie (> 0)
    int crf = 20;                   // x264 constant rate factor, 0 (lossless) .. 51 (worst)
    std::string preset = "medium";  // x264 preset: ultrafast .. veryslow
};

// H.264 (encoder "libx264", yuv420p, BT.601 limited range, chroma of 2 x 2 means) in an MP4
// container (libavformat). yuv420p needs even sizes: an odd width or height is padded by one
// column or row repeating the last one, so a w x h image gives a movie of (w + w%2) x (h + h%2).
// end() flushes the encoder, writes the trailer and renames the .part file; if end() was not
// called (an exception unwinding a run), the destructor does the same, so the movie stays
// playable up to the last frame given.
class Mp4Sink : public FrameSink {
  public:
    explicit Mp4Sink(std::string path, Mp4Options options = {});
    ~Mp4Sink() override;
    Mp4Sink(const Mp4Sink&) = delete;
    Mp4Sink& operator=(const Mp4Sink&) = delete;

    void begin(int width, int height) override;
    void frame(const Image& image, double t) override;
    void end() override;

    int video_width() const;  // the encoded size (even), valid after begin()
    int video_height() const;
    int frames_written() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace granflow::render
