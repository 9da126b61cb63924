// hemoscale — core/units.cpp
#include "units.hpp"

#include "error.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <utility>
#include <vector>

namespace hemoscale {

Dimension Dimension::operator*(const Dimension& o) const
{
    Dimension r;
    for (int i = 0; i < 4; ++i) r.e[i] = e[i] + o.e[i];
    return r;
}

Dimension Dimension::operator/(const Dimension& o) const
{
    Dimension r;
    for (int i = 0; i < 4; ++i) r.e[i] = e[i] - o.e[i];
    return r;
}

Dimension Dimension::pow(int p) const
{
    Dimension r;
    for (int i = 0; i < 4; ++i) r.e[i] = e[i] * p;
    return r;
}

std::string Dimension::str() const
{
    static const char* symbols[4] = {"m", "kg", "s", "K"};
    std::string out;
    for (int i = 0; i < 4; ++i) {
        if (e[i] == 0) continue;
        if (!out.empty()) out += ' ';
        out += symbols[i];
        if (e[i] != 1) out += "^" + std::to_string(e[i]);
    }
    return out.empty() ? "1" : out;
}

namespace {

struct Symbol {
    const char* name;
    double factor;
    Dimension dimension;
};

constexpr Dimension k_poise_dim = dim::dynamic_viscosity;

// Every unit symbol a deck may use ("u" stands for the micro sign; µ and μ are mapped to it).
const std::vector<Symbol>& symbol_table()
{
    // clang-format off
    static const std::vector<Symbol> table = {
        {"m", 1.0, dim::length},        {"km", 1e3, dim::length},      {"cm", 1e-2, dim::length},
        {"mm", 1e-3, dim::length},      {"um", 1e-6, dim::length},     {"nm", 1e-9, dim::length},
        {"pm", 1e-12, dim::length},
        {"s", 1.0, dim::time},          {"ms", 1e-3, dim::time},       {"us", 1e-6, dim::time},
        {"ns", 1e-9, dim::time},        {"ps", 1e-12, dim::time},      {"min", 60.0, dim::time},
        {"Hz", 1.0, dim::rate},         {"kHz", 1e3, dim::rate},
        {"kg", 1.0, dim::mass},         {"g", 1e-3, dim::mass},        {"mg", 1e-6, dim::mass},
        {"ug", 1e-9, dim::mass},        {"ng", 1e-12, dim::mass},      {"pg", 1e-15, dim::mass},
        {"K", 1.0, dim::temperature},
        {"N", 1.0, dim::force},         {"mN", 1e-3, dim::force},      {"uN", 1e-6, dim::force},
        {"nN", 1e-9, dim::force},       {"pN", 1e-12, dim::force},     {"fN", 1e-15, dim::force},
        {"dyn", 1e-5, dim::force},      {"dyne", 1e-5, dim::force},    {"dynes", 1e-5, dim::force},
        {"J", 1.0, dim::energy},        {"nJ", 1e-9, dim::energy},     {"pJ", 1e-12, dim::energy},
        {"fJ", 1e-15, dim::energy},     {"aJ", 1e-18, dim::energy},    {"zJ", 1e-21, dim::energy},
        {"erg", 1e-7, dim::energy},
        {"Pa", 1.0, dim::pressure},     {"mPa", 1e-3, dim::pressure},  {"kPa", 1e3, dim::pressure},
        {"MPa", 1e6, dim::pressure},    {"mmHg", 133.322387415, dim::pressure},
        {"P", 0.1, k_poise_dim},        {"cP", 1e-3, k_poise_dim},     {"mP", 1e-4, k_poise_dim},
        {"%", 1e-2, dim::none},
    };
    // clang-format on
    return table;
}

std::string known_symbols()
{
    std::string s;
    for (const auto& sym : symbol_table()) {
        if (!s.empty()) s += ", ";
        s += sym.name;
    }
    return s + " (µ or μ may replace u; combine with '*', ' ', '.', '/' and '^', e.g. 'kg/m^3', 'mPa s')";
}

bool starts_with(const std::string& t, std::size_t i, const char* seq)
{
    return t.compare(i, std::char_traits<char>::length(seq), seq) == 0;
}

/// Recursive-descent parser for unit expressions.
class UnitParser {
public:
    explicit UnitParser(const std::string& text) : t_(text) {}

    Unit parse()
    {
        skip_space();
        if (i_ == t_.size()) return Unit{};
        Unit u = expression();
        skip_space();
        if (i_ != t_.size()) fail("unexpected '" + std::string(1, t_[i_]) + "'");
        return u;
    }

private:
    [[noreturn]] void fail(const std::string& what) const { throw Error("cannot read unit '" + t_ + "': " + what); }

