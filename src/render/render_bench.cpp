// render_bench: times the renderer and the MP4 encoder separately on a synthetic frame of ~3000
// grains (a loose hexagonal packing in a tall channel with walls) at 1280x720.
// Usage: render_bench [frames=30] [mode=chain] [x264 preset=medium] [out.mp4=/tmp/render_bench.mp4]
// Prints ms per frame for render() (draw + readback) and for Mp4Sink::frame() (+ end()), and
// writes the first frame as a PNG next to the movie (out.png) for a look.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <random>
#include <string>
#include <vector>

#include "render/dump.hpp"
#include "render/renderer.hpp"
#include "render/sink.hpp"

using namespace granflow::render;

namespace {
Frame synthetic_frame(int target) {
    Frame f;
    const double d = 0.002, r = 0.5 * d;
    const int cols = 40;
    const int rows = (target + cols - 1) / cols;
    const double width = cols * d + 2.0 * d;
    const double height = rows * d * 0.8660254 + 4.0 * d;
    f.domain = {0.0, 0.0, width, height};
    f.walls = {{0.0, 0.0, 0.0, height}, {width, 0.0, width, height}, {0.0, 0.0, width, 0.0}};
    f.has_window = true;
    f.window = {0.2 * width, 0.3 * height, 0.8 * width, 0.5 * height};
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> jitter(-0.02 * d, 0.03 * d), vel(-0.1, 0.1);
    for (int k = 0; k < target; ++k) {
        const int row = k / cols, col = k % cols;
        f.x.push_back(1.5 * d + col * d + (row % 2 ? 0.5 * d : 0.0) + jitter(rng));
        f.y.push_back(r + 0.01 * d + row * d * 0.8660254 + jitter(rng));
        f.radius.push_back(r * (1.0 + 0.01 * jitter(rng) / d));
        f.vx.push_back(vel(rng));
        f.vy.push_back(vel(rng) - 0.2);
    }
    f.contact_pairs = find_contact_pairs(f.x, f.y, f.radius);
    f.contacts.assign(f.x.size(), 0);
    f.mean_sin2.assign(f.x.size(), 0.0);
    for (const auto& p : f.contact_pairs) {
        const double dx = f.x[p[1]] - f.x[p[0]], dy = f.y[p[1]] - f.y[p[0]];
        const double s2 = dy * dy / (dx * dx + dy * dy);
        for (int e : p) {
            ++f.contacts[e];
            f.mean_sin2[e] += s2;
        }
    }
    for (std::size_t i = 0; i < f.x.size(); ++i)
        if (f.contacts[i]) f.mean_sin2[i] /= f.contacts[i];
    f.grain_diameter = d;
    f.channel_width = width;
    f.n_channel = target;
    return f;
}
}  // namespace

int main(int argc, char** argv) {
    try {
        const int frames = argc > 1 ? std::atoi(argv[1]) : 30;
        const ColourMode mode = parse_colour_mode(argc > 2 ? argv[2] : "chain");
        const std::string preset = argc > 3 ? argv[3] : "medium";
        const std::string out = argc > 4 ? argv[4] : "/tmp/render_bench.mp4";
        using clock = std::chrono::steady_clock;
        const int W = 1280, H = 720;

        Frame f = synthetic_frame(3000);
        Renderer renderer(W, H);
        RenderOptions opt;
        opt.mode = mode;
        opt.show_contacts = true;
        opt.show_overlay = true;
        std::vector<Image> images;
        images.push_back(renderer.render(f, opt));  // warm-up: shader JIT, font atlas
        images.clear();
        const auto t0 = clock::now();
        for (int k = 0; k < frames; ++k) {
            f.time = k * 0.01;
            for (double& y : f.y) y -= 1e-5;  // something changes each frame
            images.push_back(renderer.render(f, opt));
        }
        const auto t1 = clock::now();
        const std::string png = out.substr(0, out.rfind('.')) + ".png";
        write_png(png, images.front());
        const auto t_enc = clock::now();
        Mp4Options mopt;
        mopt.preset = preset;
        {
            Mp4Sink sink(out, mopt);
            sink.begin(W, H);
            for (int k = 0; k < frames; ++k)
                sink.frame(images[static_cast<std::size_t>(k)], k * 0.01);
            sink.end();
        }
        const auto t2 = clock::now();
        const double draw_ms = std::chrono::duration<double, std::milli>(t1 - t0).count() / frames;
        const double enc_ms =
            std::chrono::duration<double, std::milli>(t2 - t_enc).count() / frames;
        std::printf("grains %zu, contacts %zu, %dx%d, mode %s, %d frames\n", f.x.size(),
                    f.contact_pairs.size(), W, H, to_string(mode).c_str(), frames);
        std::printf("GL: %s\n", renderer.gl_version().c_str());
        std::printf("render (draw + readback): %.2f ms/frame\n", draw_ms);
        std::printf("mp4 encode (x264 preset %s, crf %d): %.2f ms/frame -> %s\n", preset.c_str(),
                    mopt.crf, enc_ms, out.c_str());
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "render_bench: %s\n", e.what());
        return 1;
    }
}
