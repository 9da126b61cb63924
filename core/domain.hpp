// hemoscale — core/domain.hpp
/// \file
/// \brief The scene's geometry: a periodic box, a planar channel or a straight tube along x,
/// its lattice (spacing dx, node counts) and its walls, shared by every module.
///
/// Lattice nodes sit at x_i = origin + i*dx. Walls lie half-way between the last fluid node and
/// the first solid node for the planar channel, and on the true circle r = R for the tube (whose
/// staircase approximation is the fluid's business). The flow axis is always x, periodic.
#pragma once
#include "parameters.hpp"
#include "wall.hpp"

#include <array>
#include <string>

namespace hemoscale {

enum class Shape { Box, Channel, Tube };

class Domain {
public:
    static ParameterSchema schema();
    Domain() = default;
    explicit Domain(const Parameters& p);
    /// Direct construction (tests): sizes in metres. Box: length x width x height;
    /// Channel: walls normal to y at distance `height`; Tube: diameter = width.
    static Domain make(Shape shape, double dx, double length, double width, double height);

    Shape shape() const { return shape_; }
    std::string shape_name() const;
    double dx() const { return dx_; }                   ///< m
    std::array<long, 3> nodes() const { return n_; }    ///< lattice nodes along x, y, z
    long node_count() const { return n_[0] * n_[1] * n_[2]; }
    std::array<bool, 3> periodic() const;
    std::array<double, 3> origin() const { return origin_; } ///< position of node (0,0,0), m
    double length() const { return n_[0] * dx_; }       ///< periodic length along x, m
    double tube_radius() const { return radius_; }      ///< m (Tube)
    double channel_height() const { return height_; }   ///< wall-to-wall distance, m (Channel)
    /// Width across the flow (tube diameter or channel height): the scene's length scale.
    double width() const;
    /// Position of a node (m); the tube axis and the channel mid-plane are at y = z = 0.
    std::array<double, 3> position(long i, long j, long k) const
    {
        return {origin_[0] + i * dx_, origin_[1] + j * dx_, origin_[2] + k * dx_};
    }
    /// True where a node lies outside the fluid (staircase / half-way rule).
    bool solid(long i, long j, long k) const;
    /// Signed distance (m) from a point to the wall, positive in the fluid (inf for a box).
    double wall_distance(const std::array<double, 3>& x) const;
    /// The wall geometry (SI, axis at y = z = 0) for kernels: core/wall.hpp.
    Wall wall() const;
    /// Fluid volume of the exact geometry (m^3).
    double fluid_volume() const;

private:
    Shape shape_ = Shape::Box;
    double dx_ = 0.5e-6, radius_ = 0.0, height_ = 0.0;
    std::array<long, 3> n_{1, 1, 1};
    std::array<double, 3> origin_{0, 0, 0};
};

} // namespace hemoscale
