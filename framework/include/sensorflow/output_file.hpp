// An output file that is never seen half-written, and a run's outputs that appear all together.
//
// Data goes to an unnamed temporary in the target's folder (Linux O_TMPFILE: nothing is left
// behind even by kill -9), or, where the file system cannot make one, to a short hidden name
// `.sensorflow-PID-N.partial`. commit_all() then makes every file of a run visible at once:
// each is flushed, synced and given a staged name beside its target; each target that exists is
// kept under a backup name; then all are renamed into place. If any step fails, the targets
// renamed so far get their previous contents back, so a failed run leaves every previous file
// as it was. The temporary names do not contain the target's name, so a target near the
// 255-byte limit of a file name stays possible. A process killed between renames leaves
// `.sensorflow-PID-N.*` names, which the runtime removes (and reports) at the next run.
#pragma once

#include "sensorflow/errors.hpp"

#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <sys/stat.h>
#include <system_error>
#include <unistd.h>
#include <utility>
#include <vector>

namespace sensorflow {

/// Appends the shortest text that reads back to the same double ("nan" for a missing sample).
inline void append_number(std::string& out, double v) {
    if (std::isnan(v)) {
        out += "nan";
        return;
    }
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, res.ptr);
}

class OutputFile {
public:
    OutputFile() = default;
    explicit OutputFile(std::filesystem::path target)
        : target_(std::move(target)) {}
    OutputFile(const OutputFile&) = delete;
    OutputFile& operator=(const OutputFile&) = delete;
    ~OutputFile() { discard(); }

    /// Hidden names of temporaries, staged files and backups start with this.
    static constexpr std::string_view temp_prefix = ".sensorflow-";

    /// For start(): throws ConfigError (at `where`) if the target cannot be written, without
    /// creating anything.
    static void check_writable(const std::filesystem::path& target, const SourceLocation& where) {
        namespace fs = std::filesystem;
        std::error_code ec;
        const std::string text = target.string();
        if (target.empty()) throw ConfigError("output file name is empty", where);
        if (text.find('\0') != std::string::npos)
            throw ConfigError("output file name contains a NUL character", where);
        if (!target.has_filename() || target.filename() == "." || target.filename() == "..")
            throw ConfigError("output '" + text + "' names a folder, not a file", where,
                              "give a file name, e.g. '" + (target / "out.csv").string() + "'");
        if (target.filename().string().size() > NAME_MAX)
            throw ConfigError(
                "output file name is " + std::to_string(target.filename().string().size()) +
                    " bytes long; file systems allow at most " + std::to_string(NAME_MAX),
                where, "shorten the file name");
        if (fs::is_directory(target, ec))
            throw ConfigError("output '" + text + "' is a directory", where,
                              "give a file name, e.g. '" + (target / "out.csv").string() + "'");
        fs::path dir = fs::absolute(target, ec).parent_path();
        while (!dir.empty() && !fs::exists(dir, ec) && dir != dir.parent_path())
            dir = dir.parent_path();
        if (!fs::is_directory(dir, ec))
            throw ConfigError("cannot create output '" + text + "': '" + dir.string() +
                                  "' is not a directory",
                              where);
        if (::access(dir.c_str(), W_OK) != 0)
            throw ConfigError("cannot write into '" + dir.string() + "' (permission denied)",
                              where);
    }

    /// Points the object at another target, dropping anything not yet committed.
    void reset(std::filesystem::path target) {
        discard();
        target_ = std::move(target);
    }

    const std::filesystem::path& target() const { return target_; }
    bool is_open() const { return fd_ >= 0; }

    /// A live run's file (StartContext::live): written under its own name from the first
    /// write, replacing what was there, so that what flush() wrote is there whatever ends the
    /// run (the end of the input, Ctrl-C, a failure). commit() then only syncs and closes it.
    void make_progressive() { progressive_ = true; }
    bool progressive() const { return progressive_; }
    /// Writes what is buffered to the file now.
    void flush() { flush_buffer(); }

    /// For a library that writes the file itself, by name (HDF5): the path to give it, a
    /// hidden temporary beside the target (the target itself for a progressive file). The
    /// library's handle must be closed before the file is committed.
    const std::filesystem::path& named_path() {
        named_ = true;
        std::error_code ec;
        std::filesystem::create_directories(folder(), ec);
        if (progressive_) return target_;
        if (temp_.empty()) {
            temp_ = folder() / unique_name("partial");
            fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
            if (fd_ < 0) {
                const std::string reason = std::strerror(errno);
                temp_.clear();
                throw Error("cannot create a file in '" + folder().string() + "' for '" +
                            target_.string() + "': " + reason);
            }
        }
        return temp_;
    }

