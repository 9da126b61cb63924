// hemoscale — modules/membrane_sl/mesh_output.cpp
// Triangulated cells for ParaView: one HDF5 file per output time with the datasets of all cells,
// an XDMF file describing it (Topology Triangle, Geometry XYZ), and a temporal collection.
#include "membrane_sl.hpp"

#include "core/error.hpp"

#include <hdf5.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace hemoscale::membrane_sl {

namespace {

void dataset(hid_t file, const char* name, hid_t type, const void* data, hsize_t rows, hsize_t cols,
             const char* units)
{
    const hsize_t dims[2] = {rows, cols};
    const hid_t space = H5Screate_simple(cols > 1 ? 2 : 1, dims, nullptr);
    const hid_t set = H5Dcreate2(file, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (set < 0) throw Error(std::string("membrane output: cannot create dataset ") + name);
    H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
    const hid_t aspace = H5Screate(H5S_SCALAR);
    const hid_t str = H5Tcopy(H5T_C_S1);
    H5Tset_size(str, std::string(units).size() + 1);
    const hid_t attr = H5Acreate2(set, "units", str, aspace, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(attr, str, units);
    H5Aclose(attr);
    H5Tclose(str);
    H5Sclose(aspace);
    H5Dclose(set);
    H5Sclose(space);
}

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

void write_text(const std::string& path, const std::string& text)
{
    std::ofstream f(path);
    if (!f) throw Error("membrane output: cannot write '" + path + "'");
    f << text;
}

} // namespace

void write_mesh_output(const std::string& dir, const std::string& prefix, long step, double time, const Cells& cells,
                       Positions x, Positions v, Positions f, std::vector<std::string>& grids,
                       std::vector<double>& times)
{
    std::filesystem::create_directories(dir);
    char stem[512];
    std::snprintf(stem, sizeof stem, "%s_%09ld", prefix.c_str(), step);
    const std::string h5 = std::string(stem) + ".h5";
    const std::string path = dir + "/" + h5;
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
    const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (file < 0) throw Error("membrane output: cannot create '" + path + "'");
    dataset(file, "vertices", H5T_NATIVE_DOUBLE, xs.data(), cells.nv, 3, "um");
    dataset(file, "velocity", H5T_NATIVE_DOUBLE, vs.data(), cells.nv, 3, "m/s");
    dataset(file, "force", H5T_NATIVE_DOUBLE, fs.data(), cells.nv, 3, "N");
    dataset(file, "triangles", H5T_NATIVE_INT, ts.data(), cells.nt, 3, "vertex index (0-based, all cells)");
    dataset(file, "triangle_cell", H5T_NATIVE_INT, tc.data(), cells.nt, 1, "cell index");
    dataset(file, "cell_offsets", H5T_NATIVE_INT, cells.vert_off.data(), cells.vert_off.size(), 1,
            "first vertex of each cell, then the total");
    dataset(file, "time", H5T_NATIVE_DOUBLE, &time, 1, 1, "s");
    H5Fclose(file);

    const std::string grid = grid_xml(prefix, h5, time, cells.nv, cells.nt);
    const std::string head = "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n";
    write_text(dir + "/" + stem + ".xmf", head + grid + "  </Domain>\n</Xdmf>\n");
    grids.push_back(grid);
    times.push_back(time);
    std::string all = head + "    <Grid Name=\"" + prefix + "_series\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const auto& g : grids) all += g;
    write_text(dir + "/" + prefix + ".xmf", all + "    </Grid>\n  </Domain>\n</Xdmf>\n");
}

} // namespace hemoscale::membrane_sl
