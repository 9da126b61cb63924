// hemoscale — modules/brownian_ld/brownian_ld.cpp
#include "brownian_ld.hpp"
#include "ahlrichs_dunweg.hpp"
#include "core/hash.hpp"

#include "core/checkpoint.hpp"
#include "core/error.hpp"
#include "core/geometry.hpp"
#include "core/log.hpp"
#include "core/output.hpp"
#include "core/registry.hpp"
#include "core/wall.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

namespace hemoscale {

void register_brownian_ld(Registry& r)
{
    r.add("brownian_ld",
          {"particles",
           "Langevin-dynamics point particles, overdamped or inertial (exact Ornstein-Uhlenbeck); eqn:ld1-ld5",
           &brownian_ld::BrownianLD::schema,
           [](const std::string& name, const Parameters& p, const Domain& d, const Physics& ph) {
               return std::make_unique<brownian_ld::BrownianLD>(name, p, d, ph);
           }});
}

} // namespace hemoscale

namespace hemoscale::brownian_ld {

namespace {
constexpr Dimension drag_dim{0, 1, -1, 0}; // N s/m = kg/s
} // namespace

OUCoefficients ou_coefficients(double gamma, double h)
{
    // Exact OU step (eqn:ld1, eqn:ld3, eqn:ld5 with u + C/zeta constant over h), variances in kT/m:
    //   <dv^2> = 1 - e^{-2y},  <dx dv> = (1 - e^{-y})^2 / gamma,
    //   <dx^2> = (2y - 3 + 4e^{-y} - e^{-2y}) / gamma^2,  y = gamma h.
    const double y = gamma * h;
    OUCoefficients c{};
    c.decay = std::exp(-y);
    const double om = -std::expm1(-y);
    c.one_minus_decay_over_gamma = om / gamma;
    c.s_vv = -std::expm1(-2.0 * y);
    c.s_xv = om * om / gamma;
    // Below y = 1e-2 the closed form cancels (terms ~3, result ~y^3): its Taylor series to y^7
    // (truncation ~0.01 y^5 relative).
    const double sx = y < 1e-2 ? y * y * y * (2.0 / 3.0 - y * (0.5 - y * (7.0 / 30.0 - y * (1.0 / 12.0 - y * 31.0 / 1260.0))))
                               : 2.0 * y - 3.0 + 4.0 * c.decay - c.decay * c.decay;
    c.s_xx = sx / (gamma * gamma);
    return c;
}

ParameterSchema BrownianLD::schema()
{
    ParameterSchema s("brownian_ld",
                      "Langevin-dynamics point particles (the paper's eqn:ld1-eqn:ld5): overdamped (the paper's "
                      "choice) or inertial with an exact Ornstein-Uhlenbeck update; Stokes friction 3 pi mu d_p at "
                      "physics.temperature; counter-based (Philox) noise keyed by (seed, id, step, sub-step).");
    s.integer("count", "Number of particles (placement.region: uniform or point).")
        .default_value("1000")
        .min(1, true, "at least one particle")
        .max(100000000, true, "set-up places every particle on every rank before each keeps its own");
    s.quantity("diameter", dim::length, "nm", "Particle diameter d_p (paper: 10 nm to 2.5 um).")
        .default_value("100 nm")
        .min(0.0, false, "a diameter must be positive");
    s.quantity("density", dim::density, "kg/m^3", "Particle density (mass m_p of the inertial integrator).")
        .default_value("1050 kg/m^3")
        .min(0.0, false, "a density must be positive");
    s.choice("integrator", {"overdamped", "inertial"},
             "overdamped: dx = [u + C/zeta] dt + sqrt(2 kT dt/zeta) xi (paper); inertial: exact Ornstein-Uhlenbeck "
             "update of (x, v) for m_p dv/dt = C - zeta (v - u) + S (a verification swap).")
        .default_value("overdamped");
    s.boolean("noise", "Stochastic force S_p on (off: the paper's RESID runs with S_p = 0).").default_value("true");
    s.integer("seed", "Key of the counter-based random numbers (placement and noise).")
        .default_value("1")
        .min(0, true, "seeds are unsigned");
    s.integer("substeps", "Integrate sub-steps per time step.").default_value("1").min(1, true, "at least one")
        .max(1000000, true, "too many");
    s.choice("placement.region", {"uniform", "point", "file"},
             "uniform: at random in the fluid (tube: 2r/d_v <= radius_fraction; channel: 2|y|/h <= radius_fraction); "
             "point: all at placement.point; file: placement.file.")
        .default_value("uniform");
    s.real("placement.radius_fraction", "Tube/channel: seed at 2r/d_v (2|y|/h) up to this fraction (paper: 0.6).")
        .default_value("0.6")
        .min(0.0, true, "a fraction")
        .max(1.0, true, "a fraction of the vessel");
    s.real_list("placement.point", 3, "Position (um, domain coordinates: tube axis at y = z = 0) for region: point.");
    s.string("placement.file", "CSV of x, y, z in um (one particle a line; a non-numeric first line is a header).");
    s.string("placement.avoid", "Membrane instance (membrane_sl) whose cells the uniform seeding keeps out of: a draw "
                                "inside a cell or nearer its surface than d_p/2 + placement.cell_gap is drawn again "
                                "(the paper's Setup: particles and RBCs mixed, particles only among the cells).");
    s.quantity("placement.cell_gap", dim::length, "um",
               "With placement.avoid: clearance between a seeded particle's surface and a cell's membrane.")
        .default_value("0.25 um")
        .min(0.0, true, "a gap cannot be negative");
    s.integer("placement.attempts", "With placement.avoid: draws per particle before the seeding is refused.")
        .default_value("1000")
        .min(1, true, "at least one draw")
        .max(1000000, true, "too many");
    s.real_list("external_force", 3, "Constant external force on every particle, pN (part of C_p).")
        .default_value("[0, 0, 0]");
    s.quantity("trap.stiffness", dim::tension, "N/m",
               "Harmonic trap U = k |x - c|^2 / 2 on every particle (verification; 0: none).")
        .default_value("0 N/m")
        .min(0.0, true, "a stiffness cannot be negative");
    s.real_list("trap.center", 3, "Trap centre (um, domain coordinates); default the box centre.");
    s.choice("hydrodynamics.correction", {"auto", "none", "ahlrichs_dunweg"},
             "Two-way coupling drags the fluid along, so a pulled particle drifts at F (1/zeta + 1/(g eta dx)). "
             "ahlrichs_dunweg: input friction zeta_in with 1/zeta_in = 1/zeta - 1/(g eta dx) so that the drift is F/zeta, "
             "and the noise set so that the free diffusivity stays kT/zeta (docs/brownian.md). Needs 3 pi d_p < g dx "
             "(else a warning and no correction). auto: ahlrichs_dunweg when a two-way coupler moves the fluid, none "
             "otherwise. none: the uncorrected coupling (drift mobility 1/zeta + 1/(g eta dx), diffusivity kT/zeta).")
        .default_value("auto");
    s.real("hydrodynamics.g", "Ahlrichs-Duenweg g of the trilinear point force: eta dx times the fluid's self-mobility at "
                              "the particle, averaged over positions in a cell. Default: computed from the coupled fluid's "
                              "collision by a lattice sum (BGK tau = 1: 13.56, TRT Lambda = 3/16: 14.29; docs/brownian.md).")
        .min(0.0, false, "g must be positive");
    return s;
}

BrownianLD::BrownianLD(const std::string& name, const Parameters& p, const Domain& domain, const Physics& physics)
    : Module(name), params_(p), domain_(domain)
{
    dp_ = p.real("diameter");
    mu_ = physics.viscosity;
    rho_p_ = p.real("density");
    integrator_ = p.string("integrator") == "inertial" ? Integrator::Inertial : Integrator::Overdamped;
    noise_ = p.boolean("noise");
    seed_ = static_cast<std::uint64_t>(p.integer("seed"));
    substeps_ = int(p.integer("substeps"));
    zeta_si_ = 3.0 * pi * mu_ * dp_;                 // Stokes friction (eqn:ld3)
    mass_si_ = rho_p_ * pi * dp_ * dp_ * dp_ / 6.0;
    dx_ = domain.dx();
    const double a = 0.5 * dp_;
    if (domain.shape() == Shape::Tube && a >= domain.tube_radius())
        p.fail("diameter", "the particle (d_p = " + log::fmt(dp_) + " m) does not fit in the tube");
    if (domain.shape() == Shape::Channel && a >= 0.5 * domain.channel_height())
        p.fail("diameter", "the particle (d_p = " + log::fmt(dp_) + " m) does not fit in the channel");
    const std::string region = p.string("placement.region");
    if (region == "point" && !p.has("placement.point")) p.fail("placement.region", "region: point needs placement.point");
    if (region == "file" && !p.has("placement.file")) p.fail("placement.region", "region: file needs placement.file");
    const double frac = p.real("placement.radius_fraction");
    if (region == "uniform") {
        const double half = domain.shape() == Shape::Tube ? domain.tube_radius()
                            : domain.shape() == Shape::Channel ? 0.5 * domain.channel_height() : 0.0;
        if (half > 0 && frac * half > half - a)
            p.fail("placement.radius_fraction",
                   log::fmt("particles seeded out to ", frac, " of the vessel would overlap the wall (d_p/2 = ", a,
                            " m, wall at ", half, " m); use at most ", (half - a) / half));
    }
    if (p.given("placement.avoid") && region != "uniform")
        p.fail("placement.avoid", "placement.avoid keeps uniformly seeded particles out of cells; it needs "
                                  "placement.region: uniform (region '" + region + "' places them itself)");
    if (p.given("placement.avoid")) avoid_ = p.string("placement.avoid");
    if (region == "file") {
        std::ifstream in(p.string("placement.file"));
        if (!in) p.fail("placement.file", "cannot open '" + p.string("placement.file") + "'");
        std::string line;
        bool first = true;
        long row = 0;
        while (std::getline(in, line)) {
            ++row;
            if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
            for (char& c : line)
                if (c == ',' || c == ';') c = ' ';
            std::istringstream ls(line);
            double x, y, z;
            if (!(ls >> x >> y >> z)) {
                if (first) { first = false; continue; } // header
                p.fail("placement.file", "line " + std::to_string(row) + " of '" + p.string("placement.file") +
                                             "' is not three numbers x, y, z (um)");
            }
            first = false;
            x0_file_.insert(x0_file_.end(), {x * 1e-6, y * 1e-6, z * 1e-6});
        }
        if (x0_file_.empty()) p.fail("placement.file", "'" + p.string("placement.file") + "' holds no particle");
        n_global_ = long(x0_file_.size() / 3);
    } else {
        n_global_ = p.integer("count");
    }
    const auto& fe = p.list("external_force");
    for (int d = 0; d < 3; ++d) fext_[d] = fe[d] * 1e-12;
    trap_k_ = p.real("trap.stiffness");
    // Ahlrichs-Duenweg: 1/zeta = 1/zeta_in + 1/(g eta dx) (eta: the plasma viscosity, physics.viscosity).
    // Decided at the first step (resolve_correction): g needs the coupled fluid's collision.
    zeta_in_si_ = zeta_si_;
    correction_mode_ = p.string("hydrodynamics.correction");
    g_deck_ = p.has("hydrodynamics.g") ? p.real("hydrodynamics.g") : 0.0;
}

CorrectionChoice BrownianLD::correction_choice() const
{
    const bool coupled = pf_.coupled_lambda > 0.0;
    return choose_correction(name(), correction_mode_, g_deck_, coupled, pf_.coupled_lambda,
                             zeta_si_, mu_ * dx_, dp_, dx_);
}

void BrownianLD::connected()
{
    // Every coupler has connected (a two-way one set pf_.coupled_lambda): the friction correction
    // is known before the first step, so that the contact's first evaluation reads the drift's
    // friction (PointSet::zeta) as every later one does.
    if (!resolved_) resolve_correction();
}

void BrownianLD::resolve_correction()
{
    const CorrectionChoice c = correction_choice();
    corrected_ = c.corrected;
    g_ = c.g;
    correction_warning_ = c.warning;
    correction_text_ = c.description;
    zeta_in_ = zeta_ * (c.zeta_in / zeta_si_);
    zeta_in_si_ = c.zeta_in;
    pf_.zeta = zeta_in_;
    if (!correction_warning_.empty()) log::warn(correction_warning_);
    resolved_ = true;
}

std::vector<FieldDecl> BrownianLD::needs() const
{
    if (avoid_.empty()) return {};
    return {{avoid_ + ".mesh", "cells the uniform seeding keeps out of (placement.avoid)"}};
}

std::vector<FieldDecl> BrownianLD::provides() const
{
    return {{name() + ".points", "Langevin particles (PointSet, lattice units): positions, conservative forces, fluid velocity at them"}};
}

void BrownianLD::setup(Context& ctx)
{
    dec_ = SlabDecomposition(ctx.comm(), domain_.nodes()[0]);
    const UnitSystem& u = ctx.units();
    kT_si_ = ctx.physics().kT();
    kT_ = u.to_lattice(kT_si_, dim::energy);
    zeta_ = u.to_lattice(zeta_si_, drag_dim);
    zeta_in_ = zeta_;
    mass_ = u.to_lattice(mass_si_, dim::mass);
    radius_ = 0.5 * dp_ / dx_;
    for (int d = 0; d < 3; ++d) fext_[d] = u.to_lattice(fext_[d], dim::force);
    trap_k_ = u.to_lattice(trap_k_, dim::tension);
    const auto o = domain_.origin();
    const auto nn = domain_.nodes();
    if (params_.has("trap.center")) {
        const auto& c = params_.list("trap.center");
        for (int d = 0; d < 3; ++d) trap_c_[d] = (c[d] * 1e-6 - o[d]) / dx_;
    } else {
        for (int d = 0; d < 3; ++d) trap_c_[d] = 0.5 * (nn[d] - 1);
    }
    pf_.radius = radius_;
    pf_.zeta = zeta_in_;
    pf_.step_h = 1.0 / substeps_;
    pf_.n_global = n_global_;
    pf_.distributed = true;
    seed();
    compute_forces();
    ctx.fields().publish(name() + ".points", &pf_, name());
}

void BrownianLD::connect(Context& ctx)
{
    // Seeding among cells: the membrane's mesh is published in its set-up, which may come after
    // ours (set-up runs by name), so the particles are placed again here, keeping out of the cells.
    // Draw 0 of each particle is the draw of the plain seeding, so a particle far from every cell
    // keeps its position. A restart overwrites the positions afterwards.
    if (!avoid_.empty()) {
        avoid_mesh_ = ctx.fields().get<SurfaceMesh*>(avoid_ + ".mesh");
        if (avoid_mesh_->distributed)
            params_.fail("placement.avoid", "the cells of '" + avoid_ + "' are distributed over ranks; seeding among "
                                            "them needs every cell on every rank (not supported yet)");
        seed();
        compute_forces();
        avoid_mesh_ = nullptr;
    }
    // Contact forces on these particles (core/entity_forces.hpp), in name order.
    for (const auto& n : ctx.fields().matching("particle_force")) {
        const EntityForces* e = ctx.fields().get<EntityForces*>(n);
        if (e->target == name()) contact_.push_back(e);
    }
}

std::vector<Access> BrownianLD::access() const
{
    // Forces: C_p and the contact forces; the overdamped reaction takes u of the last
    // interpolation (previous step). Integrate: moves the particles with u of this step.
    const std::string pts = name() + ".points";
    return {Access::reads(Phase::Forces, "*.particle_force"), Access::reads_lagged(Phase::Forces, pts + ":u"),
            Access::writes(Phase::Forces, pts + ":f"),        Access::writes(Phase::Forces, pts + ":reaction"),
            Access::reads(Phase::Integrate, pts + ":u"),      Access::writes(Phase::Integrate, pts + ":x")};
}


long BrownianLD::wall_reflections() const { return dec_.sum(reflections_); }


void BrownianLD::compute_forces()
{
    // C_p (eqn:ld2): external load + harmonic trap -k (x - c), minimum image on periodic axes.
    const auto x = pf_.x;
    const auto f = pf_.f, rf = pf_.reaction, dmv = dmv_;
    const bool inertial = integrator_ == Integrator::Inertial;
    const double k = trap_k_;
    const auto fe = fext_, c = trap_c_;
    const auto nn = domain_.nodes();
    const auto per = domain_.periodic();
    const double L[3] = {double(nn[0]), double(nn[1]), double(nn[2])};
    const bool P[3] = {per[0], per[1], per[2]};
    Kokkos::parallel_for("brownian_ld::forces", Kokkos::RangePolicy<>(0, n_), KOKKOS_LAMBDA(const long i) {
        for (int d = 0; d < 3; ++d) {
            double r = x(i, d) - c[d];
            if (P[d]) r -= L[d] * std::nearbyint(r / L[d]);
            f(i, d) = fe[d] - k * r;
            // -F^H: overdamped C + F^H = 0; inertial m dv/dt = C + F^H (last step's dv, per unit time).
            rf(i, d) = inertial ? f(i, d) - dmv(i, d) : f(i, d);
        }
    });
    Kokkos::fence();
}

void BrownianLD::add_contact_forces(const StepInfo&)
{
    // Contact forces (core/entity_forces.hpp) join C_p and, overdamped, the reaction the fluid gets.
    if (contact_.empty()) return;
    if (long(kc_.extent(0)) != n_) kc_ = Kokkos::View<double* [6]>("brownian_ld::contact_stiffness", n_);
    if (long(kuc_.extent(0)) != n_) kuc_ = Kokkos::View<double* [3]>("brownian_ld::contact_partner_ku", n_);
    Kokkos::deep_copy(kc_, 0.0);
    Kokkos::deep_copy(kuc_, 0.0);
    const auto f = pf_.f, rf = pf_.reaction;
    const auto kc = kc_;
    const auto kuc = kuc_;
    for (const EntityForces* e : contact_) {
        const auto ef = e->f;
        const auto eK = e->K;
        const auto eKu = e->Ku;
        const bool hasK = eK.extent(0) > 0, hasKu = long(eKu.extent(0)) >= n_ && n_ > 0;
        Kokkos::parallel_for("brownian_ld::contact", Kokkos::RangePolicy<>(0, n_), KOKKOS_LAMBDA(const long i) {
            for (int d = 0; d < 3; ++d) {
                f(i, d) += ef(i, d);
                rf(i, d) += ef(i, d);
            }
            if (hasK)
                for (int c = 0; c < 6; ++c) kc(i, c) += eK(i, c);
            if (hasKu)
                for (int d = 0; d < 3; ++d) kuc(i, d) += eKu(i, d);
        });
    }
    if (integrator_ == Integrator::Overdamped) {
        // The fluid receives what the linearly implicit step transmits, zeta (v_p - u) with
        // v_p = (I + h K/zeta)^-1 (u + (C + h Ku)/zeta) (noise-free part; u of the last interpolation):
        // C_p where K = 0, C_p/(1 + h k/zeta) along a stiff contact normal of a membrane at rest
        // (docs/contact.md); Ku: the touched membranes' motion (core/entity_forces.hpp).
        const auto u = pf_.u;
        const double zeta = zeta_in_, h = 1.0 / substeps_;
        Kokkos::parallel_for("brownian_ld::contact_reaction", Kokkos::RangePolicy<>(0, n_), KOKKOS_LAMBDA(const long i) {
            const double K[6] = {kc(i, 0), kc(i, 1), kc(i, 2), kc(i, 3), kc(i, 4), kc(i, 5)};
            const double b[3] = {u(i, 0) + (f(i, 0) + h * kuc(i, 0)) / zeta, u(i, 1) + (f(i, 1) + h * kuc(i, 1)) / zeta,
                                 u(i, 2) + (f(i, 2) + h * kuc(i, 2)) / zeta};
            double vp[3];
            solve_i_plus_k(K, h / zeta, b, vp);
            for (int d = 0; d < 3; ++d) rf(i, d) = zeta * (vp[d] - u(i, d));
        });
    }
    Kokkos::fence();
}

void BrownianLD::run(Phase phase, const StepInfo& step)
{
    if (!resolved_) resolve_correction(); // every module is set up now (the coupled fluid too)
    if (phase == Phase::Forces) {
        compute_forces();
        add_contact_forces(step);
    }
    if (phase == Phase::Integrate) {
        integrate(step);
        if (step.substep == step.substeps - 1) ++steps_;
    }
}

void BrownianLD::integrate(const StepInfo& step)
{
    // Largest |dX| along the slab axis this sub-step (infinite when not finite): the migration check.
    const double max_dx = integrator_ == Integrator::Overdamped ? step_overdamped(step) : step_inertial(step);
    apply_boundaries();
    migrate(max_dx);
}

double BrownianLD::step_overdamped(const StepInfo& step)
{
    const auto x = pf_.x, f = pf_.f, u = pf_.u, v = v_;
    const auto ids = pf_.id;
    const double h = 1.0 / substeps_; // lattice time units
    // Drift through the input friction (zeta_in = zeta unless corrected); the noise keeps the
    // free diffusivity at kT/zeta.
    const double zeta = zeta_in_;
    const std::uint64_t seed = seed_, st = std::uint64_t(step.step), sub = std::uint64_t(step.substep);
    const bool noise = noise_;
    const long n = n_;
    double max_dx = 0.0;
    const double sigma = noise ? std::sqrt(2.0 * kT_ * h / zeta_) : 0.0;
    if (noise) noise_draws_ += n; // one Philox block of 4 normals per particle
    const auto kc = kc_;
    const auto kuc = kuc_;
    const bool implicit = long(kc_.extent(0)) == n && long(kuc_.extent(0)) == n && !contact_.empty();
    Kokkos::parallel_reduce("brownian_ld::overdamped", Kokkos::RangePolicy<>(0, n),
                            KOKKOS_LAMBDA(const long i, double& mx) {
        double g[4] = {0, 0, 0, 0};
        if (noise) normals4(seed, std::uint64_t(ids(i)), st, sub, Purpose::Noise, g);
        // eqn:ld1 overdamped with eqn:ld3, eqn:ld5: dx = [u + C/zeta] h + sqrt(2 kT h/zeta) xi
        double dxi[3];
        for (int d = 0; d < 3; ++d) dxi[d] = (u(i, d) + f(i, d) / zeta) * h + sigma * g[d];
        if (implicit) {
            // Linearly implicit in the contact stiffness and the relative motion, C(x') = C - K (dx - V h)
            // (V: the touched surfaces' velocities, K V = Ku): dx = (I + h K/zeta)^-1 (dx_explicit + h^2 Ku/zeta).
            for (int d = 0; d < 3; ++d) dxi[d] += h * h * kuc(i, d) / zeta;
            const double K[6] = {kc(i, 0), kc(i, 1), kc(i, 2), kc(i, 3), kc(i, 4), kc(i, 5)};
            const double b[3] = {dxi[0], dxi[1], dxi[2]};
            solve_i_plus_k(K, h / zeta, b, dxi);
        }
        for (int d = 0; d < 3; ++d) {
            x(i, d) += dxi[d];
            if (d == 0) mx = std::isfinite(dxi[0]) ? (std::abs(dxi[0]) > mx ? std::abs(dxi[0]) : mx) : INFINITY;
        }
    }, Kokkos::Max<double>(max_dx));
    return max_dx;
}

double BrownianLD::step_inertial(const StepInfo& step)
{
    const auto x = pf_.x, f = pf_.f, u = pf_.u, v = v_;
    const auto ids = pf_.id;
    const double h = 1.0 / substeps_; // lattice time units
    // Drift through the input friction (zeta_in = zeta unless corrected); the noise keeps the
    // free diffusivity at kT/zeta.
    const double zeta = zeta_in_;
    const std::uint64_t seed = seed_, st = std::uint64_t(step.step), sub = std::uint64_t(step.substep);
    const bool noise = noise_;
    const long n = n_;
    double max_dx = 0.0;
    const auto dmv = dmv_;
    const double m = mass_;
    const bool first = step.substep == 0;
    const double gamma = zeta / mass_;
    const OUCoefficients c = ou_coefficients(gamma, h);
    // Noise temperature kT zeta_in/zeta: the long-time diffusivity kT_eff/zeta_in is kT/zeta (the
    // fluid does not feel the noise); the particle's kinetic temperature is raised by zeta_in/zeta.
    const double kTm = noise ? kT_ * (zeta_in_ / zeta_) / mass_ : 0.0;
    if (noise) noise_draws_ += 2 * n; // two Philox blocks of 4 normals per particle
    const double sv = std::sqrt(kTm * c.s_vv);
    const double a_xv = sv > 0 ? kTm * c.s_xv / sv : 0.0;
    const double s_x = std::sqrt(std::max(0.0, kTm * c.s_xx - a_xv * a_xv));
    const double E = c.decay, B = c.one_minus_decay_over_gamma;
    Kokkos::parallel_reduce("brownian_ld::inertial", Kokkos::RangePolicy<>(0, n),
                            KOKKOS_LAMBDA(const long i, double& mx) {
        double g1[4] = {0, 0, 0, 0}, g2[4] = {0, 0, 0, 0};
        if (noise) {
            const std::uint64_t id = std::uint64_t(ids(i));
            normals4(seed, id, st, 2 * sub, Purpose::Noise, g1);
            normals4(seed, id, st, 2 * sub + 1, Purpose::Noise, g2);
        }
        for (int d = 0; d < 3; ++d) {
            // Exact OU step about the terminal velocity w = u + C/zeta (eqn:ld1, eqn:ld3, eqn:ld5).
            const double w = u(i, d) + f(i, d) / zeta, dv = v(i, d) - w;
            const double dX = w * h + dv * B + a_xv * g1[d] + s_x * g2[d];
            x(i, d) += dX;
            if (d == 0) mx = std::isfinite(dX) ? (std::abs(dX) > mx ? std::abs(dX) : mx) : INFINITY;
            const double vn = w + dv * E + sv * g1[d];
            dmv(i, d) = (first ? 0.0 : dmv(i, d)) + m * (vn - v(i, d));
            v(i, d) = vn;
        }
    }, Kokkos::Max<double>(max_dx));
    return max_dx;
}

void BrownianLD::apply_boundaries()
{
    // Periodic wrap (images counted) and the wall backstop (contact_morse does the physics): the
    // centre stays d_p/2 inside the wall, reflected back (core/wall.hpp).
    const auto x = pf_.x;
    const auto img = img_;
    const auto nn = domain_.nodes();
    const auto per = domain_.periodic();
    const double L[3] = {double(nn[0]), double(nn[1]), double(nn[2])};
    const bool P[3] = {per[0], per[1], per[2]};
    const int shape = int(domain_.shape());
    const int wshape = shape == int(Shape::Tube) ? 2 : (shape == int(Shape::Channel) ? 1 : 0);
    const auto o = domain_.origin();
    const double yc = -o[1] / dx_, zc = -o[2] / dx_;
    const double lim = shape == int(Shape::Tube)      ? domain_.tube_radius() / dx_ - radius_
                       : shape == int(Shape::Channel) ? 0.5 * domain_.channel_height() / dx_ - radius_
                                                      : 0.0;
    const long n = n_;
    // The reflection is a clamp of the dynamics: counted (an integer sum, order-free) and reported
    // as the series column <name>.wall_reflections; with Morse wall contact it should stay 0.
    long reflected = 0;
    Kokkos::parallel_reduce("brownian_ld::boundaries", Kokkos::RangePolicy<>(0, n), KOKKOS_LAMBDA(const long i, long& nref) {
        for (int d = 0; d < 3; ++d)
            if (P[d]) {
                const double k = std::floor(x(i, d) / L[d]);
                if (k != 0.0) {
                    x(i, d) -= k * L[d];
                    if (x(i, d) >= L[d]) x(i, d) -= L[d]; // round-off at the upper face
                    img(i, d) += std::int64_t(k);
                }
            }
        if (reflect_inside(wshape, lim, yc, zc, x(i, 1), x(i, 2))) ++nref; // core/wall.hpp
    }, reflected);
    Kokkos::fence();
    reflections_ += reflected;
}

std::vector<double> BrownianLD::unwrapped_si() const
{
    const auto nn = domain_.nodes();
    std::vector<double> out(3 * n_);
    for (long i = 0; i < n_; ++i)
        for (int d = 0; d < 3; ++d) out[3 * i + d] = (pf_.x(i, d) + double(img_(i, d)) * nn[d]) * dx_;
    return out;
}

std::vector<double> BrownianLD::initial_si() const
{
    std::vector<double> out(3 * n_);
    for (long i = 0; i < n_; ++i)
        for (int d = 0; d < 3; ++d) out[3 * i + d] = x0_(i, d);
    return out;
}

void BrownianLD::report(Report& r) const
{
    const std::string& m = name();
    r.add(m, "count", double(n_));
    r.add(m, "diameter", dp_, "m");
    r.add(m, "friction", zeta_si_, "N s/m", "zeta = 3 pi mu d_p");
    // kT comes with the context (physics.temperature): known after set-up.
    if (kT_si_ > 0) r.add(m, "diffusivity", kT_si_ / zeta_si_, "m^2/s", "Stokes-Einstein D_B = kT/zeta");
    r.add(m, "relaxation_time", mass_si_ / zeta_si_, "s", "m_p/zeta");
    // Before the first step (hemoscale info) the choice is evaluated without being applied.
    const CorrectionChoice c = resolved_ ? CorrectionChoice{corrected_, zeta_in_si_, g_, correction_warning_, correction_text_}
                                         : correction_choice();
    if (c.corrected)
        r.add(m, "input_friction", c.zeta_in, "N s/m", "Ahlrichs-Duenweg: 1/zeta_in = 1/zeta - 1/(g eta dx)");
    r.text(m, "hydrodynamic_correction", c.description);
    r.text(m, "integrator", integrator_ == Integrator::Inertial ? "inertial" : "overdamped");
    r.text(m, "wall", "reflection at d_p/2 from the wall (a backstop; contact_morse keeps particles off the wall)");
    if (!avoid_.empty())
        r.text(m, "seeding", log::fmt("uniform out of the cells of '", avoid_, "' by d_p/2 + ",
                                      params_.real("placement.cell_gap"), " m: ", seed_moved_,
                                      " particles drawn again (", seed_redraws_, " draws fell in or near a cell)"));
}

void BrownianLD::diagnostics(std::vector<std::pair<std::string, double>>& values, std::vector<std::string>& units)
{
    // Mean square displacement of unwrapped positions and mean axial displacement: displacements
    // gathered by id to every rank and summed in id order (the same bits on any rank count).
    const auto nn = domain_.nodes();
    std::vector<double> mine(3 * n_);
    for (long i = 0; i < n_; ++i)
        for (int d = 0; d < 3; ++d) mine[3 * i + d] = (pf_.x(i, d) + double(img_(i, d)) * nn[d]) * dx_ - x0_(i, d);
    std::vector<double> disp(3 * n_global_);
    if (dec_.size() == 1) {
        disp = mine;
    } else {
        std::vector<double> ids(n_);
        for (long i = 0; i < n_; ++i) ids[i] = double(pf_.id(i));
        const auto gid = dec_.gather(ids, true), gd = dec_.gather(mine, true);
        for (std::size_t r = 0; r < gid.size(); ++r)
            for (int d = 0; d < 3; ++d) disp[3 * std::size_t(gid[r]) + d] = gd[3 * r + d];
    }
    double msd = 0.0, mx = 0.0;
    for (long i = 0; i < n_global_; ++i) {
        for (int d = 0; d < 3; ++d) msd += disp[3 * i + d] * disp[3 * i + d];
        mx += disp[3 * i];
    }
    if (n_global_ > 0) {
        msd /= double(n_global_);
        mx /= double(n_global_);
    }
    values.emplace_back(name() + ".msd", msd);
    units.push_back("m^2");
    values.emplace_back(name() + ".mean_dx", mx);
    units.push_back("m");
    // Depends on the rank count by design (tests/extra.cmake checks that particles crossed slabs).
    values.emplace_back(name() + ".rank_changes", double(migrations_));
    units.push_back("1");
    // Wall backstop reflections since the start (summed over ranks): a clamp, so a scene with Morse
    // wall contact that needs it has a time step too long for its contact range (docs/contact.md).
    values.emplace_back(name() + ".wall_reflections", double(wall_reflections()));
    units.push_back("1");
}

std::uint64_t BrownianLD::state_hash()
{
    // FNV-1a over the bit patterns in id order (rank 0, from the gathered records): step,
    // positions, images, velocities.
    const auto recs = gather_records(false);
    if (dec_.rank() != 0) return 0;
    Fnv1a h;
    auto mix = [&h](std::uint64_t v) { h.add(v); };
    auto mixd = [&h](double d) { h.add_bits(d); };
    mix(std::uint64_t(steps_));
    const int W = record_width();
    const bool inertial = integrator_ == Integrator::Inertial;
    for (long i = 0; i < n_global_; ++i) {
        const double* r = &recs[std::size_t(i) * W];
        mix(std::uint64_t(r[0]));
        for (int d = 0; d < 3; ++d) {
            mixd(r[1 + d]);
            mix(std::uint64_t(std::int64_t(r[4 + d])));
            if (inertial) mixd(r[19 + d]);
        }
    }
    return h.value();
}

void BrownianLD::write_output(OutputWriter& out, const StepInfo& step)
{
    const auto recs = gather_records(false); // collective; rank 0 writes
    if (dec_.rank() != 0) return;
    const auto o = domain_.origin();
    const int W = record_width();
    std::vector<double> x(3 * n_global_), u(3 * n_global_);
    std::vector<std::int64_t> id(n_global_);
    const double us = dx_ / (step.dt > 0 ? step.dt : 1.0);
    for (long i = 0; i < n_global_; ++i) {
        const double* r = &recs[std::size_t(i) * W];
        id[i] = std::int64_t(r[0]);
        for (int d = 0; d < 3; ++d) {
            x[3 * i + d] = (o[d] + r[1 + d] * dx_) * 1e6;
            u[3 * i + d] = r[13 + d] * us;
        }
    }
    write_particle_output(out.dir(), name(), step.step, step.time, x, id, u, written_, written_times_);
    out.add_grid(written_.back()); // beside the fluid in the scene XDMF (docs/output.md)
}

void BrownianLD::write_checkpoint(CheckpointWriter& w)
{
    // Global layout by id: records gathered on rank 0, which writes them all, so any rank count
    // can read them. The RNG position is the step (the counter of every draw), restored by the
    // simulation; `steps` is checked against it.
    const auto recs = gather_records(false);
    const long N = n_global_;
    const long mine = dec_.rank() == 0 ? N : 0;
    w.attribute(name(), "count", double(N));
    w.attribute(name(), "steps", double(steps_));
    w.attribute(name(), "seed", double(seed_));
    w.attribute(name(), "wall_reflections", double(wall_reflections())); // collective
    const std::size_t rows = std::size_t(std::max(1L, mine));
    std::vector<std::int64_t> ids(rows, 0), img(3 * rows, 0);
    std::vector<double> x(3 * rows, 0.0), v(3 * rows, 0.0), dmv(3 * rows, 0.0), x0(3 * rows, 0.0);
    const int W = record_width();
    const bool inertial = integrator_ == Integrator::Inertial;
    for (long i = 0; i < mine; ++i) {
        const double* r = &recs[std::size_t(i) * W];
        ids[i] = std::int64_t(r[0]);
        for (int d = 0; d < 3; ++d) {
            x[3 * i + d] = r[1 + d];
            img[3 * i + d] = std::int64_t(r[4 + d]);
            x0[3 * i + d] = r[7 + d];
            if (inertial) {
                v[3 * i + d] = r[19 + d];
                dmv[3 * i + d] = r[22 + d];
            }
        }
    }
    w.slab(name(), "id", ids.data(), {N}, {0}, {mine});
    w.slab(name(), "position_lattice", x.data(), {N, 3}, {0, 0}, {mine, 3});
    w.slab(name(), "images", img.data(), {N, 3}, {0, 0}, {mine, 3});
    w.slab(name(), "velocity_lattice", v.data(), {N, 3}, {0, 0}, {mine, 3});
    w.slab(name(), "momentum_change_lattice", dmv.data(), {N, 3}, {0, 0}, {mine, 3}); // -> the reaction
    w.slab(name(), "initial_position", x0.data(), {N, 3}, {0, 0}, {mine, 3});
}

void BrownianLD::read_checkpoint(const CheckpointReader& r)
{
    if (!r.has(name(), "position_lattice"))
        throw Error("checkpoint '" + r.path() + "' has no particles of module '" + name() + "'");
    const double n = r.attribute_real(name(), "count");
    const long N = n_global_;
    if (long(n) != N)
        throw Error(log::fmt("checkpoint '", r.path(), "' holds ", long(n), " particles of '", name(),
                             "'; the deck makes ", N));
    if (std::uint64_t(r.attribute_real(name(), "seed")) != seed_)
        throw Error("checkpoint '" + r.path() + "': module '" + name() + "' was run with another seed");
    // Every rank reads all particles and keeps those of its slab (any rank count on write and read).
    std::vector<std::int64_t> ids(N), img(3 * N);
    std::vector<double> x(3 * N), v(3 * N), dmv(3 * N), x0(3 * N);
    r.slab(name(), "id", ids.data(), {N}, {0}, {N});
    r.slab(name(), "position_lattice", x.data(), {N, 3}, {0, 0}, {N, 3});
    r.slab(name(), "images", img.data(), {N, 3}, {0, 0}, {N, 3});
    r.slab(name(), "velocity_lattice", v.data(), {N, 3}, {0, 0}, {N, 3});
    r.slab(name(), "momentum_change_lattice", dmv.data(), {N, 3}, {0, 0}, {N, 3});
    r.slab(name(), "initial_position", x0.data(), {N, 3}, {0, 0}, {N, 3});
    const int W = record_width();
    const bool inertial = integrator_ == Integrator::Inertial;
    std::vector<double> recs, rec(W);
    for (long i = 0; i < N; ++i) {
        if (ids[i] != i)
            throw Error(log::fmt("checkpoint '", r.path(), "': particle ids of '", name(), "' are not 0 .. ", N - 1,
                                 " in order (entry ", i, " holds id ", ids[i], ")"));
        const long p = plane_of(x[3 * i]);
        if (p < dec_.offset() || p >= dec_.offset() + dec_.count()) continue;
        std::fill(rec.begin(), rec.end(), 0.0);
        rec[0] = double(i);
        for (int d = 0; d < 3; ++d) {
            rec[1 + d] = x[3 * i + d];
            rec[4 + d] = double(img[3 * i + d]);
            rec[7 + d] = x0[3 * i + d];
            if (inertial) {
                rec[19 + d] = v[3 * i + d];
                rec[22 + d] = dmv[3 * i + d];
            }
        }
        recs.insert(recs.end(), rec.begin(), rec.end());
    }
    place(recs);
    steps_ = long(r.attribute_real(name(), "steps"));
    // The backstop count continues (rank 0 holds the total; absent in checkpoints before it existed).
    long total = 0;
    try {
        total = long(r.attribute_real(name(), "wall_reflections"));
    } catch (const Error&) {
    }
    reflections_ = dec_.rank() == 0 ? total : 0;
    compute_forces();
}

} // namespace hemoscale::brownian_ld
