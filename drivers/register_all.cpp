// hemoscale — drivers/register_all.cpp
#include "register_all.hpp"

#include "modules/fluid_lbm/fluid_lbm.hpp"
#include "modules/membrane_sl/membrane_sl.hpp"
#include "modules/brownian_ld/brownian_ld.hpp"
#include "coupling/particle_fluid/particle_fluid.hpp"
#include "coupling/fluid_membrane/fluid_membrane.hpp"
#include "modules/radial_analysis/radial_analysis.hpp"
#include "modules/contact_morse/contact_morse.hpp"

namespace hemoscale {
void register_all(Registry& r)
{
    register_fluid_lbm(r);
    register_membrane_sl(r);
    register_brownian_ld(r);
    register_particle_fluid(r);
    register_fluid_membrane(r);
    register_radial_analysis(r);
    register_contact_morse(r);
}
} // namespace hemoscale
