// `mat_source`: a matrix variable of a MATLAB file (v4, v5/v7 and v7.3, through Debian's
// libmatio) as streams: chosen columns (or rows) are channels, one column may hold the time.
// The original mpu6050_gyroscope.mat layout, gyroBuffer = [time, x, y, z] with one row per
// sample, reads directly. v7.3 and uncompressed v5 variables are read a chunk at a time; a
// zlib-compressed v7 variable is inflated once, whole (matio reads a compressed slab from the
// start every time).
#pragma once

#include <sensorflow/sdk.hpp>

#include <memory>
#include <optional>

namespace sensorflow::matlab {

class MatSource final : public Block {
public:
    static BlockSpec spec();
    MatSource();
    ~MatSource() override;
    void start(StartContext& ctx) override;
    void process(ProcessContext& ctx) override;

private:
    struct File;
    void read_line(std::size_t line, std::size_t first, std::size_t count, double* out);

    std::unique_ptr<File> file_;
    std::filesystem::path path_;
    bool samples_in_rows_ = true;
    std::size_t length_ = 0, position_ = 0;
    std::vector<std::vector<std::size_t>> channels_; // per port: 0-based column (or row) indices
    std::optional<std::size_t> time_line_;
    std::vector<double> whole_; // a compressed variable, inflated once (column-major)
};

} // namespace sensorflow::matlab
