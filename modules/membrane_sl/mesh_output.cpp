// hemoscale — modules/membrane_sl/mesh_output.cpp
// Triangulated cells for ParaView: one HDF5 file per output time with the datasets of all cells,
// an XDMF file describing it (Topology Triangle, Geometry XYZ), and a temporal collection,
// written through the core's SerialSeriesWriter (temporary files and renames, core/output.hpp).
#include "membrane_sl.hpp"

#include "core/output.hpp"

#include <sstream>
#include <vector>

namespace hemoscale::membrane_sl {

namespace {

std::string grid_xml(const std::string& name, const std::string& h5, double time, long nv, long nt)
{
    std::ostringstream o;
    auto item = [&](const char* ds, long rows, int cols, const char* type, int prec) {
        o << "        <DataItem Dimensions=\"" << rows << (cols > 1 ? " " + std::to_string(cols) : std::string())
          << "\" NumberType=\"" << type << "\" Precision=\"" << prec << "\" Format=\"HDF\">" << h5 << ":/" << ds
          << "</DataItem>\n";
    };
    o.precision(17);
    o << "    <Grid Name=\"" << name << "\" GridType=\"Uniform\">\n      <Time Value=\"" << time << "\"/>\n"
      << "      <Topology TopologyType=\"Triangle\" NumberOfElements=\"" << nt << "\">\n";
    item("triangles", nt, 3, "Int", 4);
    o << "      </Topology>\n      <Geometry GeometryType=\"XYZ\">\n";
    item("vertices", nv, 3, "Float", 8);
    o << "      </Geometry>\n      <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n";
    item("velocity", nv, 3, "Float", 8);
    o << "      </Attribute>\n      <Attribute Name=\"force\" AttributeType=\"Vector\" Center=\"Node\">\n";
    item("force", nv, 3, "Float", 8);
    o << "      </Attribute>\n      <Attribute Name=\"cell\" AttributeType=\"Scalar\" Center=\"Cell\">\n";
    item("triangle_cell", nt, 1, "Int", 4);
    o << "      </Attribute>\n    </Grid>\n";
    return o.str();
}

} // namespace

void write_mesh_output(const std::string& dir, const std::string& prefix, long step, double time, const Cells& cells,
                       Positions x, Positions v, Positions f, std::vector<std::string>& grids,
                       std::vector<double>& times)
{
    auto hx = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), x);
    auto hv = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), v);
    auto hf = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), f);
    auto tri = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), cells.tri);
    auto tcell = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), cells.tri_cell);
    std::vector<double> xs(3 * cells.nv), vs(3 * cells.nv), fs(3 * cells.nv);
    for (int i = 0; i < cells.nv; ++i)
        for (int k = 0; k < 3; ++k) {
            xs[3 * i + k] = hx(i, k) * 1e6;
            vs[3 * i + k] = hv(i, k);
            fs[3 * i + k] = hf(i, k);
        }
    std::vector<int> ts(3 * cells.nt), tc(cells.nt);
    for (int t = 0; t < cells.nt; ++t) {
        for (int k = 0; k < 3; ++k) ts[3 * t + k] = tri(t, k);
        tc[t] = tcell(t);
    }
    SerialSeriesWriter out(dir, prefix, grids);
    out.begin(step);
    out.dataset("vertices", xs.data(), cells.nv, 3, "um");
    out.dataset("velocity", vs.data(), cells.nv, 3, "m/s");
    out.dataset("force", fs.data(), cells.nv, 3, "N");
    out.dataset("triangles", ts.data(), cells.nt, 3, "vertex index (0-based, all cells)");
    out.dataset("triangle_cell", tc.data(), cells.nt, 1, "cell index");
    out.dataset("cell_offsets", cells.vert_off.data(), long(cells.vert_off.size()), 1,
                "first vertex of each cell, then the total");
    out.dataset("time", &time, 1, 1, "s");
    out.end(grid_xml(prefix, out.file_name(), time, cells.nv, cells.nt));
    times.push_back(time);
}

} // namespace hemoscale::membrane_sl
