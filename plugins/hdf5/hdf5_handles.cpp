#include "hdf5_handles.hpp"

#include <algorithm>

namespace sensorflow::hdf5 {

void silence_library_errors() {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

namespace {
herr_t collect_dataset(hid_t group, const char* name, const H5L_info_t*, void* data) {
    const hid_t object = H5Oopen(group, name, H5P_DEFAULT);
    if (object < 0) return 0;
    if (H5Iget_type(object) == H5I_DATASET) {
        std::string path(1, '/');
        path += name; // (one append: GCC 12 warns wrongly on "/" + std::string)
        static_cast<std::vector<std::string>*>(data)->push_back(std::move(path));
    }
    H5Oclose(object);
    return 0;
}
} // namespace

bool dataset_exists(hid_t file, const std::string& path) {
    std::string prefix;
    std::size_t at = path.front() == '/' ? 1 : 0;
    while (at <= path.size()) {
        const auto slash = path.find('/', at);
        prefix = path.substr(0, slash);
        if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
        if (slash == std::string::npos) break;
        at = slash + 1;
    }
    const hid_t object = H5Oopen(file, path.c_str(), H5P_DEFAULT);
    if (object < 0) return false;
    const bool is_dataset = H5Iget_type(object) == H5I_DATASET;
    H5Oclose(object);
    return is_dataset;
}

std::vector<std::string> dataset_paths(hid_t file) {
    std::vector<std::string> paths;
    H5Lvisit(file, H5_INDEX_NAME, H5_ITER_INC, collect_dataset, &paths);
    std::sort(paths.begin(), paths.end());
    return paths;
}

std::vector<hsize_t> dimensions(hid_t dataset) {
    const Handle space(H5Dget_space(dataset), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0) return {};
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
    return dims;
}

namespace {
std::optional<std::vector<std::string>> read_strings(hid_t object, const char* name) {
    if (H5Aexists(object, name) <= 0) return std::nullopt;
    const Handle attribute(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
    const Handle type(H5Aget_type(attribute.get()), H5Tclose);
    if (H5Tget_class(type.get()) != H5T_STRING) return std::nullopt;
    const Handle space(H5Aget_space(attribute.get()), H5Sclose);
    const auto count =
        static_cast<std::size_t>(std::max<hssize_t>(1, H5Sget_simple_extent_npoints(space.get())));
    std::vector<std::string> out;
    if (H5Tis_variable_str(type.get()) > 0) {
        const Handle memory(H5Tcopy(H5T_C_S1), H5Tclose);
        H5Tset_size(memory.get(), H5T_VARIABLE);
        H5Tset_cset(memory.get(), H5Tget_cset(type.get()));
        std::vector<char*> values(count, nullptr);
        if (H5Aread(attribute.get(), memory.get(), values.data()) < 0) return std::nullopt;
        for (char* v : values) out.emplace_back(v ? v : "");
        H5Dvlen_reclaim(memory.get(), space.get(), H5P_DEFAULT, values.data());
        return out;
    }
    const std::size_t size = H5Tget_size(type.get());
    std::vector<char> buffer(size * count + 1, '\0');
    if (H5Aread(attribute.get(), type.get(), buffer.data()) < 0) return std::nullopt;
    for (std::size_t k = 0; k < count; ++k) {
        std::string s(buffer.data() + k * size, size);
        s.erase(std::find(s.begin(), s.end(), '\0'), s.end());
        out.push_back(s);
    }
    return out;
}
} // namespace

std::optional<std::string> string_attribute(hid_t object, const char* name) {
    auto values = read_strings(object, name);
    if (!values || values->empty()) return std::nullopt;
    return values->front();
}

std::optional<std::vector<std::string>> strings_attribute(hid_t object, const char* name) {
    auto values = read_strings(object, name);
    if (values && values->size() == 1 && values->front().find(',') != std::string::npos) {
        std::vector<std::string> split;
        std::string item;
        for (char c : values->front() + ",") {
            if (c == ',') {
                split.push_back(item);
                item.clear();
            } else if (c != ' ') {
                item += c;
            }
        }
        return split;
    }
    return values;
}

std::optional<double> number_attribute(hid_t object, const char* name) {
    if (H5Aexists(object, name) <= 0) return std::nullopt;
    const Handle attribute(H5Aopen(object, name, H5P_DEFAULT), H5Aclose);
    double v = 0.0;
    if (H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &v) < 0) return std::nullopt;
    return v;
}

void write_string_attribute(hid_t object, const char* name, const std::string& value) {
    write_strings_attribute(object, name, {value});
}

void write_strings_attribute(hid_t object, const char* name, const std::vector<std::string>& v) {
    const Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type.get(), H5T_VARIABLE);
    H5Tset_cset(type.get(), H5T_CSET_UTF8);
    const hsize_t count = v.size();
    const Handle space(v.size() == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, nullptr),
                       H5Sclose);
    const Handle attribute(
        H5Acreate2(object, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    std::vector<const char*> pointers;
    for (const std::string& s : v) pointers.push_back(s.c_str());
    H5Awrite(attribute.get(), type.get(), pointers.data());
}

void write_number_attribute(hid_t object, const char* name, double value) {
    const Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    const Handle attribute(
        H5Acreate2(object, name, H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
        H5Aclose);
    H5Awrite(attribute.get(), H5T_NATIVE_DOUBLE, &value);
}

} // namespace sensorflow::hdf5
