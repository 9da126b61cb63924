// hemoscale — modules/radial_analysis/radial_io.cpp
#include "radial_io.hpp"

#include "core/error.hpp"
#include "core/h5_support.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>

namespace hemoscale::radial {

namespace fs = std::filesystem;
using h5support::H5Id;
using h5support::check;
using h5support::check_id;

namespace {

std::string num(double v)
{
    if (!std::isfinite(v)) return "nan";
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", v);
    return b;
}

template <class T>
void dataset(hid_t file, const std::string& name, hid_t type, const std::vector<T>& data, hsize_t rows, hsize_t cols,
             const std::string& units, const std::string& path)
{
    const hsize_t dims[2] = {rows, cols};
    H5Id space(check_id(H5Screate_simple(cols > 1 ? 2 : 1, dims, nullptr), path + ": dataspace"), H5Sclose);
    H5Id set(check_id(H5Dcreate2(file, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                      path + ": cannot create dataset '" + name + "'"),
             H5Dclose);
    if (rows * cols > 0)
        check(H5Dwrite(set.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), path + ": cannot write '" + name + "'");
    h5support::write_attribute(set.get(), "units", units, path);
    set.close(path + ": " + name);
}

void write_h5(const std::string& path, const RadialResults& r, const std::string& note)
{
    h5support::h5_init();
    const RadialConfig& c = r.config;
    H5Id file(check_id(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "cannot create '" + path + "'"),
              H5Fclose);
    const hid_t f = file.get();
    const hsize_t nb = hsize_t(c.bins), S = r.time.size(), O = r.origin_time.size();
    h5support::write_attribute(f, "tube_radius", c.radius, path);
    h5support::write_attribute(f, "tube_length", c.length, path);
    h5support::write_attribute(f, "particles", std::int64_t(c.count), path);
    h5support::write_attribute(f, "bins", std::int64_t(c.bins), path);
    h5support::write_attribute(f, "lag", std::int64_t(c.lag), path);
    h5support::write_attribute(f, "blocks", std::int64_t(c.blocks), path);
    h5support::write_attribute(f, "average_from", c.average_from, path);
    h5support::write_attribute(f, "diffusivity_brownian", c.diffusivity, path);
    h5support::write_attribute(f, "sampling_interval", r.interval, path);
    h5support::write_attribute(f, "dt_msd", r.dt, path);
    h5support::write_attribute(f, "window_samples", std::int64_t(r.window_samples), path);
    h5support::write_attribute(f, "window_origins", std::int64_t(r.window_origins), path);
    h5support::write_attribute(f, "bulk_drr", r.bulk_avg, path);
    h5support::write_attribute(f, "bulk_drr_error", r.bulk_err, path);
    h5support::write_attribute(f, "note", note, path);
    const hid_t D = H5T_NATIVE_DOUBLE, L = H5T_NATIVE_LONG;
    dataset(f, "r_in", D, r.r_in, nb, 1, "m", path);
    dataset(f, "r_out", D, r.r_out, nb, 1, "m", path);
    dataset(f, "r_mid", D, r.r_mid, nb, 1, "m", path);
    dataset(f, "time", D, r.time, S, 1, "s", path);
    dataset(f, "count", L, r.count, S, nb, "particles per bin", path);
    dataset(f, "concentration", D, r.conc, S, nb, "C_n/<C_n> (eqn:radcon)", path);
    dataset(f, "concentration_error", D, r.conc_err, S, nb, "binomial standard error of C_n/<C_n>", path);
    dataset(f, "fraction", D, r.frac, S, nb, "n(r)/N", path);
    dataset(f, "fraction_error", D, r.frac_err, S, nb, "binomial standard error of n(r)/N", path);
    dataset(f, "origin_time", D, r.origin_time, O, 1, "s", path);
    dataset(f, "msd_sum", D, r.msd_sum, O, nb, "m^2 (sum of squared radial displacements over Dt per origin bin)", path);
    dataset(f, "msd_count", L, r.msd_count, O, nb, "particles in the bin at the origin", path);
    dataset(f, "bulk_drr_series", D, r.bulk, O, 1, "m^2/s", path);
    dataset(f, "concentration_average", D, r.conc_avg, nb, 1, "C_n/<C_n> over the window", path);
    dataset(f, "concentration_average_error", D, r.conc_avg_err, nb, 1, "block-average standard error", path);
    dataset(f, "fraction_average", D, r.frac_avg, nb, 1, "n(r)/N over the window", path);
    dataset(f, "fraction_average_error", D, r.frac_avg_err, nb, 1, "block-average standard error", path);
    dataset(f, "drr", D, r.drr, nb, 1, "m^2/s (eqn:raddiff over the window)", path);
    dataset(f, "drr_error", D, r.drr_err, nb, 1, "m^2/s, block-average standard error", path);
    dataset(f, "drr_samples", L, r.drr_samples, nb, 1, "squared displacements in the bin", path);
    const hsize_t nl = r.bulk_blocking.block_size.size();
    dataset(f, "bulk_drr_blocking_size", L, r.bulk_blocking.block_size, nl, 1, "origins per block (Flyvbjerg-Petersen)", path);
    dataset(f, "bulk_drr_blocking_error", D, r.bulk_blocking.error, nl, 1, "m^2/s, standard error of <D_rr> at that block size", path);
    file.close("cannot close '" + path + "'");
}

void attr_pair(hid_t f, const std::string& name, double v, double e, const std::string& path)
{
    h5support::write_attribute(f, name, v, path);
    h5support::write_attribute(f, name + "_error", e, path);
}

std::ofstream open_csv(const std::string& path)
{
    std::ofstream f(path);
    if (!f) throw Error("radial analysis: cannot write '" + path + "'");
    return f;
}

} // namespace

std::vector<std::string> write_results(const std::string& dir, const std::string& stem, const RadialResults& r,
                                       const std::string& note)
{
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw Error("radial analysis: cannot create '" + dir + "': " + ec.message());
    const RadialConfig& c = r.config;
    const int nb = c.bins;
    const std::string h5 = dir + "/" + stem + ".h5", prof = dir + "/" + stem + "_profiles.csv",
                      avg = dir + "/" + stem + "_average.csv", ser = dir + "/" + stem + "_drr_series.csv";
    write_h5(h5, r, note);
    {
        auto f = open_csv(prof);
        f << "# radial profiles per sample (eqn:radcon); errors binomial (independent particles); R = "
          << num(c.radius) << " m, N = " << c.count << "\n";
        f << "time_s,bin,r_in_m,r_out_m,count,fraction,fraction_error,concentration,concentration_error\n";
        for (std::size_t s = 0; s < r.time.size(); ++s)
            for (int b = 0; b < nb; ++b) {
                const std::size_t k = s * nb + b;
                f << num(r.time[s]) << "," << b << "," << num(r.r_in[b]) << "," << num(r.r_out[b]) << "," << r.count[k]
                  << "," << num(r.frac[k]) << "," << num(r.frac_err[k]) << "," << num(r.conc[k]) << ","
                  << num(r.conc_err[k]) << "\n";
            }
    }
    {
        auto f = open_csv(avg);
        f << "# window t >= " << num(c.average_from) << " s: " << r.window_samples << " samples, " << r.window_origins
          << " time origins, " << c.blocks << " blocks; Dt = " << num(r.dt) << " s; D_B = " << num(c.diffusivity)
          << " m^2/s; bulk <D_rr> = " << num(r.bulk_avg) << " +- " << num(r.bulk_err) << " m^2/s\n";
        if (!note.empty()) f << "# " << note << "\n";
        f << "bin,r_in_m,r_out_m,r_mid_m,concentration,concentration_error,fraction,fraction_error,drr_m2s,drr_error_m2s,"
             "drr_over_DB,drr_over_DB_error,drr_samples\n";
        const double DB = c.diffusivity > 0 ? c.diffusivity : std::nan("");
        for (int b = 0; b < nb; ++b)
            f << b << "," << num(r.r_in[b]) << "," << num(r.r_out[b]) << "," << num(r.r_mid[b]) << ","
              << num(r.conc_avg[b]) << "," << num(r.conc_avg_err[b]) << "," << num(r.frac_avg[b]) << ","
              << num(r.frac_avg_err[b]) << "," << num(r.drr[b]) << "," << num(r.drr_err[b]) << "," << num(r.drr[b] / DB)
              << "," << num(r.drr_err[b] / DB) << "," << r.drr_samples[b] << "\n";
    }
    {
        auto f = open_csv(ser);
        f << "# moving-origin radial diffusivity per origin (eqn:raddiff), Dt = " << num(r.dt) << " s\n";
        f << "origin_time_s,bulk_drr_m2s";
        for (int b = 0; b < nb; ++b) f << ",drr_bin" << b;
        f << "\n";
        for (std::size_t o = 0; o < r.origin_time.size(); ++o) {
            f << num(r.origin_time[o]) << "," << num(r.bulk[o]);
            for (int b = 0; b < nb; ++b) {
                const long m = r.msd_count[o * nb + b];
                f << "," << (m > 0 ? num(r.msd_sum[o * nb + b] / (2.0 * r.dt * double(m))) : std::string("nan"));
            }
            f << "\n";
        }
    }
    return {h5, prof, avg, ser};
}

void write_tube_results(const std::string& path, const TubeResults& t)
{
    h5support::h5_init();
    H5Id file(check_id(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), "cannot open '" + path + "'"), H5Fclose);
    const hid_t f = file.get(), D = H5T_NATIVE_DOUBLE;
    const int nb = t.config.bins;
    const hsize_t S = t.time.size(), B = hsize_t(nb);
    auto filled = [&](const std::vector<double>& v, std::size_t n) {
        return v.size() == n ? v : std::vector<double>(n, std::nan(""));
    };
    dataset(f, "tube_time", D, t.time, S, 1, "s", path);
    dataset(f, "phi", D, filled(t.phi, S * B), S, B, "local hematocrit: volume fraction of the annulus inside cells", path);
    dataset(f, "phi_average", D, t.phi_avg, B, 1, "phi(r) over the window", path);
    dataset(f, "phi_average_error", D, t.phi_err, B, 1, "block-average standard error", path);
    dataset(f, "phi_lumen", D, filled(t.phi_lumen, S), S, 1, "phi over every lumen line", path);
    dataset(f, "u_axial", D, filled(t.u, S * B), S, B, "m/s, mean u_x over the fluid nodes of the bin", path);
    dataset(f, "u_axial_average", D, t.u_avg, B, 1, "m/s, over the window", path);
    dataset(f, "u_axial_average_error", D, t.u_err, B, 1, "m/s, block-average standard error", path);
    dataset(f, "shear_rate_average", D, t.gamma_avg, B, 1, "1/s, -d<u_x>/dr at the bin centres", path);
    dataset(f, "shear_rate_average_error", D, t.gamma_err, B, 1, "1/s, block-average standard error", path);
    dataset(f, "flow_rate", D, filled(t.flow_rate, S), S, 1, "m^3/s", path);
    dataset(f, "hematocrit_tube", D, filled(t.hematocrit_tube, S), S, 1, "sum of cell volumes / (pi R^2 L)", path);
    dataset(f, "hematocrit_discharge", D, t.hematocrit_discharge, S, 1, "sum V_c U_c / (L Q)", path);
    dataset(f, "cfl_thickness", D, filled(t.cfl, S), S, 1, "m, R - mean outer vertex radius of the cell core", path);
    h5support::write_attribute(f, "tube_window_samples", std::int64_t(t.window_samples), path);
    h5support::write_attribute(f, "plasma_viscosity", t.config.viscosity, path);
    h5support::write_attribute(f, "pressure_gradient", t.config.pressure_gradient, path);
    attr_pair(f, "phi_tube", t.phi_tube, t.phi_tube_err, path);
    attr_pair(f, "hematocrit_tube_average", t.ht, t.ht_err, path);
    attr_pair(f, "hematocrit_discharge_average", t.hd, t.hd_err, path);
    attr_pair(f, "hematocrit_ratio", t.ht_hd, t.ht_hd_err, path);
    attr_pair(f, "flow_rate_average", t.q, t.q_err, path);
    h5support::write_attribute(f, "flow_rate_poiseuille", t.q_poiseuille, path);
    attr_pair(f, "apparent_viscosity", t.mu_app, t.mu_app_err, path);
    attr_pair(f, "cfl_thickness_average", t.cfl_avg, t.cfl_err, path);
    attr_pair(f, "margination_ratio", t.margination, t.margination_err, path);
    attr_pair(f, "drr_core", t.drr_core, t.drr_core_err, path);
    attr_pair(f, "drr_cfl", t.drr_cfl, t.drr_cfl_err, path);
    file.close("cannot close '" + path + "'");
}

std::vector<std::string> snapshot_files(const std::string& dir, const std::string& prefix)
{
    std::vector<std::pair<long, std::string>> found;
    std::error_code ec;
    const std::regex re(R"((.+)_(\d{9})\.h5)");
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        std::smatch m;
        const std::string name = e.path().filename().string();
        if (std::regex_match(name, m, re) && m[1] == prefix) found.emplace_back(std::stol(m[2]), e.path().string());
    }
    if (ec) throw Error("analyze: cannot list '" + dir + "': " + ec.message());
    std::sort(found.begin(), found.end());
    std::vector<std::string> out;
    for (auto& f : found) out.push_back(f.second);
    return out;
}

