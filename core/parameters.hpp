// hemoscale — core/parameters.hpp
/// \file
/// \brief Declared parameters (a schema per module or deck section) and their validated values.
///
/// One declaration serves validation (unknown, missing, mistyped, out-of-range keys stop the run
/// with file:line and key), the resolved deck written beside the output, and docs/input-deck.md.
/// \code
///   ParameterSchema s("fluid_lbm", "D3Q19 lattice Boltzmann plasma.");
///   s.choice("collision", {"bgk", "trt"}, "Collision operator.").default_value("bgk");
///   s.real("tau", "BGK relaxation time (lattice units).").default_value("1.0")
///    .min(0.5, false, "the lattice viscosity nu = (tau - 1/2)/3 must be positive");
///   s.quantity("viscosity", dim::dynamic_viscosity, "cP", "Plasma viscosity.").default_value("1.2 cP");
///   Parameters p = deck.validate("modules.fluid", s);
///   double mu = p.real("viscosity");          // SI: Pa s
/// \endcode
#pragma once
#include "error.hpp"
#include "units.hpp"

#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace YAML { class Node; }

namespace hemoscale {

enum class ParamKind { Real, Integer, Boolean, String, Choice, Quantity, RealList };

/// One declared parameter. `key` is a dotted path inside the section ("drive.wall_shear_rate").
struct ParamSpec {
    std::string key;
    ParamKind kind = ParamKind::Real;
    std::string doc;
    Dimension dimension;                     ///< Quantity only
    std::string unit;                        ///< Quantity: unit of a bare number and of the resolved deck
    bool required = false;
    std::optional<std::string> default_text; ///< as a deck would write it: "1.2 cP", "bgk", "1.0", "[0, 0, 1]"
    std::optional<double> min, max;          ///< SI for quantities
    bool min_inclusive = true, max_inclusive = true;
    std::string range_reason;                ///< why the bound exists, quoted in the error
    std::vector<std::string> choices;        ///< Choice only
    std::string group;                       ///< keys of one group are mutually exclusive
    std::size_t list_size = 0;               ///< RealList: required length (0 = any, >= 1)
};

class ParameterSchema {
public:
    /// Fluent access to the spec just declared.
    class Builder {
    public:
        explicit Builder(ParamSpec& s) : s_(&s) {}
        Builder& default_value(const std::string& text) { s_->default_text = text; return *this; }
        Builder& required() { s_->required = true; return *this; }
        Builder& min(double v, bool inclusive = true, const std::string& reason = "")
        { s_->min = v; s_->min_inclusive = inclusive; if (!reason.empty()) s_->range_reason = reason; return *this; }
        Builder& max(double v, bool inclusive = true, const std::string& reason = "")
        { s_->max = v; s_->max_inclusive = inclusive; if (!reason.empty()) s_->range_reason = reason; return *this; }
        Builder& group(const std::string& g) { s_->group = g; return *this; }
    private:
        ParamSpec* s_;
    };

    ParameterSchema() = default;
    ParameterSchema(std::string section, std::string doc);

    Builder real(const std::string& key, const std::string& doc);
    Builder integer(const std::string& key, const std::string& doc);
    Builder boolean(const std::string& key, const std::string& doc);
    Builder string(const std::string& key, const std::string& doc);
    Builder choice(const std::string& key, std::vector<std::string> choices, const std::string& doc);
    Builder quantity(const std::string& key, Dimension d, const std::string& unit, const std::string& doc);
    Builder real_list(const std::string& key, std::size_t size, const std::string& doc);
    /// Exactly one key of `group` must be given (otherwise: at most one).
    void require_one_of(const std::string& group);
    /// Append another schema's specs under a prefix (e.g. shared "drive" block).
    void include(const ParameterSchema& other, const std::string& prefix = "");

    const std::string& section() const { return section_; }
    const std::string& doc() const { return doc_; }
    const std::vector<ParamSpec>& specs() const { return specs_; }
    const ParamSpec* find(const std::string& key) const;
    const std::vector<std::string>& required_groups() const { return required_groups_; }
    /// Markdown table of every key: name, type/unit, default, range, description.
    std::string markdown() const;

private:
    Builder add(ParamSpec s);
    std::string section_, doc_;
    std::vector<ParamSpec> specs_;
    std::vector<std::string> required_groups_;
};

/// Validated values of one section. Quantities are in SI.
class Parameters {
public:
    using Value = std::variant<double, long, bool, std::string, std::vector<double>>;
    struct Entry {
        Value value;
        Location where;        ///< deck line, "--set ..." for overrides, or "default"
        bool given = false;    ///< written in the deck (or --set), not a default
        std::string text;      ///< the text as given or defaulted ("20 um")
    };

    Parameters() = default;
    Parameters(std::string section, const ParameterSchema* schema) : section_(std::move(section)), schema_(schema) {}

    double real(const std::string& key) const;               ///< Real or Quantity (SI)
    long integer(const std::string& key) const;
    bool boolean(const std::string& key) const;
    const std::string& string(const std::string& key) const; ///< String or Choice
    const std::vector<double>& list(const std::string& key) const;
    bool has(const std::string& key) const;   ///< given, or defaulted
    bool given(const std::string& key) const; ///< given in the deck or with --set
    Location where(const std::string& key) const;
    const std::string& section() const { return section_; }
    const ParameterSchema* schema() const { return schema_; }
    /// Throw a DeckError for `key` at its location (use for checks of derived numbers).
    [[noreturn]] void fail(const std::string& key, const std::string& message) const;

    void set(const std::string& key, Entry e) { entries_[key] = std::move(e); }
    const std::map<std::string, Entry>& entries() const { return entries_; }
    /// Where the section itself is (for "not set" errors of keys without a value).
    void set_location(const Location& where) { location_ = where; }
    const Location& location() const { return location_; }

private:
    const Entry& entry(const std::string& key) const;
    std::string section_;
    const ParameterSchema* schema_ = nullptr;
    std::map<std::string, Entry> entries_;
    Location location_;
};

/// Damerau-free Levenshtein distance (for "did you mean" suggestions).
std::size_t edit_distance(const std::string& a, const std::string& b);
/// The candidate nearest to `word`, or "" if none is within a useful distance.
std::string nearest(const std::string& word, const std::vector<std::string>& candidates);

} // namespace hemoscale
