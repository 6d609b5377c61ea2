// An anonymous temporary file of doubles, for whole-record filters that must not hold the
// record in memory. Internal to the design library.
#pragma once

#include <cstddef>
#include <filesystem>
#include <span>

namespace sensorflow::dsp {

class SpillFile {
public:
    /// Creates the file in `folder` and unlinks it at once: it lives as long as this object and
    /// disappears even if the process dies. Throws std::system_error naming the folder.
    explicit SpillFile(const std::filesystem::path& folder);
    ~SpillFile();
    SpillFile(const SpillFile&) = delete;
    SpillFile& operator=(const SpillFile&) = delete;

    /// Samples are addressed by index; writing past the end extends the file.
    void write(std::size_t first_sample, std::span<const double> samples);
    void read(std::size_t first_sample, std::span<double> samples) const;

private:
    int fd_;
    std::filesystem::path folder_;
};

} // namespace sensorflow::dsp
