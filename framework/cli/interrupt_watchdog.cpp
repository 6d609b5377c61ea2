#include "interrupt_watchdog.hpp"

#include "runtime/output_commit.hpp"

#include <cerrno>
#include <chrono>
#include <csignal>
#include <thread>
#include <unistd.h>

namespace sensorflow::cli {

namespace {

constexpr int interrupted_exit_code = 130;
constexpr auto grace = std::chrono::milliseconds(900);

std::atomic<bool>* stop_flag = nullptr;
std::atomic<int> signals_seen{0};
int wake_pipe[2] = {-1, -1};

void say_and_exit() {
    static const char text[] = "interrupted; no partial output was kept\n";
    [[maybe_unused]] const auto n = ::write(STDERR_FILENO, text, sizeof text - 1);
    ::_exit(interrupted_exit_code);
}

extern "C" void on_signal(int) {
    stop_flag->store(true);
    if (signals_seen.fetch_add(1) >= 1 && !runtime::outputs_committing()) say_and_exit();
    const char byte = 1;
    [[maybe_unused]] const auto n = ::write(wake_pipe[1], &byte, 1);
}

void watch() {
    char byte = 0;
    while (::read(wake_pipe[0], &byte, 1) < 0 && errno == EINTR) {
    }
    std::this_thread::sleep_for(grace);
    while (runtime::outputs_committing()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    say_and_exit();
}

} // namespace

void install_interrupt_handling(std::atomic<bool>& stop) {
    stop_flag = &stop;
    if (::pipe(wake_pipe) != 0) return; // without a watchdog, the flag alone still stops runs
    std::thread(watch).detach();
    struct sigaction action {};
    action.sa_handler = on_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = 0; // no SA_RESTART: a blocking read or open returns EINTR and is seen
    ::sigaction(SIGINT, &action, nullptr);
    ::sigaction(SIGTERM, &action, nullptr);
}

} // namespace sensorflow::cli
