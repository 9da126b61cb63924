// hemoscale — tests/unit/core/test_parameters.cpp: schemas, typed access, suggestions.
#include "core/error.hpp"
#include "core/parameters.hpp"

#include <gtest/gtest.h>

#include <string>

using namespace hemoscale;

namespace {

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

ParameterSchema fluid_schema()
{
    ParameterSchema s("fluid_lbm", "D3Q19 lattice Boltzmann plasma.");
    s.choice("collision", {"bgk", "trt"}, "Collision operator.").default_value("bgk");
    s.real("tau", "BGK relaxation time (lattice units).")
        .default_value("1.0")
        .min(0.5, false, "the lattice viscosity nu = (tau - 1/2)/3 must be positive");
    s.quantity("viscosity", dim::dynamic_viscosity, "cP", "Plasma viscosity.").default_value("1.2 cP");
    s.integer("steps", "Number of steps.").min(1).max(1000000);
    s.boolean("verbose", "Chatty output.").default_value("false");
    s.string("label", "Free text | with a pipe.");
    s.real_list("direction", 3, "Flow direction.").default_value("[0, 0, 1]");
    return s;
}

Parameters::Entry entry(Parameters::Value v, bool given = true)
{
    Parameters::Entry e;
    e.value = std::move(v);
    e.given = given;
    e.where = given ? Location{"deck.yaml", 7} : Location{"default", 0};
    return e;
}

} // namespace

TEST(Schema, DeclaresSpecs)
{
    const ParameterSchema s = fluid_schema();
    EXPECT_EQ(s.section(), "fluid_lbm");
    EXPECT_EQ(s.doc(), "D3Q19 lattice Boltzmann plasma.");
    ASSERT_EQ(s.specs().size(), 7u);
    const ParamSpec* tau = s.find("tau");
    ASSERT_NE(tau, nullptr);
    EXPECT_EQ(tau->kind, ParamKind::Real);
    ASSERT_TRUE(tau->min.has_value());
    EXPECT_DOUBLE_EQ(*tau->min, 0.5);
    EXPECT_FALSE(tau->min_inclusive);
    EXPECT_FALSE(tau->max.has_value());
    EXPECT_EQ(tau->range_reason, "the lattice viscosity nu = (tau - 1/2)/3 must be positive");
    EXPECT_EQ(*tau->default_text, "1.0");
    const ParamSpec* mu = s.find("viscosity");
    ASSERT_NE(mu, nullptr);
    EXPECT_EQ(mu->kind, ParamKind::Quantity);
    EXPECT_EQ(mu->dimension, dim::dynamic_viscosity);
    EXPECT_EQ(mu->unit, "cP");
    EXPECT_EQ(s.find("collision")->choices, (std::vector<std::string>{"bgk", "trt"}));
    EXPECT_EQ(s.find("direction")->list_size, 3u);
    EXPECT_EQ(s.find("nope"), nullptr);
}

TEST(Schema, DuplicateKeyThrows)
{
    ParameterSchema s("x", "");
    s.real("a", "first");
    try {
        s.integer("a", "second");
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_TRUE(contains(e.what(), "'a' is declared twice")) << e.what();
    }
    EXPECT_EQ(s.specs().size(), 1u);
    // A key cannot be both a value and a map of keys.
    s.real("drive.rate", "");
    EXPECT_THROW(s.real("drive", ""), Error);
    EXPECT_THROW(s.real("a.b", ""), Error);
    EXPECT_THROW(s.real("", ""), Error);
    EXPECT_THROW(s.real("a..b", ""), Error);
}

TEST(Schema, QuantityUnitMustMatchDimension)
{
    ParameterSchema s("x", "");
    EXPECT_THROW(s.quantity("d", dim::length, "s", ""), Error);
    EXPECT_THROW(s.quantity("d", dim::length, "furlong", ""), Error);
    EXPECT_NO_THROW(s.quantity("d", dim::length, "um", ""));
    EXPECT_EQ(s.specs().size(), 1u);
}

