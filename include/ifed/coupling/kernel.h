// ifed-heart: regularized delta kernels of the immersed coupling.
#ifndef ifed_coupling_kernel_h
#define ifed_coupling_kernel_h

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace ifed
{
  namespace coupling
  {
    /**
     * A one-dimensional immersed-boundary kernel phi(r) (r in grid units);
     * the discrete delta is delta_h(x) = prod_d phi(x_d / h) / h. Every
     * kernel here satisfies sum_j phi(r - j) = 1 and sum_j (r - j) phi(r - j)
     * = 0 for all r:
     *  - PIECEWISE_LINEAR (2 points): 1 - r;
     *  - IB_3 (3 points, Roma, Peskin & Berger 1999, J. Comput. Phys. 153:
     *    509), sum phi^2 = 1/2;
     *  - IB_4 (4 points, Peskin 2002, Acta Numerica 11: 479), sum phi^2 =
     *    3/8 and the even-odd condition (the sums over even and odd j are 1/2);
     *  - IB_6 (6 points, Bao, Kaye & Peskin 2016, J. Comput. Phys. 316:
     *    139), C^3: even-odd, second moment K = 59/60 (1 - sqrt(1 -
     * 3220/3481)), third moment 0, sum phi^2 constant; its weights at a point
     * solve those conditions (the constant is the sum of squares at r = 0,
     * where the sixth weight vanishes);
     *  - BSPLINE_3 (3 points, the quadratic B-spline; the paper's choice),
     *    BSPLINE_4 (4 points, the cubic B-spline).
     */
    class Kernel
    {
    public:
      /** The kernel of the name (one of names()); throws InputError naming @p
       * parameter otherwise. */
      Kernel(const std::string &name,
             const std::string &parameter = "Coupling/Kernel");

      static std::vector<std::string>
      names();

      const std::string &
      name() const
      {
        return kernel_name;
      }

      /** Grid points per direction that a point touches. */
      unsigned int
      support() const
      {
        return n_points;
      }

      /**
       * Ghost layers a spreading array needs so that every point of a box
       * reaches only stored entries: the points of a box lie within the box,
       * so a point at distance < 1 from its side touches up to support / 2
       * layers beyond it (and one more for a staggered component).
       */
      int
      reach() const
      {
        return int(n_points / 2) + 1;
      }

      /** phi(r), r in grid units. */
      double
      value(double r) const;

      /**
       * The weights of a point at position @p x in grid units (the grid
       * points are the integers): the first touched index (returned) and
       * w[k] = phi(x - (first + k)), k < support().
       */
      int
      weights(double x, double *w) const;

      /**
       * weights() of @p n points at once: x[q] -> first[q] and w[q * support()
       * + k] (a loop the compiler can vectorize).
       */
      void
      weights(std::size_t n, const double *x, int *first, double *w) const;

      static constexpr unsigned int max_support = 6;

    private:
      enum class Type
      {
        piecewise_linear,
        ib_3,
        ib_4,
        ib_6,
        bspline_3,
        bspline_4
      };
      /** The IB_6 weights at the shift r in [0, 1) of the points at r + 2, ...,
       * r - 3. */
      void
      ib6_weights(double r, double *w) const;

      std::string  kernel_name;
      Type         type;
      unsigned int n_points;
    };
  } // namespace coupling
} // namespace ifed

#endif
