#pragma once
// DRL_ADDRESS_SANITIZER is 1 when the translation unit is built with AddressSanitizer: GCC
// defines __SANITIZE_ADDRESS__, Clang (before 16) only answers __has_feature. Code that must
// differ under ASan (Eigen's aligned allocation across the boundary to Debian's PCL, the tests'
// allocation counter) tests this one macro. Includes nothing, so it can precede Eigen.

#if defined(__SANITIZE_ADDRESS__)
#define DRL_ADDRESS_SANITIZER 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define DRL_ADDRESS_SANITIZER 1
#endif
#endif
#ifndef DRL_ADDRESS_SANITIZER
#define DRL_ADDRESS_SANITIZER 0
#endif