    /// Creates missing folders and the temporary. Called lazily by write().
    void open() {
        namespace fs = std::filesystem;
        std::error_code ec;
        const fs::path dir = folder();
        fs::create_directories(dir, ec);
        if (progressive_) {
            // A library wrote a named progressive file itself: it is only opened to sync it.
            const int flags = named_ ? O_WRONLY : O_WRONLY | O_CREAT | O_TRUNC;
            fd_ = ::open(target_.c_str(), flags | O_CLOEXEC, 0666);
            if (fd_ < 0)
                throw Error("cannot create '" + target_.string() + "': " + std::strerror(errno));
            return;
        }
#ifdef O_TMPFILE
        if (::access("/proc/self/fd", X_OK) == 0) {
            fd_ = ::open(dir.c_str(), O_TMPFILE | O_WRONLY | O_CLOEXEC, 0666);
            if (fd_ >= 0) return;
        }
#endif
        temp_ = dir / unique_name("partial");
        fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd_ < 0) {
            const std::string reason = std::strerror(errno);
            temp_.clear();
            throw Error("cannot create a file in '" + dir.string() + "' for '" + target_.string() +
                        "': " + reason);
        }
    }

    void write(std::string_view text) {
        buffer_.append(text);
        if (buffer_.size() >= flush_threshold) flush_buffer();
    }
    /// Shortest text that reads back to the same double (NaN as "nan").
    void write_number(double v) {
        append_number(buffer_, v);
    }
    void write_bytes(const void* data, std::size_t size) {
        write(std::string_view(static_cast<const char*>(data), size));
    }

    /// Makes this file visible under its name. After this, the object is closed.
    void commit() {
        OutputFile* self = this;
        commit_all(std::span<OutputFile* const>(&self, 1));
    }

    /// Makes all `files` visible together, or, if any step fails, none of them: every target
    /// keeps its previous contents (or stays absent). Throws Error saying what failed.
    static void commit_all(std::span<OutputFile* const> files) {
        try {
            for (OutputFile* f : files) f->stage();
            for (OutputFile* f : files) f->keep_previous();
        } catch (...) {
            for (OutputFile* f : files) f->discard();
            throw;
        }
        std::size_t done = 0;
        for (; done < files.size(); ++done) {
            OutputFile& f = *files[done];
            if (f.progressive_) continue; // already under its name
            if (::rename(f.staged_.c_str(), f.target_.c_str()) != 0) {
                const std::string reason = std::strerror(errno);
                std::string kept; // previous versions that could not be put back
                for (std::size_t i = 0; i < done; ++i)
                    if (!files[i]->restore_previous()) kept += files[i]->restore_failure();
                for (OutputFile* g : files) g->discard();
                throw Error("cannot rename output into place as '" + f.target_.string() +
                            "': " + reason +
                            (kept.empty() ? "; every output of the run was left as it was" : kept));
            }
            f.staged_.clear();
        }
        for (OutputFile* f : files) {
            f->drop_previous();
            f->sync_folder();
        }
    }

    /// Drops everything written so far (a progressive file keeps what it has, buffer included).
    void discard() noexcept {
        if (progressive_ && fd_ >= 0) { // best effort: the run is ending anyway
            std::size_t written = 0;
            while (written < buffer_.size()) {
                const ssize_t n = ::write(fd_, buffer_.data() + written, buffer_.size() - written);
                if (n < 0 && errno == EINTR) continue;
                if (n <= 0) break;
                written += static_cast<std::size_t>(n);
            }
        }
        if (fd_ >= 0) ::close(fd_);
        fd_ = -1;
        for (std::filesystem::path* p : {&temp_, &staged_, &previous_})
            if (!p->empty()) {
                ::unlink(p->c_str());
                p->clear();
            }
        buffer_.clear();
    }

    /// The process that made `file_name` if it is one of OutputFile's hidden names.
    static std::optional<long> temp_owner(std::string_view file_name) {
        if (file_name.substr(0, temp_prefix.size()) != temp_prefix) return std::nullopt;
        file_name.remove_prefix(temp_prefix.size());
        long pid = 0;
        const auto [end, ec] =
            std::from_chars(file_name.data(), file_name.data() + file_name.size(), pid);
        if (ec != std::errc() || end == file_name.data() || *end != '-' || pid <= 0)
            return std::nullopt;
        return pid;
    }

