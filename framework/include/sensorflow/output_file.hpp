// An output file that is never seen half-written: data goes to a temporary beside the target,
// which commit() flushes, syncs and renames over the target. If the run fails or is interrupted
// before commit(), the destructor removes the temporary and the target is untouched.
#pragma once

#include "sensorflow/errors.hpp"

#include <charconv>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <string_view>
#include <system_error>
#include <unistd.h>

namespace sensorflow {

class OutputFile {
public:
    OutputFile() = default;
    explicit OutputFile(std::filesystem::path target) : target_(std::move(target)) {}
    OutputFile(const OutputFile&) = delete;
    OutputFile& operator=(const OutputFile&) = delete;
    ~OutputFile() { discard(); }

    /// For start(): throws ConfigError (at `where`) if the target cannot be written, without
    /// creating anything.
    static void check_writable(const std::filesystem::path& target, const SourceLocation& where) {
        namespace fs = std::filesystem;
        std::error_code ec;
        if (target.empty()) throw ConfigError("output file name is empty", where);
        if (fs::is_directory(target, ec))
            throw ConfigError("output '" + target.string() + "' is a directory", where,
                              "give a file name, e.g. '" + (target / "out.csv").string() + "'");
        fs::path dir = fs::absolute(target, ec).parent_path();
        while (!dir.empty() && !fs::exists(dir, ec) && dir != dir.parent_path()) dir = dir.parent_path();
        if (!fs::is_directory(dir, ec))
            throw ConfigError("cannot create output '" + target.string() + "': '" + dir.string() +
                                  "' is not a directory",
                              where);
        if (::access(dir.c_str(), W_OK) != 0)
            throw ConfigError("cannot write into '" + dir.string() + "' (permission denied)", where);
    }

    /// Points the object at another target, dropping anything not yet committed.
    void reset(std::filesystem::path target) {
        discard();
        target_ = std::move(target);
    }

    const std::filesystem::path& target() const { return target_; }
    bool is_open() const { return file_ != nullptr; }

    /// Creates missing folders and the temporary. Called lazily by write().
    void open() {
        namespace fs = std::filesystem;
        std::error_code ec;
        if (target_.has_parent_path()) fs::create_directories(target_.parent_path(), ec);
        temp_ = target_;
        temp_ += ".partial-" + std::to_string(::getpid());
        file_ = std::fopen(temp_.c_str(), "wb");
        if (!file_) throw Error("cannot create '" + temp_.string() + "': " + std::strerror(errno));
    }

    void write(std::string_view text) {
        buffer_.append(text);
        if (buffer_.size() >= flush_threshold) flush_buffer();
    }
    /// Shortest text that reads back to the same double (NaN as "nan").
    void write_number(double v) {
        char buf[32];
        if (std::isnan(v)) {
            buffer_ += "nan";
            return;
        }
        auto res = std::to_chars(buf, buf + sizeof buf, v);
        buffer_.append(buf, res.ptr);
    }
    void write_bytes(const void* data, std::size_t size) {
        write(std::string_view(static_cast<const char*>(data), size));
    }

    /// Makes the file visible under its name. After this, the object is closed.
    void commit() {
        if (!file_) open();
        flush_buffer();
        if (std::fflush(file_) != 0 || ::fsync(::fileno(file_)) != 0) fail_io("write");
        if (std::fclose(file_) != 0) {
            file_ = nullptr;
            fail_io("close");
        }
        file_ = nullptr;
        std::error_code ec;
        std::filesystem::rename(temp_, target_, ec);
        if (ec) {
            std::filesystem::remove(temp_, ec);
            throw Error("cannot rename output into place as '" + target_.string() + "'");
        }
        temp_.clear();
    }

    /// Drops everything written so far.
    void discard() noexcept {
        if (file_) std::fclose(file_);
        file_ = nullptr;
        if (!temp_.empty()) {
            std::error_code ec;
            std::filesystem::remove(temp_, ec);
            temp_.clear();
        }
        buffer_.clear();
    }

private:
    static constexpr std::size_t flush_threshold = 1 << 20;
    void flush_buffer() {
        if (buffer_.empty()) return;
        if (!file_) open();
        if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) fail_io("write");
        buffer_.clear();
    }
    [[noreturn]] void fail_io(const char* what) {
        std::string reason = std::strerror(errno);
        discard();
        throw Error("cannot " + std::string(what) + " '" + target_.string() + "': " + reason);
    }

    std::filesystem::path target_, temp_;
    std::FILE* file_ = nullptr;
    std::string buffer_;
};

} // namespace sensorflow
