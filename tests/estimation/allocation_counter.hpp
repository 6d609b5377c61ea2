// A count of the program's operator new calls (allocation_counter.cpp replaces the global
// operator new): what Eigen's malloc guard does not see, std::vector's allocations among them.
#pragma once

#include <cstddef>

namespace sensorflow::test {

std::size_t allocation_count();

} // namespace sensorflow::test