TEST(Schema, GroupsAndInclude)
{
    ParameterSchema drive("drive", "Flow drive.");
    drive.quantity("wall_shear_rate", dim::rate, "1/s", "Wall shear rate.").group("drive");
    drive.quantity("pressure_gradient", dim::pressure_gradient, "Pa/m", "Pressure gradient.").group("drive");
    drive.require_one_of("drive");
    drive.require_one_of("drive"); // idempotent
    EXPECT_EQ(drive.required_groups().size(), 1u);

    ParameterSchema s("fluid", "");
    s.real("tau", "");
    s.include(drive, "drive");
    ASSERT_EQ(s.specs().size(), 3u);
    ASSERT_NE(s.find("drive.wall_shear_rate"), nullptr);
    EXPECT_EQ(s.find("drive.wall_shear_rate")->group, "drive");
    EXPECT_EQ(s.find("drive.pressure_gradient")->unit, "Pa/m");
    EXPECT_EQ(s.required_groups(), (std::vector<std::string>{"drive"}));
    // Including twice collides.
    EXPECT_THROW(s.include(drive, "drive"), Error);
    ParameterSchema flat("flat", "");
    flat.include(drive);
    EXPECT_NE(flat.find("wall_shear_rate"), nullptr);
}

TEST(Schema, Markdown)
{
    ParameterSchema s = fluid_schema();
    s.quantity("shear", dim::rate, "1/s", "Shear rate.").group("drive").min(0.0, true).max(1e4, false);
    s.quantity("gradient", dim::pressure_gradient, "Pa/m", "Gradient.").group("drive");
    s.quantity("radius", dim::length, "um", "Radius.").required().min(1e-6, false);
    s.require_one_of("drive");
    const std::string md = s.markdown();
    EXPECT_TRUE(contains(md, "| key | type | default | allowed range | description |")) << md;
    EXPECT_TRUE(contains(md, "|---|---|---|---|---|")) << md;
    EXPECT_TRUE(contains(md, "| `collision` | choice: `bgk`, `trt` | `bgk` |")) << md;
    EXPECT_TRUE(contains(md, "| `tau` | real | `1.0` | > 0.5 | BGK relaxation time (lattice units). |")) << md;
    EXPECT_TRUE(contains(md, "| `viscosity` | quantity [cP] | `1.2 cP` |")) << md;
    EXPECT_TRUE(contains(md, "| `steps` | integer |  | >= 1, <= 1e+06 |")) << md;
    EXPECT_TRUE(contains(md, "| `radius` | quantity [um] | required | > 1 um |")) << md;
    EXPECT_TRUE(contains(md, ">= 0 1/s, < 10000 1/s")) << md;
    EXPECT_TRUE(contains(md, "list of 3 reals")) << md;
    EXPECT_TRUE(contains(md, "Free text \\| with a pipe.")) << md;
    EXPECT_TRUE(contains(md, "Exactly one of `shear`, `gradient` must be given")) << md;
    EXPECT_TRUE(contains(md, "D3Q19 lattice Boltzmann plasma.")) << md;
}

TEST(ParametersAccess, TypedGetters)
{
    const ParameterSchema s = fluid_schema();
    Parameters p("modules.fluid", &s);
    p.set("collision", entry(std::string("trt")));
    p.set("tau", entry(0.8));
    p.set("viscosity", entry(1.2e-3, false));
    p.set("steps", entry(100L));
    p.set("verbose", entry(true));
    p.set("label", entry(std::string("hello")));
    p.set("direction", entry(std::vector<double>{1, 0, 0}));

    EXPECT_EQ(p.string("collision"), "trt");
    EXPECT_DOUBLE_EQ(p.real("tau"), 0.8);
    EXPECT_DOUBLE_EQ(p.real("viscosity"), 1.2e-3);
    EXPECT_EQ(p.integer("steps"), 100);
    EXPECT_TRUE(p.boolean("verbose"));
    EXPECT_EQ(p.string("label"), "hello");
    EXPECT_EQ(p.list("direction"), (std::vector<double>{1, 0, 0}));
    EXPECT_TRUE(p.has("tau"));
    EXPECT_TRUE(p.given("tau"));
    EXPECT_TRUE(p.has("viscosity"));
    EXPECT_FALSE(p.given("viscosity"));
    EXPECT_EQ(p.where("tau").str(), "deck.yaml:7");
    EXPECT_EQ(p.where("viscosity").str(), "default");
    EXPECT_EQ(p.section(), "modules.fluid");
    EXPECT_EQ(p.schema(), &s);
}

