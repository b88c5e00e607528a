// Frame sinks (see sink.hpp): PNG sequences through write_png, MP4 through libavformat and
// libavcodec (libx264), following the send_frame/receive_packet encoding API of
// FFmpeg >= 4 (doc/examples/encode_video.c and mux.c in the FFmpeg sources describe the calls).
#include "render/sink.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
}

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "render/util.hpp"

namespace granflow::render {

// ---------------------------------------------------------------- PngSequenceSink

PngSequenceSink::PngSequenceSink(std::string dir, std::string stem)
    : dir_(std::move(dir)), stem_(std::move(stem)) {}

std::string PngSequenceSink::path_of(long index) const {
    char num[32];
    std::snprintf(num, sizeof num, "_%06ld.png", index);
    return (std::filesystem::path(dir_) / (stem_ + num)).string();
}

void PngSequenceSink::begin(int width, int height) {
    if (width <= 0 || height <= 0)
        throw std::invalid_argument("PngSequenceSink: frame size must be positive");
    std::error_code ec;
    std::filesystem::create_directories(dir_, ec);
    if (ec)
        throw std::runtime_error("PngSequenceSink: cannot create " + dir_ + ": " + ec.message());
    width_ = width;
    height_ = height;
    count_ = 0;
}

void PngSequenceSink::frame(const Image& image, double /*t*/) {
    frame_numbered(image, count_);
}

void PngSequenceSink::frame_numbered(const Image& image, long index) {
    if (image.width != width_ || image.height != height_)
        throw std::invalid_argument("PngSequenceSink " + dir_ + ": frame is " +
                                    std::to_string(image.width) + "x" +
                                    std::to_string(image.height) + ", begin() said " +
                                    std::to_string(width_) + "x" + std::to_string(height_));
    write_png(path_of(index), image);
    ++count_;
}

void PngSequenceSink::end() {}

// ---------------------------------------------------------------- Mp4Sink

namespace {
std::string av_error(int code) {
    char buf[AV_ERROR_MAX_STRING_SIZE] = {};
    av_strerror(code, buf, sizeof buf);
    return buf;
}
// RGB (8 bits a channel) to YUV 4:2:0 with ITU-R BT.601's matrix and limited (studio) range, as
// the stream is tagged (SMPTE 170M, MPEG range): Y' = 16 + (65.481 R + 128.553 G + 24.966 B) / 255,
// Cb = 128 + (-37.797 R - 74.203 G + 112 B) / 255, Cr = 128 + (112 R - 93.786 G - 18.214 B) / 255
// for R, G, B in [0, 255] (ITU-R BT.601-7, item 2.5; the same equations in Keith Jack, "Video
// Demystified", ch. 3), in 8.8 fixed point: the coefficients times 256/255, rounded (66 129 25,
// -38 -74 112, 112 -94 -18; each chroma row sums to 0, so grey has Cb = Cr = 128). Each 2 x 2
// block's chroma is that of its mean colour (the sum of four pixels, so a 10-bit shift), sited at
// the block's centre (tagged AVCHROMA_LOC_CENTER). An image one column or row short of the even
// output size repeats its last column or row.
void rgb_to_yuv420(const Image& im, int out_w, int out_h, AVFrame* yuv) {
    const std::size_t row = static_cast<std::size_t>(im.width) * 3;
    const std::uint8_t* px = im.pixels.data();
    auto at = [&](int x, int y) {
        return px + row * static_cast<std::size_t>(std::min(y, im.height - 1)) +
               3 * static_cast<std::size_t>(std::min(x, im.width - 1));
    };
    auto luma = [](const std::uint8_t* p) {
        return static_cast<std::uint8_t>(((66 * p[0] + 129 * p[1] + 25 * p[2] + 128) >> 8) + 16);
    };
    for (int y = 0; y < out_h; y += 2) {
        std::uint8_t* y0 = yuv->data[0] + static_cast<std::ptrdiff_t>(y) * yuv->linesize[0];
        std::uint8_t* y1 = y0 + yuv->linesize[0];
        std::uint8_t* cb = yuv->data[1] + static_cast<std::ptrdiff_t>(y / 2) * yuv->linesize[1];
        std::uint8_t* cr = yuv->data[2] + static_cast<std::ptrdiff_t>(y / 2) * yuv->linesize[2];
        const std::uint8_t* r0 = at(0, y);
        const std::uint8_t* r1 = at(0, y + 1);
        const int full = std::min(out_w, im.width);  // columns present in the image
        for (int x = 0; x < full; ++x) {
            y0[x] = luma(r0 + 3 * x);
            y1[x] = luma(r1 + 3 * x);
        }
        for (int x = full; x < out_w; ++x) {
            y0[x] = luma(at(x, y));
            y1[x] = luma(at(x, y + 1));
        }
        for (int x = 0; x < out_w; x += 2) {
            const int xa = 3 * x, xb = 3 * std::min(x + 1, im.width - 1);
            const std::uint8_t *a = r0 + xa, *b = r0 + xb, *c = r1 + xa, *d = r1 + xb;
            const int R = a[0] + b[0] + c[0] + d[0];
            const int G = a[1] + b[1] + c[1] + d[1];
            const int B = a[2] + b[2] + c[2] + d[2];
            // + 128 * 1024 for the offset and + 512 to round, before the shift (never negative).
            cb[x / 2] = static_cast<std::uint8_t>((-38 * R - 74 * G + 112 * B + 131584) >> 10);
            cr[x / 2] = static_cast<std::uint8_t>((112 * R - 94 * G - 18 * B + 131584) >> 10);
        }
    }
}
}  // namespace

struct Mp4Sink::Impl {
    std::string path, part;
    Mp4Options opt;
    AVFormatContext* fmt = nullptr;
    AVCodecContext* enc = nullptr;
    AVStream* stream = nullptr;
    AVFrame* yuv = nullptr;
    AVPacket* pkt = nullptr;
    int in_w = 0, in_h = 0, out_w = 0, out_h = 0;
    std::int64_t next_pts = 0;
    bool open = false;  // header written, trailer not yet

