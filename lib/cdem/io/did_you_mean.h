#pragma once
// The near miss of a misspelt name, for the messages of the scene reader and the app.
#include <string>
#include <string_view>
#include <vector>

namespace cdem::io {

/// "; did you mean 'x'?" for the closest candidate, or "" when none is close.
std::string didYouMean(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace cdem::io
