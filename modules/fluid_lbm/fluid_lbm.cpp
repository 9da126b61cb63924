// hemoscale — modules/fluid_lbm/fluid_lbm.cpp
#include "fluid_lbm.hpp"

#include "core/checkpoint.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/output.hpp"

#include <string>
#include "core/registry.hpp"

#include <cmath>

namespace hemoscale {

void register_fluid_lbm(Registry& r)
{
    r.add("fluid_lbm", {"fluid", "D3Q19 lattice-Boltzmann fluid (BGK, Guo forcing, half-way bounce-back walls)",
                        &fluid_lbm::FluidLBM::schema,
                        [](const std::string& name, const Parameters& p, const Domain& d, const Physics& ph) {
                            return std::make_unique<fluid_lbm::FluidLBM>(name, p, d, ph);
                        }});
}

} // namespace hemoscale

namespace hemoscale::fluid_lbm {

ParameterSchema FluidLBM::schema()
{
    ParameterSchema s("fluid_lbm", "D3Q19 lattice-Boltzmann plasma (eqn:lb1, eqn:lb2) with Guo forcing.");
    s.choice("collision", {"bgk", "trt"},
             "Collision operator: bgk (single relaxation time, the paper's) or trt (two relaxation times).")
        .default_value("bgk");
    s.real("magic", "TRT's free parameter Lambda = (tau - 1/2)(1/omega_minus - 1/2). 3/16 puts half-way walls exactly "
                    "half-way for any viscosity.")
        .default_value("0.1875")
        .min(0.0, false, "Lambda must be positive for a stable antisymmetric relaxation");
    s.choice("wall", {"halfway", "bouzidi"},
             "Tube wall: halfway (staircase half-way bounce-back, first order in the wall position) or bouzidi "
             "(linearly interpolated bounce-back on the true circle, second order; not mass-conserving).")
        .default_value("halfway");
    s.boolean("wall_mass_correction",
              "bouzidi only: give back, at each wall node, the mass the interpolation adds or removes (through the "
              "rest population). Without it the interpolated wall leaks mass steadily.")
        .default_value("true");
    s.quantity("walls.top_velocity", dim::velocity, "m/s", "Channel: velocity along x of the wall at +y (Couette).")
        .default_value("0 m/s");
    s.quantity("walls.bottom_velocity", dim::velocity, "m/s", "Channel: velocity along x of the wall at -y.")
        .default_value("0 m/s");
    s.real("tau", "Relaxation time in lattice units; with dx it sets the time step dt = (tau - 1/2)/3 dx^2 / nu.")
        .default_value("1.0")
        .min(0.5, false, "the lattice viscosity nu = (tau - 1/2)/3 must be positive");
    s.quantity("density", dim::density, "kg/m^3", "Mass density of the plasma.")
        .default_value("1025 kg/m^3")
        .min(0.0, false, "a density must be positive");
    s.choice("reynolds_mode", {"relaxed", "physical"},
             "relaxed: raise Re to `reynolds` when the physical Re is lower (the fluid is simulated denser, "
             "viscous stresses unchanged: fewer steps); physical: the physical density and Re.")
        .default_value("relaxed");
    s.real("reynolds", "Target Reynolds number rho u_max d / mu for reynolds_mode: relaxed (docs/units.md).")
        .default_value("0.5")
        .min(0.0, false, "a Reynolds number must be positive")
        .max(10.0, true, "above Re = 10 inertia changes the cell-scale flow the solver is meant for");
    s.quantity("drive.wall_shear_rate", dim::rate, "1/s",
               "Drive by a body force giving this wall shear rate in steady Poiseuille flow (tube or channel).")
        .group("drive")
        .min(0.0, true, "a shear rate is not negative; reverse the flow by a negative pressure_gradient");
    s.quantity("drive.pressure_gradient", dim::pressure_gradient, "Pa/m",
               "Drive by a uniform body force density equal to this pressure drop per length, along +x.")
        .group("drive");
    return s;
}

FluidLBM::FluidLBM(const std::string& name, const Parameters& p, const Domain& domain, const Physics& physics)
    : Module(name), domain_(domain), params_(p)
{
    tau_ = p.real("tau");
    mu_ = physics.viscosity;
    rho_phys_ = p.real("density");
    dx_ = domain.dx();
    reynolds_mode_ = p.string("reynolds_mode");
    lambda_ = p.real("magic");
    collision_ = p.string("collision") == "trt" ? Collision::trt(tau_, lambda_) : Collision::bgk(tau_);
    // The upper bounds of the per-node viscosity (AALattice::tau_bounds, docs/fluid.md) hold for the
    // deck's tau too. BGK: the half-way wall slip (16 Lambda - 3)/24 F/nu, Lambda = (tau - 1/2)^2, is
    // 4 F/nu at tau = 3 (a 36 % flow-rate error in a 10-node tube, tests/stability). TRT: with Lambda
    // fixed, tau_minus - 1/2 = Lambda/(tau - 1/2) must stay >= 0.01 (omega_minus <= 1.96).
    if (p.string("collision") == "bgk" && tau_ > 3.0)
        p.fail("tau", log::fmt("BGK at tau = ", tau_, " exceeds 3: its half-way wall slip (16 Lambda - 3)/24 F/nu with "
                               "Lambda = (tau - 1/2)^2 grows as tau^2 (4 F/nu at tau = 3, a hundred times that at tau = 1); "
                               "use collision: trt, whose slip Lambda fixes"));
    if (p.string("collision") == "trt" && tau_ > 0.5 + lambda_ / 0.01)
        p.fail("tau", log::fmt("TRT at tau = ", tau_, " exceeds 1/2 + Lambda/0.01 = ", 0.5 + lambda_ / 0.01,
                               ": the antisymmetric relaxation time 1/2 + Lambda/(tau - 1/2) would come within 0.01 of "
                               "1/2 (omega_minus > 1.96), where it loses stability; lower tau or raise magic"));
    wall_ = p.string("wall");
    // resolved.yaml lists every default, so the default Lambda under BGK is accepted (it is unused).
    if (p.given("magic") && p.string("collision") != "trt" && lambda_ != 3.0 / 16.0)
        p.fail("magic", "is TRT's parameter; set collision: trt or remove it");
    if (wall_ == "bouzidi" && domain.shape() != Shape::Tube)
        p.fail("wall", "bouzidi is for the curved tube wall; planar channel walls already sit half-way (use halfway)");
    top_velocity_ = p.real("walls.top_velocity");
    bottom_velocity_ = p.real("walls.bottom_velocity");
    if ((top_velocity_ != 0.0 || bottom_velocity_ != 0.0) && domain.shape() != Shape::Channel)
        p.fail(top_velocity_ != 0.0 ? "walls.top_velocity" : "walls.bottom_velocity",
               "moving walls need shape: channel (walls normal to y)");

    // Drive and the scene's characteristic velocity (u_max of Poiseuille flow) and length.
    const double L = domain.width();
    if (p.given("drive.wall_shear_rate") || p.given("drive.pressure_gradient")) {
        if (domain.shape() == Shape::Box)
            p.fail(p.given("drive.wall_shear_rate") ? "drive.wall_shear_rate" : "drive.pressure_gradient",
                   "a periodic box has no walls, so a body force accelerates the fluid without bound; "
                   "use shape: tube or channel, or remove the drive");
        // Steady Poiseuille: tube u = G (R^2 - r^2)/(4 mu), wall shear G R/(2 mu);
        // channel u = G (h^2/4 - y^2)/(2 mu), wall shear G h/(2 mu). Either way gamma_w = G L/(4 mu) * 2.
        if (p.given("drive.wall_shear_rate")) {
            shear_rate_ = p.real("drive.wall_shear_rate");
            gradient_ = 2.0 * mu_ * shear_rate_ / (0.5 * L) * (domain.shape() == Shape::Tube ? 1.0 : 0.5);
        } else {
            gradient_ = p.real("drive.pressure_gradient");
            shear_rate_ = std::abs(gradient_) * (0.5 * L) / (2.0 * mu_) * (domain.shape() == Shape::Tube ? 1.0 : 2.0);
        }
        u_char_ = shear_rate_ * L / 4.0; // u_max for both shapes
    }
    const double u_wall = std::max(std::abs(top_velocity_), std::abs(bottom_velocity_));
    if (u_wall > 0.0) {
        u_char_ = std::max(u_char_, u_wall);
        if (shear_rate_ == 0.0) shear_rate_ = std::abs(top_velocity_ - bottom_velocity_) / L; // Couette
    }
    re_phys_ = rho_phys_ * u_char_ * L / mu_;
    rho_sim_ = rho_phys_;
    if (reynolds_mode_ == "relaxed" && u_char_ > 0.0 && re_phys_ < p.real("reynolds"))
        rho_sim_ = rho_phys_ * p.real("reynolds") / re_phys_;
    re_ = rho_sim_ * u_char_ * L / mu_;
    const double nu_sim = mu_ / rho_sim_;
    dt_ = (tau_ - 0.5) / 3.0 * dx_ * dx_ / nu_sim;
    mach_ = std::sqrt(3.0) * u_char_ * dt_ / dx_;
    const std::string tkey = p.given("reynolds") ? "reynolds" : "tau";
    if (mach_ > 0.3)
        p.fail(tkey, log::fmt("the lattice Mach number Ma = sqrt(3) u_max dt/dx = ", mach_,
                              " exceeds 0.3 (u_max = ", u_char_, " m/s, dt = ", dt_,
                              " s): compressibility errors grow as Ma^2; lower tau or the Reynolds target, or refine dx"));
    if (mach_ > 0.1)
        log::warn(log::fmt(p.where(tkey).str(), ": lattice Mach number ", mach_,
                           " is above 0.1; compressibility errors (~Ma^2) may reach a few percent"));
    fluid_nodes_estimate_ = 0;
    for (long k = 0; k < domain.nodes()[2]; ++k)
        for (long j = 0; j < domain.nodes()[1]; ++j)
            if (!domain.solid(0, j, k)) fluid_nodes_estimate_ += domain.nodes()[0];
}

FluidLBM::~FluidLBM() = default;

std::vector<WallLink> tube_wall_links(const Domain& domain, const AALattice& lat, long* clamped)
{
    // Fraction t in (0, 1] along e_q where |p_perp + t e_perp| = R (lattice units, axis at y = z = 0).
    const double R = domain.tube_radius() / domain.dx();
    const auto n = lat.n(); // this slab's planes; y and z are whole
    std::vector<WallLink> links;
    for (long k = 0; k < n[2]; ++k)
        for (long j = 0; j < n[1]; ++j) {
            const auto p = domain.position(0, j, k);
            const double py = p[1] / domain.dx(), pz = p[2] / domain.dx();
            for (long i = 0; i < n[0]; ++i) {
                if (lat.solid(i, j, k)) continue;
                for (int q = 1; q < Q; ++q) {
                    if (cy[q] == 0 && cz[q] == 0) continue;
                    if (!lat.solid(i + cx[q], j + cy[q], k + cz[q])) continue;
                    const double a = cy[q] * cy[q] + cz[q] * cz[q];
                    const double b = 2.0 * (py * cy[q] + pz * cz[q]);
                    const double c = py * py + pz * pz - R * R;
                    const double t = (-b + std::sqrt(std::max(0.0, b * b - 4.0 * a * c))) / (2.0 * a);
                    // A fraction outside (1e-12, 1] (a node on the circle, round-off) is clamped: counted.
                    if (clamped && !(t >= 1e-12 && t <= 1.0)) ++*clamped;
                    links.push_back({lat.index(i, j, k), q, std::min(1.0, std::max(t, 1e-12))});
                }
            }
        }
    return links;
}

std::vector<FieldDecl> FluidLBM::provides() const
{
    return {{name() + ".lattice", "slab layout, solid mask, density and velocity on lattice nodes (LatticeFields, lattice units)"}};
}

std::vector<FieldDecl> FluidLBM::needs() const
{
    return {{"*.node_force", "force densities from coupled modules, gathered before collision", true},
            {"*.velocity_nodes", "nodes at which consumers read the velocity each step (refreshed only there)", true},
            {"*.links", "moving-surface links to bounce back (a fluid-membrane coupler's LinkSet)", true},
            {"*.viscosity", "viscosity ratio per node (NodeViscosity, e.g. cytoplasm/plasma inside cells); at most one", true}};
}

void FluidLBM::setup(Context& ctx)
{
    units_ = ctx.units();
    if (std::abs(units_.dt() - dt_) > 1e-12 * dt_)
        throw Error("module '" + name() + "': the scene's time step differs from the fluid's (dt = " +
                    log::fmt(dt_) + " s); the fluid sets the time scale");
    body_force_ = {units_.to_lattice(gradient_, dim::pressure_gradient), 0.0, 0.0};
    decomp_ = SlabDecomposition(ctx.comm(), domain_.nodes()[0]);
    lattice_ = std::make_unique<AALattice>(domain_, 1.0, std::array<double, 3>{0, 0, 0}, &decomp_);
    if (top_velocity_ != 0.0 || bottom_velocity_ != 0.0) {
        const double top = units_.to_lattice(top_velocity_, dim::velocity);
        const double bottom = units_.to_lattice(bottom_velocity_, dim::velocity);
        const long ny = domain_.nodes()[1];
        lattice_->set_wall_velocity([=](long, long j, long) {
            return std::array<double, 3>{j <= 0 ? bottom : (j >= ny - 1 ? top : 0.0), 0.0, 0.0};
        });
    }
    if (wall_ == "bouzidi") {
        long clamped = 0;
        lattice_->set_wall_links(tube_wall_links(domain_, *lattice_, &clamped), params_.boolean("wall_mass_correction"));
        wall_links_ = decomp_.sum(lattice_->wall_link_count()); // collective: every rank sets up
        wall_fallbacks_ = decomp_.sum(lattice_->wall_link_fallbacks());
        wall_clamped_ = decomp_.sum(clamped);
    }
    const auto n = lattice_->n();
    const long nodes = n[0] * n[1] * n[2];
    LatticeLayout& lay = fields_.layout;
    lay.n = n;
    lay.nx_global = domain_.nodes()[0];
    lay.x_offset = lattice_->x_offset();
    lay.ghost = 1;
    lay.periodic = domain_.periodic();
    lay.solid = MaskView("fluid_lbm::solid", nodes);
    for (long k = 0; k < n[2]; ++k)
        for (long j = 0; j < n[1]; ++j)
            for (long i = 0; i < n[0]; ++i) lay.solid(lay.index(i, j, k)) = lattice_->solid(i, j, k) ? 1 : 0;
    fields_.rho = ScalarView("fluid_lbm::rho", nodes);
    fields_.u = Vec3View("fluid_lbm::u", nodes);
    fields_.lambda = (1.0 / collision_.omega_plus - 0.5) * (1.0 / collision_.omega_minus - 0.5);
    fields_.body_force = body_force_;
    ctx.fields().publish(name() + ".lattice", &fields_, name());
}

std::vector<Access> FluidLBM::access() const
{
    return {Access::reads(Phase::Fluid, "*.node_force"), Access::reads(Phase::Fluid, "*.velocity_nodes"),
            Access::reads(Phase::Fluid, "*.links:set"), Access::reads(Phase::Correct, "*.links:uw_new"),
            Access::reads(Phase::Fluid, "*.viscosity"), Access::writes(Phase::Fluid, name() + ".lattice")};
}

void FluidLBM::connect(Context& ctx)
{
    const auto n = lattice_->n();
    const long nodes = n[0] * n[1] * n[2];
    for (const auto& src : ctx.fields().matching("node_force"))
        force_sources_.push_back(ctx.fields().get<NodeForce*>(src));
    macro_every_step_ = ctx.is_needed(name() + ".lattice");
    for (const auto& src : ctx.fields().matching("velocity_nodes"))
        velocity_nodes_.push_back(ctx.fields().get<NodeList*>(src));
    const auto link_sources = ctx.fields().matching("links");
    if (link_sources.size() > 1)
        throw Error("module '" + name() + "': " + std::to_string(link_sources.size()) + " link sets (" + link_sources[0] +
                    ", " + link_sources[1] + ", ...) bounce back on this fluid; one fluid-membrane coupler can carry "
                    "every membrane's cells: keep one");
    if (!link_sources.empty()) {
        LinkSet* l = ctx.fields().get<LinkSet*>(link_sources[0]);
        lattice_->set_surface_links(l, l->interpolated);
    }
    const auto visc = ctx.fields().matching("viscosity");
    if (visc.size() > 1)
        throw Error("module '" + name() + "': two viscosity fields, '" + visc[0] + "' and '" + visc[1] +
                    "': the fluid takes its per-node viscosity from at most one provider; let one coupler own the "
                    "viscosity ratio (remove the other's, or give it ratio 1)");
    if (visc.size() == 1) {
        viscosity_source_ = visc[0];
        set_viscosity(ctx.fields().get<NodeViscosity*>(visc[0]));
    }
    if (force_sources_.size() > 1) force_sum_ = Kokkos::View<double* [3]>("fluid_lbm::node_force", nodes);
    gather_forces();
    update_macroscopic();
}

void FluidLBM::set_viscosity(const NodeViscosity* v)
{
    lattice_->set_viscosity(v, tau_, params_.string("collision") == "trt" ? lambda_ : 0.0);
}

void FluidLBM::gather_forces()
{
    if (force_sources_.empty()) return;
    // One provider: its view, read directly by the collision (no copy). Several: their sum in a
    // fixed (name) order, a gather without atomics.
    if (force_sources_.size() == 1) {
        node_force_ = force_sources_[0]->f;
        return;
    }
    auto dst = force_sum_;
    Kokkos::deep_copy(dst, force_sources_[0]->f);
    for (std::size_t s = 1; s < force_sources_.size(); ++s) {
        auto src = force_sources_[s]->f;
        Kokkos::parallel_for(
            "fluid_lbm::gather_forces", Kokkos::RangePolicy<ExecSpace>(0, dst.extent(0)), KOKKOS_LAMBDA(const long i) {
                for (int d = 0; d < 3; ++d) dst(i, d) += src(i, d);
            });
    }
    Kokkos::fence();
    node_force_ = dst;
}

void FluidLBM::run(Phase phase, const StepInfo&)
{
    if (phase == Phase::Correct) {
        lattice_->correct_surface_links(); // nothing unless a coupler set new wall velocities
        return;
    }
    if (phase != Phase::Fluid) return;
    gather_forces();
    try {
        lattice_->step(collision_, body_force_, node_force_);
    } catch (const Error& e) {
        if (!lattice_->viscosity()) throw;
        throw Error("module '" + name() + "', viscosity field '" +
                    (viscosity_source_.empty() ? std::string("(set directly)") : viscosity_source_) + "': " + e.what());
    }
    if (!macro_every_step_) return;
    if (velocity_nodes_.empty()) {
        update_macroscopic();
        return;
    }
    // Consumers read only their listed nodes: refresh those (the same values as a full pass) and
    // leave the full pass to output steps (update_macroscopic sees the fields incomplete). A
    // listed node costs about 19 scattered cache lines, a node of the full pass (vectorised,
    // streaming) a fraction of one: past dense_fraction of the nodes the full pass is cheaper.
    const Kokkos::View<double*, Unmanaged> u_flat(fields_.u.data(), fields_.u.span());
    long listed = 0;
    for (const NodeList* l : velocity_nodes_) listed += l->n;
    if (double(listed) > dense_fraction_ * double(fields_.rho.extent(0))) {
        // Solid rows hold the zeros of the allocation (no pass writes them): no clearing needed.
        lattice_->macroscopic(body_force_, node_force_, fields_.rho, u_flat, false);
        macro_step_ = lattice_->steps();
        fields_.step = macro_step_; // current at every node
        ++dense_refreshes_;
        return;
    }
    for (const NodeList* l : velocity_nodes_)
        lattice_->macroscopic_at(body_force_, node_force_, fields_.rho, u_flat, l->nodes, l->n);
    macro_step_ = -1;
    fields_.step = -1; // current only at the listed nodes
}

void FluidLBM::update_macroscopic()
{
    if (macro_step_ == lattice_->steps()) return;
    // The lattice writes u as a flat [node * 3 + d] array: the memory of the [node][3] view.
    const Kokkos::View<double*, Unmanaged> u_flat(fields_.u.data(), fields_.u.span());
    // Solid rows hold the zeros of the allocation (no pass writes them): no clearing needed.
    lattice_->macroscopic(body_force_, node_force_, fields_.rho, u_flat, false);
    macro_step_ = lattice_->steps();
    fields_.step = macro_step_;
}

double FluidLBM::analytic_flow_rate() const
{
    if (gradient_ == 0.0) return 0.0;
    if (domain_.shape() == Shape::Tube) {
        const double R = domain_.tube_radius();
        return pi * gradient_ * R * R * R * R / (8.0 * mu_);
    }
    if (domain_.shape() == Shape::Channel) {
        const double h = domain_.channel_height();
        return gradient_ * h * h * h / (12.0 * mu_) * domain_.nodes()[2] * dx_;
    }
    return 0.0;
}

double FluidLBM::flow_rate()
{
    update_macroscopic();
    // Fixed-order sum over this slab (x fastest), then over ranks: independent of the thread
    // count, and of the rank count to round-off (reductions never feed back into the fields).
    const auto n = lattice_->n();
    double s = 0.0;
    const long nodes = n[0] * n[1] * n[2];
    for (long c = 0; c < nodes; ++c) s += fields_.u(c, 0);
    s = decomp_.sum(s);
    const double ux_mean_volume = s * dx_ * dx_ * dx_ / domain_.length(); // sum u dV / L, lattice velocity
    return ux_mean_volume * dx_ / units_.dt();
}

void FluidLBM::diagnostics(std::vector<std::pair<std::string, double>>& values, std::vector<std::string>& units)
{
    update_macroscopic();
    const auto n = lattice_->n();
    const long nodes = n[0] * n[1] * n[2];
    double mass = 0.0, umax = 0.0, ke = 0.0, ux = 0.0;
    for (long c = 0; c < nodes; ++c) {
        const double r = fields_.rho(c);
        if (r == 0.0) continue;
        mass += r;
        const double a = fields_.u(c, 0), b = fields_.u(c, 1), d = fields_.u(c, 2);
        const double u2 = a * a + b * b + d * d;
        ux += a;
        ke += 0.5 * r * u2;
        umax = std::max(umax, std::sqrt(u2));
    }
    mass = decomp_.sum(mass);
    ke = decomp_.sum(ke);
    ux = decomp_.sum(ux);
    umax = decomp_.max(umax);
    const double vel = dx_ / units_.dt();
    const double q = ux * dx_ * dx_ * dx_ / domain_.length() * vel;
    values.push_back({name() + ".flow_rate", q});
    units.push_back("m^3/s");
    values.push_back({name() + ".flow_rate_analytic", analytic_flow_rate()});
    units.push_back("m^3/s");
    values.push_back({name() + ".mass", mass * units_.mass_unit()});
    units.push_back("kg");
    values.push_back({name() + ".kinetic_energy", ke * units_.to_si(1.0, dim::energy)});
    units.push_back("J");
    values.push_back({name() + ".max_velocity", umax * vel});
    units.push_back("m/s");
    values.push_back({name() + ".max_mach", umax * std::sqrt(3.0)});
    units.push_back("1");
}

void FluidLBM::write_output(OutputWriter& out, const StepInfo&)
{
    update_macroscopic();
    const auto n = lattice_->n();
    const long nodes = n[0] * n[1] * n[2];
    const auto ng = domain_.nodes();
    GridSlab slab{{ng[0], ng[1], ng[2]}, {lattice_->x_offset(), 0, 0}, {n[0], n[1], n[2]}};
    const auto o = domain_.origin();
    GridGeometry g{{o[0] * 1e6, o[1] * 1e6, o[2] * 1e6}, dx_ * 1e6};
    std::vector<double> buf(3 * nodes);
    const double rho_unit = units_.rho_ref(), vel = dx_ / units_.dt();
    for (long c = 0; c < nodes; ++c) buf[c] = fields_.rho(c) * rho_unit;
    out.grid_field("density", buf.data(), slab, 1, "kg/m^3", g);
    for (long c = 0; c < nodes; ++c)
        for (int d = 0; d < 3; ++d) buf[3 * c + d] = fields_.u(c, d) * vel;
    out.grid_field("velocity", buf.data(), slab, 3, "m/s", g);
    const double fscale = units_.scale(dim::pressure_gradient);
    for (long c = 0; c < nodes; ++c)
        for (int d = 0; d < 3; ++d) {
            const bool fluid = fields_.rho(c) != 0.0;
            double f = fluid ? body_force_[d] : 0.0;
            if (fluid && node_force_.extent(0)) f += node_force_(c, d);
            buf[3 * c + d] = f * fscale;
        }
    out.grid_field("force", buf.data(), slab, 3, "N/m^3", g);
    std::vector<unsigned char> mask(nodes);
    for (long k = 0; k < n[2]; ++k)
        for (long j = 0; j < n[1]; ++j)
            for (long i = 0; i < n[0]; ++i) mask[i + n[0] * (j + n[1] * k)] = lattice_->solid(i, j, k) ? 1 : 0;
    out.grid_mask("solid", mask.data(), slab, g);
    if (domain_.shape() == Shape::Tube) write_radial_profile(out.dir(), out.current_file());
}

void FluidLBM::write_radial_profile(const std::string& dir, const std::string& h5file)
{
    // Axial velocity averaged over x and the angle in bins of width about dx, and the shear rate
    // -du/dr by central differences of the binned profile, beside Poiseuille's. Sums over ranks in
    // rank order (MPI reductions); the profile is output only and never feeds back.
    const auto n = lattice_->n();
    const double R = domain_.tube_radius();
    const long nb = std::max(2L, std::lround(R / dx_));
    const double w = R / nb, vel = dx_ / units_.dt();
    std::vector<double> sum(nb, 0.0), cnt(nb, 0.0), r2sum(nb, 0.0);
    for (long k = 0; k < n[2]; ++k)
        for (long j = 0; j < n[1]; ++j) {
            const auto p = domain_.position(0, j, k);
            const double r = std::sqrt(p[1] * p[1] + p[2] * p[2]);
            const long b = std::min(nb - 1, long(r / w));
            for (long i = 0; i < n[0]; ++i) {
                const long c = i + n[0] * (j + n[1] * k);
                if (fields_.rho(c) == 0.0) continue;
                sum[b] += fields_.u(c, 0) * vel;
                cnt[b] += 1.0;
                r2sum[b] += r * r;
            }
        }
    for (long b = 0; b < nb; ++b) {
        sum[b] = decomp_.sum(sum[b]);
        cnt[b] = decomp_.sum(cnt[b]);
        r2sum[b] = decomp_.sum(r2sum[b]);
    }
    std::string base = h5file;
    const auto slash = base.find_last_of('/');
    base = base.substr(slash == std::string::npos ? 0 : slash + 1);
    base = base.substr(0, base.size() - 3); // fields_<step>
    TimeSeries prof(decomp_.comm(), dir + "/radial_" + base.substr(base.find('_') + 1),
                    {"r", "u_x", "u_x_poiseuille", "r_shear", "shear_rate", "shear_rate_poiseuille", "nodes"},
                    {"m", "m/s", "m/s", "m", "1/s", "1/s", "1"});
    // r is the rms radius of a bin's nodes: the node mean of a parabola is its value there, so the
    // comparison with Poiseuille is exact in the binning; the shear rate is the difference quotient
    // of neighbouring bins, exact for a parabola at the midpoint r_shear.
    std::vector<double> u(nb, 0.0), rr(nb, 0.0);
    for (long b = 0; b < nb; ++b)
        if (cnt[b] > 0) {
            u[b] = sum[b] / cnt[b];
            rr[b] = std::sqrt(r2sum[b] / cnt[b]);
        }
    const double G = gradient_;
    for (long b = 0; b < nb; ++b) {
        if (cnt[b] == 0) continue;
        const long hi = (b + 1 < nb && cnt[b + 1] > 0) ? b + 1 : b, lo = hi == b ? b - 1 : b;
        const double rs = lo >= 0 ? 0.5 * (rr[lo] + rr[hi]) : rr[b];
        const double shear = lo >= 0 ? -(u[hi] - u[lo]) / (rr[hi] - rr[lo]) : 0.0;
        prof.append({rr[b], u[b], G * (R * R - rr[b] * rr[b]) / (4.0 * mu_), rs, shear, G * rs / (2.0 * mu_), cnt[b]});
    }
    prof.flush();
}

void FluidLBM::report(Report& r) const
{
    const std::string m = name();
    r.text(m, "collision", params_.string("collision"));
    r.text(m, "wall", wall_);
    if (params_.string("collision") == "trt") r.add(m, "magic", lambda_, "", "TRT Lambda");
    r.text(m, "reynolds_mode", reynolds_mode_);
    r.add(m, "tau", tau_, "", "relaxation time");
    if (!viscosity_source_.empty()) r.text(m, "viscosity_field", viscosity_source_);
    const auto tb = AALattice::tau_bounds(params_.string("collision") == "trt" ? lambda_ : 0.0);
    r.add(m, "viscosity_ratio_min", (tb[0] - 0.5) / (tau_ - 0.5), "", "smallest per-node viscosity ratio accepted");
    r.add(m, "viscosity_ratio_max", (tb[1] - 0.5) / (tau_ - 0.5), "", "largest per-node viscosity ratio accepted");
    r.add(m, "nu_lattice", (tau_ - 0.5) / 3.0, "", "lattice kinematic viscosity (tau - 1/2)/3");
    r.add(m, "dt", dt_, "s", "time step");
    r.add(m, "dx", dx_, "m", "lattice spacing");
    r.add(m, "viscosity", mu_, "Pa s", "dynamic viscosity");
    r.add(m, "density_physical", rho_phys_, "kg/m^3");
    r.add(m, "density_simulated", rho_sim_, "kg/m^3", "raised by the Reynolds relaxation");
    r.add(m, "reynolds_physical", re_phys_, "", "rho u_max d / mu at the physical density");
    r.add(m, "reynolds", re_, "", "simulated");
    r.add(m, "wall_shear_rate", shear_rate_, "1/s");
    r.add(m, "pressure_gradient", gradient_, "Pa/m", "body force density driving the flow");
    r.add(m, "u_max", u_char_, "m/s", "Poiseuille centre-line velocity");
    r.add(m, "u_max_lattice", u_char_ * dt_ / dx_, "", "u_max dt/dx");
    r.add(m, "mach", mach_, "", "sqrt(3) u_max dt/dx");
    r.add(m, "body_force_lattice", gradient_ * dt_ * dt_ / (rho_sim_ * dx_), "", "G dt^2/(rho dx)");
    if (shear_rate_ > 0) r.add(m, "steps_per_shear_time", 1.0 / (shear_rate_ * dt_), "", "steps per 1/gamma_w");
    r.add(m, "fluid_nodes", double(fluid_nodes_estimate_), "", "lattice nodes in the fluid");
    if (wall_ == "bouzidi" && lattice_) {
        r.add(m, "wall_links", double(wall_links_), "", "interpolated (Bouzidi) wall links");
        r.add(m, "wall_link_fallbacks", double(wall_fallbacks_), "",
              "links with q < 1/2 beside a one-node gap, taken half-way (first order there)");
        r.add(m, "wall_link_fractions_clamped", double(wall_clamped_), "", "cut fractions outside (1e-12, 1] clamped into it");
    }
    r.add(m, "viscous_time", std::pow(0.5 * domain_.width(), 2) * rho_sim_ / mu_, "s",
          "R^2/nu: time to develop the flow");
}

void FluidLBM::write_checkpoint(CheckpointWriter& w)
{
    // Populations of the owned nodes in the AA layout of the current parity (the step count says
    // which), global shape [Q][nz][ny][nx], so a checkpoint restarts on any number of ranks.
    const auto n = lattice_->n(), ng = domain_.nodes();
    lattice_->flush_pending_to_owners(); // surface links' values bound for a neighbour's slots
    const auto block = lattice_->pack_state();
    w.attribute(name(), "steps", double(lattice_->steps()));
    w.attribute(name(), "links_ready", lattice_->links_ready() ? 1.0 : 0.0);
    w.attribute(name(), "lattice", log::fmt(ng[0], "x", ng[1], "x", ng[2], " ", params_.string("collision"), " ", wall_));
    w.slab(name(), "populations", block.data(), {Q, ng[2], ng[1], ng[0]}, {0, 0, 0, lattice_->x_offset()},
           {Q, n[2], n[1], n[0]});
}

void FluidLBM::read_checkpoint(const CheckpointReader& r)
{
    const auto n = lattice_->n(), ng = domain_.nodes();
    const std::string expect = log::fmt(ng[0], "x", ng[1], "x", ng[2], " ", params_.string("collision"), " ", wall_);
    if (!r.has(name(), "populations"))
        throw Error("checkpoint " + r.path() + " has no state for module '" + name() + "'");
    const std::string got = r.attribute_string(name(), "lattice");
    if (got != expect)
        throw Error("checkpoint " + r.path() + " holds a fluid '" + got + "', the deck builds '" + expect +
                    "': restart with the deck the checkpoint was written with");
    std::vector<double> block(std::size_t(Q) * n[0] * n[1] * n[2]);
    r.slab(name(), "populations", block.data(), {Q, ng[2], ng[1], ng[0]}, {0, 0, 0, lattice_->x_offset()},
           {Q, n[2], n[1], n[0]});
    lattice_->set_steps(long(r.attribute_real(name(), "steps")));
    lattice_->unpack_state(block);
    lattice_->set_links_ready(r.attribute_real(name(), "links_ready") != 0.0);
    macro_step_ = -1;
    update_macroscopic();
}

double FluidLBM::memory_bytes() const
{
    const auto n = domain_.nodes();
    const double padded = double(n[0] + 2) * (n[1] + 2) * (n[2] + 2);
    const double nodes = double(n[0]) * n[1] * n[2];
    return padded * (Q * 8.0 + 1.0) + nodes * 8.0 * (4.0 + (force_sources_.empty() ? 0.0 : 3.0));
}

} // namespace hemoscale::fluid_lbm
