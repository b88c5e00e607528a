// The camera rule documented in camera.hpp.
#include "render/camera.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace granflow::render {

namespace {
bool valid(const Rect& r) {
    return std::isfinite(r.x0) && std::isfinite(r.x1) && std::isfinite(r.y0) &&
           std::isfinite(r.y1) && r.x1 > r.x0 && r.y1 > r.y0;
}

Rect bounding_box(const Frame& f) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    Rect b{inf, inf, -inf, -inf};
    auto grow = [&](double x0, double y0, double x1, double y1) {
        b.x0 = std::min(b.x0, x0);
        b.y0 = std::min(b.y0, y0);
        b.x1 = std::max(b.x1, x1);
        b.y1 = std::max(b.y1, y1);
    };
    for (std::size_t i = 0; i < f.x.size(); ++i) {
        const double r = i < f.radius.size() ? f.radius[i] : 0.0;
        grow(f.x[i] - r, f.y[i] - r, f.x[i] + r, f.y[i] + r);
    }
    for (std::size_t k = 0; k < f.walls.size(); ++k) {
        const Segment& s = f.walls[k];
        const double r = f.wall_r(k);
        grow(std::min(s.x0, s.x1) - r, std::min(s.y0, s.y1) - r, std::max(s.x0, s.x1) + r,
             std::max(s.y0, s.y1) + r);
    }
    if (!(b.x1 >= b.x0)) return {-1.0, -1.0, 1.0, 1.0};
    // A single point or a line: give it some extent.
    const double pad = std::max({b.x1 - b.x0, b.y1 - b.y0, 1e-3}) * 0.5;
    if (b.x1 - b.x0 < 1e-12) {
        b.x0 -= pad;
        b.x1 += pad;
    }
    if (b.y1 - b.y0 < 1e-12) {
        b.y0 -= pad;
        b.y1 += pad;
    }
    return b;
}
}  // namespace

Camera make_camera(const Frame& frame, const std::optional<Rect>& region, int width, int height) {
    if (width <= 0 || height <= 0) throw std::invalid_argument("camera: image size must be > 0");
    Rect r;
    if (region) {
        if (!valid(*region))
            throw std::invalid_argument("camera: region must have x0 < x1 and y0 < y1");
        r = *region;
    } else {
        r = valid(frame.domain) ? frame.domain : bounding_box(frame);
        const double m = kDomainMargin * std::max(r.x1 - r.x0, r.y1 - r.y0);
        r = {r.x0 - m, r.y0 - m, r.x1 + m, r.y1 + m};
    }
    Camera c;
    c.width = width;
    c.height = height;
    c.scale = std::min(width / (r.x1 - r.x0), height / (r.y1 - r.y0));
    const double cx = 0.5 * (r.x0 + r.x1), cy = 0.5 * (r.y0 + r.y1);
    c.view_x0 = cx - 0.5 * width / c.scale;
    c.view_y1 = cy + 0.5 * height / c.scale;
    return c;
}

}  // namespace granflow::render