    bool skip_space()
    {
        const std::size_t start = i_;
        while (i_ < t_.size() && (t_[i_] == ' ' || t_[i_] == '\t')) ++i_;
        return i_ != start;
    }

    static bool is_symbol_char(unsigned char c) { return std::isalpha(c) || c == '%'; }

    Unit expression()
    {
        Unit u = factor();
        while (true) {
            const bool spaced = skip_space();
            if (i_ == t_.size() || t_[i_] == ')') return u;
            bool divide = false;
            if (t_[i_] == '*' || t_[i_] == '.') {
                ++i_;
            } else if (starts_with(t_, i_, "\xC2\xB7")) { // middle dot
                i_ += 2;
            } else if (t_[i_] == '/') {
                ++i_;
                divide = true;
            } else if (!spaced) {
                fail("expected '*', '/', '^' or a space before '" + t_.substr(i_) + "'");
            }
            skip_space();
            const Unit f = factor();
            if (divide) {
                u.factor /= f.factor;
                u.dimension = u.dimension / f.dimension;
            } else {
                u.factor *= f.factor;
                u.dimension = u.dimension * f.dimension;
            }
        }
    }

    Unit factor()
    {
        Unit u = atom();
        int p = 1;
        if (i_ < t_.size() && t_[i_] == '^') {
            ++i_;
            p = exponent();
        } else {
            superscript(p);
        }
        if (p != 1) {
            u.factor = std::pow(u.factor, p);
            u.dimension = u.dimension.pow(p);
        }
        return u;
    }

    int exponent()
    {
        bool paren = false;
        if (i_ < t_.size() && t_[i_] == '(') {
            paren = true;
            ++i_;
        }
        int sign = 1;
        if (i_ < t_.size() && (t_[i_] == '-' || t_[i_] == '+')) {
            if (t_[i_] == '-') sign = -1;
            ++i_;
        }
        if (i_ >= t_.size() || !std::isdigit(static_cast<unsigned char>(t_[i_]))) fail("expected an integer after '^'");
        int v = 0;
        while (i_ < t_.size() && std::isdigit(static_cast<unsigned char>(t_[i_]))) {
            v = v * 10 + (t_[i_] - '0');
            if (v > 99) fail("exponent too large");
            ++i_;
        }
        if (paren) {
            if (i_ >= t_.size() || t_[i_] != ')') fail("expected ')' after the exponent");
            ++i_;
        }
        return sign * v;
    }

    // Unicode superscripts: ⁻ ¹ ² ³.
    bool superscript(int& p)
    {
        std::size_t j = i_;
        int sign = 1;
        if (starts_with(t_, j, "\xE2\x81\xBB")) {
            sign = -1;
            j += 3;
        }
        int v = 0;
        if (starts_with(t_, j, "\xC2\xB9")) v = 1;
        else if (starts_with(t_, j, "\xC2\xB2")) v = 2;
        else if (starts_with(t_, j, "\xC2\xB3")) v = 3;
        else return false;
        i_ = j + 2;
        p = sign * v;
        return true;
    }

    Unit atom()
    {
        if (i_ >= t_.size()) fail("expected a unit at the end");
        const unsigned char c = static_cast<unsigned char>(t_[i_]);
        if (c == '(') {
            ++i_;
            skip_space();
            Unit u = expression();
            skip_space();
            if (i_ >= t_.size() || t_[i_] != ')') fail("missing ')'");
            ++i_;
            return u;
        }
        if (std::isdigit(c)) {
            // A plain integer factor, as in "1/s".
            double v = 0;
            while (i_ < t_.size() && std::isdigit(static_cast<unsigned char>(t_[i_]))) v = v * 10 + (t_[i_++] - '0');
            return Unit{v, dim::none};
        }
        std::string name, shown;
        while (i_ < t_.size()) {
            const unsigned char ch = static_cast<unsigned char>(t_[i_]);
            if (starts_with(t_, i_, "\xC2\xB5") || starts_with(t_, i_, "\xCE\xBC")) { // micro sign, Greek mu
                name += 'u';
                shown += t_.substr(i_, 2);
                i_ += 2;
            } else if (is_symbol_char(ch)) {
                name += static_cast<char>(ch);
                shown += static_cast<char>(ch);
                ++i_;
            } else {
                break;
            }
        }
        if (name.empty()) fail("unexpected '" + std::string(1, t_[i_]) + "'");
        for (const auto& sym : symbol_table())
            if (name == sym.name) return Unit{sym.factor, sym.dimension};
        throw Error("unknown unit '" + shown + "' in '" + t_ + "'; known units: " + known_symbols());
    }

