#include "runtime/output_commit.hpp"

#include <atomic>

namespace sensorflow::runtime {

namespace {

std::atomic<int> committing{0};
static_assert(std::atomic<int>::is_always_lock_free, "read from a signal handler");

struct CommitSection {
    CommitSection() { committing.fetch_add(1); }
    ~CommitSection() { committing.fetch_sub(1); }
    CommitSection(const CommitSection&) = delete;
    CommitSection& operator=(const CommitSection&) = delete;
};

} // namespace

void publish_outputs(std::span<OutputFile* const> files) {
    const CommitSection section;
    OutputFile::commit_all(files);
}

bool outputs_committing() noexcept {
    return committing.load() > 0;
}

} // namespace sensorflow::runtime
