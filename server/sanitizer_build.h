// Whether this build runs under a sanitizer. AddressSanitizer's shadow
// memory, quarantine and fake stacks and ThreadSanitizer's shadow memory
// count in a process's RSS without being its data, so memory bounds (the
// memory guard's, and the tests' RSS checks) allow for them.
#ifndef IK_SERVER_SANITIZER_BUILD_H_
#define IK_SERVER_SANITIZER_BUILD_H_

namespace ik {

// GCC defines __SANITIZE_*__; Clang answers __has_feature.
#if !defined(__has_feature)
#define IK_HAS_FEATURE(feature) 0
#else
#define IK_HAS_FEATURE(feature) __has_feature(feature)
#endif

#if defined(__SANITIZE_ADDRESS__) || IK_HAS_FEATURE(address_sanitizer)
inline constexpr bool kAddressSanitizerBuild = true;
#else
inline constexpr bool kAddressSanitizerBuild = false;
#endif

#if defined(__SANITIZE_THREAD__) || IK_HAS_FEATURE(thread_sanitizer)
inline constexpr bool kThreadSanitizerBuild = true;
#else
inline constexpr bool kThreadSanitizerBuild = false;
#endif

#undef IK_HAS_FEATURE

}  // namespace ik

#endif  // IK_SERVER_SANITIZER_BUILD_H_
