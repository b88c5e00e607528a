// Checkpoints: a run interrupted at step K and continued from the checkpoint ends in the same bits
// as the run that never stopped; a damaged, truncated or other-version checkpoint is refused whole
// before anything is changed or written.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "physics/config.hpp"
#include "helpers.hpp"
#include "measure/run.hpp"
#include "physics/checkpoint.hpp"

using namespace granflow;
namespace fs = std::filesystem;

namespace {
scene::Scene busy_scene(std::vector<std::string> extra = {}) {
    // Inflow, sink, friction, polydispersity and a partial fill: every piece of state is in play.
    std::vector<std::string> sets = {"inflow.rate=4000",           "inflow.speed=0.4",
                                     "fill.kind=random",           "fill.count=300",
                                     "grains.polydispersity=0.15", "run.seed=9"};
    sets.insert(sets.end(), extra.begin(), extra.end());
    return scene::parse_scene(test::paper_text("dt = { reduced = 2e-4 }\nuntil = 1\n"), "ckpt.toml",
                              sets);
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

namespace {
// Loads bytes into b and sb; returns the error's message, or "" when the load succeeded.
std::string load_error(const std::string& bytes, physics::World& b, physics::Sources& sb) {
    std::stringstream in(bytes);
    try {
        physics::Checkpoint::load(in, b, sb);
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "";
}
bool has(const std::string& text, const std::string& part) {
    return text.find(part) != std::string::npos;
}
}  // namespace

// Every kind of damage is found by the load, with a clear message, before anything of the world
// is changed: a flipped bit anywhere (header, every array, the trailer), a truncation at any
// length, bytes after the end, another format version. The same world then loads the good
// checkpoint and continues bit-identically.
// A format 2 checkpoint (before the tangential spring's history) still loads and resumes with the
// same bits: format 3 of a viscous-law state is format 2's payload followed by two empty history
// arrays (two zero counts, 16 bytes), so format 2's record is made from it by hand here (magic,
// length, payload without those 16 bytes, CRC-32), as the build before format 3 wrote it.
TEST(Checkpoint, FormatTwoStillLoads) {
    const auto s = busy_scene();
    const auto cfg = physics::configure(s);
    physics::World a(cfg);
    physics::Sources sa(s, a);
    a.compute_forces();
    advance(a, sa, 2000);
    std::stringstream ck;
    physics::Checkpoint::save(ck, a, sa);
    const std::string v3 = ck.str();
    ASSERT_EQ(v3.substr(0, 8), "GFPHYS03");
    const std::string tail = v3.substr(v3.size() - 4 - 16, 16);
    ASSERT_EQ(tail, std::string(16, '\0'));  // the empty history of the viscous law
    std::string v2 = "GFPHYS02" + std::string(8, '\0') + v3.substr(16, v3.size() - 16 - 4 - 16);
    const std::uint64_t length = v2.size() + 4;
    std::memcpy(v2.data() + 8, &length, 8);
    const std::uint32_t crc = physics::crc32(v2);
    v2.append(reinterpret_cast<const char*>(&crc), 4);
    advance(a, sa, 2000);
    physics::World b(cfg);
    physics::Sources sb(s, b);
    physics::Checkpoint::load(v2, b, sb);
    advance(b, sb, 2000);
    EXPECT_EQ(a.grains.x, b.grains.x);
    EXPECT_EQ(a.grains.w, b.grains.w);
    EXPECT_EQ(a.steps, b.steps);
}

TEST(Checkpoint, AnyDamageIsFoundBeforeTheStateIsTouched) {
    const auto s = busy_scene();
    const auto cfg = physics::configure(s);
    physics::World a(cfg);
    physics::Sources sa(s, a);
    a.compute_forces();
    advance(a, sa, 3000);
    std::stringstream ck;
    physics::Checkpoint::save(ck, a, sa);
    const std::string full = ck.str();
    ASSERT_GT(full.size(), 10000u);

    physics::World b(cfg);
    physics::Sources sb(s, b);
    const auto fresh_ids = b.grains.id;
    auto untouched = [&] {
        return b.steps == 0 && b.time == 0 && b.grains.id == fresh_ids && sb.inserted() == 0;
    };

    // One flipped bit at every byte of the first and last 64 and at 400 places in between.
    std::vector<std::size_t> at;
    for (std::size_t i = 0; i < 64; ++i) at.push_back(i);
    for (std::size_t k = 0; k < 400; ++k) at.push_back(64 + k * (full.size() - 128) / 400);
    for (std::size_t i = full.size() - 64; i < full.size(); ++i) at.push_back(i);
    for (std::size_t i : at) {
        std::string bad = full;
        bad[i] = static_cast<char>(bad[i] ^ (1 << (i % 8)));
        const std::string e = load_error(bad, b, sb);
        ASSERT_FALSE(e.empty()) << "a flipped bit at byte " << i << " of " << full.size()
                                << " was not noticed";
        if (i >= 8) {
            EXPECT_TRUE(has(e, "damaged or truncated")) << "byte " << i << ": " << e;
        }
        ASSERT_TRUE(untouched()) << "byte " << i << ": the failed load changed the world";
    }
    // Truncated at several lengths, from nothing to one byte short.
    for (std::size_t n :
         {std::size_t{0}, std::size_t{1}, std::size_t{7}, std::size_t{8}, std::size_t{15},
          std::size_t{16}, std::size_t{20}, std::size_t{1000}, full.size() / 3, full.size() / 2,
          full.size() - 5, full.size() - 4, full.size() - 1}) {
        const std::string e = load_error(full.substr(0, n), b, sb);
        EXPECT_TRUE(has(e, "damaged or truncated")) << "cut at " << n << ": '" << e << "'";
        ASSERT_TRUE(untouched()) << "cut at " << n;
    }
    // Bytes after the end: one, a hundred, a second copy.
    for (const std::string& tail : {std::string(1, '\0'), std::string(100, '\x7f'), full}) {
        const std::string e = load_error(full + tail, b, sb);
        EXPECT_TRUE(has(e, "damaged or truncated"))
            << tail.size() << " trailing bytes: '" << e << "'";
        ASSERT_TRUE(untouched());
    }
    // Another version of the format (the version digits close the 8-byte magic).
    // (02 is read too, as a state without a spring's history; the flip of the magic then shows
    // as damage, since the CRC covers it: Checkpoint.FormatTwoStillLoads reads a real one.)
    for (const char* version : {"01", "04", "99"}) {
        std::string other = full;
        other.replace(6, 2, version);
        const std::string e = load_error(other, b, sb);
        EXPECT_TRUE(has(e, "another version")) << version << ": '" << e << "'";
        ASSERT_TRUE(untouched());
    }
    EXPECT_TRUE(
        has(load_error("GFRUN002" + full.substr(8), b, sb), "not a granflow physics checkpoint"));

    // The good one, into the same world, still continues bit-identically.
    ASSERT_EQ(load_error(full, b, sb), "");
    advance(a, sa, 2000);
    advance(b, sb, 2000);
    EXPECT_EQ(a.steps, b.steps);
    EXPECT_EQ(a.grains.id, b.grains.id);
    EXPECT_EQ(a.grains.x, b.grains.x);
    EXPECT_EQ(a.grains.vy, b.grains.vy);
    EXPECT_EQ(a.grains.w, b.grains.w);
    EXPECT_EQ(sa.inserted(), sb.inserted());
}

namespace {
std::string fresh_dir(const std::string& name) {
    return test::fresh_dir("ckpt_" + name);
}
using test::slurp;
void spit(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary) << bytes;
}
}  // namespace

// The run checkpoint (DIR/checkpoint.bin: the scene, the rows, then the physics record) is
// verified whole: damage in the embedded scene text, in the grain arrays or at the end, a
// truncation or trailing bytes are all "damaged or truncated checkpoint" when its scene is read,
// and a resume from it throws before it makes any file.
TEST(Checkpoint, ARunCheckpointIsVerifiedWholeBeforeAResumeWritesAnything) {
    const auto s = busy_scene({"time.until=0.03", "checkpoint.interval=0.02"});
    const std::string dir = fresh_dir("run"), bad = dir + "/bad.bin";
    {
        measure::RunOptions opt;
        opt.out_dir = dir;
        opt.scene_text = test::paper_text("dt = { reduced = 2e-4 }\nuntil = 1\n");
        measure::run_scene(s, opt);
    }
    const std::string full = slurp(dir + "/checkpoint.bin");
    ASSERT_GT(full.size(), 20000u);
    std::vector<std::pair<std::string, std::string>> cases;
    for (std::size_t at :
         {std::size_t{40}, std::size_t{100}, full.size() / 4, full.size() / 2, full.size() - 8}) {
        std::string b = full;
        b.replace(at, 8, std::string(8, '\x7f'));
        cases.emplace_back("8 bytes at " + std::to_string(at), b);
    }
    for (std::size_t n : {std::size_t{12}, std::size_t{100}, full.size() / 2, full.size() - 1})
        cases.emplace_back("cut at " + std::to_string(n), full.substr(0, n));
    cases.emplace_back("trailing bytes", full + "garbage");
    for (const auto& [name, bytes] : cases) {
        spit(bad, bytes);
        try {
            measure::read_checkpoint(bad);
            ADD_FAILURE() << name << ": the scene was read";
        } catch (const std::runtime_error& e) {
            EXPECT_EQ(std::string(e.what()).rfind(bad + ": damaged or truncated checkpoint (", 0),
                      0u)
                << name << ": " << e.what();
        }
        const std::string out = fresh_dir("resume");
        measure::RunOptions opt;
        opt.out_dir = out;
        opt.resume = bad;
        EXPECT_THROW(measure::run_scene(s, opt), std::runtime_error) << name;
        EXPECT_TRUE(fs::is_empty(out))
            << name << ": the failed resume wrote " << fs::directory_iterator(out)->path();
        fs::remove_all(out);
    }
    // The good one still resumes.
    measure::RunOptions opt;
    opt.out_dir = fresh_dir("resume");
    opt.resume = dir + "/checkpoint.bin";
    EXPECT_NO_THROW(measure::run_scene(s, opt));
    EXPECT_EQ(slurp(opt.out_dir + "/state.csv"), slurp(dir + "/state.csv"));
    fs::remove_all(opt.out_dir);
    fs::remove_all(dir);
}

// What the command line checks before it makes the output folder: the checkpoint's time and step
// (for --until), and the whole state loading into the scene rebuilt from it (the Run).
TEST(Checkpoint, TheResumeChecksSeeTheCheckpointsTimeAndState) {
    const auto s = busy_scene({"time.until=0.03", "checkpoint.interval=0.02"});
    const std::string dir = fresh_dir("info"), ck = dir + "/checkpoint.bin";
    measure::RunOptions opt;
    opt.out_dir = dir;
    opt.scene_text = "(text)";
    opt.overrides = {"a=1", "b=2"};
    measure::run_scene(s, opt);
    // Every run ends with a checkpoint: this one is at the end, 0.03 s (the periodic one at
    // 0.02 s was replaced).
    const auto cs = measure::read_checkpoint(ck);
    EXPECT_EQ(cs.steps, static_cast<std::uint64_t>(std::llround(0.03 / s.dt)));
    EXPECT_NEAR(cs.time, 0.03, s.dt);
    EXPECT_EQ(cs.text, "(text)");
    EXPECT_EQ(cs.overrides, opt.overrides);
    // The Run a resume builds (before any file is made) loads the whole state.
    const auto load = [&](const std::string& path) {
        const measure::RunCheckpoint c = measure::read_checkpoint(path);
        measure::RunSetup setup;
        setup.resume = &c;
        measure::Run run(s, setup);
        return run.step();
    };
    EXPECT_EQ(load(ck), cs.steps);
    std::string b = slurp(ck);
    b[b.size() / 2] ^= 1;
    spit(dir + "/bad.bin", b);
    EXPECT_THROW(load(dir + "/bad.bin"), physics::CheckpointError);
    // The old formats are named as such: 1 (no length, no CRC) and 2 (timeseries rows without
    // the window_packing column, which must not be read with a column missing).
    for (const char* old : {"GFRUN001", "GFRUN002"}) {
        spit(dir + "/old.bin", old + slurp(ck).substr(8));
        try {
            measure::read_checkpoint(dir + "/old.bin");
            ADD_FAILURE() << "an old-format checkpoint was read: " << old;
        } catch (const physics::CheckpointError& e) {
            const std::string want = std::string("written by another version of granflow (run checkpoint format ") +
                                     old[7] + "; this build reads format 3";
            EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
        }
    }
    fs::remove_all(dir);
}

// CRC-32 as in ISO 3309 / RFC 1952: the standard check values, whole and in parts.
TEST(Checkpoint, Crc32IsTheStandardOne) {
    EXPECT_EQ(physics::crc32("123456789"), 0xCBF43926u);
    EXPECT_EQ(physics::crc32("6789", physics::crc32("12345")), 0xCBF43926u);
    EXPECT_EQ(physics::crc32("The quick brown fox jumps over the lazy dog"), 0x414FA339u);
    EXPECT_EQ(physics::crc32(""), 0u);
}

