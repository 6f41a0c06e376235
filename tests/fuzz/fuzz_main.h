#pragma once
// The libFuzzer entry of one fuzz target: runs `entry` and aborts on any exception it lets escape (an
// undocumented exception type or a broken invariant, see fuzz_entries.h), so that libFuzzer records the input.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <typeinfo>

#include "fuzz_entries.h"

#define ROADBRDF_FUZZ_TARGET(entry)                                                                      \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {                    \
    try {                                                                                                \
      (void)entry(data, size);                                                                           \
    } catch (const std::exception& e) {                                                                  \
      std::fprintf(stderr, "fuzz: undocumented exception %s: %s\n", typeid(e).name(), e.what());         \
      std::abort();                                                                                      \
    } catch (...) {                                                                                      \
      std::fprintf(stderr, "fuzz: exception of a non-std type\n");                                       \
      std::abort();                                                                                      \
    }                                                                                                    \
    return 0;                                                                                            \
  }
