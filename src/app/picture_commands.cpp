// `granflow render` and `granflow imgdiff`: the commands that need the renderer (built only with
// it; main.cpp offers them only then).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "app/commands.hpp"
#include "app/outputs.hpp"
#include "render/dump.hpp"
#include "render/image.hpp"
#include "render/renderer.hpp"
#include "scene/reader.hpp"

namespace granflow::app {

namespace fs = std::filesystem;

namespace {
// "x0,y0,x1,y1" in metres.
bool parse_region(const std::string& text, render::Rect& r) {
    double v[4];
    char tail = 0;
    if (std::sscanf(text.c_str(), "%lf,%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &v[3], &tail) != 4) return false;
    for (double x : v)
        if (!std::isfinite(x)) return false;
    r = {v[0], v[1], v[2], v[3]};
    return r.x1 > r.x0 && r.y1 > r.y0;
}
}  // namespace

int cmd_render(const RenderArgs& a) {
    render::RenderOptions o;
    try {
        o.mode = render::parse_colour_mode(a.color);
    } catch (const std::invalid_argument& e) {
        std::cerr << "granflow render: --color " << a.color << ": " << e.what() << "\n";
        return 2;
    }
    if (!a.camera.empty()) {
        render::Rect r{};
        if (!parse_region(a.camera, r)) {
            std::cerr << "granflow render: --camera " << a.camera
                      << ": expected x0,y0,x1,y1 in metres with x1 > x0 and y1 > y0\n";
            return 2;
        }
        o.camera = r;
    }
    if (a.force_options && o.mode != render::ColourMode::force) {
        std::cerr << "granflow render: --force-unit and --force-max set the force bar of --color "
                     "force; --color "
                  << a.color << " has none\n";
        return 2;
    }
    if (a.force_unit == "mg") {
        o.force_unit = render::RenderOptions::ForceUnit::mg;
    } else if (a.force_unit == "N") {
        o.force_unit = render::RenderOptions::ForceUnit::newton;
    } else {
        std::cerr << "granflow render: --force-unit " << a.force_unit << ": expected mg or N\n";
        return 2;
    }
    if (!(a.force_max >= 0) || !std::isfinite(a.force_max)) {
        std::cerr << "granflow render: --force-max " << a.force_max << ": must be >= 0 (0: the largest in view)\n";
        return 2;
    }
    std::array<int, 3> bg{};
    if (!scene::parse_hex_colour(a.background, bg)) {
        std::cerr << "granflow render: --background " << a.background << ": expected #rrggbb\n";
        return 2;
    }
    o.background = {static_cast<std::uint8_t>(bg[0]), static_cast<std::uint8_t>(bg[1]),
                    static_cast<std::uint8_t>(bg[2])};
    if (a.width < 0 || a.width > 8192 || a.height < 0 || a.height > 8192 || (a.width > 0 && a.width < 16) ||
        (a.height > 0 && a.height < 16)) {
        std::cerr << "granflow render: --width/--height must be in [16, 8192] (0: from the camera's aspect)\n";
        return 2;
    }
    {
        // Where the PNG goes is bad input like any option: checked before the dump is read.
        std::error_code ec;
        const fs::path parent = fs::path(a.out).parent_path();
        if (fs::is_directory(a.out, ec)) {
            std::cerr << "granflow render: --out " << a.out << ": is a folder; give the PNG's file name\n";
            return 2;
        }
        if (!parent.empty() && !fs::is_directory(parent, ec)) {
            std::cerr << "granflow render: --out " << a.out << ": folder " << parent.string()
                      << " does not exist\n";
            return 2;
        }
    }
    render::Frame f;
    try {
        f = render::read_dump(a.dump);
    } catch (const std::exception& e) {
        std::cerr << "granflow render: " << e.what() << "\n";
        return 2;
    }
    if (render::mark_ids(f, a.mark) > 0) {
        std::cerr << "granflow render: --mark: grain ids not in " << a.dump << ":";
        for (std::uint64_t id : a.mark)
            if (std::none_of(f.marked.begin(), f.marked.end(),
                             [&](std::int32_t i) { return f.id[static_cast<std::size_t>(i)] == id; }))
                std::cerr << " " << id;
        std::cerr << (f.id.empty() ? " (the dump has no id column)\n" : "\n");
        return 2;
    }
    o.width = a.width;
    o.height = a.height;
    fit_size(view_region(f.domain, o.camera), o.width, o.height);
    o.show_contacts = a.contacts;
    o.show_overlay = a.overlay;
    o.show_legend = !a.no_legend;
    o.show_window = !a.no_window;
    if (o.mode == render::ColourMode::force) {
        if (!f.has_forces) {
            std::cerr << "granflow render: " << a.dump
                      << ": --color force needs the contacts' normal forces (the contact_id and contact_fn "
                         "columns of the dumps granflow writes), and this file has none\n";
            return 2;
        }
        const double mg = f.grain_mass * f.gravity;
        if (o.force_unit == render::RenderOptions::ForceUnit::mg && a.force_max > 0 && !(mg > 0)) {
            std::cerr << "granflow render: " << a.dump
                      << ": --force-max in mg needs the grain's weight (grain_mass and gravity), and this file "
                         "has none; give --force-unit N\n";
            return 2;
        }
        o.force_max = o.force_unit == render::RenderOptions::ForceUnit::mg ? a.force_max * mg : a.force_max;
    }
    try {
        render::Renderer r(o.width, o.height);
        render::write_png(a.out, r.render(f, o));
    } catch (const std::exception& e) {
        std::cerr << "granflow render: " << e.what() << "\n";
        return 1;
    }
    std::cout << "granflow render: " << f.x.size() << " grains at t = " << f.time << " s, " << o.width << "x"
              << o.height << ", " << render::to_string(o.mode) << " -> " << a.out << "\n";
    return 0;
}

int cmd_imgdiff(const ImgdiffArgs& a) {
    if (a.tol < 0 || a.tol > 255 || !(a.max_fraction >= 0 && a.max_fraction <= 1)) {
        std::cerr << "granflow imgdiff: --tol must be in [0, 255] and --max-fraction in [0, 1]\n";
        return 2;
    }
    const int rc = render::imgdiff_main(a.a, a.b, a.tol, a.max_fraction);
    if (rc == 0 && !a.diff.empty())
        std::cout << "no difference image: the images are the same within --tol and --max-fraction\n";
    if (rc == 1 && !a.diff.empty()) {
        try {
            render::write_png(a.diff, render::difference_image(render::read_png(a.a), render::read_png(a.b), a.tol));
            std::cout << "difference image: " << a.diff << "\n";
        } catch (const std::exception& e) {  // sizes differ: there is no per-pixel picture
            std::cerr << "granflow imgdiff: no difference image: " << e.what() << "\n";
        }
    }
    return rc;
}
}  // namespace granflow::app
