// hemoscale — modules/brownian_ld/particle_output.cpp
// Particles for ParaView: one HDF5 file per output time (positions um, ids, fluid velocity at the
// particles), an XDMF file (Topology Polyvertex, Geometry XYZ) and a temporal collection.
#include "brownian_ld.hpp"

#include "core/error.hpp"

#include <hdf5.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hemoscale::brownian_ld {

namespace {

void write_set(hid_t file, const char* name, hid_t type, const void* data, hsize_t rows, hsize_t cols,
               const char* units)
{
    const hsize_t dims[2] = {rows, cols};
    const hid_t space = H5Screate_simple(cols > 1 ? 2 : 1, dims, nullptr);
    const hid_t set = H5Dcreate2(file, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (set < 0) throw Error(std::string("particle output: cannot create dataset ") + name);
    if (rows > 0) H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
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

void write_text(const std::string& path, const std::string& text)
{
    std::ofstream f(path);
    if (!f) throw Error("particle output: cannot write '" + path + "'");
    f << text;
}

} // namespace

void write_particle_output(const std::string& dir, const std::string& prefix, long step, double time,
                           const std::vector<double>& x_um, const std::vector<std::int64_t>& id,
                           const std::vector<double>& u_ms, std::vector<std::string>& files,
                           std::vector<double>& times)
{
    std::filesystem::create_directories(dir);
    char stem[512];
    std::snprintf(stem, sizeof stem, "%s_%09ld", prefix.c_str(), step);
    const std::string h5 = std::string(stem) + ".h5", path = dir + "/" + h5;
    const long n = long(id.size());
    const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    if (file < 0) throw Error("particle output: cannot create '" + path + "'");
    write_set(file, "position", H5T_NATIVE_DOUBLE, x_um.data(), n, 3, "um");
    write_set(file, "id", H5T_NATIVE_INT64, id.data(), n, 1, "global particle id");
    write_set(file, "fluid_velocity", H5T_NATIVE_DOUBLE, u_ms.data(), n, 3, "m/s");
    write_set(file, "time", H5T_NATIVE_DOUBLE, &time, 1, 1, "s");
    H5Fclose(file);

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
    const std::string head = "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n";
    write_text(dir + "/" + stem + ".xmf", head + g.str() + "  </Domain>\n</Xdmf>\n");
    files.push_back(g.str());
    times.push_back(time);
    std::string all = head + "    <Grid Name=\"" + prefix + "_series\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const auto& s : files) all += s;
    write_text(dir + "/" + prefix + ".xmf", all + "    </Grid>\n  </Domain>\n</Xdmf>\n");
}

} // namespace hemoscale::brownian_ld
