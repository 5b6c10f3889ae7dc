// SPDX-License-Identifier: MIT
// Private to ingest: the read path's two halves on two cores (issue 15 item 4). A reader's
// HDF5 read of a chunk is the kernel's copy out of the page cache; the conversion of the chunk
// before (rows to origin + offsets, the id order) is a second pass over memory. One after the
// other, a step costs both; here the caller reads chunk k + 1 while a helper thread converts
// chunk k, and a step costs about the longer of the two (plume_bench_read: docs/BENCHMARKS.md).
#pragma once
#include <cstddef>
#include <functional>

namespace plume::ingest::pipeline {

/// Chunks 0..count-1: `read(k, slot)` on the calling thread (every HDF5 call stays there),
/// then `convert(k, slot)` on a helper thread, in chunk order, while the caller reads the next
/// chunk into the other slot (slot = k % 2: a chunk's slot is reused only after its convert
/// has returned). A convert the helper has not started when the caller needs its slot back
/// runs on the caller instead (a loaded machine: the helper waits for a core), so `convert`
/// runs on either thread, never two at once. Returns after the last convert; the first exception of
/// either is rethrown once the helper no longer touches the caller's buffers, and no chunk is read
/// after a convert failed. Runs inline instead (read 0, convert 0, read 1, ...) when there is one
/// chunk, one core, the helper is busy with another reader's step, or PLUME_READ_HELPER=0 is
/// set (read at each call: tests and benchmarks compare both).
void run(std::size_t count, const std::function<void(std::size_t, int)>& read,
         const std::function<void(std::size_t, int)>& convert);

/// Whether run() would use the helper now (not counting a busy helper).
bool helperEnabled();

}  // namespace plume::ingest::pipeline
