// SPDX-License-Identifier: MIT
// Defaults for AddressSanitizer builds (PLUME_SANITIZE=address); unused otherwise. A flipped
// byte makes HDF5 ask for a 2^51-byte block and handle the failure itself, which ASan would turn
// into an abort; and HDF5 leaks a little of its own on some damaged files, as does OpenVDB 10
// when a truncated .vdb throws inside RootNode::readTopology (the child node it was reading).
extern "C" const char* __asan_default_options() {
    return "allocator_may_return_null=1";
}
extern "C" const char* __lsan_default_suppressions() {
    return "leak:libhdf5\nleak:readTopology\n";
}
