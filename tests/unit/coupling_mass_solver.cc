// The consistent mass solves of the elemental coupling (MassSolver): the L2
// projection of a field that the finite element space contains returns the
// field. For f = constant and f = a linear function of X, the right-hand
// side b_i = int phi_i f dX is computed here with FEValues (not by the code
// under test) and M x = b must give x = f at the nodes. Both
// preconditioners: the profile Cholesky factor (on one rank, where it is the
// exact inverse: at most one CG iteration; on two ranks, whose blocks couple,
// the diagonal is chosen) and the diagonal, in 2D (triangles) and 3D
// (tetrahedra), P1 and P2, on 1 and 2 ranks.
// Tolerance: CG stops at |b - M x| <= 1e-12 |b|; the mass matrix's
// condition number on these meshes is below 1e3 (P2 with the diagonal:
// about 40 iterations), so the nodal error is below ~1e-9 relative to |f|;
// a wrong matrix, factor or ordering gives an error of order 1.
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_generator.h>

#include <ifed/coupling/mass_solver.h>
#include <ifed/structure/part.h>

#include "../tests.h"

using namespace dealii;
using namespace ifed::structure;

namespace
{
  template <int dim>
  Triangulation<dim>
  box_mesh()
  {
    Triangulation<dim>        quads, simplices;
    std::vector<unsigned int> subdivisions(dim, dim == 2 ? 6 : 3);
    subdivisions[0] *= 2;
    Point<dim> upper;
    for (unsigned int d = 0; d < dim; ++d)
      upper[d] = d == 0 ? 2.0 : 1.0;
    GridGenerator::subdivided_hyper_rectangle(quads,
                                              subdivisions,
                                              Point<dim>(),
                                              upper);
    GridGenerator::convert_hypercube_to_simplex_mesh(quads, simplices);
    return simplices;
  }

  /** f_c(X) = 1 + c (constant) or 0.5 + X_0 - 2 c X_{dim-1} (linear). */
  template <int dim>
  double
  field(const Point<dim> &X, const unsigned int c, const bool linear)
  {
    return linear ? 0.5 + X[0] - 2.0 * c * X[dim - 1] : 1.0 + c;
  }

  template <int dim>
  void
  check(const unsigned int degree, const bool allow_factor)
  {
    const MPI_Comm      comm = MPI_COMM_WORLD;
    StructureParameters prm;
    prm.degree            = degree;
    prm.quadrature_points = degree + 1;
    prm.length_unit       = 1.0;
    MaterialParameters m;
    m.law            = Law::neo_hookean;
    prm.materials[0] = m;
    prm.fibre_rule   = "constant";
    Part<dim> part(prm, comm);
    part.setup(box_mesh<dim>());
    ifed::coupling::MassSolver<dim> solver;
    solver.initialize(part, degree + 1, allow_factor);
    const std::string name = std::to_string(dim) + "D P" +
                             std::to_string(degree) +
                             (solver.uses_factor() ? " factor" : " diagonal");
    for (const bool linear : {false, true})
      {
        // b_i = int phi_i f_c(i) dX, with a rule exact for these degrees
        TrilinosWrappers::MPI::Vector b(part.owned, comm), x(part.owned, comm);
        const QGaussSimplex<dim>      quad(degree + 2);
        FEValues<dim>                 fev(*part.mapping,
                          *part.fe,
                          quad,
                          update_values | update_JxW_values |
                            update_quadrature_points);
        std::vector<types::global_dof_index> ind(part.fe->n_dofs_per_cell());
        for (const auto &cell : part.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              fev.reinit(cell);
              cell->get_dof_indices(ind);
              for (unsigned int i = 0; i < ind.size(); ++i)
                {
                  const unsigned int c   = part.component[i];
                  double             sum = 0;
                  for (unsigned int q = 0; q < quad.size(); ++q)
                    sum += fev.shape_value_component(i, q, c) *
                           field<dim>(fev.quadrature_point(q), c, linear) *
                           fev.JxW(q);
                  b(ind[i]) += sum;
                }
            }
        b.compress(VectorOperation::add);
        const unsigned int iterations = solver.solve(b, x, 1e-12);
        // the nodal values: f at the reference position of each owned node
        double             error   = 0;
        const unsigned int n_nodes = ind.size() / dim;
        for (const auto &cell : part.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              cell->get_dof_indices(ind);
              for (unsigned int a = 0; a < n_nodes; ++a)
                {
                  Point<dim> X;
                  for (unsigned int d = 0; d < dim; ++d)
                    X[d] = part.reference_position
                             [ind[part.fe->component_to_system_index(d, a)]];
                  for (unsigned int c = 0; c < dim; ++c)
                    {
                      const auto g =
                        ind[part.fe->component_to_system_index(c, a)];
                      if (part.owned.is_element(g))
                        error =
                          std::max(error,
                                   std::abs(x[g] - field<dim>(X, c, linear)));
                    }
                }
            }
        error               = Utilities::MPI::max(error, comm);
        const bool one_rank = Utilities::MPI::n_mpi_processes(comm) == 1;
        if (Utilities::MPI::this_mpi_process(comm) == 0)
          {
            deallog << name << (linear ? " linear" : " constant")
                    << ": projection exact: " << ifed_tests::yes(error <= 1e-9)
                    << std::endl;
            if (solver.uses_factor() && one_rank)
              deallog << name << (linear ? " linear" : " constant")
                      << ": one iteration with the exact factor: "
                      << ifed_tests::yes(iterations <= 1) << std::endl;
            if (!(error <= 1e-9))
              std::cout << name << ": error " << error << " iterations "
                        << iterations << "\n";
          }
      }
  }
} // namespace

int
main(int argc, char **argv)
{
  Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  if (Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
    ifed_tests::initlog();
  for (const unsigned int degree : {1u, 2u})
    for (const bool allow_factor : {true, false})
      {
        check<2>(degree, allow_factor);
        check<3>(degree, allow_factor);
      }
}
