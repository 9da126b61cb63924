// hemoscale — tests/unit/core/test_units.cpp: unit expressions, quantities, lattice unit system.
#include "core/error.hpp"
#include "core/units.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace hemoscale;

namespace {

// Relative comparison for values spanning many decades.
::testing::AssertionResult rel_eq(double a, double b, double tol = 1e-12)
{
    if (std::fabs(a - b) <= tol * std::fabs(b)) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << a << " != " << b << " (rel tol " << tol << ")";
}

std::string error_of(const std::string& text, const Dimension& d, const std::string& unit)
{
    try {
        parse_quantity(text, d, unit);
    } catch (const Error& e) {
        return e.what();
    }
    return "<no error>";
}

} // namespace

TEST(Dimension, Arithmetic)
{
    EXPECT_EQ(dim::length * dim::rate, dim::velocity);
    EXPECT_EQ(dim::force / dim::length.pow(2), dim::pressure);
    EXPECT_EQ(dim::pressure * dim::time, dim::dynamic_viscosity);
    EXPECT_EQ(dim::dynamic_viscosity / dim::density, dim::kinematic_viscosity);
    EXPECT_EQ(dim::length.pow(-1), dim::inverse_length);
    EXPECT_EQ(dim::force / dim::length, dim::tension);
    EXPECT_NE(dim::force, dim::energy);
}

TEST(Dimension, Str)
{
    EXPECT_EQ(dim::none.str(), "1");
    EXPECT_EQ(dim::length.str(), "m");
    EXPECT_EQ(dim::kinematic_viscosity.str(), "m^2 s^-1");
    EXPECT_EQ(dim::dynamic_viscosity.str(), "m^-1 kg s^-1");
    EXPECT_EQ(dim::temperature.str(), "K");
    EXPECT_EQ(Dimension(3, 0, 0, 0).str(), "m^3");
}

TEST(DimensionName, KnownAndUnknown)
{
    EXPECT_EQ(dimension_name(dim::length), "length");
    EXPECT_EQ(dimension_name(dim::time), "time");
    EXPECT_EQ(dimension_name(dim::rate), "rate");
    EXPECT_EQ(dimension_name(dim::dynamic_viscosity), "dynamic viscosity");
    EXPECT_EQ(dimension_name(dim::kinematic_viscosity), "kinematic viscosity or diffusivity");
    EXPECT_EQ(dimension_name(dim::diffusivity), "kinematic viscosity or diffusivity");
    EXPECT_EQ(dimension_name(dim::density), "density");
    EXPECT_EQ(dimension_name(dim::velocity), "velocity");
    EXPECT_EQ(dimension_name(dim::force), "force");
    EXPECT_EQ(dimension_name(dim::energy), "energy");
    EXPECT_EQ(dimension_name(dim::pressure), "pressure");
    EXPECT_EQ(dimension_name(dim::pressure_gradient), "pressure gradient or force density");
    EXPECT_EQ(dimension_name(dim::tension), "tension (force per length)");
    EXPECT_EQ(dimension_name(dim::mass), "mass");
    EXPECT_EQ(dimension_name(dim::temperature), "temperature");
    EXPECT_EQ(dimension_name(dim::inverse_length), "inverse length");
    EXPECT_EQ(dimension_name(dim::none), "dimensionless");
    EXPECT_EQ(dimension_name(Dimension(3, 0, 0, 0)), "m^3");
}

TEST(ParseUnit, Lengths)
{
    EXPECT_TRUE(rel_eq(parse_unit("m").factor, 1.0));
    EXPECT_TRUE(rel_eq(parse_unit("um").factor, 1e-6));
    EXPECT_TRUE(rel_eq(parse_unit("\xC2\xB5m").factor, 1e-6)); // micro sign
    EXPECT_TRUE(rel_eq(parse_unit("\xCE\xBCm").factor, 1e-6)); // Greek mu
    EXPECT_TRUE(rel_eq(parse_unit("nm").factor, 1e-9));
    EXPECT_TRUE(rel_eq(parse_unit("mm").factor, 1e-3));
    EXPECT_TRUE(rel_eq(parse_unit("cm").factor, 1e-2));
    for (const char* u : {"m", "um", "nm", "mm", "cm", "\xC2\xB5m"})
        EXPECT_EQ(parse_unit(u).dimension, dim::length) << u;
}