TEST(ParametersAccess, ProgrammingErrors)
{
    const ParameterSchema s = fluid_schema();
    Parameters p("modules.fluid", &s);
    p.set("tau", entry(0.8));
    p.set("steps", entry(3L));
    try {
        p.real("tua");
        FAIL() << "no error";
    } catch (const DeckError&) {
        FAIL() << "an undeclared key is a programming error, not a deck error";
    } catch (const Error& e) {
        EXPECT_TRUE(contains(e.what(), "parameter 'modules.fluid.tua'")) << e.what();
        EXPECT_TRUE(contains(e.what(), "not declared")) << e.what();
    }
    try {
        p.integer("tau");
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_TRUE(contains(e.what(), "parameter 'modules.fluid.tau' is a real, not an integer")) << e.what();
    }
    EXPECT_THROW(p.real("steps"), Error); // integer, not real
    EXPECT_THROW(p.string("tau"), Error);
    EXPECT_THROW(p.boolean("tau"), Error);
    EXPECT_THROW(p.list("tau"), Error);
    EXPECT_THROW(p.has("nope"), Error);
}

TEST(ParametersAccess, OptionalWithoutValueIsADeckError)
{
    const ParameterSchema s = fluid_schema();
    Parameters p("modules.fluid", &s);
    p.set_location(Location{"deck.yaml", 12});
    EXPECT_FALSE(p.has("label"));
    EXPECT_FALSE(p.given("label"));
    EXPECT_EQ(p.where("label").str(), "deck.yaml:12");
    try {
        p.string("label");
        FAIL() << "no error";
    } catch (const DeckError& e) {
        EXPECT_EQ(e.where().line, 12);
        EXPECT_EQ(e.key(), "modules.fluid.label");
        EXPECT_TRUE(contains(e.what(), "deck.yaml:12: key 'modules.fluid.label': is not set")) << e.what();
    }
}

TEST(ParametersAccess, Fail)
{
    const ParameterSchema s = fluid_schema();
    Parameters p("modules.fluid", &s);
    p.set("tau", entry(0.8));
    try {
        p.fail("tau", "Mach number too high");
        FAIL() << "no error";
    } catch (const DeckError& e) {
        EXPECT_EQ(std::string(e.what()), "deck.yaml:7: key 'modules.fluid.tau': Mach number too high");
    }
}

TEST(ParametersAccess, WithoutSchema)
{
    Parameters p("sec", nullptr);
    p.set("x", entry(2.5));
    EXPECT_DOUBLE_EQ(p.real("x"), 2.5);
    EXPECT_THROW(p.integer("x"), Error);
    EXPECT_THROW(p.real("y"), Error);
    EXPECT_FALSE(p.has("y"));
}

TEST(Suggestions, EditDistance)
{
    EXPECT_EQ(edit_distance("", ""), 0u);
    EXPECT_EQ(edit_distance("abc", ""), 3u);
    EXPECT_EQ(edit_distance("", "abcd"), 4u);
    EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
    EXPECT_EQ(edit_distance("tau", "tua"), 2u); // no transpositions
    EXPECT_EQ(edit_distance("viscosity", "viscosity"), 0u);
    EXPECT_EQ(edit_distance("flaw", "lawn"), 2u);
}

TEST(Suggestions, Nearest)
{
    const std::vector<std::string> keys = {"collision", "tau", "viscosity", "wall_shear_rate"};
    EXPECT_EQ(nearest("viscocity", keys), "viscosity");
    EXPECT_EQ(nearest("colision", keys), "collision");
    EXPECT_EQ(nearest("ta", keys), "tau");
    EXPECT_EQ(nearest("wall_sheer_rate", keys), "wall_shear_rate");
    EXPECT_EQ(nearest("wal_sher_rat", keys), "wall_shear_rate"); // 3 edits, limit 12/3 = 4
    EXPECT_EQ(nearest("density", keys), "");
    EXPECT_EQ(nearest("xyz", keys), "");
    EXPECT_EQ(nearest("tau", {}), "");
    // Limit is max(2, len/3): 2 edits on a short word are accepted, 3 are not.
    EXPECT_EQ(nearest("abcd", {"abxy"}), "abxy");
    EXPECT_EQ(nearest("abcd", {"axyz"}), "");
}
