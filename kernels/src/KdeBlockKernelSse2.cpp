// SPDX-License-Identifier: MIT
// The block kernel for sse2 (flags in kernels/CMakeLists.txt; chosen at run time by KdeBinned.cpp).
#define PLUME_KDE_ISA sse2
#include "KdeBlockKernel.inl"