TEST(ParseUnit, TimesMassesTemperature)
{
    EXPECT_TRUE(rel_eq(parse_unit("s").factor, 1.0));
    EXPECT_TRUE(rel_eq(parse_unit("ms").factor, 1e-3));
    EXPECT_TRUE(rel_eq(parse_unit("us").factor, 1e-6));
    EXPECT_TRUE(rel_eq(parse_unit("\xC2\xB5s").factor, 1e-6));
    EXPECT_TRUE(rel_eq(parse_unit("ns").factor, 1e-9));
    EXPECT_EQ(parse_unit("ms").dimension, dim::time);
    EXPECT_TRUE(rel_eq(parse_unit("kg").factor, 1.0));
    EXPECT_TRUE(rel_eq(parse_unit("g").factor, 1e-3));
    EXPECT_EQ(parse_unit("g").dimension, dim::mass);
    EXPECT_TRUE(rel_eq(parse_unit("K").factor, 1.0));
    EXPECT_EQ(parse_unit("K").dimension, dim::temperature);
}

TEST(ParseUnit, ForcesEnergiesPressures)
{
    EXPECT_TRUE(rel_eq(parse_unit("N").factor, 1.0));
    EXPECT_TRUE(rel_eq(parse_unit("pN").factor, 1e-12));
    EXPECT_TRUE(rel_eq(parse_unit("nN").factor, 1e-9));
    EXPECT_TRUE(rel_eq(parse_unit("uN").factor, 1e-6));
    EXPECT_TRUE(rel_eq(parse_unit("\xC2\xB5N").factor, 1e-6));
    EXPECT_TRUE(rel_eq(parse_unit("mN").factor, 1e-3));
    for (const char* u : {"dyn", "dyne", "dynes"}) {
        EXPECT_TRUE(rel_eq(parse_unit(u).factor, 1e-5)) << u;
        EXPECT_EQ(parse_unit(u).dimension, dim::force) << u;
    }
    EXPECT_EQ(parse_unit("pN").dimension, dim::force);
    EXPECT_EQ(parse_unit("J").dimension, dim::energy);
    EXPECT_EQ(parse_unit("N m").dimension, dim::energy);
    EXPECT_TRUE(rel_eq(parse_unit("pN nm").factor, 1e-21));
    EXPECT_TRUE(rel_eq(parse_unit("Pa").factor, 1.0));
    EXPECT_TRUE(rel_eq(parse_unit("mPa").factor, 1e-3));
    EXPECT_TRUE(rel_eq(parse_unit("kPa").factor, 1e3));
    EXPECT_EQ(parse_unit("kPa").dimension, dim::pressure);
    EXPECT_EQ(parse_unit("N/m^2").dimension, dim::pressure);
}

TEST(ParseUnit, Viscosities)
{
    // 1 cP = 1 mPa s = 1e-3 Pa s; 1 P = 0.1 Pa s.
    for (const char* u : {"cP", "mPa*s", "mPa s", "mPa.s", "mPa\xC2\xB7s"}) {
        EXPECT_TRUE(rel_eq(parse_unit(u).factor, 1e-3)) << u;
        EXPECT_EQ(parse_unit(u).dimension, dim::dynamic_viscosity) << u;
    }
    EXPECT_TRUE(rel_eq(parse_unit("P").factor, 0.1));
    EXPECT_TRUE(rel_eq(parse_unit("Pa s").factor, 1.0));
    EXPECT_EQ(parse_unit("m^2/s").dimension, dim::kinematic_viscosity);
    EXPECT_TRUE(rel_eq(parse_unit("um^2/s").factor, 1e-12));
    EXPECT_TRUE(rel_eq(parse_unit("cm^2/s").factor, 1e-4));
}