std::vector<std::string> snapshot_prefixes(const std::string& dir)
{
    h5support::h5_init();
    std::vector<std::string> out;
    std::error_code ec;
    const std::regex re(R"((.+)_(\d{9})\.h5)");
    for (const auto& e : fs::directory_iterator(dir, ec)) {
        std::smatch m;
        const std::string name = e.path().filename().string();
        if (!std::regex_match(name, m, re) || std::find(out.begin(), out.end(), m[1].str()) != out.end()) continue;
        const hid_t f = H5Fopen(e.path().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
        if (f < 0) continue;
        const bool ok = H5Lexists(f, "id", H5P_DEFAULT) > 0 && H5Lexists(f, "position", H5P_DEFAULT) > 0;
        H5Fclose(f);
        H5Eclear2(H5E_DEFAULT);
        if (ok) out.push_back(m[1]);
    }
    if (ec) throw Error("analyze: cannot list '" + dir + "': " + ec.message());
    std::sort(out.begin(), out.end());
    return out;
}

namespace {
/// A snapshot file `<prefix>_<9-digit step>.h5` opened read-only; *step from its name (0 otherwise).
H5Id open_snapshot(const std::string& path, long* step)
{
    h5support::h5_init();
    const std::regex re(R"(.*_(\d{9})\.h5)");
    std::smatch m;
    const std::string name = fs::path(path).filename().string();
    if (std::regex_match(name, m, re)) *step = std::stol(m[1]);
    return H5Id(check_id(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "analyze: cannot open '" + path + "'"),
                H5Fclose);
}
} // namespace

Snapshot read_snapshot(const std::string& path)
{
    Snapshot s;
    H5Id file = open_snapshot(path, &s.step);
    auto rows = [&](const char* set, int cols) {
        if (H5Lexists(file.get(), set, H5P_DEFAULT) <= 0)
            throw Error("analyze: '" + path + "' has no dataset '" + set + "' (not a particle snapshot of brownian_ld)");
        H5Id d(check_id(H5Dopen2(file.get(), set, H5P_DEFAULT), path + ": " + set), H5Dclose);
        H5Id sp(check_id(H5Dget_space(d.get()), path + ": " + set), H5Sclose);
        hsize_t dims[2] = {0, 0};
        const int nd = H5Sget_simple_extent_dims(sp.get(), dims, nullptr);
        if (nd < 1 || (cols > 1 && (nd != 2 || dims[1] != hsize_t(cols))))
            throw Error("analyze: dataset '" + std::string(set) + "' of '" + path + "' has an unexpected shape");
        return std::make_pair(std::move(d), long(dims[0]));
    };
    {
        auto [d, n] = rows("id", 1);
        s.id.resize(n);
        if (n > 0) check(H5Dread(d.get(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, s.id.data()), path + ": id");
    }
    {
        auto [d, n] = rows("position", 3);
        if (n != long(s.id.size())) throw Error("analyze: '" + path + "' holds different numbers of ids and positions");
        s.position_um.resize(3 * n);
        if (n > 0)
            check(H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, s.position_um.data()), path + ": position");
    }
    {
        auto [d, n] = rows("time", 1);
        if (n != 1) throw Error("analyze: '" + path + "' has no single time value");
        check(H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &s.time), path + ": time");
    }
    return s;
}

