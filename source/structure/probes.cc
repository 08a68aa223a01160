// ifed-heart: material points of a structure part.
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature.h>

#include <deal.II/fe/fe_values.h>

#include <ifed/base/exceptions.h>
#include <ifed/structure/probes.h>

namespace ifed
{
  namespace structure
  {
    namespace
    {
      /** Unit-cell coordinates of @p x in the straight simplex of @p cell. */
      template <int dim>
      Point<dim>
      affine_unit_point(const typename Triangulation<dim>::cell_iterator &cell,
                        const Point<dim>                                 &x)
      {
        Tensor<2, dim> M;
        for (unsigned int k = 0; k < dim; ++k)
          for (unsigned int d = 0; d < dim; ++d)
            M[d][k] = cell->vertex(k + 1)[d] - cell->vertex(0)[d];
        return Point<dim>(invert(M) * (x - cell->vertex(0)));
      }

      template <int dim>
      bool
      inside_unit_simplex(const Point<dim> &xi, const double tol)
      {
        double sum = 0;
        for (unsigned int d = 0; d < dim; ++d)
          {
            if (xi[d] < -tol)
              return false;
            sum += xi[d];
          }
        return sum <= 1 + tol;
      }
    } // namespace

    template <int dim>
    struct MeshProbes<dim>::Located
    {
      unsigned int                                   index;
      typename DoFHandler<dim>::active_cell_iterator cell;
      std::unique_ptr<FEValues<dim>>                 fev;
    };

    template <int dim>
    MeshProbes<dim>::MeshProbes(const Part<dim>          &part_,
                                const std::vector<Probe> &probes)
        : part(part_)
        , n_probes(probes.size())
    {
      const MPI_Comm     comm = part.dof_handler.get_communicator();
      const unsigned int rank = Utilities::MPI::this_mpi_process(comm);
      for (unsigned int i = 0; i < probes.size(); ++i)
        {
          Point<dim> X;
          for (unsigned int d = 0; d < dim; ++d)
            X[d] = probes[i].position[d];
          unsigned int found = numbers::invalid_unsigned_int;
          auto         loc   = std::make_unique<Located>();
          for (const auto &cell : part.dof_handler.active_cell_iterators())
            if (cell->is_locally_owned())
              {
                const Point<dim> xi = affine_unit_point<dim>(cell, X);
                if (!inside_unit_simplex(xi, 1e-10))
                  continue;
                const Quadrature<dim> q(std::vector<Point<dim>>(1, xi),
                                        std::vector<double>(1, 1.0));
                loc->index = i;
                loc->cell  = cell;
                loc->fev =
                  std::make_unique<FEValues<dim>>(*part.mapping,
                                                  *part.fe,
                                                  q,
                                                  update_values |
                                                    update_quadrature_points);
                found = rank;
                break;
              }
          const unsigned int owner = Utilities::MPI::min(found, comm);
          require(owner != numbers::invalid_unsigned_int,
                  "Structure/Measurements/Probes: probe <" + probes[i].name +
                    "> lies outside the mesh");
          Point<dim> x;
          if (owner == rank)
            {
              loc->fev->reinit(loc->cell);
              x = loc->fev->quadrature_point(0);
              here.push_back(std::move(loc));
            }
          for (unsigned int d = 0; d < dim; ++d)
            x[d] = Utilities::MPI::sum(owner == rank ? x[d] : 0.0, comm);
          reference.push_back(x);
        }
    }

    template <int dim>
    MeshProbes<dim>::~MeshProbes() = default;

    template <int dim>
    std::vector<Tensor<1, dim>>
    MeshProbes<dim>::displacements(const TrilinosWrappers::MPI::Vector &u) const
    {
      std::vector<double> values(n_probes * dim, 0.0);
      for (const auto &loc : here)
        {
          loc->fev->reinit(loc->cell);
          std::vector<Tensor<1, dim>> v(1);
          (*loc->fev)[FEValuesExtractors::Vector(0)].get_function_values(u, v);
          for (unsigned int d = 0; d < dim; ++d)
            values[loc->index * dim + d] = v[0][d];
        }
      Utilities::MPI::sum(values, part.dof_handler.get_communicator(), values);
      std::vector<Tensor<1, dim>> out(n_probes);
      for (unsigned int i = 0; i < n_probes; ++i)
        for (unsigned int d = 0; d < dim; ++d)
          out[i][d] = values[i * dim + d];
      return out;
    }

    template class MeshProbes<2>;
    template class MeshProbes<3>;
  } // namespace structure
} // namespace ifed
