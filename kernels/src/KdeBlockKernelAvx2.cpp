// SPDX-License-Identifier: MIT
// The block kernel for avx2 (flags in kernels/CMakeLists.txt; chosen at run time by KdeBinned.cpp).
#define PLUME_KDE_ISA avx2
#include "KdeBlockKernel.inl"
