// hemoscale — modules/membrane_sl/mesh_io.cpp
// Mesh files: OFF and PLY (ASCII and binary little-endian) reading, OFF writing.
#include "mesh.hpp"

#include "core/error.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <unordered_map>

#include "mesh_vec.hpp"

namespace hemoscale::membrane_sl {

using namespace mesh_vec;

// ---- I/O -------------------------------------------------------------------------------------------

namespace {

struct LineReader {
    std::istream& in;
    std::string path;
    int line = 0;
    /// Next non-empty line without comments; false at end.
    bool next(std::string& out, bool strip_comments = true)
    {
        while (std::getline(in, out)) {
            ++line;
            if (strip_comments) {
                const auto h = out.find('#');
                if (h != std::string::npos) out.erase(h);
            }
            if (out.find_first_not_of(" \t\r") != std::string::npos) return true;
        }
        return false;
    }
    [[noreturn]] void fail(const std::string& msg) const
    {
        throw Error(path + ":" + std::to_string(line) + ": " + msg);
    }
};

void add_polygon(TriMesh& m, const std::vector<long>& idx, const LineReader& r)
{
    if (idx.size() < 3) r.fail("a face needs at least 3 vertices");
    for (long i : idx)
        if (i < 0 || i >= m.nv())
            r.fail("vertex index " + std::to_string(i) + " is out of range (the file has " + std::to_string(m.nv()) +
                   " vertices)");
    for (std::size_t k = 1; k + 1 < idx.size(); ++k) m.t.push_back({int(idx[0]), int(idx[k]), int(idx[k + 1])});
}

TriMesh read_off(std::istream& in, const std::string& path)
{
    LineReader r{in, path};
    std::string l;
    if (!r.next(l)) r.fail("empty file");
    std::istringstream head(l);
    std::string magic;
    head >> magic;
    if (magic != "OFF") r.fail("an OFF file starts with 'OFF' (got '" + magic + "')");
    long nv = -1, nf = -1, ne = 0;
    if (!(head >> nv >> nf >> ne)) {
        if (!r.next(l)) r.fail("missing the vertex and face counts");
        std::istringstream c(l);
        if (!(c >> nv >> nf)) r.fail("expected '<vertices> <faces> <edges>'");
    }
    if (nv < 4 || nf < 4) r.fail("a closed mesh needs at least 4 vertices and 4 faces");
    TriMesh m;
    for (long i = 0; i < nv; ++i) {
        if (!r.next(l)) r.fail("the file ends after " + std::to_string(i) + " of " + std::to_string(nv) + " vertices");
        std::istringstream v(l);
        Vec3 p;
        if (!(v >> p[0] >> p[1] >> p[2])) r.fail("expected three coordinates");
        m.x.push_back(p);
    }
    for (long f = 0; f < nf; ++f) {
        if (!r.next(l)) r.fail("the file ends after " + std::to_string(f) + " of " + std::to_string(nf) + " faces");
        std::istringstream v(l);
        long k;
        if (!(v >> k) || k < 3) r.fail("expected a face '<n> <i1> ... <in>' with n >= 3");
        std::vector<long> idx(k);
        for (auto& i : idx)
            if (!(v >> i)) r.fail("the face lists fewer than " + std::to_string(k) + " vertex indices");
        add_polygon(m, idx, r);
    }
    return m;
}

template <class T>
T read_le(std::istream& in)
{
    T v;
    in.read(reinterpret_cast<char*>(&v), sizeof(T));
    return v;
}

double read_scalar(std::istream& in, const std::string& type, bool binary)
{
    if (!binary) {
        double v;
        in >> v;
        return v;
    }
    if (type == "float" || type == "float32") return read_le<float>(in);
    if (type == "double" || type == "float64") return read_le<double>(in);
    if (type == "uchar" || type == "uint8" || type == "char" || type == "int8") return double(read_le<unsigned char>(in));
    if (type == "short" || type == "int16") return read_le<std::int16_t>(in);
    if (type == "ushort" || type == "uint16") return read_le<std::uint16_t>(in);
    if (type == "int" || type == "int32") return read_le<std::int32_t>(in);
    if (type == "uint" || type == "uint32") return read_le<std::uint32_t>(in);
    throw Error("PLY: unsupported property type '" + type + "'");
}

TriMesh read_ply(std::istream& in, const std::string& path)
{
    LineReader r{in, path};
    std::string l;
    r.next(l, false);
    bool binary = false;
    long nv = -1, nf = -1;
    std::vector<std::pair<std::string, std::string>> vprops; // (type, name)
    std::string list_count, list_index, current;
    while (true) {
        if (!r.next(l, false)) r.fail("the PLY header has no end_header");
        std::istringstream h(l);
        std::string w;
        h >> w;
        if (w == "format") {
            std::string f;
            h >> f;
            if (f == "binary_little_endian") binary = true;
            else if (f != "ascii") r.fail("PLY format '" + f + "' is not supported (ascii, binary_little_endian)");
        } else if (w == "element") {
            long n;
            h >> current >> n;
            if (current == "vertex") nv = n;
            else if (current == "face") nf = n;
            else r.fail("PLY element '" + current + "' is not supported (vertex, face)");
        } else if (w == "property") {
            std::string type, name;
            h >> type;
            if (type == "list") {
                h >> list_count >> list_index >> name;
                if (current != "face") r.fail("list properties are only supported on faces");
            } else {
                h >> name;
                if (current == "vertex") vprops.push_back({type, name});
                else r.fail("face properties other than the vertex index list are not supported");
            }
        } else if (w == "end_header") {
            break;
        }
    }
    if (nv < 4 || nf < 4) r.fail("a closed mesh needs at least 4 vertices and 4 faces");
    int ix = -1, iy = -1, iz = -1;
    for (int k = 0; k < int(vprops.size()); ++k) {
        if (vprops[k].second == "x") ix = k;
        if (vprops[k].second == "y") iy = k;
        if (vprops[k].second == "z") iz = k;
    }
    if (ix < 0 || iy < 0 || iz < 0) r.fail("the vertex element needs properties x, y and z");
    TriMesh m;
    std::vector<double> vals(vprops.size());
    for (long i = 0; i < nv; ++i) {
        if (!binary) {
            if (!r.next(l)) r.fail("the file ends inside the vertex list");
            std::istringstream v(l);
            for (auto& x : vals)
                if (!(v >> x)) r.fail("a vertex line has fewer values than the header declares");
        } else {
            for (std::size_t k = 0; k < vals.size(); ++k) vals[k] = read_scalar(in, vprops[k].first, true);
        }
        m.x.push_back({vals[ix], vals[iy], vals[iz]});
    }
    for (long f = 0; f < nf; ++f) {
        std::vector<long> idx;
        if (!binary) {
            if (!r.next(l)) r.fail("the file ends inside the face list");
            std::istringstream v(l);
            long k;
            if (!(v >> k) || k < 3) r.fail("expected a face '<n> <i1> ... <in>' with n >= 3");
            idx.resize(k);
            for (auto& i : idx)
                if (!(v >> i)) r.fail("the face lists fewer vertex indices than its count");
        } else {
            const long k = long(read_scalar(in, list_count, true));
            idx.resize(k);
            for (auto& i : idx) i = long(read_scalar(in, list_index, true));
            if (!in) r.fail("the binary face list is truncated");
        }
        add_polygon(m, idx, r);
    }
    return m;
}

} // namespace

TriMesh read_mesh(const std::string& path, double scale_to_um)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("cannot open the mesh file '" + path + "'");
    std::string first;
    std::getline(in, first);
    in.seekg(0);
    TriMesh m;
    if (first.rfind("OFF", 0) == 0) m = read_off(in, path);
    else if (first.rfind("ply", 0) == 0) m = read_ply(in, path);
    else throw Error(path + ": not an OFF or PLY file (the first line is neither 'OFF' nor 'ply')");
    for (auto& p : m.x) p = scale(p, scale_to_um);
    for (const auto& p : m.x)
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
            throw Error(path + ": a vertex coordinate is not a finite number");
    const TopologyCheck c = check_topology(m);
    if (!c.closed_manifold())
        throw Error(path + ": the membrane must be a closed, consistently oriented triangle mesh of genus 0: " +
                    c.describe());
    if (c.signed_volume < 0.0)
        for (auto& t : m.t) std::swap(t[1], t[2]); // inward-facing file: turn outward
    return m;
}

void write_off(const TriMesh& m, const std::string& path)
{
    std::ofstream o(path);
    if (!o) throw Error("cannot write '" + path + "'");
    o.precision(17);
    o << "OFF\n" << m.nv() << " " << m.nt() << " 0\n";
    for (const auto& p : m.x) o << p[0] << " " << p[1] << " " << p[2] << "\n";
    for (const auto& t : m.t) o << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
}


} // namespace hemoscale::membrane_sl
