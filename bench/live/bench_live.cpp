// sensorflow_bench_live: the shipped live graph (graphs/live/gyro_chain.toml: resample ->
// low-pass -> temperature correction -> pseudo-model EKF) run by the `sensorflow` command on
// loopback UDP, fed at a fixed rate by this program, which receives the corrected samples back and
// measures each one's latency from the moment it sent the sample to the moment it received the
// result: the whole path, both kernels' UDP stacks included. It also counts every sample lost on
// the way in or out and reports the command's CPU load. See README.md for the figures.
//
//   sensorflow_bench_live [--rate HZ] [--seconds S] [--batch N] [--cli PATH] [--graph PATH]
//
// --batch N sends N samples per datagram (a logger's batching; 1 by default).
#include <algorithm>
#include <arpa/inet.h>
#include <atomic>
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fcntl.h>
#include <netinet/in.h>
#include <string>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace {

double monotonic_s() {
    timespec t{};
    clock_gettime(CLOCK_MONOTONIC, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

int udp_socket(int port) { // bound to 127.0.0.1:port (0: any free port)
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
        std::perror("bind");
        std::exit(2);
    }
    const int buffer = 8 << 20;
    setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &buffer, sizeof buffer);
    return fd;
}

int port_of(int fd) {
    sockaddr_in a{};
    socklen_t len = sizeof a;
    getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    return ntohs(a.sin_port);
}

double quantile(std::vector<double> v, double q) {
    if (v.empty()) return 0;
    const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
}

} // namespace

