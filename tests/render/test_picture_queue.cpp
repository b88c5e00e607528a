// render::PictureQueue, the run's picture worker: jobs run in the order given and each picture
// equals the one the Renderer draws on the calling thread (the reference is drawn here, by a
// Renderer on this thread, not by the queue); a step's Frame is drawn once for all its outputs; the
// queue holds at most `capacity` jobs; a failing output is reported once, names what failed, and
// the jobs after it are not run; a Renderer that cannot start fails the constructor; the worker
// runs at the nice value asked for.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <future>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/picture_queue.hpp"
#include "render/renderer.hpp"
#include "test_util.hpp"

namespace granflow::render {
namespace {

std::shared_ptr<const Frame> frame_at(double t) {
    Frame f = test::sample_frame();
    f.time = t;
    for (double& x : f.x) x += 1e-4 * t;  // each frame different, so a mix-up shows
    return std::make_shared<const Frame>(std::move(f));
}

RenderOptions options() {
    RenderOptions o;
    o.mode = ColourMode::speed;
    o.show_contacts = true;
    o.show_legend = false;  // no font needed
    return o;
}

TEST(PictureQueue, JobsRunInOrderAndDrawWhatTheRendererDraws) {
    constexpr int n = 12;
    std::vector<std::shared_ptr<const Frame>> frames;
    for (int k = 0; k < n; ++k) frames.push_back(frame_at(k));
    std::vector<int> order;
    std::vector<Image> got;
    {
        PictureQueue q(160, 120, 2);
        for (int k = 0; k < n; ++k)
            q.submit(frames[k], options(), static_cast<std::uint64_t>(k),
                     {[&order, &got, k](const Image& img) {
                         order.push_back(k);  // only the worker writes these, one job at a time
                         got.push_back(img);
                     }});
        q.drain();
        EXPECT_EQ(q.draws(), n);
    }
    ASSERT_EQ(order.size(), static_cast<std::size_t>(n));
    Renderer here(160, 120);
    for (int k = 0; k < n; ++k) {
        EXPECT_EQ(order[k], k);
        const Image want = here.render(*frames[k], options());
        EXPECT_EQ(got[k].width, want.width);
        EXPECT_EQ(got[k].height, want.height);
        EXPECT_TRUE(got[k].pixels == want.pixels) << "picture " << k << " differs";
    }
    // The pictures differ from each other (the test could not see a mix-up otherwise).
    EXPECT_FALSE(got[0].pixels == got[n - 1].pixels);
}

TEST(PictureQueue, OneDrawPerKeyForAllItsOutputs) {
    PictureQueue q(96, 64);
    std::vector<std::string> seen;
    auto out = [&seen](std::string name) {
        return [&seen, name](const Image& img) { seen.push_back(name + ":" + std::to_string(img.width)); };
    };
    const auto f = frame_at(0), g = frame_at(1);
    q.submit(f, options(), 7, {out("movie")});
    q.submit(f, options(), 7, {out("frames"), out("snapshot")});
    q.submit(g, options(), 8, {out("movie")});
    q.drain();
    EXPECT_EQ(q.draws(), 2);
    EXPECT_EQ(seen, (std::vector<std::string>{"movie:96", "frames:96", "snapshot:96", "movie:96"}));
}

TEST(PictureQueue, HoldsAtMostCapacityJobs) {
    constexpr std::size_t capacity = 2;
    PictureQueue q(32, 32, capacity);
    std::promise<void> release;
    std::shared_future<void> released = release.get_future().share();
    std::promise<void> first_running;
    q.submit(frame_at(0), options(), 0, {[&](const Image&) {
                 first_running.set_value();
                 released.wait();
             }});
    first_running.get_future().wait();  // job 0 is on the worker, the queue is empty
    for (std::size_t k = 1; k <= capacity; ++k)
        q.submit(frame_at(static_cast<double>(k)), options(), k, {[](const Image&) {}});
    std::atomic<bool> returned{false};
    auto extra = std::async(std::launch::async, [&] {
        q.submit(frame_at(9), options(), 9, {[](const Image&) {}});
        returned = true;
    });
    // The queue is full: this submit must wait for the worker. (If the queue wrongly took it, it
    // returns at once; 300 ms is far beyond the time a return takes.)
    EXPECT_EQ(extra.wait_for(std::chrono::milliseconds(300)), std::future_status::timeout);
    EXPECT_FALSE(returned);
    release.set_value();
    extra.get();
    q.drain();
    EXPECT_EQ(q.draws(), static_cast<long>(capacity) + 2);
}

TEST(PictureQueue, AFailureIsReportedOnceAndLaterJobsAreNotRun) {
    PictureQueue q(32, 32);
    std::vector<int> ran;
    q.submit(frame_at(0), options(), 0, {[&](const Image&) { ran.push_back(0); }});
    q.submit(frame_at(1), options(), 1, {[&](const Image&) {
                 ran.push_back(1);
                 throw std::runtime_error("write_png /x/snapshot_t1.png: libpng: disk full");
             }});
    q.submit(frame_at(2), options(), 2, {[&](const Image&) { ran.push_back(2); }});
    try {
        q.drain();
        ADD_FAILURE() << "drain() did not report the failure";
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "write_png /x/snapshot_t1.png: libpng: disk full");
    }
    EXPECT_EQ(ran, (std::vector<int>{0, 1}));
    // Reported once: the producer has failed already; later calls neither throw again nor run.
    EXPECT_NO_THROW(q.submit(frame_at(3), options(), 3, {[&](const Image&) { ran.push_back(3); }}));
    EXPECT_NO_THROW(q.stop());
    EXPECT_EQ(ran, (std::vector<int>{0, 1}));
    EXPECT_THROW(q.submit(frame_at(4), options(), 4, {}), std::logic_error);  // after stop()
}

TEST(PictureQueue, ABadFrameFailsLikeTheRenderer) {
    PictureQueue q(32, 32);
    auto bad = std::make_shared<Frame>(test::sample_frame());
    bad->y.pop_back();  // inconsistent per-grain arrays
    q.submit(bad, options(), 0, {[](const Image&) { ADD_FAILURE() << "output called"; }});
    EXPECT_THROW(q.stop(), std::invalid_argument);
}

TEST(PictureQueue, ARendererThatCannotStartFailsTheConstructor) {
    // As RenderErrors.NoCoreContextIsAClearError: in a child process, with the GL version capped.
    GTEST_FLAG_SET(death_test_style, "threadsafe");
    EXPECT_EXIT(
        {
            setenv("MESA_GL_VERSION_OVERRIDE", "3.0", 1);
            try {
                PictureQueue q(8, 8);
            } catch (const std::runtime_error& e) {
                std::fprintf(stderr, "%s\n", e.what());
                std::exit(3);
            }
            std::exit(0);
        },
        ::testing::ExitedWithCode(3), "could not create an OpenGL 3.3 core-profile context");
}

TEST(PictureQueue, TheWorkerRunsNiceIncrementLevelsLower) {
    const int own = getpriority(PRIO_PROCESS, 0);  // this thread's (Linux: per thread)
    for (int inc : {0, 7, 40}) {
        int seen = -100;
        PictureQueue q(16, 16, 1, inc);
        q.submit(frame_at(0), options(), 0, {[&seen](const Image&) { seen = getpriority(PRIO_PROCESS, 0); }});
        q.stop();
        EXPECT_EQ(seen, std::min(19, own + inc)) << "increment " << inc;
    }
    EXPECT_EQ(getpriority(PRIO_PROCESS, 0), own);  // this thread's own priority unchanged
    EXPECT_THROW(PictureQueue(16, 16, 1, -1), std::invalid_argument);
}

}  // namespace
}  // namespace granflow::render