private:
    static constexpr std::size_t flush_threshold = 1 << 20;

    std::filesystem::path folder() const {
        const std::filesystem::path dir = target_.parent_path();
        return dir.empty() ? std::filesystem::path(".") : dir;
    }
    // Unique while this object lives: the process and the object's address (a counter would
    // be one per shared library, each starting at zero).
    std::string unique_name(const char* kind) const {
        char address[2 * sizeof(void*) + 1];
        const auto end = std::to_chars(address, address + sizeof address - 1,
                                       reinterpret_cast<std::uintptr_t>(this), 16)
                             .ptr;
        return std::string(temp_prefix) + std::to_string(::getpid()) + "-" +
               std::string(address, end) + "." + kind;
    }

    void flush_buffer() {
        if (buffer_.empty()) return;
        if (fd_ < 0) open();
        std::size_t written = 0;
        while (written < buffer_.size()) {
            const ssize_t n = ::write(fd_, buffer_.data() + written, buffer_.size() - written);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) fail_io("write");
            written += static_cast<std::size_t>(n);
        }
        buffer_.clear();
    }

    // Flushed, synced, closed and named beside the target.
    void stage() {
        if (fd_ < 0) open();
        flush_buffer();
        if (::fsync(fd_) != 0) fail_io("write");
        if (progressive_) {
            const int fd = std::exchange(fd_, -1);
            if (::close(fd) != 0) fail_io("close");
            return;
        }
        staged_ = folder() / unique_name("staged");
        if (temp_.empty()) {
            const std::string proc = "/proc/self/fd/" + std::to_string(fd_);
            if (::linkat(AT_FDCWD, proc.c_str(), AT_FDCWD, staged_.c_str(), AT_SYMLINK_FOLLOW) !=
                0) {
                staged_.clear();
                fail_io("name");
            }
        } else {
            if (::rename(temp_.c_str(), staged_.c_str()) != 0) {
                staged_.clear();
                fail_io("name");
            }
            temp_.clear();
        }
        const int fd = fd_;
        fd_ = -1;
        if (::close(fd) != 0) fail_io("close");
    }

    // A hard link to the target's current contents, for restore_previous().
    void keep_previous() {
        if (progressive_) return;
        struct stat st {};
        if (::lstat(target_.c_str(), &st) != 0) return; // nothing there yet
        if (S_ISDIR(st.st_mode)) return;                // the rename will refuse it
        previous_ = folder() / unique_name("previous");
        if (::link(target_.c_str(), previous_.c_str()) != 0) {
            previous_.clear();
            fail_io("keep the previous version of");
        }
    }
    // False when the backup could not be renamed back: then it must not be deleted.
    bool restore_previous() noexcept {
        if (previous_.empty()) return ::unlink(target_.c_str()) == 0 || errno == ENOENT;
        if (::rename(previous_.c_str(), target_.c_str()) != 0) return false;
        previous_.clear();
        return true;
    }
    // What restore_previous() could not do, for the error message; a backup it could not put
    // back becomes the user's to keep (discard() leaves it).
    std::string restore_failure() {
        if (previous_.empty()) return "; the new '" + target_.string() + "' could not be removed";
        const std::string kept = previous_.string();
        previous_.clear();
        return "; the previous '" + target_.string() + "' is kept as '" + kept + "'";
    }
    void drop_previous() noexcept {
        if (previous_.empty()) return;
        ::unlink(previous_.c_str());
        previous_.clear();
    }
    // The renames reach the disk too, not only the data.
    void sync_folder() noexcept {
        const int fd = ::open(folder().c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
        if (fd < 0) return;
        ::fsync(fd);
        ::close(fd);
    }

    [[noreturn]] void fail_io(const char* what) {
        std::string reason = std::strerror(errno);
        discard();
        throw Error("cannot " + std::string(what) + " '" + target_.string() + "': " + reason);
    }

    std::filesystem::path target_, temp_, staged_, previous_;
    int fd_ = -1;
    bool progressive_ = false, named_ = false;
    std::string buffer_;
};

} // namespace sensorflow
