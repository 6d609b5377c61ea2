// `hdf5_sink`: its inputs as datasets of an HDF5 file, appended a chunk at a time (chunked,
// extendible datasets: bounded memory), with attributes sample_rate_hz, units, channels and
// start_time_s that hdf5_source (and h5py users) read back. The file appears only when the run
// completes, as every output does (written under a hidden name, renamed at the end); in a live
// graph it is written under its name and flushed every call.
#pragma once

#include "hdf5_handles.hpp"

namespace sensorflow::hdf5 {

class Hdf5Sink final : public Block {
public:
    static BlockSpec spec();
    void start(StartContext& ctx) override;
    void process(ProcessContext& ctx) override;
    void finish(FinishContext& ctx) override;

private:
    struct Output {
        std::string name;
        std::size_t port = 0, channels = 1;
        Handle dataset;
    };
    void create(const StartContext& ctx);
    void append(const Output& out, std::size_t rows, const double* data);

    OutputFile file_;
    Handle h5_;
    std::string group_;
    bool with_time_ = true;
    std::vector<Output> outputs_;
    Output time_;
    std::uint64_t written_ = 0;
    std::vector<double> scratch_;
    std::vector<StreamInfo> streams_;
};

} // namespace sensorflow::hdf5
