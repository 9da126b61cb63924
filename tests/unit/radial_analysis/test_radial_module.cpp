// hemoscale — tests/unit/radial_analysis/test_radial_module.cpp
// Requirements (issue 7, module): the radial_analysis module gathers particles by global id, so
// particles split over ranks (PointSet::distributed, each rank holding ascending ids) give
// bitwise the same samples as replicated ones (a test-only particle module publishes both layouts;
// run on 1 and 2 ranks); the sampling interval in seconds becomes whole steps, reported by `info`;
// the paper's scene inputs/tube_hct0.yaml builds; bad decks are refused with clear messages.
#include "core/context.hpp"
#include "core/deck.hpp"
#include "core/registry.hpp"
#include "coupling/run/simulation.hpp"
#include "drivers/register_all.hpp"
#include "core/seams.hpp"
#include "modules/radial_analysis/radial_analysis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

using namespace hemoscale;

namespace {

/// Deterministic particles on a tube of radius 3 um: particle i at radius 2.9 um * frac(0.37 i +
/// 0.011 step), angle 0.7 i. `split: true` keeps ids i % ranks == rank on each rank (distributed).
class FakeParticles final : public Module {
public:
    FakeParticles(const std::string& name, const Parameters& p) : Module(name), split_(p.boolean("split")) {}
    std::string type() const override { return "test_fake_particles"; }
    std::vector<FieldDecl> provides() const override { return {{name() + ".points", "fake"}}; }
    std::vector<Phase> phases() const override { return {Phase::Integrate}; }
    void setup(Context& ctx) override
    {
        MPI_Comm_rank(ctx.comm(), &rank_);
        MPI_Comm_size(ctx.comm(), &size_);
        dx_ = ctx.domain().dx();
        o_ = ctx.domain().origin();
        long n = 0;
        for (long i = 0; i < N; ++i)
            if (!split_ || i % size_ == rank_) ++n;
        pf_.x = Vec3View("x", n);
        pf_.id = Kokkos::View<std::int64_t*>("id", n);
        pf_.n = n;
        pf_.n_global = N;
        pf_.distributed = split_;
        pf_.zeta = 1.0;
        place(0);
        ctx.fields().publish(name() + ".points", &pf_, name());
    }
    void run(Phase, const StepInfo& s) override { place(s.step + 1); }

private:
    void place(long step)
    {
        long k = 0;
        for (long i = 0; i < N; ++i) {
            if (split_ && i % size_ != rank_) continue;
            const double f = 0.37 * i + 0.011 * step;
            const double r = 2.9e-6 * (f - std::floor(f)), th = 0.7 * i;
            pf_.id(k) = i;
            pf_.x(k, 0) = 0.0;
            pf_.x(k, 1) = (r * std::cos(th) - o_[1]) / dx_;
            pf_.x(k, 2) = (r * std::sin(th) - o_[2]) / dx_;
            ++k;
        }
    }
    static constexpr long N = 301;
    bool split_;
    int rank_ = 0, size_ = 1;
    double dx_ = 1;
    std::array<double, 3> o_{};
    PointSet pf_;
};

void register_fake(Registry& r)
{
    r.add("test_fake_particles", {"particles", "test-only deterministic particles",
                                  [] {
                                      ParameterSchema s("test_fake_particles", "test");
                                      s.boolean("split", "distribute over ranks").default_value("false");
                                      return s;
                                  },
                                  [](const std::string& n, const Parameters& p, const Domain&, const Physics&) {
                                      return std::make_unique<FakeParticles>(n, p);
                                  }});
}

std::string fake_deck(bool split)
{
    return std::string("scene: {name: fake}\n"
                       "domain: {shape: tube, diameter: 6 um, length: 2 um, dx: 0.5 um}\n"
                       "time: {steps: 50, dt: 1e-4 s}\n"
                       "modules:\n"
                       "  p: {type: test_fake_particles, split: ") +
           (split ? "true" : "false") +
           "}\n"
           "  radial: {type: radial_analysis, particles: p, interval: 5e-4 s, lag: 2, blocks: 3, plot: false}\n"
           "output: {snapshots: 0, series: 0, checkpoints: 0}\n";
}

struct Built {
    Registry reg;
    std::unique_ptr<Deck> deck;
    std::unique_ptr<Simulation> sim;
    explicit Built(const std::string& text, bool setup = true)
    {
        register_all(reg);
        register_fake(reg);
        deck = std::make_unique<Deck>(Deck::from_string(text, "radial.yaml"));
        RunOptions o;
        o.progress = false;
        o.out_dir = (std::filesystem::temp_directory_path() / "hemoscale_radial_module").string();
        sim = std::make_unique<Simulation>(*deck, reg, MPI_COMM_WORLD, o);
        if (setup) sim->setup();
    }
    radial::RadialAnalysis* ra() { return dynamic_cast<radial::RadialAnalysis*>(sim->scheduler().find("radial")); }
};

std::string error_of(const std::string& text)
{
    try {
        Built b(text);
        return "";
    } catch (const Error& e) {
        return e.what();
    }
}

} // namespace

