#include "runtime/batch_mpi.hpp"

#include <mpi.h>

#include <charconv>
#include <cstdlib>
#include <sstream>

namespace sensorflow::runtime::mpi {

namespace {
constexpr int tag_request = 1; // worker -> 0: "give me work" with the previous result
constexpr int tag_work = 2;    // 0 -> worker: an item index, or -1 for "no more"
bool initialised = false;

void send_text(const std::string& text, int to, int tag) {
    MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, to, tag, MPI_COMM_WORLD);
}
std::string receive_text(int from, int tag, MPI_Status& status) {
    MPI_Probe(from, tag, MPI_COMM_WORLD, &status);
    int count = 0;
    MPI_Get_count(&status, MPI_CHAR, &count);
    std::string text(static_cast<std::size_t>(count), '\0');
    MPI_Recv(text.data(), count, MPI_CHAR, status.MPI_SOURCE, tag, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    return text;
}
} // namespace

bool started_under_mpi(int& argc, char**& argv) {
    // Only when a launcher set up a world: a plain run must not need an MPI runtime.
    const bool launched =
        std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
    if (!launched) return false;
    MPI_Init(&argc, &argv);
    initialised = true;
    return size() > 1;
}

int rank() {
    int r = 0;
    if (initialised) MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
}

int size() {
    int s = 1;
    if (initialised) MPI_Comm_size(MPI_COMM_WORLD, &s);
    return s;
}

void shutdown() {
    if (initialised) MPI_Finalize();
    initialised = false;
}

std::string encode(const ItemResult& r) {
    std::ostringstream out;
    out << static_cast<int>(r.status) << '\n'
        << detail::format_real(r.seconds) << '\n'
        << r.samples << '\n'
        << r.figures.size() << '\n';
    for (const auto& [name, value] : r.figures)
        out << name << '\n' << detail::format_real(value) << '\n';
    out << r.error;
    return out.str();
}

ItemResult decode(const std::string& text) {
    std::istringstream in(text);
    ItemResult r;
    std::string line;
    auto next = [&] {
        std::getline(in, line);
        return line;
    };
    r.status = static_cast<ItemStatus>(std::stoi(next()));
    r.seconds = std::stod(next());
    r.samples = std::stoull(next());
    const std::size_t figures = std::stoull(next());
    for (std::size_t i = 0; i < figures; ++i) {
        std::string name = next();
        const std::string value = next();
        r.figures.emplace_back(std::move(name), value == "nan" ? std::nan("") : std::stod(value));
    }
    std::ostringstream rest;
    rest << in.rdbuf();
    r.error = rest.str();
    return r;
}

std::vector<ItemResult> run_batch_distributed(const BatchRequest& request,
                                              const std::vector<WorkItem>& items,
                                              const PluginRegistry& registry,
                                              const std::atomic<bool>* stop,
                                              BatchProgress& progress) {
    progress.total = items.size();
    if (rank() != 0) {
        // A worker: report the previous result (empty at first), receive the next index.
        std::string report;
        while (true) {
            send_text(report, 0, tag_request);
            long index = -1;
            MPI_Recv(&index, 1, MPI_LONG, 0, tag_work, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
            if (index < 0) return {};
            const auto& item = items[static_cast<std::size_t>(index)];
            const ItemResult result = run_item(request, item, registry, stop, {});
            report = std::to_string(index) + "\n" + encode(result);
        }
    }
    std::vector<ItemResult> results(items.size());
    std::size_t next = 0;
    int workers_left = size() - 1;
    while (workers_left > 0) {
        MPI_Status status;
        const std::string report = receive_text(MPI_ANY_SOURCE, tag_request, status);
        if (!report.empty()) {
            const std::size_t newline = report.find('\n');
            const std::size_t index = std::stoull(report.substr(0, newline));
            results[index] = decode(report.substr(newline + 1));
            progress.samples += results[index].samples;
            ++progress.finished;
        }
        long index = -1;
        if (next < items.size() && !(stop && stop->load())) index = static_cast<long>(next++);
        MPI_Send(&index, 1, MPI_LONG, status.MPI_SOURCE, tag_work, MPI_COMM_WORLD);
        if (index < 0) --workers_left;
    }
    for (std::size_t i = next; i < items.size(); ++i) {
        results[i].status = ItemStatus::interrupted;
        results[i].error = "not started: interrupted";
    }
    return results;
}

} // namespace sensorflow::runtime::mpi
