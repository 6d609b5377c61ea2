#include "spill_file.hpp"

#include <cerrno>
#include <string>
#include <system_error>

#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

namespace sensorflow::dsp {
namespace {

[[noreturn]] void fail(const std::string& what, const std::filesystem::path& folder) {
    throw std::system_error(errno, std::generic_category(),
                            what + " (spill folder " + folder.string() + ")");
}

} // namespace

SpillFile::SpillFile(const std::filesystem::path& folder)
    : fd_(-1)
    , folder_(folder) {
    std::string name = (folder / "sensorflow-spill-XXXXXX").string();
    fd_ = ::mkstemp(name.data());
    if (fd_ < 0) fail("cannot create a temporary file", folder_);
    if (::unlink(name.c_str()) != 0) {
        const int saved = errno;
        ::close(fd_);
        errno = saved;
        fail("cannot unlink the temporary file " + name, folder_);
    }
}

SpillFile::~SpillFile() {
    if (fd_ >= 0) ::close(fd_);
}

void SpillFile::write(std::size_t first_sample, std::span<const double> samples) {
    const char* bytes = reinterpret_cast<const char*>(samples.data());
    std::size_t left = samples.size_bytes();
    auto offset = static_cast<off_t>(first_sample * sizeof(double));
    while (left > 0) {
        const ssize_t done = ::pwrite(fd_, bytes, left, offset);
        if (done < 0) {
            if (errno == EINTR) continue;
            fail("cannot write the temporary file", folder_);
        }
        bytes += done;
        left -= static_cast<std::size_t>(done);
        offset += done;
    }
}

void SpillFile::read(std::size_t first_sample, std::span<double> samples) const {
    char* bytes = reinterpret_cast<char*>(samples.data());
    std::size_t left = samples.size_bytes();
    auto offset = static_cast<off_t>(first_sample * sizeof(double));
    while (left > 0) {
        const ssize_t done = ::pread(fd_, bytes, left, offset);
        if (done < 0) {
            if (errno == EINTR) continue;
            fail("cannot read the temporary file", folder_);
        }
        if (done == 0) {
            errno = EIO;
            fail("temporary file shorter than written", folder_);
        }
        bytes += done;
        left -= static_cast<std::size_t>(done);
        offset += done;
    }
}

} // namespace sensorflow::dsp
