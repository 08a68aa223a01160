// The regularized delta kernels (coupling::Kernel) against the conditions
// that define them, at 2001 shifts r in [0, 1) (weights(x) at x = r + 7, so
// the first index matters too):
//  - every kernel: sum_j phi(r - j) = 1 and sum_j (r - j) phi(r - j) = 0;
//  - IB_3: sum phi^2 = 1/2; IB_4: sum phi^2 = 3/8 and the even-odd condition
//    (the weights of even and of odd j sum to 1/2 each); IB_6: even-odd,
//    second moment K = 59/60 (1 - sqrt(1 - 3220/3481)), third moment 0,
//    sum phi^2 constant (its value at r = 0);
//  - BSPLINE_3 and BSPLINE_4: second moments 1/4 and 1/3 (constant);
//  - value(x) = the weights, and phi is continuous: the largest jump
//    |phi(x + 1e-9) - phi(x - 1e-9)| over the breakpoints is below 1e-7
//    (a kernel with a jump of size J fails it by J).
// Tolerances: 1e-13 for sums of at most six terms of order one (round-off
// ~1e-16 per term, and IB_6's weights come from a 5x5 solve with a
// condition number ~1e3).
#include <ifed/base/exceptions.h>
#include <ifed/coupling/kernel.h>

#include <cmath>

#include "../tests.h"

using ifed::coupling::Kernel;

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  ifed_tests::initlog();
  const double K = 59.0 / 60.0 * (1.0 - std::sqrt(1.0 - 3220.0 / 3481.0));
  for (const auto &name : Kernel::names())
    {
      const Kernel kernel(name);
      double sum_err = 0, m1_err = 0, sq_min = 1e9, sq_max = -1e9, even_err = 0,
             m2_min = 1e9, m2_max = -1e9, m3_err = 0, value_err = 0, jump = 0;
      double w[Kernel::max_support];
      for (unsigned int n = 0; n <= 2000; ++n)
        {
          const double r     = std::min(n / 2000.0, 1.0 - 1e-12);
          const double x     = 7 + r;
          const int    first = kernel.weights(x, w);
          double       s = 0, m1 = 0, m2 = 0, m3 = 0, sq = 0, even = 0;
          for (unsigned int k = 0; k < kernel.support(); ++k)
            {
              const double d = x - (first + int(k));
              s += w[k];
              m1 += d * w[k];
              m2 += d * d * w[k];
              m3 += d * d * d * w[k];
              sq += w[k] * w[k];
              if ((first + int(k)) % 2 == 0)
                even += w[k];
              value_err = std::max(value_err, std::abs(kernel.value(d) - w[k]));
            }
          sum_err  = std::max(sum_err, std::abs(s - 1));
          m1_err   = std::max(m1_err, std::abs(m1));
          m3_err   = std::max(m3_err, std::abs(m3));
          even_err = std::max(even_err, std::abs(even - 0.5));
          sq_min   = std::min(sq_min, sq);
          sq_max   = std::max(sq_max, sq);
          m2_min   = std::min(m2_min, m2);
          m2_max   = std::max(m2_max, m2);
        }
      // continuity at the breakpoints (integers and half-integers)
      for (int b = -6; b <= 6; ++b)
        jump = std::max(jump,
                        std::abs(kernel.value(0.5 * b + 1e-9) -
                                 kernel.value(0.5 * b - 1e-9)));
      const auto yes = [](const bool ok) { return ifed_tests::yes(ok); };
      dealii::deallog << name << ": sum 1 " << yes(sum_err < 1e-13)
                      << ", first moment 0 " << yes(m1_err < 1e-13)
                      << ", value() = weights() " << yes(value_err < 1e-13)
                      << ", continuous " << yes(jump < 1e-7);
      if (name == "IB_3")
        dealii::deallog << ", sum of squares 1/2 "
                        << yes(std::abs(sq_min - 0.5) < 1e-13 &&
                               std::abs(sq_max - 0.5) < 1e-13);
      if (name == "IB_4")
        dealii::deallog << ", sum of squares 3/8 "
                        << yes(std::abs(sq_min - 0.375) < 1e-13 &&
                               std::abs(sq_max - 0.375) < 1e-13)
                        << ", even-odd " << yes(even_err < 1e-13);
      if (name == "IB_6")
        dealii::deallog << ", even-odd " << yes(even_err < 1e-13)
                        << ", second moment K "
                        << yes(std::abs(m2_min - K) < 1e-13 &&
                               std::abs(m2_max - K) < 1e-13)
                        << ", third moment 0 " << yes(m3_err < 1e-13)
                        << ", sum of squares constant "
                        << yes(sq_max - sq_min < 1e-13);
      if (name == "BSPLINE_3" || name == "BSPLINE_4")
        {
          const double m = name == "BSPLINE_3" ? 0.25 : 1.0 / 3.0;
          dealii::deallog << ", second moment "
                          << (name == "BSPLINE_3" ? "1/4 " : "1/3 ")
                          << yes(std::abs(m2_min - m) < 1e-13 &&
                                 std::abs(m2_max - m) < 1e-13);
        }
      dealii::deallog << std::endl;
    }
  try
    {
      Kernel bad("IB_5");
    }
  catch (const ifed::InputError &e)
    {
      dealii::deallog << e.what() << std::endl;
    }
}