int main(int argc, char** argv) {
    double rate = 1000.0, seconds = 10.0;
    int batch = 1;
    std::string cli = SENSORFLOW_BENCH_CLI, graph = SENSORFLOW_BENCH_GRAPH;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i];
        if (a == "--rate")
            rate = std::atof(argv[i + 1]);
        else if (a == "--seconds")
            seconds = std::atof(argv[i + 1]);
        else if (a == "--batch")
            batch = std::max(1, std::atoi(argv[i + 1]));
        else if (a == "--cli")
            cli = argv[i + 1];
        else if (a == "--graph")
            graph = argv[i + 1];
        else {
            std::fprintf(stderr, "unknown option %s\n", a.c_str());
            return 2;
        }
    }
    const auto samples = static_cast<std::size_t>(rate * seconds);
    const int receiver = udp_socket(0);
    const int probe = udp_socket(0); // a free port for the graph's input, released for it
    const int graph_port = port_of(probe);
    close(probe);

    char folder[] = "/tmp/sensorflow_bench_live_XXXXXX";
    if (!mkdtemp(folder)) return 2;
    const std::string log = std::string(folder) + "/run.log";
    char r[64];
    std::snprintf(r, sizeof r, "%.17g", rate);
    std::vector<std::string> args = {
        cli,     "run",
        graph,   "--realtime",
        "--out", folder,
        "--set", "in.type=udp_source",
        "--set", "in.port=" + std::to_string(graph_port),
        "--set", "in.fields=[\"seq\",\"time_s\",\"rate\",\"temperature\"]",
        "--set", "in.sequence_column=seq",
        "--set", "in.idle_timeout_s=1.0",
        "--set", std::string("in.sample_rate_hz=") + r,
        "--set", std::string("rate_grid.rate_hz=") + r,
        "--set", std::string("temperature_grid.rate_hz=") + r,
        "--set", "out.type=udp_sink",
        "--set", "out.port=" + std::to_string(port_of(receiver)),
        "--set", "out.sequence=true",
        "--set", "out.header=false"};
    const double wall_start = monotonic_s();
    const pid_t child = fork();
    if (child == 0) {
        const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        dup2(fd, 1);
        dup2(fd, 2);
        std::vector<char*> c;
        for (std::string& s : args) c.push_back(s.data());
        c.push_back(nullptr);
        execv(c[0], c.data());
        _exit(127);
    }
    usleep(1000 * 1000); // the graph plans and binds its port

    std::vector<double> sent_at(samples, 0.0), latency;
    latency.reserve(samples);
    std::atomic<bool> sending{true};
    std::size_t received = 0, duplicates = 0;
    std::vector<char> seen(samples, 0);
    std::thread receive([&] {
        timeval timeout{0, 100000};
        setsockopt(receiver, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
        char buffer[65536];
        double quiet_since = monotonic_s();
        while (true) {
            const ssize_t n = recv(receiver, buffer, sizeof buffer - 1, 0);
            const double now = monotonic_s();
            if (n <= 0) {
                if (!sending && (received == samples || now - quiet_since > 2.0)) break;
                continue;
            }
            quiet_since = now;
            buffer[n] = '\0';
            for (char* line = buffer; line && *line;) {
                char* end = std::strchr(line, '\n');
                if (end) *end = '\0';
                double seq = 0, t = 0;
                if (std::sscanf(line, "%lf,%lf", &seq, &t) == 2) {
                    const auto i = static_cast<std::size_t>(std::llround(t * rate));
                    if (i < samples) {
                        if (seen[i]) {
                            ++duplicates;
                        } else {
                            seen[i] = 1;
                            ++received;
                            latency.push_back((now - sent_at[i]) * 1e6);
                        }
                    }
                }
                line = end ? end + 1 : nullptr;
            }
        }
    });

    const int sender = socket(AF_INET, SOCK_DGRAM, 0);
    sockaddr_in to{};
    to.sin_family = AF_INET;
    to.sin_port = htons(static_cast<std::uint16_t>(graph_port));
    to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    timespec start{};
    clock_gettime(CLOCK_MONOTONIC, &start);
    std::string datagram;
    char line[160];
    std::size_t send_failures = 0;
    for (std::size_t i = 0; i < samples; i += static_cast<std::size_t>(batch)) {
        // the sample's time is its place on the grid: i / rate, exactly as resample computes it
        const double due = static_cast<double>(i) / rate;
        timespec at = start;
        const double whole = std::floor(due);
        at.tv_sec += static_cast<time_t>(whole);
        at.tv_nsec += static_cast<long>((due - whole) * 1e9);
        if (at.tv_nsec >= 1000000000L) {
            at.tv_nsec -= 1000000000L;
            ++at.tv_sec;
        }
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr);
        datagram.clear();
        const std::size_t last = std::min(samples, i + static_cast<std::size_t>(batch));
        for (std::size_t k = i; k < last; ++k) {
            const double t = static_cast<double>(k) / rate;
            std::snprintf(line, sizeof line, "%zu,%.17g,%.6f,%.4f\n", k, t, 0.5 + 0.1 * std::sin(t),
                          25.0 + 1e-4 * t);
            datagram += line;
        }
        const double now = monotonic_s();
        for (std::size_t k = i; k < last; ++k) sent_at[k] = now;
        if (sendto(sender, datagram.data(), datagram.size(), 0, reinterpret_cast<sockaddr*>(&to),
                   sizeof to) < 0)
            ++send_failures;
    }
    const double send_time = monotonic_s() - (static_cast<double>(start.tv_sec) +
                                              1e-9 * static_cast<double>(start.tv_nsec));
    sending = false;
    receive.join();
    int status = 0;
    waitpid(child, &status, 0);
    const double wall = monotonic_s() - wall_start;
    rusage usage{};
    getrusage(RUSAGE_CHILDREN, &usage);
    const double cpu = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                       1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);

    std::printf("sensorflow_bench_live: %s on loopback UDP, %.0f Hz for %.0f s, %d sample(s) per "
                "datagram\n",
                graph.c_str(), rate, seconds, batch);
    std::printf("  sent %zu samples in %.2f s (%.0f samples/s reached; %zu send failures), "
                "received %zu corrected (%zu lost, %zu twice)\n",
                samples, send_time, static_cast<double>(samples) / send_time, send_failures,
                received, samples - received, duplicates);
    std::printf("  latency send -> corrected sample received (us): p50 %.1f  p99 %.1f  p99.9 %.1f  "
                "max %.1f  (goal: p99 < 200)\n",
                quantile(latency, 0.5), quantile(latency, 0.99), quantile(latency, 0.999),
                latency.empty() ? 0.0 : *std::max_element(latency.begin(), latency.end()));
    std::printf("  the command's CPU: %.2f s over %.1f s of wall time: %.1f %% of one core\n", cpu,
                wall, 100.0 * cpu / wall);
    std::printf("  the command's own report (%s):\n", log.c_str());
    if (FILE* f = std::fopen(log.c_str(), "r")) {
        char text[512];
        while (std::fgets(text, sizeof text, f))
            if (std::strstr(text, "in.") == text || std::strstr(text, "out.") == text ||
                std::strstr(text, "  ") == text || std::strstr(text, "latency") == text ||
                std::strstr(text, "lost"))
                std::printf("    %s", text);
        std::fclose(f);
    }
    const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    if (!ok) std::printf("  the command failed: see %s\n", log.c_str());
    return ok && received == samples ? 0 : 1;
}
