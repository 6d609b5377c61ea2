#include "hdf5_sink.hpp"

namespace sensorflow::hdf5 {

namespace {
constexpr hsize_t chunk_rows = 4096;
}

BlockSpec Hdf5Sink::spec() {
    return BlockSpec("hdf5_sink",
                     "Writes its inputs as datasets of an HDF5 file (one per input port, "
                     "samples x channels), with their rate, units and channel names as "
                     "attributes.")
        .on_missing(MissingPolicy::skip, "a missing sample is written as NaN")
        .inputs_named_by("columns", "a dataset of the file")
        .named_ports_channels(any_channels)
        .param(ParamSpec::output_file("path", "the HDF5 file to write").require())
        .param(ParamSpec::strings("columns", "input port (and dataset) names, in order").require())
        .param(ParamSpec::string("group", "the group the datasets go in").default_to("/"))
        .param(
            ParamSpec::boolean("time", "a dataset time_s of each sample's time").default_to(true));
}

void Hdf5Sink::start(StartContext& ctx) {
    silence_library_errors();
    const Parameters& p = ctx.params();
    file_.reset(p.string("path"));
    OutputFile::check_writable(file_.target(), p.where("path"));
    if (ctx.live()) file_.make_progressive();
    group_ = p.string("group");
    if (group_.empty() || group_.front() != '/') group_ = "/" + group_;
    if (group_.back() != '/') group_ += "/";
    with_time_ = p.boolean("time");
    const auto names = p.strings("columns");
    for (std::size_t port = 0; port < names.size(); ++port) {
        outputs_.push_back({names[port], port, ctx.input_channels(port), Handle()});
        streams_.push_back(ctx.input(port));
    }
    if (!ctx.dry_run()) create(ctx);
}

void Hdf5Sink::create(const StartContext& ctx) {
    // HDF5 writes through its own file handle, by name: the output's hidden temporary name
    // (or, in a live graph, the target itself).
    const std::filesystem::path& where = file_.named_path();
    h5_ = Handle(H5Fcreate(where.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (!h5_) throw Error("cannot create HDF5 file '" + file_.target().string() + "'");
    const Handle link_properties(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
    H5Pset_create_intermediate_group(link_properties.get(), 1);
    auto make = [&](Output& out, const StreamInfo* stream, std::vector<std::string> channels) {
        const int rank = out.channels > 1 ? 2 : 1;
        hsize_t dims[2] = {0, out.channels}, max[2] = {H5S_UNLIMITED, out.channels},
                chunk[2] = {chunk_rows, out.channels};
        const Handle space(H5Screate_simple(rank, dims, max), H5Sclose);
        const Handle properties(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
        H5Pset_chunk(properties.get(), rank, chunk);
        const std::string path = group_ + out.name;
        out.dataset = Handle(H5Dcreate2(h5_.get(), path.c_str(), H5T_IEEE_F64LE, space.get(),
                                        link_properties.get(), properties.get(), H5P_DEFAULT),
                             H5Dclose);
        if (!out.dataset) throw Error("cannot create dataset '" + path + "'");
        if (!stream) {
            write_string_attribute(out.dataset.get(), "units", "s");
            return;
        }
        write_number_attribute(out.dataset.get(), "sample_rate_hz", stream->sample_rate_hz);
        write_number_attribute(out.dataset.get(), "start_time_s", stream->start_time_s);
        if (!stream->unit.empty()) write_string_attribute(out.dataset.get(), "units", stream->unit);
        if (out.channels > 1) write_strings_attribute(out.dataset.get(), "channels", channels);
    };
    for (Output& out : outputs_) {
        std::vector<std::string> channels;
        for (std::size_t c = 0; c < out.channels; ++c)
            channels.push_back(ctx.input(out.port, c).channel.empty()
                                   ? std::to_string(c)
                                   : ctx.input(out.port, c).channel);
        make(out, &streams_[out.port], channels);
    }
    if (with_time_) {
        time_ = {"time_s", 0, 1, Handle()};
        make(time_, nullptr, {});
    }
}

void Hdf5Sink::append(const Output& out, std::size_t rows, const double* data) {
    hsize_t size[2] = {written_ + rows, out.channels};
    H5Dset_extent(out.dataset.get(), size);
    const Handle space(H5Dget_space(out.dataset.get()), H5Sclose);
    hsize_t start[2] = {written_, 0}, count[2] = {rows, out.channels};
    H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
    const Handle memory(H5Screate_simple(out.channels > 1 ? 2 : 1, count, nullptr), H5Sclose);
    if (H5Dwrite(out.dataset.get(), H5T_NATIVE_DOUBLE, memory.get(), space.get(), H5P_DEFAULT,
                 data) < 0)
        throw Error("cannot write '" + group_ + out.name + "' to " + file_.target().string());
}

void Hdf5Sink::process(ProcessContext& ctx) {
    const std::size_t n = ctx.in(0).size();
    if (n == 0) return;
    for (const Output& out : outputs_) {
        scratch_.resize(n * out.channels);
        for (std::size_t c = 0; c < out.channels; ++c) {
            const auto in = ctx.in(out.port, c);
            for (std::size_t i = 0; i < n; ++i) scratch_[i * out.channels + c] = in[i];
        }
        append(out, n, scratch_.data());
    }
    if (with_time_) {
        scratch_.resize(n);
        const auto t = ctx.in_time(0);
        for (std::size_t i = 0; i < n; ++i)
            scratch_[i] =
                t.empty() ? streams_[0].start_time_s + static_cast<double>(ctx.in_position(0) + i) /
                                                           streams_[0].sample_rate_hz
                          : t[i];
        append(time_, n, scratch_.data());
    }
    written_ += n;
    if (file_.progressive()) H5Fflush(h5_.get(), H5F_SCOPE_GLOBAL);
}

void Hdf5Sink::finish(FinishContext& ctx) {
    // Closed before it is renamed into place: HDF5 writes its last metadata on close.
    for (Output& out : outputs_) out.dataset.reset();
    time_.dataset.reset();
    h5_.reset();
    ctx.publish(file_);
    ctx.print("wrote " + file_.target().string() + " (" + std::to_string(written_) + " samples)");
}

} // namespace sensorflow::hdf5
