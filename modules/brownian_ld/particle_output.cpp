// hemoscale — modules/brownian_ld/particle_output.cpp
// Particles for ParaView: one HDF5 file per output time (positions um, ids, fluid velocity at the
// particles), an XDMF file (Topology Polyvertex, Geometry XYZ) and a temporal collection, written
// through the core's SerialSeriesWriter (temporary files and renames, core/output.hpp).
#include "brownian_ld.hpp"

#include "core/output.hpp"

#include <sstream>

namespace hemoscale::brownian_ld {

void write_particle_output(const std::string& dir, const std::string& prefix, long step, double time,
                           const std::vector<double>& x_um, const std::vector<std::int64_t>& id,
                           const std::vector<double>& u_ms, std::vector<std::string>& files,
                           std::vector<double>& times)
{
    const long n = long(id.size());
    SerialSeriesWriter out(dir, prefix, files);
    out.begin(step);
    out.dataset("position", x_um.data(), n, 3, "um");
    out.dataset("id", id.data(), n, 1, "global particle id");
    out.dataset("fluid_velocity", u_ms.data(), n, 3, "m/s");
    out.dataset("time", &time, 1, 1, "s");
    const std::string& h5 = out.file_name();

    std::ostringstream g;
    g.precision(17);
    auto item = [&](const char* ds, int cols, const char* type, int prec) {
        g << "        <DataItem Dimensions=\"" << n << (cols > 1 ? " " + std::to_string(cols) : std::string())
          << "\" NumberType=\"" << type << "\" Precision=\"" << prec << "\" Format=\"HDF\">" << h5 << ":/" << ds
          << "</DataItem>\n";
    };
    g << "    <Grid Name=\"" << prefix << "\" GridType=\"Uniform\">\n      <Time Value=\"" << time << "\"/>\n"
      << "      <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\"/>\n"
      << "      <Geometry GeometryType=\"XYZ\">\n";
    item("position", 3, "Float", 8);
    g << "      </Geometry>\n      <Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">\n";
    item("id", 1, "Int", 8);
    g << "      </Attribute>\n      <Attribute Name=\"fluid_velocity\" AttributeType=\"Vector\" Center=\"Node\">\n";
    item("fluid_velocity", 3, "Float", 8);
    g << "      </Attribute>\n    </Grid>\n";
    out.end(g.str());
    times.push_back(time);
}

} // namespace hemoscale::brownian_ld
