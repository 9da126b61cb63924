// hemoscale — core/fields.hpp
/// \file
/// \brief The registry of named fields through which modules exchange data.
///
/// A provider publishes a handle (a Kokkos::View, or a small struct of views) under
/// "<module>.<what>"; a consumer looks it up by name and type. Handles are reference-counted
/// views, so nothing is copied. A type mismatch or a missing name is a clear error.
#pragma once
#include "error.hpp"

#include <any>
#include <map>
#include <string>
#include <typeinfo>
#include <vector>

namespace hemoscale {

class FieldRegistry {
public:
    template <class T>
    void publish(const std::string& name, T handle, const std::string& provider)
    {
        if (entries_.count(name))
            throw Error("field '" + name + "' is published twice (by '" + entries_[name].provider + "' and '" +
                        provider + "')");
        entries_[name] = {std::any(std::move(handle)), provider};
    }
    template <class T>
    T get(const std::string& name) const
    {
        auto it = entries_.find(name);
        if (it == entries_.end()) throw Error("field '" + name + "' has no provider" + known());
        if (const T* p = std::any_cast<T>(&it->second.value)) return *p;
        throw Error("field '" + name + "' (from '" + it->second.provider + "') is not of the type the consumer expects");
    }
    bool has(const std::string& name) const { return entries_.count(name) != 0; }
    /// Every published name ending in ".<what>" (for "*.<what>" needs), in name order.
    std::vector<std::string> matching(const std::string& what) const
    {
        std::vector<std::string> out;
        const std::string suffix = "." + what;
        for (const auto& [n, e] : entries_)
            if (n.size() > suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
                out.push_back(n);
        return out;
    }
    std::vector<std::string> names() const
    {
        std::vector<std::string> out;
        for (const auto& [n, e] : entries_) out.push_back(n);
        return out;
    }

private:
    std::string known() const
    {
        std::string s = " (published: ";
        bool first = true;
        for (const auto& [n, e] : entries_) { s += (first ? "" : ", ") + n; first = false; }
        return s + (first ? "none)" : ")");
    }
    struct Entry {
        std::any value;
        std::string provider;
    };
    std::map<std::string, Entry> entries_;
};

} // namespace hemoscale
