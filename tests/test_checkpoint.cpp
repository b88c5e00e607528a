// Checkpoints: a run interrupted at step K and continued from the checkpoint ends in the same bits
// as the run that never stopped.
#include <gtest/gtest.h>

#include <sstream>

#include "helpers.hpp"
#include "physics/checkpoint.hpp"

using namespace granflow;

namespace {
scene::Scene busy_scene() {
    // Inflow, sink, friction, polydispersity and a partial fill: every piece of state is in play.
    return scene::parse_scene(test::paper_text("dt = { reduced = 2e-4 }\nuntil = 1\n"), "ckpt.toml",
                              {"inflow.rate=4000", "inflow.speed=0.4", "fill.kind=random", "fill.count=300",
                               "grains.polydispersity=0.15", "run.seed=9"});
}
void advance(physics::World& w, physics::Sources& src, long steps) {
    for (long k = 0; k < steps; ++k) {
        w.step();
        src.after_step(w);
    }
}
}  // namespace

TEST(Checkpoint, ResumeIsBitIdentical) {
    const auto s = busy_scene();
    const auto cfg = physics::configure(s);
    const long K = 9000, N = 24000;  // 0.1 s: the first grains fall out of the opening after ~0.05 s

    physics::World a(cfg);
    physics::Sources sa(s, a);
    a.compute_forces();
    advance(a, sa, K);
    std::stringstream ck;
    physics::Checkpoint::save(ck, a, sa);
    advance(a, sa, N - K);

    physics::World b(cfg);
    physics::Sources sb(s, b);
    physics::Checkpoint::load(ck, b, sb);
    advance(b, sb, N - K);

    ASSERT_GT(sa.exits().size(), 0u);  // grains left through the opening in the resumed part
    EXPECT_EQ(a.steps, b.steps);
    EXPECT_EQ(a.time, b.time);
    EXPECT_EQ(a.grains.id, b.grains.id);
    EXPECT_EQ(a.grains.x, b.grains.x);
    EXPECT_EQ(a.grains.y, b.grains.y);
    EXPECT_EQ(a.grains.vx, b.grains.vx);
    EXPECT_EQ(a.grains.w, b.grains.w);
    EXPECT_EQ(sa.inserted(), sb.inserted());
    EXPECT_EQ(sa.dropped(), sb.dropped());
    ASSERT_EQ(sa.exits().size(), sb.exits().size());
    for (std::size_t i = 0; i < sa.exits().size(); ++i) EXPECT_EQ(sa.exits()[i].t_exit, sb.exits()[i].t_exit);
}

TEST(Checkpoint, DamagedStreamIsAClearError) {
    const auto s = busy_scene();
    const auto cfg = physics::configure(s);
    physics::World a(cfg);
    physics::Sources sa(s, a);
    std::stringstream ck;
    physics::Checkpoint::save(ck, a, sa);
    const std::string full = ck.str();
    for (std::size_t cut : {std::size_t{0}, std::size_t{5}, full.size() / 2, full.size() - 1}) {
        std::stringstream part(full.substr(0, cut));
        physics::World b(cfg);
        physics::Sources sb(s, b);
        EXPECT_THROW(physics::Checkpoint::load(part, b, sb), std::runtime_error) << "cut at " << cut;
    }
}
