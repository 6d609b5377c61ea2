#include "runtime/stale_outputs.hpp"

#include <sensorflow/output_file.hpp>

#include <cerrno>
#include <set>
#include <signal.h>
#include <system_error>

namespace sensorflow::runtime {

namespace fs = std::filesystem;

namespace {

bool process_gone(long pid) {
    return ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

} // namespace

std::vector<std::string> remove_stale_temporaries(const Plan& plan) {
    std::set<fs::path> folders;
    for (const PlannedBlock& b : plan.blocks)
        for (const ParamSpec& p : b.spec().params)
            if (p.type == ParamType::output_path && b.params.has(p.name)) {
                const fs::path dir = fs::path(b.params.string(p.name)).parent_path();
                folders.insert(dir.empty() ? fs::path(".") : dir);
            }
    std::vector<std::string> notes;
    for (const fs::path& dir : folders) {
        std::error_code ec;
        std::size_t removed = 0;
        for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
            const auto owner = OutputFile::temp_owner(it->path().filename().string());
            if (!owner || !process_gone(*owner)) continue;
            std::error_code rm;
            if (fs::remove(it->path(), rm)) ++removed;
        }
        if (removed > 0)
            notes.push_back("removed " + std::to_string(removed) + " temporary file(s) that an " +
                            "interrupted run left in '" + dir.string() + "'");
    }
    return notes;
}

} // namespace sensorflow::runtime