    const std::string& t_;
    std::size_t i_ = 0;
};

std::string trim(const std::string& s)
{
    std::size_t b = 0, e = s.size();
    while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
    return s.substr(b, e - b);
}

/// Length of the leading decimal number in `s` (0 if none).
std::size_t number_prefix(const std::string& s)
{
    std::size_t i = 0, digits = 0;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
    if (i < s.size() && s[i] == '.') {
        ++i;
        while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
    }
    if (digits == 0) return 0;
    if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
        std::size_t j = i + 1;
        if (j < s.size() && (s[j] == '+' || s[j] == '-')) ++j;
        if (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) {
            while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
            i = j;
        }
    }
    return i;
}

std::string describe(const Dimension& d)
{
    if (d == dim::none) return "a plain number (dimensionless)";
    const std::string name = dimension_name(d);
    if (name == d.str()) return "a quantity in " + name;
    const char c = name[0];
    const bool vowel = c == 'a' || c == 'e' || c == 'i' || c == 'o' || c == 'u';
    return std::string(vowel ? "an " : "a ") + name + " (" + d.str() + ")";
}

} // namespace

Unit parse_unit(const std::string& text)
{
    UnitParser parser(text);
    return parser.parse();
}

double parse_quantity(const std::string& text, const Dimension& expected, const std::string& default_unit)
{
    const std::string t = trim(text);
    const std::size_t n = number_prefix(t);
    const std::string example = default_unit.empty() ? "'1.5'" : "'1.5 " + default_unit + "'";
    if (n == 0)
        throw Error("cannot read '" + text + "' as " + describe(expected) + ": expected a number and a unit, e.g. " +
                    example);
    const double number = std::strtod(t.substr(0, n).c_str(), nullptr);
    if (!std::isfinite(number)) throw Error("number out of range in '" + text + "'");
    const std::string unit_text = trim(t.substr(n));
    const Unit u = parse_unit(unit_text.empty() ? default_unit : unit_text);
    if (u.dimension != expected) {
        if (unit_text.empty())
            throw Error("default unit '" + default_unit + "' is " + describe(u.dimension) + ", expected " +
                        describe(expected) + " for '" + text + "'");
        throw Error("expected " + describe(expected) + ", got " + describe(u.dimension) + " in '" + text + "'");
    }
    const double v = number * u.factor;
    if (!std::isfinite(v)) throw Error("number out of range in '" + text + "'");
    return v;
}

std::string dimension_name(const Dimension& d)
{
    static const std::vector<std::pair<Dimension, const char*>> names = {
        {dim::none, "dimensionless"},
        {dim::length, "length"},
        {dim::inverse_length, "inverse length"},
        {dim::time, "time"},
        {dim::rate, "rate"},
        {dim::mass, "mass"},
        {dim::temperature, "temperature"},
        {dim::density, "density"},
        {dim::velocity, "velocity"},
        {dim::dynamic_viscosity, "dynamic viscosity"},
        {dim::kinematic_viscosity, "kinematic viscosity or diffusivity"},
        {dim::force, "force"},
        {dim::energy, "energy"},
        {dim::pressure, "pressure"},
        {dim::pressure_gradient, "pressure gradient or force density"},
        {dim::tension, "tension (force per length)"},
    };
    for (const auto& [dd, name] : names)
        if (dd == d) return name;
    return d.str();
}

std::string format_quantity(double value_si, const std::string& unit)
{
    const Unit u = parse_unit(unit);
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.6g", value_si / u.factor);
    std::string s = buf;
    if (s == "-0") s = "0";
    return unit.empty() ? s : s + " " + unit;
}

UnitSystem::UnitSystem(double dx, double dt, double rho_ref) : dx_(dx), dt_(dt), rho_(rho_ref)
{
    if (!(dx > 0) || !(dt > 0) || !(rho_ref > 0) || !std::isfinite(dx) || !std::isfinite(dt) || !std::isfinite(rho_ref))
        throw Error("lattice unit system needs positive, finite dx, dt and rho_ref (got dx = " + std::to_string(dx) +
                    " m, dt = " + std::to_string(dt) + " s, rho_ref = " + std::to_string(rho_ref) + " kg/m^3)");
}

double UnitSystem::scale(const Dimension& d) const
{
    return std::pow(dx_, d.e[0]) * std::pow(mass_unit(), d.e[1]) * std::pow(dt_, d.e[2]);
}

} // namespace hemoscale
