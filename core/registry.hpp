// hemoscale — core/registry.hpp
/// \file
/// \brief Maps deck type names to module implementations, so a deck selects and swaps modules.
/// \code
///   Registry r;
///   register_fluid_lbm(r);                      // r.add("fluid_lbm", schema, factory)
///   auto m = r.create("fluid_lbm", "fluid", params);
/// \endcode
#pragma once
#include "error.hpp"
#include "module.hpp"
#include "parameters.hpp"

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace hemoscale {

class Domain;
struct Physics;

class Registry {
public:
    using Factory = std::function<std::unique_ptr<Module>(const std::string& name, const Parameters& p,
                                                          const Domain& domain, const Physics& physics)>;
    struct Entry {
        std::string kind;   ///< "fluid", "membrane", "particles", "contact", "coupling"
        std::string doc;
        std::function<ParameterSchema()> schema;
        Factory factory;
    };

    void add(const std::string& type, Entry e)
    {
        if (entries_.count(type)) throw Error("module type '" + type + "' is registered twice");
        entries_[type] = std::move(e);
    }
    bool has(const std::string& type) const { return entries_.count(type) != 0; }
    /// The entry for `type`; an unknown name throws Error with the list of known ones.
    const Entry& at(const std::string& type) const
    {
        auto it = entries_.find(type);
        if (it == entries_.end()) throw Error("unknown module type '" + type + "'" + suggestion(type) + known());
        return it->second;
    }
    std::unique_ptr<Module> create(const std::string& type, const std::string& name, const Parameters& p,
                                   const Domain& d, const Physics& ph) const
    {
        return at(type).factory(name, p, d, ph);
    }
    std::vector<std::string> types() const
    {
        std::vector<std::string> out;
        for (const auto& [k, e] : entries_) out.push_back(k);
        return out;
    }
    std::string known() const
    {
        std::string s = " (known types: ";
        bool first = true;
        for (const auto& [k, e] : entries_) { s += (first ? "" : ", ") + k; first = false; }
        return s + (first ? "none registered)" : ")");
    }
    std::string suggestion(const std::string& type) const
    {
        const std::string n = nearest(type, types());
        return n.empty() ? "" : "; did you mean '" + n + "'?";
    }

private:
    std::map<std::string, Entry> entries_;
};

} // namespace hemoscale
