#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/timer.h>

#include <deal.II/fe/fe_values.h>

#include <ifed/coupling/immersed_part.h>
#include <ifed/coupling/interaction_rules.h>
#include <ifed/structure/mesh.h>

#include <cmath>

#include <Epetra_Vector.h>

namespace ifed
{
  namespace coupling
  {
    using namespace dealii;

    namespace
    {
      /** The rule on a boundary face of a simplex with m points per direction.
       */
      template <int dim>
      Quadrature<dim - 1>
      face_rule(const unsigned int m)
      {
        if constexpr (dim == 2)
          return QGauss<1>(m);
        else
          return degree_rule<dim - 1>(m);
      }

      /**
       * f(NN) with the nodes per cell of the simplex elements (P1, P2 in 2D
       * and 3D: 3, 6, 4, 10) known at compile time, so that the loops over
       * a cell's nodes unroll and its sums stay in registers; f(0) (the
       * count at run time) for any other element.
       */
      template <class F>
      void
      with_cell_nodes(const unsigned int n, const F &f)
      {
        switch (n)
          {
            case 3:
              return f(std::integral_constant<unsigned int, 3>());
            case 4:
              return f(std::integral_constant<unsigned int, 4>());
            case 6:
              return f(std::integral_constant<unsigned int, 6>());
            case 10:
              return f(std::integral_constant<unsigned int, 10>());
            default:
              return f(std::integral_constant<unsigned int, 0>());
          }
      }
    } // namespace

    template <int dim>
    typename ImmersedPart<dim>::ElementRule
    ImmersedPart<dim>::element_rule(
      const typename DoFHandler<dim>::active_cell_iterator &cell,
      const double                                          size_in_cells)
    {
      const unsigned int m =
        std::max(sp.degree + 1,
                 (unsigned int)std::ceil(prm.point_density * size_in_cells -
                                         1e-12));
      CellRule &entry = cell_rules[cell->active_cell_index()];
      if (entry.m == m)
        return ElementRule{entry.N, &entry.JxW};
      auto &fev = element_rules[m];
      if (!fev)
        {
          const Quadrature<dim> rule = prm.points_by_spacing
                                         ? spacing_rule<dim>(m, 2 * sp.degree)
                                         : degree_rule<dim>(m);
          fev                        = std::make_unique<FEValues<dim>>(
            *part.mapping, *part.fe, rule, update_values | update_JxW_values);
          // the shape values do not depend on the cell (FE_SimplexP)
          fev->reinit(cell);
          std::vector<double> &N = rule_shape_values[m];
          N.resize(fev->n_quadrature_points * n_cell_nodes);
          for (unsigned int q = 0; q < fev->n_quadrature_points; ++q)
            for (unsigned int a = 0; a < n_cell_nodes; ++a)
              N[q * n_cell_nodes + a] = fev->shape_value_component(
                part.fe->component_to_system_index(0, a), q, 0);
        }
      fev->reinit(cell);
      entry.m = m;
      entry.N = &rule_shape_values[m];
      entry.JxW.assign(fev->get_JxW_values().begin(),
                       fev->get_JxW_values().end());
      return ElementRule{entry.N, &entry.JxW};
    }

    template <int dim>
    double
    ImmersedPart<dim>::deformed_size(const double *x) const
    {
      // the largest vertex distance (vertex nodes come first in FE_SimplexP)
      double size = 0;
      for (unsigned int a = 0; a <= dim; ++a)
        for (unsigned int b = a + 1; b <= dim; ++b)
          {
            double d2 = 0;
            for (unsigned int c = 0; c < dim; ++c)
              d2 += (x[a * dim + c] - x[b * dim + c]) *
                    (x[a * dim + c] - x[b * dim + c]);
            size = std::max(size, std::sqrt(d2));
          }
      return size;
    }

    template <int dim>
    void
    ImmersedPart<dim>::setup_elemental()
    {
      n_cell_nodes = part.fe->n_dofs_per_cell() / dim;
      ghost_sums   = std::make_unique<Epetra_Vector>(
        part.reference_position.trilinos_partitioner());
      cell_rules.assign(part.tria.n_active_cells(), CellRule());
    }