CellSnapshot read_cell_snapshot(const std::string& path)
{
    CellSnapshot s;
    H5Id file = open_snapshot(path, &s.step);
    auto read = [&](const char* set, int cols, hid_t type, void* buf, long expect) {
        if (H5Lexists(file.get(), set, H5P_DEFAULT) <= 0)
            throw Error("analyze: '" + path + "' has no dataset '" + set + "' (not a cell snapshot of membrane_sl)");
        H5Id d(check_id(H5Dopen2(file.get(), set, H5P_DEFAULT), path + ": " + set), H5Dclose);
        H5Id sp(check_id(H5Dget_space(d.get()), path + ": " + set), H5Sclose);
        hsize_t dims[2] = {0, 0};
        const int nd = H5Sget_simple_extent_dims(sp.get(), dims, nullptr);
        const long rows = nd >= 1 ? long(dims[0]) : -1;
        if (nd < 1 || (cols > 1 && (nd != 2 || dims[1] != hsize_t(cols))) || (expect >= 0 && rows != expect))
            throw Error("analyze: dataset '" + std::string(set) + "' of '" + path + "' has an unexpected shape");
        if (buf && rows > 0) check(H5Dread(d.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf), path + ": " + set);
        return rows;
    };
    const long nv = read("vertices", 3, H5T_NATIVE_DOUBLE, nullptr, -1);
    const long nt = read("triangles", 3, H5T_NATIVE_INT, nullptr, -1);
    const long no = read("cell_offsets", 1, H5T_NATIVE_INT, nullptr, -1);
    HostMesh& h = s.mesh;
    h.x.resize(3 * nv);
    h.v.resize(3 * nv);
    h.tri.resize(3 * nt);
    h.vert_off.resize(no);
    std::vector<int> tcell(nt);
    read("vertices", 3, H5T_NATIVE_DOUBLE, h.x.data(), nv);
    read("velocity", 3, H5T_NATIVE_DOUBLE, h.v.data(), nv);
    read("triangles", 3, H5T_NATIVE_INT, h.tri.data(), nt);
    read("triangle_cell", 1, H5T_NATIVE_INT, tcell.data(), nt);
    read("cell_offsets", 1, H5T_NATIVE_INT, h.vert_off.data(), no);
    read("time", 1, H5T_NATIVE_DOUBLE, &s.time, 1);
    for (double& x : h.x) x *= 1e-6; // um -> m
    // triangles are stored cell by cell: tri_off from the triangles' cells
    const int nc = int(no) - 1;
    if (nc < 1 || h.vert_off.back() != nv)
        throw Error("analyze: '" + path + "': cell_offsets does not end at the vertex count");
    h.tri_off.assign(nc + 1, 0);
    for (long t = 0; t < nt; ++t) {
        if (tcell[t] < 0 || tcell[t] >= nc || (t > 0 && tcell[t] < tcell[t - 1]))
            throw Error("analyze: '" + path + "': triangle_cell is not sorted by cell in [0, " + std::to_string(nc) + ")");
        ++h.tri_off[tcell[t] + 1];
    }
    for (int c = 0; c < nc; ++c) h.tri_off[c + 1] += h.tri_off[c];
    return s;
}

