// ifed-heart: regularized delta kernels.
#include <ifed/base/exceptions.h>
#include <ifed/base/vector_clones.h>
#include <ifed/coupling/kernel.h>

#include <algorithm>
#include <cmath>

namespace ifed
{
  namespace coupling
  {
    namespace
    {
      /** The second moment of IB_6 (Bao, Kaye & Peskin 2016). */
      const double ib6_K =
        59.0 / 60.0 * (1.0 - std::sqrt(1.0 - 3220.0 / 3481.0));

      /** Solve the 5x5 system M y = b (partial pivoting); M and b are
       * overwritten. */
      void
      solve5(double M[5][5], double b[5])
      {
        for (int c = 0; c < 5; ++c)
          {
            int p = c;
            for (int r = c + 1; r < 5; ++r)
              if (std::abs(M[r][c]) > std::abs(M[p][c]))
                p = r;
            std::swap(M[c], M[p]);
            std::swap(b[c], b[p]);
            for (int r = c + 1; r < 5; ++r)
              {
                const double f = M[r][c] / M[c][c];
                for (int k = c; k < 5; ++k)
                  M[r][k] -= f * M[c][k];
                b[r] -= f * b[c];
              }
          }
        for (int c = 4; c >= 0; --c)
          {
            for (int k = c + 1; k < 5; ++k)
              b[c] -= M[c][k] * b[k];
            b[c] /= M[c][c];
          }
      }

      /**
       * The linear conditions of IB_6 on the weights w_k at the distances
       * d_k = r + 2 - k: sum, even-odd, first, second (K) and third moments.
       * Row i, column k; @p rhs the right-hand sides.
       */
      void
      ib6_conditions(const double r, double A[5][6], double rhs[5])
      {
        for (int k = 0; k < 6; ++k)
          {
            const double d = r + 2 - k;
            A[0][k]        = 1;
            A[1][k]        = (k % 2 == 0) ? 1 : 0;
            A[2][k]        = d;
            A[3][k]        = d * d;
            A[4][k]        = d * d * d;
          }
        rhs[0] = 1;
        rhs[1] = 0.5;
        rhs[2] = 0;
        rhs[3] = ib6_K;
        rhs[4] = 0;
      }

      /** The IB_6 weights at r with the last one zero (r = 0: the kernel's
       * support ends there). */
      void
      ib6_particular(const double r, double p[6], double n[6])
      {
        double A[5][6], rhs[5], M[5][5], b[5];
        ib6_conditions(r, A, rhs);
        // p: w_5 = 0; n: the null vector with n_5 = 1
        for (int i = 0; i < 5; ++i)
          {
            for (int k = 0; k < 5; ++k)
              M[i][k] = A[i][k];
            b[i] = rhs[i];
          }
        solve5(M, b);
        for (int k = 0; k < 5; ++k)
          p[k] = b[k];
        p[5] = 0;
        for (int i = 0; i < 5; ++i)
          {
            for (int k = 0; k < 5; ++k)
              M[i][k] = A[i][k];
            b[i] = -A[i][5];
          }
        solve5(M, b);
        for (int k = 0; k < 5; ++k)
          n[k] = b[k];
        n[5] = 1;
      }

      /**
       * ib6_particular without the solves: p and n are cubic in r (the
       * moment conditions in d_k = r + 2 - k are a unit-triangular transform
       * of those in 2 - k, with right-hand sides cubic in r), so they are
       * interpolated exactly from their values at r = 0, 1/3, 2/3, 1.
       */
      void
      ib6_particular_cubic(const double r, double p[6], double n[6])
      {
        struct Table
        {
          double p[4][6], n[4][6];
          Table()
          {
            for (int j = 0; j < 4; ++j)
              ib6_particular(j / 3.0, p[j], n[j]);
          }
        };
        static const Table table;
        const double r0 = r, r1 = r - 1.0 / 3, r2 = r - 2.0 / 3, r3 = r - 1;
        // the Lagrange basis of the nodes 0, 1/3, 2/3, 1
        const double L[4] = {r1 * r2 * r3 * (-4.5),
                             r0 * r2 * r3 * 13.5,
                             r0 * r1 * r3 * (-13.5),
                             r0 * r1 * r2 * 4.5};
        for (int k = 0; k < 6; ++k)
          {
            p[k] = L[0] * table.p[0][k] + L[1] * table.p[1][k] +
                   L[2] * table.p[2][k] + L[3] * table.p[3][k];
            n[k] = L[0] * table.n[0][k] + L[1] * table.n[1][k] +
                   L[2] * table.n[2][k] + L[3] * table.n[3][k];
          }
      }

      /** The sum of squares of IB_6: its value at r = 0. */
      double
      ib6_sum_of_squares()
      {
        double p[6], n[6], s = 0;
        ib6_particular(0.0, p, n);
        for (const double w : p)
          s += w * w;
        return s;
      }

