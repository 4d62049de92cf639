# fdem_target_warnings(<target>): warning flags for fdem's own tests, benchmarks and examples.
# Never applied to the exported fdem::fdem target. With FDEM_WARNINGS_AS_ERRORS=ON (CI) warnings
# become errors. Third-party headers reached through imported targets (Eigen3::Eigen,
# Catch2::Catch2, benchmark::benchmark) are included with -isystem, so their warnings stay quiet.
function(fdem_target_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "^(GNU|Clang|AppleClang)$")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
    if(FDEM_WARNINGS_AS_ERRORS)
      target_compile_options(${target} PRIVATE -Werror)
    endif()
  endif()
endfunction()

# fdem_target_native(<target>): -march=native when FDEM_NATIVE=ON. For fdem's own tests,
# benchmarks and examples only, never for the exported target.
function(fdem_target_native target)
  if(FDEM_NATIVE AND CMAKE_CXX_COMPILER_ID MATCHES "^(GNU|Clang|AppleClang)$")
    target_compile_options(${target} PRIVATE -march=native)
    # GCC 12's own AVX-512 intrinsics (the _mm512_undefined_* placeholders in avx512fintrin.h,
    # reached through Eigen) trip -Wmaybe-uninitialized on AVX-512 machines, which -Werror turns
    # into a failed build: a known false positive of GCC >= 12, not a bug of ours.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12)
      target_compile_options(${target} PRIVATE -Wno-maybe-uninitialized)
    endif()
  endif()
endfunction()