    template <int dim>
    void
    ImmersedPart<dim>::elemental_points(const TrilinosWrappers::MPI::Vector &u)
    {
      points.X.clear();
      points.first.resize(part.local.cells.size());
      points.rules.resize(part.local.cells.size());
      const double *X0 = part.reference_position.trilinos_vector()[0];
      const double *du = u.trilinos_vector()[0];
      with_cell_nodes(n_cell_nodes, [&](auto node_count) {
        constexpr unsigned int NN = decltype(node_count)::value;
        const unsigned int     nn = NN > 0 ? NN : n_cell_nodes, n = nn * dim;
        std::vector<double>    x(n);
        for (std::size_t k = 0; k < part.local.cells.size(); ++k)
          {
            const int *dofs = &part.local.cell_dofs[k * n];
            for (unsigned int i = 0; i < n; ++i)
              x[i] = X0[dofs[i]] + du[dofs[i]];
            const ElementRule rule =
              element_rule(part.local.cells[k],
                           deformed_size(x.data()) / fluid.cell_size());
            points.first[k]      = points.X.size();
            points.rules[k]      = rule;
            const std::size_t nq = rule.n_points();
            points.X.resize(points.X.size() + nq);
            Point<dim>   *X = &points.X[points.first[k]];
            const double *N = rule.N->data();
            for (unsigned int q = 0; q < nq; ++q, N += nn)
              {
                // summed in registers (X may alias N and x for the compiler)
                double sum[dim] = {};
                for (unsigned int a = 0; a < nn; ++a)
                  for (unsigned int c = 0; c < dim; ++c)
                    sum[c] += N[a] * x[a * dim + c];
                for (unsigned int c = 0; c < dim; ++c)
                  X[q][c] = sum[c];
              }
          }
      });
    }

    template <int dim>
    void
    ImmersedPart<dim>::mass_solve(const TrilinosWrappers::MPI::Vector &b,
                                  TrilinosWrappers::MPI::Vector       &x,
                                  SolveHistory                        &history)
    {
      Timer timer;
      if (!prm.consistent_mass)
        {
          for (const auto i : part.owned)
            x[i] = b[i] / part.lumped_mass[i];
          x.compress(VectorOperation::insert);
          return;
        }
      // x comes in as the last step's solution of the same system; with the
      // one before it, the first guess 2 x^n - x^{n-1} is closer by a
      // factor of order dt, so CG needs fewer iterations to the tolerance
      if (history.n_solutions >= 2)
        {
          x.sadd(2.0, -1.0, history.previous); // 2 x^n - x^{n-1}
          history.previous.sadd(0.5, 0.5, x);  // x^n
        }
      else
        {
          if (history.n_solutions == 0)
            history.previous.reinit(x);
          history.previous = x;
        }
      ++history.n_solutions;
      mass_cg_iterations += mass_solver.solve(b, x, 1e-12);
      mass_solve_seconds += timer.wall_time();
      ++mass_solves;
    }

    template <int dim>
    void
    ImmersedPart<dim>::setup_boundary_faces()
    {
      boundary_faces.clear();
      std::map<unsigned int, std::unique_ptr<FEFaceValues<dim>>>
        rules; // by points per direction
      for (std::size_t k = 0; k < part.local.cells.size(); ++k)
        for (const unsigned int f : part.local.cells[k]->face_indices())
          if (part.local.cells[k]->at_boundary(f))
            {
              const double size = part.local.cells[k]->face(f)->diameter();
              const unsigned int m =
                std::max(sp.degree + 1,
                         (unsigned int)std::ceil(prm.point_density * size /
                                                   fluid.cell_size() -
                                                 1e-12));
              auto &fev = rules[m];
              if (!fev)
                fev = std::make_unique<FEFaceValues<dim>>(
                  *part.mapping,
                  *part.fe,
                  face_rule<dim>(m),
                  update_values | update_gradients | update_normal_vectors |
                    update_JxW_values | update_quadrature_points);
              fev->reinit(part.local.cells[k], f);
              BoundaryFace       face;
              const unsigned int nq = fev->n_quadrature_points;
              face.cell             = k;
              face.N.resize(nq * n_cell_nodes);
              face.grad_N.resize(nq * n_cell_nodes);
              for (unsigned int q = 0; q < nq; ++q)
                {
                  face.normal.push_back(fev->normal_vector(q));
                  face.JxW.push_back(fev->JxW(q));
                  for (unsigned int a = 0; a < n_cell_nodes; ++a)
                    {
                      const unsigned int i =
                        part.fe->component_to_system_index(0, a);
                      face.N[q * n_cell_nodes + a] =
                        fev->shape_value_component(i, q, 0);
                      face.grad_N[q * n_cell_nodes + a] =
                        fev->shape_grad_component(i, q, 0);
                    }
                }
              face.G =
                part.reference_gradients_at(fev->get_quadrature_points());
              boundary_faces.push_back(std::move(face));
            }
    }

