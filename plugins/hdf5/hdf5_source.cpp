#include "hdf5_source.hpp"

#include <sensorflow/channel_name.hpp>
#include <sensorflow/nominal_rate.hpp>

#include <algorithm>

namespace sensorflow::hdf5 {

BlockSpec Hdf5Source::spec() {
    return BlockSpec("hdf5_source",
                     "Reads datasets of an HDF5 file as streams, a chunk at a time.\n\n"
                     "datasets = { gyro = \"/imu/gyro\", temperature = \"/imu/temperature\" }: "
                     "one output port per key. A 2-D dataset is samples x channels (channels x "
                     "samples with channels_first, as a column-major writer such as MATLAB "
                     "stores a matrix). Attributes sample_rate_hz, units and channels are "
                     "read when the parameters do not say. Integer and float types convert "
                     "to double.")
        .output_groups_named_by("datasets")
        .variable_production()
        .param(ParamSpec::input_file("path", "the HDF5 file").require())
        .param(ParamSpec::table("datasets", "port = \"/path/of/dataset\"").require())
        .param(ParamSpec::boolean("channels_first", "2-D datasets are channels x samples")
                   .default_to(false))
        .param(ParamSpec::string("time_dataset",
                                 "a 1-D dataset of each sample's time in seconds; makes the "
                                 "streams irregular"))
        .param(ParamSpec::real("sample_rate_hz",
                               "sample rate (nominal with time_dataset); default: the first "
                               "dataset's sample_rate_hz attribute")
                   .in_unit("Hz")
                   .above(0))
        .param(ParamSpec::table("units", "port = unit, where the dataset has no units attribute"));
}

namespace {
// The dataset's channels attribute, or x, y, z (c0, c1, ... beyond three).
std::string channel_name(const std::optional<std::vector<std::string>>& names, std::size_t c,
                         std::size_t count) {
    if (names && c < names->size()) return (*names)[c];
    return default_channel_name(c, count);
}
} // namespace

void Hdf5Source::start(StartContext& ctx) {
    silence_library_errors();
    const Parameters& p = ctx.params();
    path_ = p.string("path");
    channels_first_ = p.boolean("channels_first");
    open(p, ctx);
}

void Hdf5Source::open(const Parameters& p, StartContext& ctx) {
    std::error_code ec;
    if (!std::filesystem::exists(path_, ec))
        throw ConfigError(path_.string() + " not found", p.where("path"));
    if (H5Fis_hdf5(path_.c_str()) <= 0)
        throw ConfigError(path_.string() + " is not an HDF5 file", p.where("path"));
    file_ = Handle(H5Fopen(path_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file_) throw ConfigError("cannot open " + path_.string(), p.where("path"));
    auto known = [&] {
        std::string list;
        const auto paths = dataset_paths(file_.get());
        for (std::size_t k = 0; k < paths.size() && k < 20; ++k)
            list += (list.empty() ? "" : ", ") + paths[k];
        if (paths.size() > 20) list += ", ...";
        return list.empty() ? std::string("the file holds no dataset") : "it holds " + list;
    };
    auto open_dataset = [&](const std::string& name, const SourceLocation& where) {
        Handle d(dataset_exists(file_.get(), name)
                     ? H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT)
                     : -1,
                 H5Dclose);
        if (!d)
            throw ConfigError(path_.string() + " has no dataset '" + name + "'", where, known());
        return d;
    };
    const Value& datasets = p.value("datasets");
    std::optional<double> rate;
    if (p.has("sample_rate_hz")) rate = p.real("sample_rate_hz");
    std::size_t port = 0;
    for (const auto& [key, value] : datasets.as_table()) {
        if (!value.is_string())
            throw ConfigError("datasets." + key + " is a dataset path, e.g. \"/imu/" + key + "\"",
                              value.where());
        Port entry{value.as_string(), open_dataset(value.as_string(), value.where()), 1};
        const std::vector<hsize_t> dims = dimensions(entry.handle.get());
        if (dims.empty() || dims.size() > 2)
            throw ConfigError("dataset '" + entry.dataset + "' has " + std::to_string(dims.size()) +
                                  " dimensions; a stream is 1-D or 2-D",
                              value.where());
        const std::size_t samples = dims.size() == 2 && channels_first_ ? dims[1] : dims[0];
        entry.channels = dims.size() == 1 ? 1 : (channels_first_ ? dims[0] : dims[1]);
        if (port == 0) length_ = samples;
        if (samples != length_)
            throw ConfigError("dataset '" + entry.dataset + "' has " + std::to_string(samples) +
                                  " samples, the first " + std::to_string(length_),
                              value.where(), "every stream of one source has one length");
        if (!rate) rate = number_attribute(entry.handle.get(), "sample_rate_hz");
        ctx.set_output_channels(port, entry.channels);
        const auto names = strings_attribute(entry.handle.get(), "channels");
        std::string unit = string_attribute(entry.handle.get(), "units").value_or("");
        if (unit.empty() && p.has("units"))
            if (const Value* u = p.value("units").find(key); u && u->is_string())
                unit = u->as_string();
        for (std::size_t c = 0; c < entry.channels; ++c) {
            StreamInfo& s = ctx.output(port, c);
            s.name = key;
            s.unit = unit;
            s.length = length_;
            if (entry.channels > 1) s.channel = channel_name(names, c, entry.channels);
        }
        ports_.push_back(std::move(entry));
        ++port;
    }
    double start_time = 0.0;
    if (p.has("time_dataset")) {
        const std::string name = p.string("time_dataset");
        time_ = Port{name, open_dataset(name, p.where("time_dataset")), 1};
        const auto dims = dimensions(time_->handle.get());
        if (dims.size() != 1 || dims[0] != length_)
            throw ConfigError("time dataset '" + name + "' is not 1-D with " +
                                  std::to_string(length_) + " samples",
                              p.where("time_dataset"));
        std::vector<double> first(std::min<std::size_t>(length_, 1000));
        if (!first.empty()) {
            read_rows(*time_, 0, first.size(), first.data());
            start_time = first[0];
            if (!rate) rate = nominal_rate(first);
        }
    }
    if (!rate)
        throw ConfigError(path_.string() + ": no sample rate: neither sample_rate_hz nor a "
                                           "sample_rate_hz attribute",
                          p.block_location(), "give sample_rate_hz, or a time_dataset");
    for (std::size_t k = 0; k < ports_.size(); ++k)
        for (std::size_t c = 0; c < ports_[k].channels; ++c) {
            StreamInfo& s = ctx.output(k, c);
            s.sample_rate_hz = *rate;
            s.timing = time_ ? Timing::irregular : Timing::uniform;
            s.start_time_s = start_time;
        }
}

void Hdf5Source::read_rows(const Port& port, std::size_t first, std::size_t count, double* out) {
    const Handle file_space(H5Dget_space(port.handle.get()), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(file_space.get());
    hsize_t start[2] = {first, 0}, size[2] = {count, port.channels};
    if (rank == 2 && channels_first_) {
        start[0] = 0;
        start[1] = first;
        size[0] = port.channels;
        size[1] = count;
    }
    H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, size, nullptr);
    const Handle memory(H5Screate_simple(rank, size, nullptr), H5Sclose);
    if (H5Dread(port.handle.get(), H5T_NATIVE_DOUBLE, memory.get(), file_space.get(), H5P_DEFAULT,
                out) < 0)
        throw DataError(path_.string() + ": cannot read '" + port.dataset + "' at samples " +
                        std::to_string(first) + "-" + std::to_string(first + count));
}

void Hdf5Source::process(ProcessContext& ctx) {
    const std::size_t n = std::min(ctx.out(0).size(), length_ - position_);
    for (std::size_t k = 0; k < ports_.size(); ++k) {
        const Port& port = ports_[k];
        scratch_.resize(n * port.channels);
        read_rows(port, position_, n, scratch_.data());
        for (std::size_t c = 0; c < port.channels; ++c) {
            double* out = ctx.out(k, c).data();
            for (std::size_t i = 0; i < n; ++i)
                out[i] = channels_first_ ? scratch_[c * n + i] : scratch_[i * port.channels + c];
        }
        if (time_) read_rows(*time_, position_, n, ctx.out_time(k).data());
    }
    position_ += n;
    ctx.produce_all(n);
    if (position_ == length_) ctx.finish_stream();
}

} // namespace sensorflow::hdf5