FluidSnapshot read_fluid_snapshot(const std::string& path, const std::string& fluid)
{
    FluidSnapshot s;
    H5Id file = open_snapshot(path, &s.step);
    const hid_t f = file.get();
    auto number = [&](const std::string& name, double* v) {
        if (H5Aexists(f, name.c_str()) <= 0)
            throw Error("analyze: '" + path + "' has no attribute '" + name + "' (not a fields snapshot of fluid_lbm '" +
                        fluid + "')");
        H5Id a(check_id(H5Aopen(f, name.c_str(), H5P_DEFAULT), path + ": " + name), H5Aclose);
        check(H5Aread(a.get(), H5T_NATIVE_DOUBLE, v), path + ": " + name);
    };
    number("time", &s.time);
    number(fluid + ".pressure_gradient", &s.pressure_gradient);
    if (H5Lexists(f, "velocity", H5P_DEFAULT) <= 0)
        throw Error("analyze: '" + path + "' has no dataset 'velocity' (not a fields snapshot of fluid_lbm '" + fluid + "')");
    H5Id d(check_id(H5Dopen2(f, "velocity", H5P_DEFAULT), path + ": velocity"), H5Dclose);
    H5Id sp(check_id(H5Dget_space(d.get()), path + ": velocity"), H5Sclose);
    hsize_t dims[4] = {0, 0, 0, 0};
    if (H5Sget_simple_extent_ndims(sp.get()) != 4 || H5Sget_simple_extent_dims(sp.get(), dims, nullptr) != 4 || dims[3] != 3)
        throw Error("analyze: dataset 'velocity' of '" + path + "' is not [nz][ny][nx][3]");
    s.nodes = {long(dims[2]), long(dims[1]), long(dims[0])};
    // Only the x component: a third of the field in memory.
    const hsize_t off[4] = {0, 0, 0, 0}, cnt[4] = {dims[0], dims[1], dims[2], 1};
    s.ux.resize(std::size_t(dims[0] * dims[1] * dims[2]));
    if (s.ux.empty()) return s;
    check(H5Sselect_hyperslab(sp.get(), H5S_SELECT_SET, off, nullptr, cnt, nullptr), path + ": velocity");
    H5Id mem(check_id(H5Screate_simple(4, cnt, nullptr), path + ": velocity"), H5Sclose);
    check(H5Dread(d.get(), H5T_NATIVE_DOUBLE, mem.get(), sp.get(), H5P_DEFAULT, s.ux.data()), path + ": velocity");
    return s;
}

} // namespace hemoscale::radial
