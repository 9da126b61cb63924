// hemoscale — core/checkpoint_format.cpp
// Checkpoints (format; writer in checkpoint_writer.cpp, reader in checkpoint_reader.cpp): parallel HDF5 (MPI-IO, collective hyperslab writes) to `<name>.tmp`, renamed on
// commit; every dataset carries an FNV-1a 64-bit hash of its bytes in global order.
//
// Error policy (as core/output.cpp, shared helpers in core/h5_support.hpp): every HDF5 call is
// checked; a failure on any rank becomes the same hemoscale::Error on every rank, so no rank is
// left waiting in a collective call.
// A refused checkpoint's message ends with the previous valid checkpoint of its folder.
//
// Hash: FNV-1a 64 over the little-endian bytes of the whole global array, row-major. It does not
// depend on the decomposition: the writer gathers the array to rank 0 in slices along the first
// dimension (at most ~64 MiB at a time, so rank 0 never holds the whole array) and hashes them in
// order; the reader's rank 0 reads the dataset back in the same slices. Both are serial passes
// over the whole array on rank 0: fine for checkpoints up to a few hundred MB.
//
// Collective: the constructors, slab(), commit() and both destructors (they close an MPI-IO
// file). The reader's step/time/deck/has/attribute_* are local (independent metadata reads).
// list_checkpoints() is local too (serial sec2 driver): safe on rank 0 alone.
#include "core/checkpoint_format.hpp"
#include "core/checkpoint.hpp"

#include <filesystem>
#include <set>

