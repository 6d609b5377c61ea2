// Small RAII over the HDF5 C library (Debian's libhdf5-dev): handles that close themselves, and
// the few reads the source and sink need (attributes, dataset shapes, the datasets a file holds).
// HDF5's own error printing is switched off: every failure becomes one of our messages.
#pragma once

#include <sensorflow/sdk.hpp>

#include <hdf5.h>

#include <optional>
#include <string>
#include <vector>

namespace sensorflow::hdf5 {

class Handle {
public:
    Handle() = default;
    Handle(hid_t id, herr_t (*close)(hid_t))
        : id_(id)
        , close_(close) {}
    Handle(Handle&& o) noexcept
        : id_(o.id_)
        , close_(o.close_) {
        o.id_ = -1;
    }
    Handle& operator=(Handle&& o) noexcept {
        reset();
        id_ = o.id_;
        close_ = o.close_;
        o.id_ = -1;
        return *this;
    }
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    ~Handle() { reset(); }
    void reset() {
        if (id_ >= 0 && close_) close_(id_);
        id_ = -1;
    }
    hid_t get() const { return id_; }
    explicit operator bool() const { return id_ >= 0; }

private:
    hid_t id_ = -1;
    herr_t (*close_)(hid_t) = nullptr;
};

/// Turns HDF5's error printing off for this process (our messages say what failed).
void silence_library_errors();

/// True when `path` ("/imu/gyro") names a dataset (every link on the way must exist).
bool dataset_exists(hid_t file, const std::string& path);

/// Every dataset's path in the file ("/imu/gyro"), in name order.
std::vector<std::string> dataset_paths(hid_t file);

/// The dataset's dimensions (rank 1 or 2 are streams).
std::vector<hsize_t> dimensions(hid_t dataset);

/// A string attribute (fixed or variable length), or nothing.
std::optional<std::string> string_attribute(hid_t object, const char* name);
/// A list of strings (an array attribute, or one string of comma-separated names).
std::optional<std::vector<std::string>> strings_attribute(hid_t object, const char* name);
std::optional<double> number_attribute(hid_t object, const char* name);

void write_string_attribute(hid_t object, const char* name, const std::string& value);
void write_strings_attribute(hid_t object, const char* name, const std::vector<std::string>& v);
void write_number_attribute(hid_t object, const char* name, double value);

} // namespace sensorflow::hdf5
