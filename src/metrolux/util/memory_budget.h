#pragma once
// The memory budget: what a scene, an image or a render may allocate before Metrolux refuses it
// with a message that says so (instead of a std::bad_alloc, the OOM killer or swapping for
// minutes). The budget is the memory the system can still give this process: MemAvailable of
// /proc/meminfo, lowered to the cgroup (v2 memory.max, v1 memory.limit_in_bytes) headroom when
// there is one, plus what the process already holds would be a guess, so it is left out.
// METROLUX_MEMORY_BUDGET overrides it: a byte count with an optional K, M, G or T suffix
// (powers of 1024), e.g. "512M" (tests use it to simulate a small machine).
#include <cstdint>
#include <string>

namespace metrolux {

// The current budget in bytes (re-read on every call; SIZE_MAX if nothing could be read).
uint64_t memory_budget_bytes();

// Throws metrolux::Error "WHAT needs about X GiB of memory but only Y GiB is available ..." if
// `bytes` exceeds memory_budget_bytes(). `what` names the thing and its file, e.g.
// "image.exr: a 20000x20000 image".
void require_memory(uint64_t bytes, const std::string& what);

// "1.5 GiB", "340 MiB", "12 KiB": for messages.
std::string format_bytes(uint64_t bytes);

}  // namespace metrolux
