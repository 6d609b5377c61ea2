// A temporary binary file of fixed-size records of doubles, for whole-recording algorithms (the RTS
// smoother) that must keep memory bounded on hours of data. The file is created in a given scratch
// folder (or the system's temporary folder) and unlinked at once, so the operating system deletes
// it when it is closed, even if the process dies.
#pragma once

#include "sensorflow/errors.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <unistd.h>

namespace sensorflow::estimation {

class SpillFile {
public:
    SpillFile(const std::filesystem::path& folder, std::size_t record_doubles)
        : record_(record_doubles) {
        if (folder.empty()) {
            file_ = std::tmpfile();
            if (!file_)
                throw ConfigError(std::string("cannot create a temporary file: ") +
                                  std::strerror(errno));
            return;
        }
        std::string name = (folder / "sensorflow-spill-XXXXXX").string();
        const int fd = ::mkstemp(name.data());
        if (fd < 0)
            throw ConfigError("cannot create a scratch file in '" + folder.string() +
                                  "': " + std::strerror(errno),
                              {}, "set the scratch folder to an existing, writable folder");
        ::unlink(name.c_str());
        file_ = ::fdopen(fd, "w+b");
        if (!file_) {
            ::close(fd);
            throw ConfigError("cannot open a scratch file in '" + folder.string() + "'");
        }
    }
    ~SpillFile() {
        if (file_) std::fclose(file_);
    }
    SpillFile(const SpillFile&) = delete;
    SpillFile& operator=(const SpillFile&) = delete;

    std::size_t record_doubles() const { return record_; }
    std::size_t size() const { return size_; }

    /// Writes `count` records at record index `first` (appending when first == size()).
    void write(std::size_t first, std::size_t count, const double* records) {
        seek(first);
        if (std::fwrite(records, sizeof(double) * record_, count, file_) != count)
            throw ProcessingError("cannot write the scratch file (disk full?): " +
                                  std::string(std::strerror(errno)));
        size_ = std::max(size_, first + count);
    }
    void append(std::size_t count, const double* records) { write(size_, count, records); }
    void read(std::size_t first, std::size_t count, double* records) {
        if (first + count > size_) throw ProcessingError("scratch file read past its end");
        seek(first);
        if (std::fread(records, sizeof(double) * record_, count, file_) != count)
            throw ProcessingError("cannot read the scratch file back: " +
                                  std::string(std::strerror(errno)));
    }

private:
    void seek(std::size_t record) {
        const auto offset = static_cast<off_t>(record * record_ * sizeof(double));
        if (::fseeko(file_, offset, SEEK_SET) != 0)
            throw ProcessingError("cannot seek in the scratch file: " +
                                  std::string(std::strerror(errno)));
    }
    std::FILE* file_ = nullptr;
    std::size_t record_;
    std::size_t size_ = 0;
};

} // namespace sensorflow::estimation
