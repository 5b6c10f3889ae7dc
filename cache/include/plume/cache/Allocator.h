// SPDX-License-Identifier: MIT
// The allocator setting a streaming process wants. A baked step is a few large vectors (MiB
// each); glibc serves those with fresh mmap()ed pages and unmaps them on free, so every step
// loaded pays a page fault per 4 KiB on first touch (in this VM's kernel, 40 % of a step's load
// time). Served from the heap instead, and the heap not trimmed, an evicted step's memory is
// reused by the next one without faults. Measured in docs/BENCHMARKS.md (playback).
#pragma once

namespace plume::cache {

/// Raises glibc's mmap threshold to its maximum (32 MiB) and keeps freed heap memory for reuse
/// (no trimming). Call once, early in main(), before threads start. No effect off glibc or when
/// PLUME_MALLOC_DEFAULT=1 (to measure the difference). Returns whether it changed anything.
bool tuneAllocatorForStreaming() noexcept;

}  // namespace plume::cache
