// hemoscale — core/units.hpp
/// \file
/// \brief Physical quantities with units, parsed from decks, and the lattice unit system.
///
/// Decks are in physical units ("20 um", "1.2 cP", "1025 kg/m^3"). Everything is converted to SI
/// at parse time, and to lattice units once at set-up through UnitSystem; kernels never see SI.
#pragma once
#include <array>
#include <string>

namespace hemoscale {

constexpr double k_boltzmann = 1.380649e-23; ///< J/K (exact, SI 2019)
constexpr double pi = 3.14159265358979323846;

/// Exponents of (metre, kilogram, second, kelvin).
struct Dimension {
    std::array<int, 4> e{0, 0, 0, 0};
    constexpr Dimension() = default;
    constexpr Dimension(int m, int kg, int s, int K) : e{m, kg, s, K} {}
    bool operator==(const Dimension& o) const { return e == o.e; }
    bool operator!=(const Dimension& o) const { return !(*this == o); }
    Dimension operator*(const Dimension& o) const;
    Dimension operator/(const Dimension& o) const;
    Dimension pow(int p) const;
    std::string str() const; ///< e.g. "m^2 s^-1"; "1" for dimensionless
};

namespace dim {
constexpr Dimension none{0, 0, 0, 0};
constexpr Dimension length{1, 0, 0, 0};
constexpr Dimension inverse_length{-1, 0, 0, 0};
constexpr Dimension time{0, 0, 1, 0};
constexpr Dimension rate{0, 0, -1, 0};
constexpr Dimension mass{0, 1, 0, 0};
constexpr Dimension temperature{0, 0, 0, 1};
constexpr Dimension density{-3, 1, 0, 0};
constexpr Dimension velocity{1, 0, -1, 0};
constexpr Dimension dynamic_viscosity{-1, 1, -1, 0};   // Pa s
constexpr Dimension kinematic_viscosity{2, 0, -1, 0};  // m^2/s
constexpr Dimension force{1, 1, -2, 0};                // N
constexpr Dimension energy{2, 1, -2, 0};               // J
constexpr Dimension pressure{-1, 1, -2, 0};            // Pa
constexpr Dimension pressure_gradient{-2, 1, -2, 0};   // Pa/m, also N/m^3 (force density)
constexpr Dimension tension{0, 1, -2, 0};              // N/m (shear modulus of a membrane)
constexpr Dimension diffusivity{2, 0, -1, 0};          // m^2/s
} // namespace dim

/// A parsed unit expression: value_si = number * factor.
struct Unit {
    double factor = 1.0;
    Dimension dimension;
};

/// Parse a unit expression: products with '*', ' ' or '.', quotients with '/', powers with '^'
/// (negative allowed), e.g. "um", "µm", "Pa*s", "cP", "kg/m^3", "1/s", "s^-1", "uN/m", "dyn/cm".
/// Throws hemoscale::Error naming the unknown symbol and the known ones.
Unit parse_unit(const std::string& text);

/// Parse "20 um" / "1.2e-3 Pa s" / "310 K" into an SI value of the expected dimension.
/// A bare number is read in `default_unit`. Throws hemoscale::Error on a wrong dimension
/// ("expected a length (m), got a time (s)") or malformed text.
double parse_quantity(const std::string& text, const Dimension& expected, const std::string& default_unit);

/// Human name of a dimension ("length", "dynamic viscosity", ...) or its exponent string.
std::string dimension_name(const Dimension& d);

/// Format an SI value in a chosen unit, e.g. format_quantity(2e-5, "um") == "20 um".
std::string format_quantity(double value_si, const std::string& unit);

/// Lattice units: dx [m], dt [s] and a mass unit rho_ref*dx^3 [kg]. A quantity of dimension
/// m^a kg^b s^c converts by value / (dx^a * (rho_ref dx^3)^b * dt^c); kelvin is not scaled
/// (temperatures enter the numerics only as k_B T, an energy).
class UnitSystem {
public:
    UnitSystem() = default;
    UnitSystem(double dx, double dt, double rho_ref);
    double dx() const { return dx_; }
    double dt() const { return dt_; }
    double rho_ref() const { return rho_; }
    double mass_unit() const { return rho_ * dx_ * dx_ * dx_; }
    double scale(const Dimension& d) const; ///< SI value of one lattice unit of dimension d
    double to_lattice(double value_si, const Dimension& d) const { return value_si / scale(d); }
    double to_si(double value_lattice, const Dimension& d) const { return value_lattice * scale(d); }

private:
    double dx_ = 1.0, dt_ = 1.0, rho_ = 1.0;
};

} // namespace hemoscale
