// ifed-heart tests: fields on a structure part.
#ifndef ifed_tests_structure_helpers_h
#define ifed_tests_structure_helpers_h

#include <deal.II/base/function.h>
#include <deal.II/base/tensor.h>

namespace ifed_tests
{
  /** The homogeneous displacement u = (F - I) X. */
  template <int dim>
  class Homogeneous : public dealii::Function<dim>
  {
  public:
    Homogeneous(const dealii::Tensor<2, dim> &F)
        : dealii::Function<dim>(dim)
        , F(F)
    {
    }
    double
    value(const dealii::Point<dim> &p, const unsigned int c) const override
    {
      double s = -p[c];
      for (unsigned int d = 0; d < dim; ++d)
        s += F[c][d] * p[d];
      return s;
    }

  private:
    const dealii::Tensor<2, dim> F;
  };
} // namespace ifed_tests

#endif