      /** floor(x) as an int without a library call (baseline x86-64 has no
       * rounding instruction). */
      inline int
      floor_of(const double x)
      {
        const int i = int(x);
        return x < i ? i - 1 : i;
      }

      /**
       * floor(y) for |y| < 2^51 in double arithmetic only (rounding to the
       * nearest by adding and subtracting 1.5 2^52, then one down if above),
       * so that a loop over points vectorizes without a rounding instruction.
       */
      inline double
      floor_in_doubles(const double y)
      {
        constexpr double magic   = 6755399441055744.0; // 1.5 * 2^52
        const double     nearest = (y + magic) - magic;
        return nearest - (nearest > y ? 1.0 : 0.0);
      }
    } // namespace

    Kernel::Kernel(const std::string &name, const std::string &parameter)
        : kernel_name(name)
    {
      if (name == "PIECEWISE_LINEAR")
        type = Type::piecewise_linear, n_points = 2;
      else if (name == "IB_3")
        type = Type::ib_3, n_points = 3;
      else if (name == "IB_4")
        type = Type::ib_4, n_points = 4;
      else if (name == "IB_6")
        type = Type::ib_6, n_points = 6;
      else if (name == "BSPLINE_3")
        type = Type::bspline_3, n_points = 3;
      else if (name == "BSPLINE_4")
        type = Type::bspline_4, n_points = 4;
      else
        {
          std::string all;
          for (const auto &n : names())
            all += (all.empty() ? "" : ", ") + n;
          throw InputError(parameter + " = " + name +
                           ": unknown kernel; the kernels are " + all);
        }
    }

    std::vector<std::string>
    Kernel::names()
    {
      return {
        "PIECEWISE_LINEAR", "IB_3", "IB_4", "IB_6", "BSPLINE_3", "BSPLINE_4"};
    }

    double
    Kernel::value(const double x) const
    {
      const double r = std::abs(x);
      switch (type)
        {
          case Type::piecewise_linear:
            return r < 1 ? 1 - r : 0;
          case Type::ib_3:
            if (r < 0.5)
              return (1 + std::sqrt(1 - 3 * r * r)) / 3;
            if (r < 1.5)
              return (5 - 3 * r -
                      std::sqrt(std::max(0.0, 1 - 3 * (1 - r) * (1 - r)))) /
                     6;
            return 0;
          case Type::ib_4:
            if (r < 1)
              return (3 - 2 * r + std::sqrt(1 + 4 * r - 4 * r * r)) / 8;
            if (r < 2)
              return (5 - 2 * r -
                      std::sqrt(std::max(0.0, -7 + 12 * r - 4 * r * r))) /
                     8;
            return 0;
          case Type::bspline_3:
            if (r <= 0.5)
              return 0.75 - r * r;
            if (r <= 1.5)
              return 0.5 * (1.5 - r) * (1.5 - r);
            return 0;
          case Type::bspline_4:
            if (r <= 1)
              return (4 - 6 * r * r + 3 * r * r * r) / 6;
            if (r <= 2)
              return (2 - r) * (2 - r) * (2 - r) / 6;
            return 0;
          case Type::ib_6:
            {
              if (r >= 3)
                return 0;
              // phi(x) is weight k of the shift s = x - floor(x) with
              // x = s + 2 - k
              const double s = x - std::floor(x);
              const int    k = int(std::lround(s + 2 - x));
              double       w[6];
              ib6_weights(s, w);
              return w[k];
            }
        }
      return 0;
    }

    void
    Kernel::ib6_weights(const double r, double *w) const
    {
      static const double C = ib6_sum_of_squares();
      double              p[6], n[6];
      ib6_particular_cubic(r, p, n);
      // |p + t n|^2 = C; of the two roots, the kernel is the one whose
      // smallest weight is largest (the nonnegative, Gaussian-like branch;
      // at r = 0 it is t = 0)
      double a = 0, b = 0, c = -C;
      for (int k = 0; k < 6; ++k)
        {
          a += n[k] * n[k];
          b += 2 * p[k] * n[k];
          c += p[k] * p[k];
        }
      const double root = std::sqrt(std::max(0.0, b * b - 4 * a * c));
      double       best = -1e300;
      for (const double t : {(-b + root) / (2 * a), (-b - root) / (2 * a)})
        {
          double smallest = 1e300;
          for (int k = 0; k < 6; ++k)
            smallest = std::min(smallest, p[k] + t * n[k]);
          if (smallest > best)
            {
              best = smallest;
              for (int k = 0; k < 6; ++k)
                w[k] = p[k] + t * n[k];
            }
        }
    }

    namespace
    {
      /**
       * The weights of one point in closed form per shift: even supports from
       * r = x - floor(x) in [0, 1), odd ones from the offset t in [-1/2, 1/2)
       * of x from its nearest point (one square root at most, where value()
       * needs one per weight). Returns the first index, floor(x - support/2)
       * + 1.
       */
      constexpr int
      support_of(const int type)
      {
        return type == 0 ? 2 : (type == 1 || type == 4) ? 3 : 4;
      }

