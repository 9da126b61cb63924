// hemoscale — drivers/experiments/stretching.hpp
/// \file
/// \brief The optical-tweezers stretching experiment (Mills et al. 2004) on a membrane module:
/// quasi-static continuation through a list of loads, each run to equilibrium with the module's
/// own dynamics (validation-data.md section 1).
#pragma once
#include "modules/membrane_sl/membrane_sl.hpp"

#include <string>
#include <vector>

namespace hemoscale::membrane_sl {

struct StretchPoint {
    double force = 0;                ///< total force per side (N)
    double axial = 0, transverse = 0;///< diameters of cell 0 (m)
    double area_error = 0, volume_error = 0, max_extension = 0;
    long steps = 0;                  ///< steps taken at this load
    int inner_substeps = 1;          ///< most inner sub-steps so far
    int inverted = 0;                ///< inverted triangles at equilibrium
    bool converged = false;
};

/// For each force (increasing), set the load and advance by steps of dt until both diameters
/// change by less than rel_tol between checks `check_every` steps apart (at most max_steps).
std::vector<StretchPoint> stretch_curve(MembraneSL& m, const std::vector<double>& forces, double dt,
                                        double rel_tol = 1e-4, long check_every = 300, long max_steps = 40000);

/// CSV: force_pN, DA_um, DT_um, area_error, volume_error, max_extension, steps.
void write_stretch_csv(const std::vector<StretchPoint>& c, const std::string& path, const std::string& comment);

} // namespace hemoscale::membrane_sl
