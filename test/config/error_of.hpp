#pragma once
// The ConfigError a call throws, for the config tests to look at its file, line, key and text.
#include <gtest/gtest.h>

#include "config/config_error.hpp"

namespace pevsched::testing {

// What `call` throws; when it throws nothing, a test failure and an empty error.
template <class Call>
ConfigError ErrorOf(Call call) {
  try {
    call();
  } catch (const ConfigError& e) {
    return e;
  }
  ADD_FAILURE() << "no ConfigError";
  return ConfigError("", 0, "", "");
}

}  // namespace pevsched::testing
