// SPDX-License-Identifier: MIT
// Private to ingest: the read path's two halves on two cores (issue 15 item 4). A reader's
// HDF5 read of a chunk is the kernel's copy out of the page cache; the conversion of the chunk
// before (rows to origin + offsets, the id order) is a second pass over memory. One after the
// other, a step costs both; with the helper, the caller reads chunk k + 1 while a helper
// thread converts chunk k, so that on an idle second core a step would cost about the longer
// of the two. Opt-in (PLUME_READ_HELPER=1): on the loaded 2-core test machine it did not pay
// (plume_bench_read --profile, docs/BENCHMARKS.md: 1e7 wall medians 10-40 % worse, CPU time
// 3-10 % more, 1e6 within noise), and a quiet machine to show the overlap was not available.
#pragma once
#include <cstddef>
#include <functional>

namespace plume::ingest::pipeline {

/// Chunks 0..count-1: `read(k, slot)` on the calling thread (every HDF5 call stays there),
/// then `convert(k, slot)` on a helper thread, in chunk order, while the caller reads the next
/// chunk into the other slot (slot = k % 2: a chunk's slot is reused only after its convert
/// has returned). A convert the helper has not started when the caller needs its slot back
/// runs on the caller instead (a loaded machine: the helper waits for a core), so `convert`
/// runs on either thread, never two at once. Returns after the last convert; the first
/// exception of either is rethrown once the helper no longer touches the caller's buffers,
/// and no chunk is read after a convert failed. Runs inline (read 0, convert 0, read 1, ...)
/// unless PLUME_READ_HELPER=1 is set (read at each call: tests and benchmarks compare both),
/// and also then when there is one chunk, one core, or the helper is busy with another
/// reader's step.
void run(std::size_t count, const std::function<void(std::size_t, int)>& read,
         const std::function<void(std::size_t, int)>& convert);

/// Whether run() would use the helper now (PLUME_READ_HELPER=1 and two cores; a busy helper
/// aside).
bool helperEnabled();

}  // namespace plume::ingest::pipeline