    [[noreturn]] void fail(const std::string& what, int code) const {
        throw std::runtime_error("Mp4Sink " + path + ": " + what +
                                 (code ? ": " + av_error(code) : std::string()));
    }

    void release() {
        if (fmt && fmt->pb) avio_closep(&fmt->pb);
        if (fmt) avformat_free_context(fmt);
        fmt = nullptr;
        stream = nullptr;
        avcodec_free_context(&enc);
        av_frame_free(&yuv);
        av_packet_free(&pkt);
        open = false;
    }

    // Sends one frame (nullptr flushes) and writes every packet the encoder has ready.
    void encode(const AVFrame* f) {
        int rc = avcodec_send_frame(enc, f);
        if (rc < 0) fail("avcodec_send_frame", rc);
        for (;;) {
            rc = avcodec_receive_packet(enc, pkt);
            if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return;
            if (rc < 0) fail("avcodec_receive_packet", rc);
            if (pkt->duration == 0) pkt->duration = 1;  // one frame, in the encoder's time base
            av_packet_rescale_ts(pkt, enc->time_base, stream->time_base);
            pkt->stream_index = stream->index;
            rc = av_interleaved_write_frame(fmt, pkt);  // takes ownership of pkt's data
            if (rc < 0) fail("av_interleaved_write_frame", rc);
        }
    }

    void finish() {
        if (!open) return;
        open = false;
        try {
            encode(nullptr);
            const int rc = av_write_trailer(fmt);
            if (rc < 0) fail("av_write_trailer", rc);
            const int rc2 = avio_closep(&fmt->pb);
            if (rc2 < 0) fail("closing the file", rc2);
        } catch (...) {
            release();
            throw;
        }
        release();
        rename_part(part, path);
    }
};

Mp4Sink::Mp4Sink(std::string path, Mp4Options options) : impl_(std::make_unique<Impl>()) {
    impl_->path = std::move(path);
    impl_->part = impl_->path + ".part";
    impl_->opt = std::move(options);
    if (!(impl_->opt.fps > 0.0) || impl_->opt.fps > 1000.0)
        throw std::invalid_argument("Mp4Sink " + impl_->path + ": fps must be in (0, 1000]");
    if (impl_->opt.crf < 0 || impl_->opt.crf > 51)
        throw std::invalid_argument("Mp4Sink " + impl_->path + ": crf must be in 0..51");
}

Mp4Sink::~Mp4Sink() {
    try {
        impl_->finish();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());  // a destructor must not throw
    }
    impl_->release();
}

