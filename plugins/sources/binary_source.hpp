// `binary_source`: raw little-endian float32/float64 samples, channels interleaved; the fast
// format for long recordings (no parsing).
#pragma once

#include <sensorflow/sdk.hpp>

#include <cstdio>

namespace sensorflow::sources {

class BinarySource final : public Block {
public:
    static BlockSpec spec();
    ~BinarySource() override;
    void start(StartContext& ctx) override;
    void process(ProcessContext& ctx) override;

private:
    std::filesystem::path path_;
    std::FILE* file_ = nullptr;
    std::size_t channels_ = 0, value_size_ = 8;
    std::uint64_t frames_ = 0, frames_read_ = 0;
    std::vector<unsigned char> raw_;
};

} // namespace sensorflow::sources
