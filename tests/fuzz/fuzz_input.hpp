// What every fuzz target checks: a parser given any bytes returns or throws InputError (exit 2 in
// the CLI, with the file and field named). Anything else escapes and is a finding: another
// exception, a crash, a sanitizer report, a hang (docs/hardening.md "Fuzzing").
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "ugrasp/core/error.hpp"

namespace ugrasp::fuzz {

inline std::string text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

template <class Parse>
int expect_result_or_input_error(Parse&& parse) {
  try {
    parse();
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace ugrasp::fuzz