TEST(ParseUnit, CompoundExpressions)
{
    EXPECT_EQ(parse_unit("1/s").dimension, dim::rate);
    EXPECT_TRUE(rel_eq(parse_unit("1/s").factor, 1.0));
    EXPECT_EQ(parse_unit("s^-1").dimension, dim::rate);
    EXPECT_EQ(parse_unit("s^(-1)").dimension, dim::rate);
    EXPECT_TRUE(rel_eq(parse_unit("ms^-1").factor, 1e3));
    EXPECT_EQ(parse_unit("kg/m^3").dimension, dim::density);
    EXPECT_TRUE(rel_eq(parse_unit("g/cm^3").factor, 1e3));
    EXPECT_EQ(parse_unit("1/um").dimension, dim::inverse_length);
    EXPECT_TRUE(rel_eq(parse_unit("1/um").factor, 1e6));
    EXPECT_EQ(parse_unit("uN/m").dimension, dim::tension);
    EXPECT_TRUE(rel_eq(parse_unit("uN/m").factor, 1e-6));
    EXPECT_EQ(parse_unit("dyn/cm").dimension, dim::tension);
    EXPECT_TRUE(rel_eq(parse_unit("dyn/cm").factor, 1e-3));
    EXPECT_EQ(parse_unit("Pa/m").dimension, dim::pressure_gradient);
    EXPECT_EQ(parse_unit("N/m^3").dimension, dim::pressure_gradient);
    EXPECT_EQ(parse_unit("um/s").dimension, dim::velocity);
    EXPECT_EQ(parse_unit("kg m^-3").dimension, dim::density);
    EXPECT_EQ(parse_unit("m/s/s").dimension, parse_unit("m s^-2").dimension);
    EXPECT_TRUE(rel_eq(parse_unit("um/ms/ms").factor, 1.0));
    EXPECT_EQ(parse_unit("kg / (m s)").dimension, dim::dynamic_viscosity);
    EXPECT_EQ(parse_unit("\xC2\xB5m\xC2\xB2").dimension, dim::length.pow(2)); // µm²
    EXPECT_TRUE(rel_eq(parse_unit("\xC2\xB5m\xC2\xB2").factor, 1e-12));
    EXPECT_EQ(parse_unit("").dimension, dim::none);
}

TEST(ParseUnit, UnknownSymbolListsKnownOnes)
{
    try {
        parse_unit("furlong/s");
        FAIL() << "no error";
    } catch (const Error& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("unknown unit 'furlong'"), std::string::npos) << m;
        EXPECT_NE(m.find("known units:"), std::string::npos) << m;
        EXPECT_NE(m.find("um"), std::string::npos) << m;
        EXPECT_NE(m.find("cP"), std::string::npos) << m;
        EXPECT_NE(m.find("dyn"), std::string::npos) << m;
    }
    EXPECT_THROW(parse_unit("mPas"), Error); // must be written "mPa s"
    EXPECT_THROW(parse_unit("L"), Error);
}

TEST(ParseUnit, MalformedExpressions)
{
    EXPECT_THROW(parse_unit("m^"), Error);
    EXPECT_THROW(parse_unit("m^x"), Error);
    EXPECT_THROW(parse_unit("kg//m"), Error);
    EXPECT_THROW(parse_unit("kg/"), Error);
    EXPECT_THROW(parse_unit("(m"), Error);
    EXPECT_THROW(parse_unit("m2"), Error);
    EXPECT_THROW(parse_unit("m)"), Error);
}

TEST(ParseQuantity, Values)
{
    EXPECT_TRUE(rel_eq(parse_quantity("20 um", dim::length, "um"), 20e-6));
    EXPECT_TRUE(rel_eq(parse_quantity("20um", dim::length, "m"), 20e-6));
    EXPECT_TRUE(rel_eq(parse_quantity("20 \xC2\xB5m", dim::length, "m"), 20e-6));
    EXPECT_TRUE(rel_eq(parse_quantity("1.2e-3 Pa s", dim::dynamic_viscosity, "cP"), 1.2e-3));
    EXPECT_TRUE(rel_eq(parse_quantity("1.2 cP", dim::dynamic_viscosity, "Pa s"), 1.2e-3));
    EXPECT_TRUE(rel_eq(parse_quantity("310 K", dim::temperature, "K"), 310.0));
    EXPECT_TRUE(rel_eq(parse_quantity("-5 um", dim::length, "um"), -5e-6));
    EXPECT_TRUE(rel_eq(parse_quantity("  +2.5e1 ms ", dim::time, "s"), 0.025));
    EXPECT_TRUE(rel_eq(parse_quantity(".5 mm", dim::length, "m"), 5e-4));
    EXPECT_TRUE(rel_eq(parse_quantity("1025 kg/m^3", dim::density, "kg/m^3"), 1025.0));
    EXPECT_TRUE(rel_eq(parse_quantity("100 1/s", dim::rate, "1/s"), 100.0));
    EXPECT_TRUE(rel_eq(parse_quantity("100 s^-1", dim::rate, "1/s"), 100.0));
}

