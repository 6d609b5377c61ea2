// A whole record of samples kept on disk while it streams in: an unlinked temporary file in the
// run's scratch folder (the OS deletes it on close, even after a crash), written in blocks and
// read back once at the end.
#pragma once

#include <sensorflow/errors.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

namespace sensorflow::identification {

class SampleSpill {
public:
    SampleSpill() = default;
    SampleSpill(const SampleSpill&) = delete;
    SampleSpill& operator=(const SampleSpill&) = delete;
    ~SampleSpill() {
        if (file_) std::fclose(file_);
    }

    void open(const std::filesystem::path& folder) {
        std::filesystem::path dir =
            folder.empty() ? std::filesystem::temp_directory_path() : folder;
        std::error_code ec;
        std::filesystem::create_directories(dir, ec);
        std::string pattern = (dir / "sensorflow-spill-XXXXXX").string();
        const int fd = ::mkstemp(pattern.data());
        if (fd < 0)
            throw Error("cannot create a spill file in '" + dir.string() +
                        "': " + std::strerror(errno));
        ::unlink(pattern.c_str());
        file_ = ::fdopen(fd, "w+b");
        if (!file_) {
            ::close(fd);
            throw Error("cannot open the spill file: " + std::string(std::strerror(errno)));
        }
    }

    void push(double v) {
        buffer_.push_back(v);
        if (buffer_.size() >= 65536) flush();
    }
    std::uint64_t size() const { return count_ + buffer_.size(); }

    /// The first `limit` samples from `first` on (all when fewer).
    std::vector<double> read(std::uint64_t limit, std::uint64_t first = 0) {
        flush();
        const std::uint64_t available = first < count_ ? count_ - first : 0;
        std::vector<double> out(static_cast<std::size_t>(std::min(limit, available)));
        if (std::fseek(file_, static_cast<long>(first * sizeof(double)), SEEK_SET) != 0 ||
            std::fread(out.data(), sizeof(double), out.size(), file_) != out.size())
            throw Error("cannot read the spill file back: " + std::string(std::strerror(errno)));
        return out;
    }

private:
    void flush() {
        if (buffer_.empty()) return;
        if (std::fwrite(buffer_.data(), sizeof(double), buffer_.size(), file_) != buffer_.size())
            throw Error("cannot write the spill file (disk full?): " +
                        std::string(std::strerror(errno)));
        count_ += buffer_.size();
        buffer_.clear();
    }
    std::FILE* file_ = nullptr;
    std::vector<double> buffer_;
    std::uint64_t count_ = 0;
};

} // namespace sensorflow::identification
