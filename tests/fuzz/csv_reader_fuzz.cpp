// Fuzz target: any bytes as a CSV file, read by the CSV reader csv_source uses. The first byte
// picks the format (delimiter, header, decimal comma, missing-value rule, skipped rows, columns
// by name or number), the rest is the file.
// A bad file must end in sensorflow::Error naming the file and line; anything else (another
// exception, a crash, a hang, a sanitizer report) is a bug.
#include "csv_reader.hpp"

#include <cstdint>
#include <cstdio>
#include <string>
#include <unistd.h>
#include <vector>

using namespace sensorflow;
using namespace sensorflow::sources;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    const std::uint8_t mode = data[0];
    static const std::string path = "/tmp/sensorflow-fuzz-" + std::to_string(::getpid()) + ".csv";
    {
        std::FILE* f = std::fopen(path.c_str(), "wb");
        if (!f) return 0;
        std::fwrite(data + 1, 1, size - 1, f);
        std::fclose(f);
    }
    CsvFormat format;
    const char delimiters[] = {',', ';', '\t', ' '};
    format.delimiter = delimiters[mode & 3];
    format.header = (mode & 4) == 0;
    format.decimal_comma = (mode & 8) != 0 && format.delimiter != ',';
    format.missing = static_cast<MissingValues>((mode >> 4) % 3);
    format.skip_rows = (mode >> 6) & 1;
    const std::vector<std::string> columns = format.header && (mode & 0x80) != 0
                                                 ? std::vector<std::string>{"x", "t"}
                                                 : std::vector<std::string>{"1", "2"};
    try {
        CsvReader reader(path, format, columns);
        std::vector<double> a(37), b(37);
        std::vector<std::uint64_t> lines;
        while (reader.read(37, {a.data(), b.data()}, &lines) == 37) {
        }
    } catch (const Error&) {
    }
    return 0;
}