TEST(ParseQuantity, BareNumberUsesDefaultUnit)
{
    EXPECT_TRUE(rel_eq(parse_quantity("20", dim::length, "um"), 20e-6));
    EXPECT_TRUE(rel_eq(parse_quantity("1.2", dim::dynamic_viscosity, "cP"), 1.2e-3));
    EXPECT_TRUE(rel_eq(parse_quantity("0.5", dim::none, ""), 0.5));
    EXPECT_TRUE(rel_eq(parse_quantity("45 %", dim::none, ""), 0.45));
}

TEST(ParseQuantity, Conversions)
{
    EXPECT_TRUE(rel_eq(parse_quantity("1 cP", dim::dynamic_viscosity, "cP") /
                           parse_quantity("1 Pa s", dim::dynamic_viscosity, "cP"),
                       1e-3));
    EXPECT_TRUE(rel_eq(parse_quantity("1 dyn/cm", dim::tension, "N/m"), 1e-3));
    EXPECT_TRUE(rel_eq(parse_quantity("0.0063 dyn/cm", dim::tension, "uN/m"), 6.3e-6));
    EXPECT_TRUE(rel_eq(parse_quantity("6.3 uN/m", dim::tension, "uN/m"), 6.3e-6));
    EXPECT_TRUE(rel_eq(parse_quantity("1 g/cm^3", dim::density, "kg/m^3"), 1000.0));
    // µm <-> m round trip through text.
    const double v = parse_quantity("7.5 um", dim::length, "um");
    EXPECT_EQ(format_quantity(v, "um"), "7.5 um");
    EXPECT_EQ(format_quantity(v, "m"), "7.5e-06 m");
    EXPECT_TRUE(rel_eq(parse_quantity(format_quantity(v, "m"), dim::length, "um"), v));
}

TEST(ParseQuantity, DimensionMismatch)
{
    EXPECT_EQ(error_of("3 s", dim::length, "um"), "expected a length (m), got a time (s) in '3 s'");
    const std::string m = error_of("1.2 cP", dim::kinematic_viscosity, "m^2/s");
    EXPECT_NE(m.find("expected a kinematic viscosity or diffusivity (m^2 s^-1), got a dynamic viscosity"),
              std::string::npos)
        << m;
    EXPECT_NE(error_of("5 pN", dim::energy, "J").find("expected an energy"), std::string::npos);
    EXPECT_NE(error_of("5 um^3", dim::length, "um").find("got a quantity in m^3"), std::string::npos);
}

TEST(ParseQuantity, MalformedText)
{
    EXPECT_NE(error_of("um", dim::length, "um").find("expected a number and a unit, e.g. '1.5 um'"), std::string::npos);
    EXPECT_NE(error_of("", dim::length, "um").find("cannot read"), std::string::npos);
    EXPECT_NE(error_of("20 parsecs", dim::length, "um").find("unknown unit 'parsecs'"), std::string::npos);
    EXPECT_THROW(parse_quantity("1e999 m", dim::length, "m"), Error);
    EXPECT_THROW(parse_quantity("nan m", dim::length, "m"), Error);
}

TEST(FormatQuantity, SignificantDigits)
{
    EXPECT_EQ(format_quantity(2e-5, "um"), "20 um");
    EXPECT_EQ(format_quantity(1.2e-3, "cP"), "1.2 cP");
    EXPECT_EQ(format_quantity(1.23456789e-6, "um"), "1.23457 um");
    EXPECT_EQ(format_quantity(310, "K"), "310 K");
    EXPECT_EQ(format_quantity(-5e-6, "um"), "-5 um");
    EXPECT_EQ(format_quantity(6.3e-6, "dyn/cm"), "0.0063 dyn/cm");
    EXPECT_EQ(format_quantity(0.25, ""), "0.25");
}

