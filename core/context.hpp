// hemoscale — core/context.hpp
/// \file
/// \brief What a module sees at set-up: the domain, the unit system, the scene's physics,
/// the field registry and the communicator.
#pragma once
#include "domain.hpp"
#include "fields.hpp"
#include "units.hpp"

#include <mpi.h>

#include <string>

namespace hemoscale {

/// Scene-wide physical settings (deck section `physics`).
struct Physics {
    double temperature = 310.0;                 ///< K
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

private:
    const Domain& domain_;
    const UnitSystem& units_;
    const Physics& physics_;
    FieldRegistry& fields_;
    MPI_Comm comm_;
};

} // namespace hemoscale
