// Counts global operator new calls, so a benchmark can report heap allocations per message.
#pragma once
#include <cstdint>

namespace tipcast_bench {
std::uint64_t allocations();
}
