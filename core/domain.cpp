// hemoscale — core/domain.cpp
#include "domain.hpp"

#include "log.hpp"

#include <cmath>
#include <limits>

namespace hemoscale {

ParameterSchema Domain::schema()
{
    ParameterSchema s("domain", "Geometry of the scene. The flow axis is x and periodic.");
    s.choice("shape", {"box", "channel", "tube"},
             "box: periodic in x, y, z; channel: walls normal to y, periodic in x and z; tube: a straight tube along x.")
        .required();
    s.quantity("dx", dim::length, "um",
               "Lattice spacing. 0.5 um is about the edge length of the paper's 613-vertex RBC mesh.")
        .default_value("0.5 um")
        .min(0.0, false, "the lattice spacing must be positive");
    s.quantity("length", dim::length, "um", "Periodic length along the flow axis x.")
        .required()
        .min(0.0, false, "the domain must have a positive length");
    s.quantity("diameter", dim::length, "um", "Tube diameter (shape: tube).")
        .min(0.0, false, "the tube must have a positive diameter");
    s.quantity("height", dim::length, "um", "Wall-to-wall distance (channel) or box extent along y (box).")
        .min(0.0, false, "the height must be positive");
    s.quantity("width", dim::length, "um", "Extent along z (box and channel).")
        .min(0.0, false, "the width must be positive");
    return s;
}

namespace {
long count_nodes(const Parameters& p, const std::string& key, double value, double dx)
{
    const double n = value / dx;
    const long rounded = std::lround(n);
    if (rounded < 2)
        p.fail(key, log::fmt("spans only ", n, " lattice spacings (dx = ", dx * 1e6,
                             " um); it needs at least 2: make it larger or dx smaller"));
    if (std::abs(n - rounded) > 1e-6 * n)
        log::warn(log::fmt(p.where(key).str(), ": ", key, " = ", value * 1e6, " um is not a multiple of dx = ",
                           dx * 1e6, " um; using ", rounded * dx * 1e6, " um"));
    return rounded;
}
} // namespace

Domain::Domain(const Parameters& p)
{
    const std::string shape = p.string("shape");
    dx_ = p.real("dx");
    auto need = [&](const std::string& key) {
        if (!p.has(key)) p.fail(key, "is required for shape '" + shape + "'");
        return p.real(key);
    };
    auto forbid = [&](const std::string& key, const std::string& why) {
        if (p.given(key)) p.fail(key, "is not used by shape '" + shape + "' (" + why + "); remove it");
    };
    const long nx = count_nodes(p, "length", p.real("length"), dx_);
    if (shape == "tube") {
        shape_ = Shape::Tube;
        forbid("height", "a tube is set by its diameter");
        forbid("width", "a tube is set by its diameter");
        const double d = need("diameter");
        const long nd = count_nodes(p, "diameter", d, dx_);
        radius_ = 0.5 * d;
        // One solid layer beyond the wall on each side; node centres symmetric about the axis.
        n_ = {nx, nd + 2, nd + 2};
        origin_ = {0.0, -0.5 * (n_[1] - 1) * dx_, -0.5 * (n_[2] - 1) * dx_};
    } else if (shape == "channel") {
        shape_ = Shape::Channel;
        forbid("diameter", "use height for the wall distance");
        const long nh = count_nodes(p, "height", need("height"), dx_);
        const long nz = count_nodes(p, "width", need("width"), dx_);
        height_ = nh * dx_;
        n_ = {nx, nh + 2, nz};
        origin_ = {0.0, -0.5 * (n_[1] - 1) * dx_, 0.0};
    } else {
        shape_ = Shape::Box;
        forbid("diameter", "a box has no walls");
        n_ = {nx, count_nodes(p, "height", need("height"), dx_), count_nodes(p, "width", need("width"), dx_)};
        origin_ = {0.0, 0.0, 0.0};
    }
}

Domain Domain::make(Shape shape, double dx, double length, double width, double height)
{
    Domain d;
    d.shape_ = shape;
    d.dx_ = dx;
    const long nx = std::lround(length / dx);
    if (shape == Shape::Tube) {
        const long nd = std::lround(width / dx);
        d.radius_ = 0.5 * nd * dx;
        d.n_ = {nx, nd + 2, nd + 2};
        d.origin_ = {0.0, -0.5 * (nd + 1) * dx, -0.5 * (nd + 1) * dx};
    } else if (shape == Shape::Channel) {
        const long nh = std::lround(height / dx);
        d.height_ = nh * dx;
        d.n_ = {nx, nh + 2, std::lround(width / dx)};
        d.origin_ = {0.0, -0.5 * (nh + 1) * dx, 0.0};
    } else {
        d.n_ = {nx, std::lround(height / dx), std::lround(width / dx)};
    }
    return d;
}

std::string Domain::shape_name() const
{
    switch (shape_) {
    case Shape::Box: return "box";
    case Shape::Channel: return "channel";
    case Shape::Tube: return "tube";
    }
    return "?";
}

std::array<bool, 3> Domain::periodic() const
{
    switch (shape_) {
    case Shape::Box: return {true, true, true};
    case Shape::Channel: return {true, false, true};
    case Shape::Tube: return {true, false, false};
    }
    return {true, true, true};
}

double Domain::width() const
{
    switch (shape_) {
    case Shape::Tube: return 2.0 * radius_;
    case Shape::Channel: return height_;
    case Shape::Box: return n_[1] * dx_;
    }
    return 0.0;
}

bool Domain::solid(long i, long j, long k) const
{
    const auto x = position(i, j, k);
    switch (shape_) {
    case Shape::Box: return false;
    case Shape::Channel: return std::abs(x[1]) > 0.5 * height_;
    case Shape::Tube: return x[1] * x[1] + x[2] * x[2] > radius_ * radius_;
    }
    return false;
}

double Domain::wall_distance(const std::array<double, 3>& x) const
{
    if (shape_ == Shape::Box) return std::numeric_limits<double>::infinity();
    const Wall w = wall();
    const double p[3] = {x[0], x[1], x[2]};
    double r, n[3];
    hemoscale::wall_distance(w, p, r, n); // core/wall.hpp
    return r;
}

Wall Domain::wall() const
{
    return {shape_ == Shape::Tube ? 2 : (shape_ == Shape::Channel ? 1 : 0), radius_, height_};
}

double Domain::fluid_volume() const
{
    switch (shape_) {
    case Shape::Box: return length() * n_[1] * dx_ * n_[2] * dx_;
    case Shape::Channel: return length() * height_ * n_[2] * dx_;
    case Shape::Tube: return length() * pi * radius_ * radius_;
    }
    return 0.0;
}

} // namespace hemoscale
