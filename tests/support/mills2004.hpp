// hemoscale — tests/support/mills2004.hpp
/// \file
/// \brief The optical-tweezers set-up shared by test_stretching and test_stretching_modulus: the
/// Mills et al. 2004 table (tests/data/mills2004_stretching.csv), the deck of the stretched
/// 613-vertex cell and the mean signed deviation of a computed curve from the experimental means.
#pragma once
#include "drivers/experiments/stretching.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace hemoscale::test {

struct MillsRow {
    double F, dT, dA, dT_lo, dT_hi, dA_lo, dA_hi; ///< pN, um
};

inline std::vector<MillsRow> mills2004()
{
    std::ifstream in(std::string(HEMOSCALE_TEST_DATA) + "/mills2004_stretching.csv");
    EXPECT_TRUE(in.good()) << "tests/data/mills2004_stretching.csv";
    std::vector<MillsRow> rows;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#' || line[0] == 'f') continue;
        MillsRow r;
        char c;
        std::istringstream s(line);
        s >> r.F >> c >> r.dT >> c >> r.dA >> c >> r.dT_lo >> c >> r.dT_hi >> c >> r.dA_lo >> c >> r.dA_hi;
        rows.push_back(r);
    }
    return rows;
}

/// The stretching deck (no fluid; drag for fast convergence only; 2 % of the vertices per side).
inline std::string stretching_deck(const std::string& extra = "")
{
    return "scene: {name: stretching}\n"
           "domain: {shape: box, length: 24 um, height: 12 um, width: 12 um, dx: 0.5 um}\n"
           "time: {dt: 1e-7 s, steps: 1}\n"
           "modules:\n  rbc:\n    type: membrane_sl\n    mesh: {vertices: 613}\n"
           "    drag: 3e-12 N*s/m\n    load: {fraction: 0.02}\n    stability_safety: 0.9\n    write_meshes: false\n" +
           extra + "output: {snapshots: 0, series: 0}\n";
}

/// The three forces (19.3, 47.2, 87.8 pN, rows 2, 5, 7) of the modulus controls: the low, middle and
/// high end of F <= 100 pN, where the table's points are within 10 % of the mean.
inline std::vector<int> mills_control_rows() { return {2, 5, 7}; }

/// Bound on the mean signed deviation (over the forces) of D_A and of D_T from the Mills means.
/// 8 %: the modelling uncertainties outside the calibration of mu0, about 5 % -- the 613 mesh's
/// resolution error (613 against 2562 vertices at <= 88 pN: up to 1.6 % in D_A, 3.6 % in D_T,
/// docs/membrane.md), the local area modulus choice (1.2 % in D_T at 47 pN) and the load patch (2 %
/// of the vertices, an inference about the 2 um bead contact) -- plus about 3 % for the experimental
/// means themselves (averages over a few cells with a +-1 SD band of about +-10 % at 47-88 pN).
/// Measured: the calibrated cell +5.4 % (D_A) and +3.2 % (D_T) over all twelve forces, +4.5 % and
/// +6.2 % over the three control forces; mu0 x 0.8: D_A +9.1 %, mu0 x 1.2: D_T +9.6 % (both fail).
/// So the check sees a 20 % modulus error, but with about 1-1.5 points to spare: not 10 %.
constexpr double kMillsMeanDeviationBound = 0.08;

/// Mean signed relative deviation of the computed D_A and D_T from the Mills means, over the rows
/// `rows` (indices into the table) and the matching points of `curve` (curve[k] is at rows[k]).
struct MeanDeviation {
    double axial = 0, transverse = 0;
};

inline MeanDeviation mean_deviation(const std::vector<MillsRow>& table, const std::vector<int>& rows,
                                    const std::vector<membrane_sl::StretchPoint>& curve)
{
    MeanDeviation m;
    for (std::size_t k = 0; k < rows.size(); ++k) {
        m.axial += curve[k].axial * 1e6 / table[rows[k]].dA - 1.0;
        m.transverse += curve[k].transverse * 1e6 / table[rows[k]].dT - 1.0;
    }
    m.axial /= double(rows.size());
    m.transverse /= double(rows.size());
    return m;
}

} // namespace hemoscale::test
