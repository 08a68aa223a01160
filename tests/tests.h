// ifed-heart: helpers for the deal.II-style unit tests (our own, after the
// conventions of deal.II's tests/tests.h, which is not installed).
#ifndef ifed_tests_h
#define ifed_tests_h

#include <deal.II/base/logstream.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/utilities.h>

#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

// Every Assert is checked, also in release builds.
#undef Assert
#define Assert AssertThrow

namespace ifed_tests
{
  /** deallog to the file "output", which the harness compares. */
  inline std::ofstream &
  initlog()
  {
    static std::ofstream out("output");
    dealii::deallog.attach(out, false);
    dealii::deallog.depth_console(0);
    dealii::deallog << std::setprecision(6);
    return out;
  }

  /** A reproducible random number generator. */
  inline std::mt19937 &
  rng()
  {
    static std::mt19937 g(20261212);
    return g;
  }

  inline double
  random_value(const double lo = 0.0, const double hi = 1.0)
  {
    return std::uniform_real_distribution<double>(lo, hi)(rng());
  }

  /** The whole text of the file at @p path (empty if it cannot be read). */
  inline std::string
  read_file(const std::string &path)
  {
    std::ifstream      in(path);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }

  /** How often @p what occurs in @p text. */
  inline unsigned int
  count_of(const std::string &text, const std::string &what)
  {
    unsigned int n = 0;
    for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1))
      ++n;
    return n;
  }
} // namespace ifed_tests

#endif
