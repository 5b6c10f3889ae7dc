// SPDX-License-Identifier: MIT
// The block kernel for avx512 (flags in kernels/CMakeLists.txt; chosen at run time by
// KdeBinned.cpp).
#define PLUME_KDE_ISA avx512
#include "KdeBlockKernel.inl"
