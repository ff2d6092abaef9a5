#include "cdem/io/did_you_mean.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <limits>

namespace cdem::io {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

/// Optimal string alignment distance, ignoring case: insertions, deletions, substitutions
/// and swaps of two adjacent letters each cost 1, so "desnity" is one edit from "density".
std::size_t editDistance(std::string_view aIn, std::string_view bIn) {
  const std::string a = lower(aIn), b = lower(bIn);
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::vector<std::size_t>> d(n + 1, std::vector<std::size_t>(m + 1, 0));
  for (std::size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  }
  return d[n][m];
}

}  // namespace

/// "; did you mean 'x'?" for the closest candidate, or "" when none is close. "Close"
/// grows with the length of the words (about one edit per three letters, at most three)
/// and never means replacing a whole word, so that short words do not match everything.
std::string didYouMean(std::string_view word, const std::vector<std::string>& candidates) {
  std::size_t best = std::numeric_limits<std::size_t>::max();
  const std::string* bestName = nullptr;
  for (const std::string& c : candidates) {
    const std::size_t longer = std::max(word.size(), c.size());
    const std::size_t shorter = std::min(word.size(), c.size());
    const std::size_t limit = std::max<std::size_t>(1, std::min<std::size_t>(3, (longer + 2) / 3));
    const std::size_t dist = editDistance(word, c);
    if (dist <= limit && dist < shorter && dist < best) {
      best = dist;
      bestName = &c;
    }
  }
  return bestName ? fmt::format("; did you mean '{}'?", *bestName) : std::string();
}

}  // namespace cdem::io