void Mp4Sink::begin(int width, int height) {
    Impl& m = *impl_;
    if (m.open || m.fmt) throw std::logic_error("Mp4Sink " + m.path + ": begin() called twice");
    if (width <= 0 || height <= 0)
        throw std::invalid_argument("Mp4Sink " + m.path + ": frame size must be positive");
    m.in_w = width;
    m.in_h = height;
    m.out_w = width + (width & 1);
    m.out_h = height + (height & 1);
    m.next_pts = 0;
    // libx264 and the muxer log statistics at INFO level; keep stderr for warnings and errors
    // unless the caller chose a level already.
    if (av_log_get_level() == AV_LOG_INFO) av_log_set_level(AV_LOG_WARNING);
    try {
        const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
        if (!codec)
            m.fail("the libx264 encoder is not in this libavcodec (Debian's libavcodec59 has it)",
                   0);
        int rc = avformat_alloc_output_context2(&m.fmt, nullptr, "mp4", m.part.c_str());
        if (rc < 0 || !m.fmt) m.fail("avformat_alloc_output_context2", rc);
        m.stream = avformat_new_stream(m.fmt, nullptr);
        if (!m.stream) m.fail("avformat_new_stream", 0);
        m.enc = avcodec_alloc_context3(codec);
        if (!m.enc) m.fail("avcodec_alloc_context3", 0);
        const AVRational rate = av_d2q(m.opt.fps, 100000);
        m.enc->width = m.out_w;
        m.enc->height = m.out_h;
        m.enc->pix_fmt = AV_PIX_FMT_YUV420P;
        m.enc->framerate = rate;
        m.enc->time_base = av_inv_q(rate);
        m.enc->colorspace = AVCOL_SPC_SMPTE170M;  // rgb_to_yuv420's matrix, range and siting
        m.enc->color_range = AVCOL_RANGE_MPEG;
        m.enc->chroma_sample_location = AVCHROMA_LOC_CENTER;
        if (m.fmt->oformat->flags & AVFMT_GLOBALHEADER) m.enc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
        if ((rc = av_opt_set(m.enc->priv_data, "preset", m.opt.preset.c_str(), 0)) < 0)
            m.fail("x264 preset \"" + m.opt.preset + "\"", rc);
        if ((rc = av_opt_set(m.enc->priv_data, "crf", std::to_string(m.opt.crf).c_str(), 0)) < 0)
            m.fail("x264 crf", rc);
        if ((rc = avcodec_open2(m.enc, codec, nullptr)) < 0) m.fail("avcodec_open2", rc);
        if ((rc = avcodec_parameters_from_context(m.stream->codecpar, m.enc)) < 0)
            m.fail("avcodec_parameters_from_context", rc);
        m.stream->time_base = m.enc->time_base;
        m.stream->avg_frame_rate = rate;
        if ((rc = avio_open(&m.fmt->pb, m.part.c_str(), AVIO_FLAG_WRITE)) < 0)
            m.fail("cannot open " + m.part + " for writing", rc);
        if ((rc = avformat_write_header(m.fmt, nullptr)) < 0) m.fail("avformat_write_header", rc);
        m.open = true;
        m.yuv = av_frame_alloc();
        m.pkt = av_packet_alloc();
        if (!m.yuv || !m.pkt) m.fail("out of memory", 0);
        m.yuv->format = AV_PIX_FMT_YUV420P;
        m.yuv->width = m.out_w;
        m.yuv->height = m.out_h;
        if ((rc = av_frame_get_buffer(m.yuv, 0)) < 0) m.fail("av_frame_get_buffer", rc);
    } catch (...) {
        m.release();
        std::error_code ec;
        std::filesystem::remove(m.part, ec);
        throw;
    }
}

void Mp4Sink::frame(const Image& image, double /*t*/) {
    Impl& m = *impl_;
    if (!m.open) throw std::logic_error("Mp4Sink " + m.path + ": frame() outside begin()/end()");
    if (image.width != m.in_w || image.height != m.in_h)
        throw std::invalid_argument("Mp4Sink " + m.path + ": frame is " +
                                    std::to_string(image.width) + "x" +
                                    std::to_string(image.height) + ", begin() said " +
                                    std::to_string(m.in_w) + "x" + std::to_string(m.in_h));
    const int rc = av_frame_make_writable(m.yuv);
    if (rc < 0) m.fail("av_frame_make_writable", rc);
    rgb_to_yuv420(image, m.out_w, m.out_h, m.yuv);
    m.yuv->pts = m.next_pts++;
    m.encode(m.yuv);
}

void Mp4Sink::end() {
    impl_->finish();
}

int Mp4Sink::video_width() const {
    return impl_->out_w;
}
int Mp4Sink::video_height() const {
    return impl_->out_h;
}
int Mp4Sink::frames_written() const {
    return static_cast<int>(impl_->next_pts);
}

}  // namespace granflow::render
