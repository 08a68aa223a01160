// ifed-heart: small string helpers for parsing parameter values.
#ifndef ifed_base_strings_h
#define ifed_base_strings_h

#include <string>

namespace ifed
{
  /** @p s without leading and trailing blanks, tabs and newlines. */
  inline std::string
  trim(const std::string &s)
  {
    const auto b = s.find_first_not_of(" \t\n");
    if (b == std::string::npos)
      return "";
    const auto e = s.find_last_not_of(" \t\n");
    return s.substr(b, e - b + 1);
  }
} // namespace ifed

#endif