    template <int dim>
    void
    ImmersedPart<dim>::split_boundary_forces(
      const TrilinosWrappers::MPI::Vector &u)
    {
      // b = int (div P) phi - int_boundary (P N) phi: the interior load adds
      // the boundary integral back, the boundary points carry -P N dA
      const double      *X0 = part.reference_position.trilinos_vector()[0];
      const double      *du = u.trilinos_vector()[0];
      const unsigned int n  = n_cell_nodes * dim;
      surface.X.clear();
      surface.V.clear();
      ghost_sums->PutScalar(0.0);
      double             *sums = ghost_sums->Values();
      std::vector<double> x(n), uc(n), local(n);
      structure::on_every_rank(comm, [&]() {
        for (const auto &face : boundary_faces)
          {
            const auto &cell = part.local.cells[face.cell];
            const int  *dofs = &part.local.cell_dofs[face.cell * n];
            for (unsigned int i = 0; i < n; ++i)
              {
                uc[i] = du[dofs[i]];
                x[i]  = X0[dofs[i]] + uc[i];
              }
            const unsigned int           id    = cell->material_id();
            const structure::Material   &mat   = part.material(id);
            const double                 gamma = part.active_fibre_strain(id);
            const structure::FibreFrame &frame = part.fibre_frames(cell)[0];
            std::fill(local.begin(), local.end(), 0.0);
            for (unsigned int q = 0; q < face.JxW.size(); ++q)
              {
                const double         *N  = &face.N[q * n_cell_nodes];
                const Tensor<1, dim> *dN = &face.grad_N[q * n_cell_nodes];
                Tensor<2, dim>        F  = unit_symmetric_tensor<dim>();
                Point<dim>            X;
                for (unsigned int a = 0; a < n_cell_nodes; ++a)
                  for (unsigned int c = 0; c < dim; ++c)
                    {
                      X[c] += N[a] * x[a * dim + c];
                      F[c] += uc[a * dim + c] * dN[a];
                    }
                Tensor<2, 3> P;
                structure::mesh_stress<dim>(mat,
                                            F,
                                            face.G.empty() ? nullptr
                                                           : &face.G[q],
                                            frame,
                                            gamma,
                                            sp.active_tension,
                                            P,
                                            nullptr,
                                            dim == 2);
                Tensor<1, dim> T;
                for (unsigned int c = 0; c < dim; ++c)
                  for (unsigned int d = 0; d < dim; ++d)
                    T[c] += P[c][d] * face.normal[q][d];
                for (unsigned int a = 0; a < n_cell_nodes; ++a)
                  for (unsigned int c = 0; c < dim; ++c)
                    local[a * dim + c] += T[c] * N[a] * face.JxW[q];
                surface.X.push_back(X);
                surface.V.push_back(-face.JxW[q] * T);
              }
            for (unsigned int i = 0; i < n; ++i)
              sums[dofs[i]] += local[i];
          }
      });
      part.export_sums(*ghost_sums, interior_load);
      interior_load.add(1.0, load);
    }

    template <int dim>
    void
    ImmersedPart<dim>::spread_elemental(std::array<std::vector<double>, 3> &w)
    {
      // F = M^-1 b, evaluated at the points, times their JxW (split: b
      // without its boundary term, and the boundary points' tractions)
      mass_solve(prm.split_forces ? interior_load : load,
                 force_density,
                 force_density_history);
      part.import_ghosts(force_density, ghosted_work);
      const double                *F = ghosted_work.trilinos_vector()[0];
      std::vector<Tensor<1, dim>> &V = point_values;
      V.resize(points.X.size());
      with_cell_nodes(n_cell_nodes, [&](auto node_count) {
        constexpr unsigned int NN = decltype(node_count)::value;
        const unsigned int     nn = NN > 0 ? NN : n_cell_nodes, n = nn * dim;
        for (std::size_t k = 0; k < part.local.cells.size(); ++k)
          {
            const int    *dofs = &part.local.cell_dofs[k * n];
            const auto   &JxW  = *points.rules[k].JxW;
            const double *N    = points.rules[k].N->data();
            for (unsigned int q = 0; q < JxW.size(); ++q, N += nn)
              {
                Tensor<1, dim> v;
                for (unsigned int a = 0; a < nn; ++a)
                  for (unsigned int c = 0; c < dim; ++c)
                    v[c] += N[a] * F[dofs[a * dim + c]];
                V[points.first[k] + q] = v * JxW[q];
              }
          }
      });
      if (prm.split_forces)
        std::copy(surface.V.begin(),
                  surface.V.end(),
                  V.end() - surface.V.size());
      transfer->spread_into_wide(V, w);
    }

