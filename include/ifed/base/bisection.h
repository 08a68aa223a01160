// ifed-heart: the root of an increasing function by bisection (the closed
// forms' inverse functions).
#ifndef ifed_base_bisection_h
#define ifed_base_bisection_h

namespace ifed
{
  /** The x in [lo, hi] with f(x) = y for f increasing there, by 200 halvings of
   * the bracket (to round-off). */
  template <typename Function>
  inline double
  bisect_increasing(const Function &f, const double y, double lo, double hi)
  {
    for (unsigned int it = 0; it < 200; ++it)
      {
        const double mid       = 0.5 * (lo + hi);
        (f(mid) < y ? lo : hi) = mid;
      }
    return 0.5 * (lo + hi);
  }
} // namespace ifed

#endif
