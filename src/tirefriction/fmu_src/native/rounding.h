/* The same rounding as the Python models with any compiler and flags (fmpy compile too): no
 * fused multiply-add.  Included first by every source that computes. */
#ifndef TIREFRICTION_ROUNDING_H
#define TIREFRICTION_ROUNDING_H

#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#elif defined(_MSC_VER)
#pragma fp_contract(off)
#endif

#endif
