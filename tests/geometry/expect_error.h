#pragma once
// Shared by the geometry tests: an error must be thrown, and its message must say `text`.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "cdem/common.h"

namespace cdem::geometry {

inline void expectThrowsWith(const std::function<void()>& f, const std::string& text) {
  try {
    f();
    ADD_FAILURE() << "no exception, expected one containing '" << text << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos)
        << "message '" << e.what() << "' lacks '" << text << "'";
  }
}

}  // namespace cdem::geometry
