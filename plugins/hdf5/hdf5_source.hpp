// `hdf5_source`: datasets of an HDF5 file as streams, read a chunk at a time (any file size in
// bounded memory). A 1-D dataset is a one-channel stream, a 2-D one (samples x channels, or
// channels x samples with channels_first) a multichannel stream. Rate, units and channel names
// come from the parameters or from the datasets' attributes (sample_rate_hz, units, channels).
#pragma once

#include "hdf5_handles.hpp"

namespace sensorflow::hdf5 {

class Hdf5Source final : public Block {
public:
    static BlockSpec spec();
    void start(StartContext& ctx) override;
    void process(ProcessContext& ctx) override;

private:
    struct Port {
        std::string dataset;
        Handle handle;
        std::size_t channels = 1;
    };
    void open(const Parameters& p, StartContext& ctx);
    void read_rows(const Port& port, std::size_t first, std::size_t count, double* out);

    std::filesystem::path path_;
    Handle file_;
    std::vector<Port> ports_;
    std::optional<Port> time_;
    bool channels_first_ = false;
    std::size_t length_ = 0, position_ = 0;
    std::vector<double> scratch_;
};

} // namespace sensorflow::hdf5
