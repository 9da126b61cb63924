// hemoscale — core/parameters.cpp
#include "parameters.hpp"

#include <algorithm>
#include <initializer_list>
#include <type_traits>

namespace hemoscale {

namespace {

const char* kind_name(ParamKind k)
{
    switch (k) {
    case ParamKind::Real: return "real";
    case ParamKind::Integer: return "integer";
    case ParamKind::Boolean: return "boolean";
    case ParamKind::String: return "string";
    case ParamKind::Choice: return "choice";
    case ParamKind::Quantity: return "quantity";
    case ParamKind::RealList: return "list of reals";
    }
    return "?";
}

std::string join(const std::vector<std::string>& v, const std::string& sep, const std::string& quote = "")
{
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + quote + v[i] + quote;
    return s;
}

std::string md_escape(const std::string& s)
{
    std::string out;
    for (char c : s) {
        if (c == '|') out += "\\|";
        else if (c == '\n') out += ' ';
        else out += c;
    }
    return out;
}

std::string bound_text(const ParamSpec& s, double v)
{
    if (s.kind == ParamKind::Quantity) return format_quantity(v, s.unit);
    return format_quantity(v, "");
}

} // namespace

// ---- ParameterSchema ----------------------------------------------------------------------------

ParameterSchema::ParameterSchema(std::string section, std::string doc)
    : section_(std::move(section)), doc_(std::move(doc))
{
}

ParameterSchema::Builder ParameterSchema::add(ParamSpec s)
{
    const std::string where = "parameter schema '" + section_ + "': ";
    if (s.key.empty() || s.key.front() == '.' || s.key.back() == '.' || s.key.find("..") != std::string::npos)
        throw Error(where + "invalid key '" + s.key + "'");
    for (const auto& o : specs_) {
        if (o.key == s.key) throw Error(where + "key '" + s.key + "' is declared twice");
        // A key cannot be both a value and a map of further keys.
        if (o.key.compare(0, s.key.size() + 1, s.key + ".") == 0 ||
            s.key.compare(0, o.key.size() + 1, o.key + ".") == 0)
            throw Error(where + "keys '" + o.key + "' and '" + s.key + "' conflict (one is a map holding the other)");
    }
    specs_.push_back(std::move(s));
    return Builder(specs_.back());
}

ParameterSchema::Builder ParameterSchema::real(const std::string& key, const std::string& doc)
{
    ParamSpec s;
    s.key = key;
    s.kind = ParamKind::Real;
    s.doc = doc;
    return add(std::move(s));
}

ParameterSchema::Builder ParameterSchema::integer(const std::string& key, const std::string& doc)
{
    ParamSpec s;
    s.key = key;
    s.kind = ParamKind::Integer;
    s.doc = doc;
    return add(std::move(s));
}

ParameterSchema::Builder ParameterSchema::boolean(const std::string& key, const std::string& doc)
{
    ParamSpec s;
    s.key = key;
    s.kind = ParamKind::Boolean;
    s.doc = doc;
    return add(std::move(s));
}

ParameterSchema::Builder ParameterSchema::string(const std::string& key, const std::string& doc)
{
    ParamSpec s;
    s.key = key;
    s.kind = ParamKind::String;
    s.doc = doc;
    return add(std::move(s));
}

ParameterSchema::Builder ParameterSchema::choice(const std::string& key, std::vector<std::string> choices,
                                                 const std::string& doc)
{
    if (choices.empty()) throw Error("parameter schema '" + section_ + "': choice '" + key + "' has no choices");
    ParamSpec s;
    s.key = key;
    s.kind = ParamKind::Choice;
    s.doc = doc;
    s.choices = std::move(choices);
    return add(std::move(s));
}

ParameterSchema::Builder ParameterSchema::quantity(const std::string& key, Dimension d, const std::string& unit,
                                                   const std::string& doc)
{
    const Unit u = parse_unit(unit);
    if (u.dimension != d)
        throw Error("parameter schema '" + section_ + "': unit '" + unit + "' of '" + key + "' is not a " +
                    dimension_name(d));
    ParamSpec s;
    s.key = key;
    s.kind = ParamKind::Quantity;
    s.doc = doc;
    s.dimension = d;
    s.unit = unit;
    return add(std::move(s));
}

ParameterSchema::Builder ParameterSchema::real_list(const std::string& key, std::size_t size, const std::string& doc)
{
    ParamSpec s;
    s.key = key;
    s.kind = ParamKind::RealList;
    s.doc = doc;
    s.list_size = size;
    return add(std::move(s));
}

void ParameterSchema::require_one_of(const std::string& group)
{
    if (group.empty()) throw Error("parameter schema '" + section_ + "': require_one_of needs a group name");
    if (std::find(required_groups_.begin(), required_groups_.end(), group) == required_groups_.end())
        required_groups_.push_back(group);
}

void ParameterSchema::include(const ParameterSchema& other, const std::string& prefix)
{
    for (ParamSpec s : other.specs_) {
        if (!prefix.empty()) s.key = prefix + "." + s.key;
        add(std::move(s));
    }
    for (const auto& g : other.required_groups_) require_one_of(g);
}

const ParamSpec* ParameterSchema::find(const std::string& key) const
{
    for (const auto& s : specs_)
        if (s.key == key) return &s;
    return nullptr;
}

std::string ParameterSchema::markdown() const
{
    std::string md;
    if (!section_.empty()) md += "### `" + section_ + "`\n\n";
    if (!doc_.empty()) md += md_escape(doc_) + "\n\n";
    md += "| key | type | default | allowed range | description |\n";
    md += "|---|---|---|---|---|\n";
    for (const auto& s : specs_) {
        std::string type = kind_name(s.kind);
        if (s.kind == ParamKind::Quantity) type += " [" + s.unit + "]";
        if (s.kind == ParamKind::Choice) type += ": " + join(s.choices, ", ", "`");
        if (s.kind == ParamKind::RealList && s.list_size > 0)
            type = "list of " + std::to_string(s.list_size) + " reals";
        std::string def = s.default_text ? "`" + *s.default_text + "`" : (s.required ? "required" : "");
        std::string range;
        if (s.min) range += std::string(s.min_inclusive ? ">= " : "> ") + bound_text(s, *s.min);
        if (s.max)
            range += std::string(range.empty() ? "" : ", ") + (s.max_inclusive ? "<= " : "< ") + bound_text(s, *s.max);
        std::string doc = s.doc;
        if (!s.group.empty()) doc += " (group `" + s.group + "`)";
        md += "| `" + s.key + "` | " + md_escape(type) + " | " + md_escape(def) + " | " + md_escape(range) + " | " +
              md_escape(doc) + " |\n";
    }
    // One line per group: exactly one (required) or at most one.
    std::vector<std::string> groups;
    for (const auto& s : specs_)
        if (!s.group.empty() && std::find(groups.begin(), groups.end(), s.group) == groups.end())
            groups.push_back(s.group);
    if (!groups.empty()) md += "\n";
    for (const auto& g : groups) {
        std::vector<std::string> keys;
        for (const auto& s : specs_)
            if (s.group == g) keys.push_back(s.key);
        const bool req = std::find(required_groups_.begin(), required_groups_.end(), g) != required_groups_.end();
        md += std::string(req ? "Exactly one of " : "At most one of ") + join(keys, ", ", "`") +
              (req ? " must be given" : " may be given") + " (group `" + g + "`).\n";
    }
    for (const auto& g : required_groups_)
        if (std::find(groups.begin(), groups.end(), g) == groups.end())
            md += "Exactly one key of group `" + g + "` must be given.\n";
    return md;
}

// ---- Parameters ---------------------------------------------------------------------------------

namespace {

std::string full_key(const std::string& section, const std::string& key)
{
    return section.empty() ? key : section + "." + key;
}

std::string with_article(const std::string& noun)
{
    const bool vowel = !noun.empty() && std::string("aeiou").find(noun[0]) != std::string::npos;
    return (vowel ? "an " : "a ") + noun;
}

template <class T>
const char* held_name()
{
    if constexpr (std::is_same_v<T, double>) return "real";
    else if constexpr (std::is_same_v<T, long>) return "integer";
    else if constexpr (std::is_same_v<T, bool>) return "boolean";
    else if constexpr (std::is_same_v<T, std::string>) return "string";
    else return "list of reals";
}

// Checks that `key` is declared with one of `kinds` and returns the value of type T.
template <class T>
const T& typed(const Parameters& p, const std::string& key, std::initializer_list<ParamKind> kinds,
               const Parameters::Entry* e)
{
    const std::string name = "parameter '" + full_key(p.section(), key) + "'";
    if (p.schema()) {
        const ParamSpec* s = p.schema()->find(key);
        if (!s) throw Error(name + " is not declared in schema '" + p.schema()->section() + "' (programming error)");
        if (std::find(kinds.begin(), kinds.end(), s->kind) == kinds.end())
            throw Error(name + " is " + with_article(kind_name(s->kind)) + ", not " + with_article(held_name<T>()) +
                        " (programming error)");
        if (!e)
            throw DeckError(p.location(), full_key(p.section(), key),
                            "is not set (it has no default); give it in the deck");
    } else if (!e) {
        throw Error(name + " is not set and there is no schema (programming error)");
    }
    const T* v = std::get_if<T>(&e->value);
    if (!v) throw Error(name + " does not hold " + with_article(held_name<T>()) + " (programming error)");
    return *v;
}

} // namespace

const Parameters::Entry& Parameters::entry(const std::string& key) const
{
    if (schema_ && !schema_->find(key))
        throw Error("parameter '" + full_key(section_, key) + "' is not declared in schema '" + schema_->section() +
                    "' (programming error)");
    auto it = entries_.find(key);
    if (it == entries_.end()) {
        if (schema_)
            throw DeckError(location_, full_key(section_, key), "is not set (it has no default); give it in the deck");
        throw Error("parameter '" + full_key(section_, key) + "' is not set (programming error)");
    }
    return it->second;
}

namespace {
const Parameters::Entry* lookup(const std::map<std::string, Parameters::Entry>& m, const std::string& key)
{
    auto it = m.find(key);
    return it == m.end() ? nullptr : &it->second;
}
} // namespace

double Parameters::real(const std::string& key) const
{
    return typed<double>(*this, key, {ParamKind::Real, ParamKind::Quantity}, lookup(entries_, key));
}

long Parameters::integer(const std::string& key) const
{
    return typed<long>(*this, key, {ParamKind::Integer}, lookup(entries_, key));
}

bool Parameters::boolean(const std::string& key) const
{
    return typed<bool>(*this, key, {ParamKind::Boolean}, lookup(entries_, key));
}

const std::string& Parameters::string(const std::string& key) const
{
    return typed<std::string>(*this, key, {ParamKind::String, ParamKind::Choice}, lookup(entries_, key));
}

const std::vector<double>& Parameters::list(const std::string& key) const
{
    return typed<std::vector<double>>(*this, key, {ParamKind::RealList}, lookup(entries_, key));
}

bool Parameters::has(const std::string& key) const
{
    if (schema_ && !schema_->find(key))
        throw Error("parameter '" + full_key(section_, key) + "' is not declared in schema '" + schema_->section() +
                    "' (programming error)");
    return entries_.count(key) != 0;
}

bool Parameters::given(const std::string& key) const
{
    if (!has(key)) return false;
    return entries_.at(key).given;
}

Location Parameters::where(const std::string& key) const
{
    if (!has(key)) return location_;
    return entries_.at(key).where;
}

void Parameters::fail(const std::string& key, const std::string& message) const
{
    Location loc = location_;
    if (entries_.count(key)) loc = entries_.at(key).where;
    throw DeckError(loc, full_key(section_, key), message);
}

// ---- suggestions --------------------------------------------------------------------------------

std::size_t edit_distance(const std::string& a, const std::string& b)
{
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j) {
            const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
        }
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

std::string nearest(const std::string& word, const std::vector<std::string>& candidates)
{
    const std::size_t limit = std::max<std::size_t>(2, word.size() / 3);
    std::string best;
    std::size_t best_d = limit + 1;
    for (const auto& c : candidates) {
        const std::size_t d = edit_distance(word, c);
        if (d < best_d) {
            best_d = d;
            best = c;
        }
    }
    return best;
}

} // namespace hemoscale
