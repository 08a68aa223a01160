// The elemental coupling's rules per element (coupling::degree_rule,
// coupling::spacing_rule) on the reference triangle and tetrahedron, for P1
// and P2 (p = 1, 2) and every m from p + 1 to 16 (2D) or 10 (3D):
//  - both: positive weights, points inside the simplex, and exact for every
//    monomial of degree <= 2p (what the coupling needs: the P_p force
//    density's total and the L2 projection of a P_p velocity on affine
//    elements); the rule by degree for m <= 7 (2D) or 5 (3D), a single
//    Witherden-Vincent rule, also to degree 2m - 1;
//  - the rule by spacing: at least m^dim / dim! points and no more than the
//    rule by degree.
// Exact integrals: int x^a y^b = a! b! / (a + b + 2)! (and c!, + 3 in 3D).
// Tolerance 1e-12 relative: sums of at most ~5000 positive terms of order
// one (round-off ~1e-16 per term) against integrals no smaller than 1e-9.
#include <deal.II/base/quadrature.h>

#include <ifed/coupling/interaction_rules.h>

#include <cmath>

#include "../tests.h"

namespace
{
  double
  factorial(const unsigned int n)
  {
    return n < 2 ? 1.0 : n * factorial(n - 1);
  }

  /** The largest relative error over the monomials of degree <= @p degree. */
  template <int dim>
  double
  moment_error(const dealii::Quadrature<dim> &q, const unsigned int degree)
  {
    double worst = 0;
    for (unsigned int a = 0; a <= degree; ++a)
      for (unsigned int b = 0; a + b <= degree; ++b)
        for (unsigned int c = 0; c <= (dim == 3 ? degree - a - b : 0u); ++c)
          {
            const double exact = factorial(a) * factorial(b) * factorial(c) /
                                 factorial(a + b + c + dim);
            double sum = 0;
            for (unsigned int k = 0; k < q.size(); ++k)
              sum += q.weight(k) * std::pow(q.point(k)[0], a) *
                     std::pow(q.point(k)[1], b) *
                     (dim == 3 ? std::pow(q.point(k)[dim - 1], c) : 1.0);
            worst = std::max(worst, std::abs(sum - exact) / exact);
          }
    return worst;
  }

  /** Positive weights and points inside the reference simplex. */
  template <int dim>
  bool
  positive_inside(const dealii::Quadrature<dim> &q)
  {
    for (unsigned int k = 0; k < q.size(); ++k)
      {
        double sum = 0;
        for (unsigned int d = 0; d < dim; ++d)
          {
            sum += q.point(k)[d];
            if (q.point(k)[d] < -1e-14)
              return false;
          }
        if (!(q.weight(k) > 0) || sum > 1 + 1e-14)
          return false;
      }
    return true;
  }

  template <int dim>
  void
  check(const unsigned int p)
  {
    const unsigned int m_max         = dim == 2 ? 16 : 10,
                       max_symmetric = dim == 2 ? 7 : 5;
    bool inside = true, exact = true, exact_degree = true, enough = true,
         fewer = true;
    for (unsigned int m = p + 1; m <= m_max; ++m)
      {
        const dealii::Quadrature<dim> by_degree =
          ifed::coupling::degree_rule<dim>(m);
        const dealii::Quadrature<dim> by_spacing =
          ifed::coupling::spacing_rule<dim>(m, 2 * p);
        inside =
          inside && positive_inside(by_degree) && positive_inside(by_spacing);
        exact = exact && moment_error(by_degree, 2 * p) < 1e-12 &&
                moment_error(by_spacing, 2 * p) < 1e-12;
        exact_degree =
          exact_degree &&
          (m > max_symmetric || moment_error(by_degree, 2 * m - 1) < 1e-12);
        enough = enough &&
                 by_spacing.size() >= std::pow(double(m), dim) / factorial(dim);
        fewer = fewer && by_spacing.size() <= by_degree.size();
      }
    dealii::deallog << dim << "D, P" << p << ": positive and inside "
                    << ifed_tests::ok(inside) << ", exact to degree " << 2 * p
                    << ' ' << ifed_tests::ok(exact)
                    << ", single rules by degree exact to 2m - 1 "
                    << ifed_tests::ok(exact_degree)
                    << ", by spacing m^dim/dim! points or more "
                    << ifed_tests::ok(enough)
                    << ", by spacing no more than by degree "
                    << ifed_tests::ok(fewer) << std::endl;
  }
} // namespace

int
main()
{
  ifed_tests::initlog();
  for (const unsigned int p : {1u, 2u})
    {
      check<2>(p);
      check<3>(p);
    }
}