// Lattice units for the tube benchmark: dx = 0.5 um, dt = 3.5587e-8 s, rho_ref = 1025 kg/m^3.
class Lattice : public ::testing::Test {
protected:
    UnitSystem u{0.5e-6, 3.5587e-8, 1025.0};
};

TEST_F(Lattice, Scales)
{
    EXPECT_DOUBLE_EQ(u.scale(dim::length), 0.5e-6);
    EXPECT_DOUBLE_EQ(u.scale(dim::time), 3.5587e-8);
    EXPECT_DOUBLE_EQ(u.scale(dim::mass), 1025.0 * 0.125e-18);
    EXPECT_DOUBLE_EQ(u.mass_unit(), 1025.0 * 0.125e-18);
    EXPECT_DOUBLE_EQ(u.scale(dim::density), 1025.0);
    EXPECT_DOUBLE_EQ(u.scale(dim::none), 1.0);
    EXPECT_DOUBLE_EQ(u.scale(dim::temperature), 1.0); // kelvin is not scaled
}

TEST_F(Lattice, HandComputedConversions)
{
    // nu_lat = nu dt / dx^2
    EXPECT_TRUE(rel_eq(u.to_lattice(1.1707e-6, dim::kinematic_viscosity), 0.1666468036));
    // mu_lat = mu dt dx / m_unit: 1.2 cP / 1025 kg/m^3 ~ 1.1707e-6 m^2/s.
    EXPECT_TRUE(rel_eq(u.to_lattice(1.2e-3, dim::dynamic_viscosity), 0.16665131707317074));
    // u_lat = u dt / dx: 1 mm/s.
    EXPECT_TRUE(rel_eq(u.to_lattice(1e-3, dim::velocity), 7.1174e-05));
    // F_lat = F dt^2 / (m_unit dx): 1 pN.
    EXPECT_TRUE(rel_eq(u.to_lattice(1e-12, dim::force), 1.976873473560976e-05));
    // kT_lat = k_B T dt^2 / (m_unit dx^2) at 310 K.
    EXPECT_TRUE(rel_eq(u.to_lattice(k_boltzmann * 310.0, dim::energy), 1.6922083983270626e-07));
    // Membrane shear modulus 6.3 uN/m: mu_s dt^2 / m_unit.
    EXPECT_TRUE(rel_eq(u.to_lattice(6.3e-6, dim::tension), 6.227151441717074e-05));
    // Pressure 100 Pa: p dt^2 dx / m_unit.
    EXPECT_TRUE(rel_eq(u.to_lattice(100.0, dim::pressure), 0.000494218368390244));
    EXPECT_TRUE(rel_eq(u.to_lattice(1025.0, dim::density), 1.0));
    EXPECT_TRUE(rel_eq(u.to_lattice(20e-6, dim::length), 40.0));
}

TEST_F(Lattice, RoundTrips)
{
    const Dimension dims[] = {dim::length,
                              dim::time,
                              dim::rate,
                              dim::mass,
                              dim::density,
                              dim::velocity,
                              dim::dynamic_viscosity,
                              dim::kinematic_viscosity,
                              dim::force,
                              dim::energy,
                              dim::pressure,
                              dim::pressure_gradient,
                              dim::tension,
                              dim::inverse_length};
    for (const auto& d : dims) {
        const double v = 1.234e-3;
        EXPECT_TRUE(rel_eq(u.to_si(u.to_lattice(v, d), d), v)) << d.str();
        EXPECT_TRUE(rel_eq(u.to_lattice(u.to_si(v, d), d), v)) << d.str();
    }
    // Derived scales are products of base scales.
    EXPECT_TRUE(rel_eq(u.scale(dim::velocity), u.scale(dim::length) / u.scale(dim::time)));
    EXPECT_TRUE(
        rel_eq(u.scale(dim::force), u.scale(dim::mass) * u.scale(dim::length) / std::pow(u.scale(dim::time), 2)));
}

TEST(UnitSystem, RejectsNonPositive)
{
    EXPECT_THROW(UnitSystem(0.0, 1e-8, 1000.0), Error);
    EXPECT_THROW(UnitSystem(1e-6, -1e-8, 1000.0), Error);
    EXPECT_THROW(UnitSystem(1e-6, 1e-8, 0.0), Error);
    const UnitSystem def;
    EXPECT_DOUBLE_EQ(def.scale(dim::force), 1.0);
}