      /**
       * The first index, floor(x - support/2) + 1, and the shift @p r in
       * [0, 1): x - floor(x) for even supports, x - 1/2 - floor(x - 1/2) for
       * odd ones (whose nearest point, first + 1, is at the offset r - 1/2).
       */
      template <int type>
      inline int
      first_and_shift(const double x, double &r)
      {
        constexpr int support = support_of(type);
        const double  y       = support % 2 == 0 ? x : x - 0.5;
        const double  base    = floor_in_doubles(y);
        r                     = y - base;
        return int(base) - (support % 2 == 0 ? support / 2 - 1 : 0);
      }

      /**
       * The weights of the shift r in closed form (one square root at most,
       * where value() needs one per weight).
       */
      template <int type>
      inline void
      shift_weights(const double r, double *w)
      {
        if constexpr (type == 0) // PIECEWISE_LINEAR
          {
            w[0] = 1 - r;
            w[1] = r;
          }
        else if constexpr (type ==
                           1) // IB_3, t the offset from the nearest point
          {
            const double t = r - 0.5;
            const double q = std::sqrt(std::max(0.0, 1 - 3 * t * t));
            w[0]           = (2 - 3 * t - q) / 6;
            w[1]           = (1 + q) / 3;
            w[2]           = (2 + 3 * t - q) / 6;
          }
        else if constexpr (type == 2) // IB_4
          {
            const double q = std::sqrt(std::max(0.0, 1 + 4 * r - 4 * r * r));
            w[0]           = (3 - 2 * r - q) / 8;
            w[1]           = (3 - 2 * r + q) / 8;
            w[2]           = (1 + 2 * r + q) / 8;
            w[3]           = (1 + 2 * r - q) / 8;
          }
        else if constexpr (type == 3) // BSPLINE_4
          {
            const double s = 1 - r;
            w[0]           = s * s * s / 6;
            w[1]           = (4 - 6 * r * r + 3 * r * r * r) / 6;
            w[2]           = (4 - 6 * s * s + 3 * s * s * s) / 6;
            w[3]           = r * r * r / 6;
          }
        else // BSPLINE_3
          {
            const double t = r - 0.5;
            w[0]           = 0.5 * (0.5 - t) * (0.5 - t);
            w[1]           = 0.75 - t * t;
            w[2]           = 0.5 * (0.5 + t) * (0.5 + t);
          }
      }

      template <int type>
      inline int
      closed_form_weights(const double x, double *w)
      {
        double    r;
        const int first = first_and_shift<type>(x, r);
        shift_weights<type>(r, w);
        return first;
      }

      template <int type>
      IFED_VECTOR_CLONES void
      closed_form_weights(const std::size_t n,
                          const double     *x,
                          int              *first,
                          double           *w)
      {
        // in blocks: the shifts first, then the weights in a loop without
        // branches that the compiler vectorizes
        constexpr int         support = support_of(type);
        constexpr std::size_t block   = 256;
        double                r[block];
        for (std::size_t b = 0; b < n; b += block)
          {
            const std::size_t m = std::min(block, n - b);
            for (std::size_t q = 0; q < m; ++q)
              first[b + q] = first_and_shift<type>(x[b + q], r[q]);
            for (std::size_t q = 0; q < m; ++q)
              shift_weights<type>(r[q], w + (b + q) * support);
          }
      }
    } // namespace

    int
    Kernel::weights(const double x, double *w) const
    {
      switch (type)
        {
          case Type::piecewise_linear:
            return closed_form_weights<0>(x, w);
          case Type::ib_3:
            return closed_form_weights<1>(x, w);
          case Type::ib_4:
            return closed_form_weights<2>(x, w);
          case Type::bspline_4:
            return closed_form_weights<3>(x, w);
          case Type::bspline_3:
            return closed_form_weights<4>(x, w);
          case Type::ib_6:
            break;
        }
      // first = floor(x) - 2: the weights of the shift in one solve
      ib6_weights(x - floor_of(x), w);
      return floor_of(x) - 2;
    }

    void
    Kernel::weights(const std::size_t n,
                    const double     *x,
                    int              *first,
                    double           *w) const
    {
      switch (type)
        {
          case Type::piecewise_linear:
            return closed_form_weights<0>(n, x, first, w);
          case Type::ib_3:
            return closed_form_weights<1>(n, x, first, w);
          case Type::ib_4:
            return closed_form_weights<2>(n, x, first, w);
          case Type::bspline_4:
            return closed_form_weights<3>(n, x, first, w);
          case Type::bspline_3:
            return closed_form_weights<4>(n, x, first, w);
          case Type::ib_6:
            for (std::size_t q = 0; q < n; ++q)
              first[q] = weights(x[q], w + q * n_points);
            return;
        }
    }
  } // namespace coupling
} // namespace ifed