    template <int dim>
    void
    ImmersedPart<dim>::interpolate_elemental(
      const std::array<std::vector<double>, 3> &v,
      TrilinosWrappers::MPI::Vector            &U,
      SolveHistory                             &history)
    {
      // U = M^-1 RHS, RHS_i = sum_q phi_i(X_q) u(chi(X_q)) JxW_q, summed on
      // the ghosted layout and exported to the owners
      std::vector<Tensor<1, dim>> &values = point_values;
      transfer->interpolate(v, values);
      ghost_sums->PutScalar(0.0);
      double *sums = ghost_sums->Values();
      with_cell_nodes(n_cell_nodes, [&](auto node_count) {
        constexpr unsigned int NN = decltype(node_count)::value;
        const unsigned int     nn = NN > 0 ? NN : n_cell_nodes, n = nn * dim;
        // a cell's sums on the stack when its node count is known
        std::vector<double> local_heap(NN > 0 ? 0 : n);
        double              local_stack[NN > 0 ? NN * dim : 1];
        double             *local = NN > 0 ? local_stack : local_heap.data();
        for (std::size_t k = 0; k < part.local.cells.size(); ++k)
          {
            const auto   &JxW = *points.rules[k].JxW;
            const double *N   = points.rules[k].N->data();
            for (unsigned int i = 0; i < n; ++i)
              local[i] = 0;
            for (unsigned int q = 0; q < JxW.size(); ++q, N += nn)
              {
                const Tensor<1, dim> w = values[points.first[k] + q] * JxW[q];
                for (unsigned int a = 0; a < nn; ++a)
                  for (unsigned int c = 0; c < dim; ++c)
                    local[a * dim + c] += N[a] * w[c];
              }
            const int *dofs = &part.local.cell_dofs[k * n];
            for (unsigned int i = 0; i < n; ++i)
              sums[dofs[i]] += local[i];
          }
      });
      TrilinosWrappers::MPI::Vector &rhs = load_scratch;
      part.export_sums(*ghost_sums, rhs);
      mass_solve(rhs, U, history);
    }

#define IFED_INSTANTIATE(dim)                                              \
  template typename ImmersedPart<dim>::ElementRule                         \
  ImmersedPart<dim>::element_rule(                                         \
    const typename DoFHandler<dim>::active_cell_iterator &cell,            \
    const double                                          size_in_cells);                                           \
  template double ImmersedPart<dim>::deformed_size(const double *x) const; \
  template void   ImmersedPart<dim>::setup_elemental();                    \
  template void   ImmersedPart<dim>::elemental_points(                     \
    const TrilinosWrappers::MPI::Vector &u);                             \
  template void ImmersedPart<dim>::mass_solve(                             \
    const TrilinosWrappers::MPI::Vector &b,                                \
    TrilinosWrappers::MPI::Vector       &x,                                \
    SolveHistory                        &history);                                                \
  template void ImmersedPart<dim>::setup_boundary_faces();                 \
  template void ImmersedPart<dim>::split_boundary_forces(                  \
    const TrilinosWrappers::MPI::Vector &u);                               \
  template void ImmersedPart<dim>::spread_elemental(                       \
    std::array<std::vector<double>, 3> &f);                                \
  template void ImmersedPart<dim>::interpolate_elemental(                  \
    const std::array<std::vector<double>, 3> &v,                           \
    TrilinosWrappers::MPI::Vector            &U,                           \
    SolveHistory                             &history);


    IFED_INSTANTIATE(2)
    IFED_INSTANTIATE(3)
#undef IFED_INSTANTIATE
  } // namespace coupling
} // namespace ifed
