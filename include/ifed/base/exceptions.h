// ifed-heart: the one exception type for bad user input.
#ifndef ifed_base_exceptions_h
#define ifed_base_exceptions_h

#include <stdexcept>
#include <string>

namespace ifed
{
  /**
   * Bad input: a parameter value, a missing file, an inconsistent combination
   * or a solve that cannot go on. The message names the parameter or file and
   * what is allowed; the application prints it and exits with status 1.
   */
  class InputError : public std::runtime_error
  {
  public:
    using std::runtime_error::runtime_error;
  };

  /** Throw an InputError with @p message unless @p condition holds. */
  inline void
  require(const bool condition, const std::string &message)
  {
    if (!condition)
      throw InputError(message);
  }
} // namespace ifed

#endif
