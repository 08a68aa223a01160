// ifed-heart: small string helpers for parsing parameter values.
#ifndef ifed_base_strings_h
#define ifed_base_strings_h

#include <ifed/base/exceptions.h>

#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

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

  /**
   * The finite number @p s (all of it); otherwise an InputError
   * "<where>: <s> is not a number".
   */
  inline double
  to_double(const std::string &s, const std::string &where)
  {
    try
      {
        std::size_t  n = 0;
        const double v = std::stod(s, &n);
        if (n == s.size() && std::isfinite(v))
          return v;
      }
    catch (...)
      {
      }
    throw InputError(where + ": <" + s + "> is not a number");
  }

  /** The non-empty items of @p text between separators @p separator, trimmed.
   */
  inline std::vector<std::string>
  split_trimmed(const std::string &text, const char separator)
  {
    std::vector<std::string> out;
    std::istringstream       all(text);
    std::string              item;
    while (std::getline(all, item, separator))
      if (!trim(item).empty())
        out.push_back(trim(item));
    return out;
  }

  /** Split "a: b; c: d" into trimmed pairs; an item without ':' is an
   * InputError naming @p where. */
  inline std::vector<std::pair<std::string, std::string>>
  split_map(const std::string &text, const std::string &where)
  {
    std::vector<std::pair<std::string, std::string>> out;
    for (const std::string &item : split_trimmed(text, ';'))
      {
        const auto colon = item.find(':');
        require(colon != std::string::npos,
                where + ": <" + item + "> is not of the form 'key: value'");
        out.emplace_back(trim(item.substr(0, colon)),
                         trim(item.substr(colon + 1)));
      }
    return out;
  }

  /** The boundary or material id @p s in [0, 254]; otherwise an InputError
   * naming @p where. */
  inline unsigned int
  to_id(const std::string &s, const std::string &where)
  {
    try
      {
        std::size_t n  = 0;
        const int   id = std::stoi(s, &n);
        if (n == s.size() && id >= 0 && id < 255)
          return static_cast<unsigned int>(id);
      }
    catch (...)
      {
      }
    throw InputError(where + ": <" + s +
                     "> is not a boundary/material id in [0, 254]");
  }

  /**
   * 'id: value; id: value' (material ids) as a map; a value must be > 0
   * (@p strictly_positive) or >= 0, and an item holding two entries (a
   * comma instead of ';') is refused with a hint; messages name @p where.
   */
  inline std::map<unsigned int, double>
  values_per_id(const std::string &text,
                const std::string &where,
                const bool         strictly_positive)
  {
    std::map<unsigned int, double> values;
    for (const auto &kv : split_map(text, where))
      {
        require(kv.second.find(':') == std::string::npos,
                where + ": <" + kv.first + ": " + kv.second +
                  "> holds two entries: separate them by ';', e.g. '1: "
                  "1e6; 2: 1e6'");
        const double v = to_double(kv.second, where);
        require(strictly_positive ? v > 0 : v >= 0,
                where + ": the value of material " + kv.first +
                  (strictly_positive ? " must be > 0" : " must be >= 0"));
        values[to_id(kv.first, where)] = v;
      }
    return values;
  }
} // namespace ifed

#endif
