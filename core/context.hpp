// hemoscale — core/context.hpp
/// \file
/// \brief What a module sees at set-up: the domain, the unit system, the scene's physics,
/// the field registry and the communicator.
#pragma once
#include "domain.hpp"
#include "fields.hpp"
#include "units.hpp"

#include <mpi.h>

#include <set>
#include <string>

namespace hemoscale {

/// Scene-wide physical settings (deck section `physics`), known to modules from construction.
struct Physics {
    double temperature = 310.0;                 ///< K
    double viscosity = 1.2e-3;                  ///< Pa s: dynamic viscosity of the plasma (paper: 1.2 cP)
    double kT() const { return k_boltzmann * temperature; } ///< J
};

class Context {
public:
    Context(const Domain& domain, const UnitSystem& units, const Physics& physics, FieldRegistry& fields,
            MPI_Comm comm)
        : domain_(domain), units_(units), physics_(physics), fields_(fields), comm_(comm) {}
    const Domain& domain() const { return domain_; }
    const UnitSystem& units() const { return units_; }
    const Physics& physics() const { return physics_; }
    FieldRegistry& fields() { return fields_; }
    MPI_Comm comm() const { return comm_; }
    /// True when some module of the scene needs `field` (exactly or through a "*.what" pattern):
    /// a provider computes what nobody consumes only on output steps.
    bool is_needed(const std::string& field) const
    {
        for (const auto& n : needed_) {
            if (n == field) return true;
            if (n.rfind("*.", 0) == 0 && field.size() > n.size() - 1 &&
                field.compare(field.size() - (n.size() - 1), n.size() - 1, n, 1, std::string::npos) == 0)
                return true;
        }
        return false;
    }
    void set_needed(std::set<std::string> needed) { needed_ = std::move(needed); }

private:
    std::set<std::string> needed_;
    const Domain& domain_;
    const UnitSystem& units_;
    const Physics& physics_;
    FieldRegistry& fields_;
    MPI_Comm comm_;
};

} // namespace hemoscale