namespace hemoscale {
namespace checkpoint_format {

namespace fs = std::filesystem;

AttrKind attribute_kind(hid_t loc, const std::string& name)
{
    const htri_t exists = H5Aexists(loc, name.c_str());
    H5Eclear2(H5E_DEFAULT);
    if (exists <= 0) return AttrKind::missing;
    H5Id attr(H5Aopen(loc, name.c_str(), H5P_DEFAULT), H5Aclose);
    if (!attr.valid()) return AttrKind::other;
    H5Id type(H5Aget_type(attr.get()), H5Tclose);
    H5Id space(H5Aget_space(attr.get()), H5Sclose);
    if (!type.valid() || !space.valid() || H5Sget_simple_extent_npoints(space.get()) != 1) return AttrKind::other;
    const H5T_class_t cls = H5Tget_class(type.get());
    if (cls == H5T_FLOAT || cls == H5T_INTEGER) return AttrKind::number;
    if (cls == H5T_STRING) return AttrKind::string;
    return AttrKind::other;
}

std::string read_string(hid_t loc, const std::string& name, const std::string& what)
{
    H5Id attr(check_id(H5Aopen(loc, name.c_str(), H5P_DEFAULT), what), H5Aclose);
    H5Id ftype(check_id(H5Aget_type(attr.get()), what), H5Tclose);
    const htri_t vl = H5Tis_variable_str(ftype.get());
    if (vl < 0) h5_fail(what);
    if (vl > 0) {
        H5Id mtype(check_id(H5Tcopy(H5T_C_S1), what), H5Tclose);
        check(H5Tset_size(mtype.get(), H5T_VARIABLE), what);
        check(H5Tset_cset(mtype.get(), H5Tget_cset(ftype.get())), what);
        char* p = nullptr;
        check(H5Aread(attr.get(), mtype.get(), &p), what);
        std::string s = p ? p : "";
        if (p) H5free_memory(p);
        return s;
    }
    const size_t n = H5Tget_size(ftype.get());
    std::string s(n, '\0');
    check(H5Aread(attr.get(), ftype.get(), s.data()), what);
    s.resize(std::strlen(s.c_str()));
    return s;
}

std::string label(const std::string& group, const std::string& name)
{
    return group.empty() ? name : group + "/" + name;
}

std::string check_names(const std::string& group, const std::string& name, const std::string& what)
{
    std::string err = group.empty() ? std::string() : check_name(group, what + ": group");
    if (err.empty()) err = check_name(name, what);
    return err;
}

std::string shape_str(const std::vector<long>& d)
{
    std::string s = "[";
    for (size_t i = 0; i < d.size(); ++i) s += (i ? ", " : "") + std::to_string(d[i]);
    return s + "]";
}

long product(const std::vector<long>& d)
{
    long p = 1;
    for (long v : d) p *= v;
    return p;
}

std::string check_block(const std::string& what, const std::vector<long>& global, const std::vector<long>& offset,
                        const std::vector<long>& count, const void* data)
{
    if (global.empty() || global.size() > 4)
        return what + ": " + std::to_string(global.size()) + " dimensions (1 to 4 are supported)";
    if (offset.size() != global.size() || count.size() != global.size())
        return what + ": global shape " + shape_str(global) + " but offset " + shape_str(offset) + " and count " +
               shape_str(count);
    for (size_t d = 0; d < global.size(); ++d) {
        if (global[d] < 0 || global[d] > INT_MAX)
            return what + ": global shape " + shape_str(global) + " has an extent outside 0 to 2^31-1";
        if (offset[d] < 0 || count[d] < 0 || offset[d] + count[d] > global[d])
            return what + ": block at " + shape_str(offset) + " of extent " + shape_str(count) +
                   " is outside the global shape " + shape_str(global);
    }
    if (global.size() > 1) {
        const long row = product(std::vector<long>(global.begin() + 1, global.end()));
        if (row > INT_MAX)
            return what + ": global shape " + shape_str(global) +
                   ": one index of the first dimension spans more than 2^31-1 values (not supported)";
    }
    if (product(count) > 0 && data == nullptr) return what + ": null data pointer for a non-empty block";
    return {};
}

std::vector<hsize_t> to_hsize(const std::vector<long>& v) { return std::vector<hsize_t>(v.begin(), v.end()); }

long slice_rows(const std::vector<long>& global)
{
    const long row = std::max(1L, product(std::vector<long>(global.begin() + 1, global.end())));
    return std::max(1L, slice_bytes / (8 * row));
}

long parse_step(const std::string& filename)
{
    static const std::string head = "checkpoint_", tail = ".h5";
    if (filename.size() <= head.size() + tail.size() || filename.compare(0, head.size(), head) != 0 ||
        filename.compare(filename.size() - tail.size(), tail.size(), tail) != 0)
        return -1;
    const std::string digits = filename.substr(head.size(), filename.size() - head.size() - tail.size());
    if (digits.size() > 18 || digits.find_first_not_of("0123456789") != std::string::npos) return -1;
    return std::stol(digits);
}

std::string validate(hid_t file, const std::string& path, Header* out)
{
    const std::string cp = "checkpoint " + path;
    return attempt([&] {
        const AttrKind fmt = attribute_kind(file, "format");
        if (fmt == AttrKind::missing) throw Error(cp + " is not a hemoscale checkpoint (no 'format' attribute)");
        const std::string f = fmt == AttrKind::string ? read_string(file, "format", cp) : "<not a string>";
        if (f != format_name)
            throw Error(cp + " is not a hemoscale checkpoint (format '" + f + "', expected '" + format_name + "')");
        if (attribute_kind(file, "complete") != AttrKind::number ||
            read_number<std::int64_t>(file, "complete", H5T_NATIVE_INT64, cp) != 1)
            throw Error(cp + " was not completely written (complete flag not set: the run stopped while writing it)");
        for (const char* a : {"step", "time"})
            if (attribute_kind(file, a) != AttrKind::number)
                throw Error(cp + " is corrupted (attribute '" + a + "' is missing or not a number)");
        if (!out) return;
        out->step = static_cast<long>(read_number<std::int64_t>(file, "step", H5T_NATIVE_INT64, cp));
        out->time = read_number<double>(file, "time", H5T_NATIVE_DOUBLE, cp);
        const AttrKind deck = attribute_kind(file, "deck");
        if (deck == AttrKind::string)
            out->deck = read_string(file, "deck", cp);
        else if (deck != AttrKind::missing)
            throw Error(cp + " is corrupted (attribute 'deck' is not a string)");
    });
}

bool valid_serial(const std::string& path)
{
    H5Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    if (!fapl.valid() || H5Pset_fapl_sec2(fapl.get()) < 0 || H5Pset_file_locking(fapl.get(), false, true) < 0) {
        H5Eclear2(H5E_DEFAULT);
        return false;
    }
    H5Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose);
    H5Eclear2(H5E_DEFAULT);
    return file.valid() && validate(file.get(), path, nullptr).empty();
}

std::vector<std::pair<long, std::string>> valid_checkpoints(const std::string& dir, const std::string& exclude)
{
    h5_init();
    std::vector<std::pair<long, std::string>> found;
    std::error_code ec;
    fs::directory_iterator it(dir.empty() ? fs::path(".") : fs::path(dir), ec);
    if (ec) return found;
    for (const auto& e : it) {
        const std::string name = e.path().filename().string();
        const long step = parse_step(name);
        if (step < 0 || name == exclude || !e.is_regular_file(ec)) continue;
        const std::string path = (fs::path(dir) / name).string();
        if (valid_serial(path)) found.emplace_back(step, path);
    }
    std::sort(found.begin(), found.end());
    return found;
}

std::string previous_suffix(const std::string& path)
{
    const fs::path p(path);
    const std::string dir = p.parent_path().empty() ? std::string(".") : p.parent_path().string();
    const std::string name = p.filename().string();
    const long step = parse_step(name);
    std::string best;
    for (const auto& [s, c] : valid_checkpoints(dir, name))
        if (step < 0 || s < step) best = c;
    if (best.empty()) return "; there is no previous checkpoint in " + dir;
    return "; the previous checkpoint is " + best + ": restart from it with --restart " + best;
}

[[noreturn]] void refuse(MPI_Comm comm, const std::string& msg, const std::string& path)
{
    int rank = 0;
    MPI_Comm_rank(comm, &rank);
    std::string suffix;
    if (rank == 0) suffix = previous_suffix(path);
    bcast_string(comm, 0, suffix);
    throw Error(msg + suffix);
}

} // namespace checkpoint_format

std::vector<std::string> list_checkpoints(const std::string& dir)
{
    std::vector<std::string> out;
    for (auto& [step, path] : checkpoint_format::valid_checkpoints(dir, std::string())) out.push_back(std::move(path));
    return out;
}

} // namespace hemoscale