TEST(RadialModule, DistributedParticlesGiveTheSamplesOfReplicatedOnes)
{
    Built rep(fake_deck(false)), dis(fake_deck(true));
    rep.sim->advance(50);
    dis.sim->advance(50);
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    // interval 5e-4 s at dt = 1e-4 s: every 5 steps, samples at steps 0, 5, ..., 45.
    EXPECT_EQ(rep.ra()->interval_steps(), 5);
    if (rank == 0) {
        EXPECT_EQ(rep.ra()->accumulator().samples(), 10);
        EXPECT_EQ(rep.ra()->accumulator().hash(), dis.ra()->accumulator().hash());
        const auto r = dis.ra()->accumulator().results();
        long total = 0;
        for (int b = 0; b < 10; ++b) total += r.count[b];
        EXPECT_EQ(total, 301); // every particle gathered once
        EXPECT_EQ(r.origin_time.size(), 8u); // lag 2
    }
}

TEST(RadialModule, InfoReportsTheSamplingStepsOfThePaperScene)
{
    Registry reg;
    register_all(reg);
    Deck deck = Deck::load(std::string(HEMOSCALE_SOURCE_DIR) + "/inputs/tube_hct0.yaml");
    RunOptions o;
    o.progress = false;
    Simulation sim(deck, reg, MPI_COMM_WORLD, o);
    const Report r = sim.report();
    const double dt = r.find("scene", "dt")->value;
    EXPECT_EQ(r.find("radial", "interval_steps")->value, 1000.0); // the paper's Delta t in lattice steps
    EXPECT_DOUBLE_EQ(r.find("radial", "msd_dt")->value, 1000.0 * dt);
    EXPECT_DOUBLE_EQ(r.find("radial", "bin_width")->value, 1e-6); // R/10 of the 20 um tube
    // t * gamma_w = 2000 at 1000 1/s: 2 s of simulated time.
    EXPECT_NEAR(r.find("scene", "duration")->value, 2.0, dt);
}

TEST(RadialModule, BadDecksAreRefusedClearly)
{
    const std::string box = "scene: {name: b}\ndomain: {shape: box, length: 4 um, width: 4 um, height: 4 um, dx: 0.5 um}\n"
                            "time: {steps: 2, dt: 1e-4 s}\nmodules:\n  p: {type: brownian_ld, count: 2}\n"
                            "  radial: {type: radial_analysis, particles: p}\noutput: {snapshots: 0, series: 0, checkpoints: 0}\n";
    EXPECT_NE(error_of(box).find("needs a tube"), std::string::npos) << error_of(box);
    std::string d = fake_deck(false);
    std::string short_interval = d;
    short_interval.replace(short_interval.find("interval: 5e-4 s"), 16, "interval: 1e-6 s");
    EXPECT_NE(error_of(short_interval).find("shorter than the time step"), std::string::npos) << error_of(short_interval);
    std::string both = d;
    both.replace(both.find("interval: 5e-4 s"), 16, "interval: 5e-4 s, interval_steps: 5");
    EXPECT_NE(error_of(both), "");
    std::string missing = d;
    missing.replace(missing.find("particles: p,"), 13, "particles: q,");
    EXPECT_NE(error_of(missing).find("q.points"), std::string::npos) << error_of(missing);
    std::string one_block = d;
    one_block.replace(one_block.find("blocks: 3"), 9, "blocks: 1");
    EXPECT_NE(error_of(one_block).find("at least two blocks"), std::string::npos) << error_of(one_block);
}
