// ifed-heart: helpers for the deal.II-style unit tests (our own, after the
// conventions of deal.II's tests/tests.h, which is not installed).
#ifndef ifed_tests_h
#define ifed_tests_h

#include <deal.II/base/logstream.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/utilities.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>

// Every Assert is checked, also in release builds.
#undef Assert
#define Assert AssertThrow

namespace ifed_tests
{
  /** How many verdicts of this process said no (see yes() and ok()). */
  inline unsigned int &
  failures()
  {
    static unsigned int n = 0;
    return n;
  }

  /** Whether this process opened the file "output" (rank 0 in MPI tests). */
  inline bool &
  output_opened()
  {
    static bool opened = false;
    return opened;
  }

  /** The file "output", which the harness compares. */
  inline std::ofstream &
  output_file()
  {
    static std::ofstream out("output");
    output_opened() = true;
    return out;
  }

  /**
   * At exit after a failed verdict: the process ends with status 1, so that
   * the harness fails the test whatever the golden holds (a golden with a
   * failure in it cannot pass). Every stream is flushed first.
   */
  inline void
  exit_with_verdicts()
  {
    if (output_opened())
      output_file().flush();
    std::cout.flush();
    std::cerr << failures() << " verdict(s) failed\n";
    std::cerr.flush();
    std::fflush(nullptr);
    std::_Exit(1);
  }

  /** Count a failed verdict; the first one sets the exit status. */
  inline void
  record_failure()
  {
    if (failures()++ == 0)
      std::atexit(exit_with_verdicts);
  }

  /** deallog to the file "output". */
  inline std::ofstream &
  initlog()
  {
    std::ofstream &out = output_file();
    dealii::deallog.attach(out, false);
    dealii::deallog.depth_console(0);
    dealii::deallog << std::setprecision(6);
    return out;
  }

  /** "yes" or "NO"; a NO fails the test at exit, on any rank. */
  inline const char *
  yes(const bool pass)
  {
    if (!pass)
      record_failure();
    return pass ? "yes" : "NO";
  }

  /** "ok" or "FAILED"; a FAILED fails the test at exit, on any rank. */
  inline const char *
  ok(const bool pass)
  {
    if (!pass)
      record_failure();
    return pass ? "ok" : "FAILED";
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
    for (std::size_t p = text.find(what); p != std::string::npos;
         p             = text.find(what, p + 1))
      ++n;
    return n;
  }
} // namespace ifed_tests

#endif
