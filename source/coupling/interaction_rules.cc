// ifed-heart: the elemental coupling's rules per element (by degree, by
// spacing).
#include <deal.II/base/quadrature_lib.h>

#include <ifed/coupling/interaction_rules.h>

#include <cmath>

namespace ifed
{
  namespace coupling
  {
    using namespace dealii;

    template <int dim>
    Quadrature<dim>
    collapsed_gauss_rule(const unsigned int m)
    {
      const QGauss<1>         g(m);
      std::vector<Point<dim>> points;
      std::vector<double>     weights;
      for (unsigned int a = 0; a < m; ++a)
        for (unsigned int b = 0; b < m; ++b)
          for (unsigned int c = 0; c < (dim == 3 ? m : 1u); ++c)
            {
              const double s0 = g.point(a)[0], s1 = g.point(b)[0],
                           s2 = dim == 3 ? g.point(c)[0] : 0.0;
              Point<dim> x;
              x[0]     = s0;
              x[1]     = s1 * (1 - s0);
              double w = g.weight(a) * g.weight(b) * (1 - s0);
              if (dim == 3)
                {
                  x[dim - 1] = s2 * (1 - s0) * (1 - s1);
                  w *= g.weight(c) * (1 - s0) * (1 - s1);
                }
              points.push_back(x);
              weights.push_back(w);
            }
      return Quadrature<dim>(points, weights);
    }

    template <int dim>
    Quadrature<dim>
    degree_rule(const unsigned int m)
    {
      const unsigned int max_symmetric = dim == 2 ? 7u : 5u;
      if (m <= max_symmetric)
        return QWitherdenVincentSimplex<dim>(m);
      Quadrature<dim> best = collapsed_gauss_rule<dim>(m);
      for (unsigned int copies = 2; copies <= 8; copies *= 2)
        {
          const unsigned int m_sub = (m + copies - 1) / copies;
          if (m_sub > max_symmetric)
            continue;
          const QIteratedSimplex<dim> iterated(
            QWitherdenVincentSimplex<dim>(m_sub), copies);
          if (iterated.size() < best.size())
            best = iterated;
        }
      return best;
    }

    template <int dim>
    Quadrature<dim>
    spacing_rule(const unsigned int m, const unsigned int min_degree)
    {
      const double needed = std::pow(double(m), dim) / (dim == 2 ? 2.0 : 6.0);
      const unsigned int max_n = dim == 2 ? 7u : 5u;
      Quadrature<dim>    best  = collapsed_gauss_rule<dim>(m);
      for (unsigned int copies = 1; copies <= 8; copies *= 2)
        for (unsigned int n = 1; n <= max_n; ++n)
          for (const bool odd : {true, false})
            if ((odd ? 2 * n - 1 : 2 * n) >= min_degree)
              {
                const QWitherdenVincentSimplex<dim> base(n, odd);
                const double size = base.size() * std::pow(double(copies), dim);
                if (size >= needed && size < best.size())
                  best =
                    copies == 1
                      ? Quadrature<dim>(base)
                      : Quadrature<dim>(QIteratedSimplex<dim>(base, copies));
              }
      return best;
    }

    template Quadrature<2>
    collapsed_gauss_rule<2>(unsigned int);
    template Quadrature<3>
    collapsed_gauss_rule<3>(unsigned int);
    template Quadrature<2>
    degree_rule<2>(unsigned int);
    template Quadrature<3>
    degree_rule<3>(unsigned int);
    template Quadrature<2>
    spacing_rule<2>(unsigned int, unsigned int);
    template Quadrature<3>
    spacing_rule<3>(unsigned int, unsigned int);
  } // namespace coupling
} // namespace ifed
