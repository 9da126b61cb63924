// hemoscale — drivers/experiments/stretching.cpp
#include "stretching.hpp"

#include "core/error.hpp"

#include <cmath>
#include <fstream>

namespace hemoscale::membrane_sl {

std::vector<StretchPoint> stretch_curve(MembraneSL& m, const std::vector<double>& forces, double dt, double rel_tol,
                                        long check_every, long max_steps)
{
    std::vector<StretchPoint> out;
    for (double F : forces) {
        m.set_load(F);
        StretchPoint p;
        p.force = F;
        double pa = 0.0, pt = 0.0;
        for (long done = 0; done < max_steps; done += check_every) {
            m.advance(check_every, dt);
            p.steps += check_every;
            const auto [a, t] = m.diameters(0);
            if (p.steps >= 3 * check_every && std::abs(a - pa) < rel_tol * a && std::abs(t - pt) < rel_tol * t) {
                p.converged = true;
                break;
            }
            pa = a;
            pt = t;
        }
        std::tie(p.axial, p.transverse) = m.diameters(0);
        std::tie(p.area_error, p.volume_error) = m.area_volume_errors();
        p.max_extension = m.last_stats().max_extension;
        p.inner_substeps = m.max_inner_substeps();
        p.inverted = count_inverted(m.cells(), m.positions());
        out.push_back(p);
    }
    return out;
}

void write_stretch_csv(const std::vector<StretchPoint>& c, const std::string& path, const std::string& comment)
{
    std::ofstream o(path);
    if (!o) throw Error("cannot write '" + path + "'");
    o << "# " << comment << "\n";
    o << "force_pN,DA_um,DT_um,area_error,volume_error,max_extension,steps\n";
    o.precision(10);
    for (const auto& p : c)
        o << p.force * 1e12 << "," << p.axial * 1e6 << "," << p.transverse * 1e6 << "," << p.area_error << ","
          << p.volume_error << "," << p.max_extension << "," << p.steps << "\n";
}

} // namespace hemoscale::membrane_sl
