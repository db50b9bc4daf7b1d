// The SpecError a spec text must raise, for the parser and compiler tests.
#pragma once

#include "parser/spec.hpp"

#include <gtest/gtest.h>

#include <string>

namespace ivm::test {

// The error compiling `text` raises; a test failure when it compiles.
inline SpecError spec_error(const std::string& text, const std::string& file = "t.ivm") {
  try {
    compile_spec(text, file);
  } catch (const SpecError& e) {
    return e;
  }
  ADD_FAILURE() << "no SpecError for:\n" << text;
  return SpecError("", {}, "", "");
}

// "line:column: what" of the error.
inline std::string brief(const std::string& text) {
  const SpecError e = spec_error(text);
  return std::to_string(e.where().line) + ":" + std::to_string(e.where().column) + ": " + e.what();
}

}  // namespace ivm::test
