#pragma once
// Header-only by default. Separate compilation, for a project that includes the heavy headers in
// many units: define CLUTTEREST_SEPARATE_COMPILATION in every unit, and compile one more unit
// that defines CLUTTEREST_SOURCE and includes every header holding a function marked
// CLUTTEREST_INLINE (`grep -l '^CLUTTEREST_INLINE' -r include/clutterest`). Those functions
// (large, each call doing far more work than the call: mesh building, convex hulls, network
// construction, rendering) are then only declared, and compiled once, in that unit.

#if defined(CLUTTEREST_SOURCE)
#define CLUTTEREST_DEFINE 1
#define CLUTTEREST_INLINE
#elif defined(CLUTTEREST_SEPARATE_COMPILATION)
#define CLUTTEREST_DEFINE 0
#define CLUTTEREST_INLINE
#else
#define CLUTTEREST_DEFINE 1
#define CLUTTEREST_INLINE inline
#endif
