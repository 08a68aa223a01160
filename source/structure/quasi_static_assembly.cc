#include <deal.II/base/timer.h>

#include <deal.II/fe/fe_values.h>

#include <ifed/base/exceptions.h>
#include <ifed/structure/activation.h>
#include <ifed/structure/quasi_static_solver.h>

#include <limits>

namespace ifed
{
  namespace structure
  {
    template <int dim>
    void
    QuasiStaticSolver<dim>::assemble(
      const TrilinosWrappers::MPI::Vector &u,
      const TrilinosWrappers::MPI::Vector &p_field,
      const double                         load,
      const double                         cavity_p,
      const bool                           with_matrix)
    {
      Timer      timer;
      const bool amg_blocks =
        mixed && with_matrix && parameters.linear_solver == "amg";
      if (with_matrix)
        matrix = 0;
      if (amg_blocks)
        {
          displacement_matrix = 0;
          schur_matrix        = 0;
        }
      rhs = 0;
      if (volume_control)
        cavity_gradient = 0;

      // A cell with det F <= 0 ends this rank's loop; every rank still takes
      // part in the compress() calls below, then all throw together.
      int         failed = 0;
      std::string failure;
      try
        {
          forces.prepare(part, u, nullptr, 0.0);
          assemble_cells(u, p_field, load, cavity_p, with_matrix, amg_blocks);
        }
      catch (const NonPhysicalDeformation &e)
        {
          failed  = 1;
          failure = e.what();
        }
      if (with_matrix)
        matrix.compress(VectorOperation::add);
      if (amg_blocks)
        {
          displacement_matrix.compress(VectorOperation::add);
          schur_matrix.compress(VectorOperation::add);
        }
      rhs.compress(VectorOperation::add);
      if (volume_control)
        cavity_gradient.compress(VectorOperation::add);
      if (Utilities::MPI::max(failed, comm) > 0)
        throw NonPhysicalDeformation(failed ? failure
                                            : "det F <= 0 on another rank");
      if (with_matrix)
        {
          assembly_seconds += timer.wall_time();
          ++n_assemblies;
        }
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::assemble_cells(
      const TrilinosWrappers::MPI::Vector &u,
      const TrilinosWrappers::MPI::Vector &p_field,
      const double                         load,
      const double                         cavity_p,
      const bool                           with_matrix,
      const bool                           amg_blocks)
    {
      const unsigned int n = part.fe->n_dofs_per_cell();
      // mixed: m pressure DoFs per cell after the n displacement DoFs of
      // the local system
      const unsigned int m = mixed ? pressure_fe->n_dofs_per_cell() : 0;
      FullMatrix<double> K(n + m, n + m), K_uu(n, n), S(m, m);
      FullMatrix<double> K_cavity(volume_control ? n : 0,
                                  volume_control ? n : 0);
      Vector<double> r(n + m), r_u(n), g_cell(volume_control ? n : 0);
      std::vector<types::global_dof_index> ind(n), pind(m), all(n + m);
      std::vector<double>                  p_local(m);
      CellState<dim>                       state;
      state.displacement.reinit(n);
      state.load = load;
      for (const auto &cell : part.dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            // the displacement terms: the part's force contributions
            state.cell = cell;
            cell->get_dof_values(u, state.displacement);
            K_uu = 0;
            r_u  = 0;
            forces.add_cell(state, r_u, with_matrix ? &K_uu : nullptr);
            cell->get_dof_indices(ind);
            if (volume_control)
              {
                // the cavity's load g at unit pressure (= dV/du), scaled by
                // cavity_p
                g_cell     = 0;
                K_cavity   = 0;
                state.load = 1.0;
                cavity_force->add_cell(state,
                                       g_cell,
                                       with_matrix ? &K_cavity : nullptr);
                state.load = load;
                r_u.add(cavity_p, g_cell);
                if (with_matrix)
                  K_uu.add(cavity_p, K_cavity);
                constraints.distribute_local_to_global(g_cell,
                                                       ind,
                                                       cavity_gradient);
              }
            K = 0;
            r = 0;
            for (unsigned int i = 0; i < n; ++i)
              {
                r(i) = r_u(i);
                if (with_matrix)
                  for (unsigned int j = 0; j < n; ++j)
                    K(i, j) = K_uu(i, j);
              }
            if (mixed)
              {
                pressure_cell(cell)->get_dof_indices(pind);
                for (unsigned int k = 0; k < m; ++k)
                  p_local[k] = p_field(pind[k]);
                if (amg_blocks)
                  S = 0;
                add_mixed_terms(cell,
                                state.displacement,
                                p_local,
                                with_matrix,
                                amg_blocks,
                                r,
                                K,
                                S);
              }
            system_dof_indices(ind, pind, all);
            if (with_matrix)
              constraints.distribute_local_to_global(K, r, all, matrix, rhs);
            else
              constraints.distribute_local_to_global(r, all, rhs);
            if (amg_blocks)
              {
                for (unsigned int i = 0; i < n; ++i)
                  for (unsigned int j = 0; j < n; ++j)
                    K_uu(i, j) = K(i, j);
                constraints.distribute_local_to_global(K_uu,
                                                       ind,
                                                       displacement_matrix);
                schur_matrix.add(pind, S);
              }
          }
    }

    template <int dim>
    void
    QuasiStaticSolver<dim>::add_mixed_terms(
      const typename DoFHandler<dim>::active_cell_iterator &cell,
      const Vector<double>                                 &u_local,
      const std::vector<double>                            &p_local,
      const bool                                            with_matrix,
      const bool                                            amg_blocks,
      Vector<double>                                       &r,
      FullMatrix<double>                                   &K,
      FullMatrix<double>                                   &S)
    {
      // Pi = int W_iso + p J - Beta (exp(p/Beta) - 1): the internal forces
      // p J F^-T : grad N_i and, scaled by c, the volume constraint
      // J - exp(p/Beta) = 0 tested with M_k; the unknown is q = p / c.
      const unsigned int               n    = part.fe->n_dofs_per_cell();
      const unsigned int               m    = p_local.size();
      const std::vector<unsigned int> &comp = part.component;
      const Quadrature<dim>           &quad = part.quadrature();
      if (!mixed_fev)
        mixed_fev = std::make_unique<FEValues<dim>>(
          *part.mapping, *part.fe, quad, update_gradients | update_JxW_values);
      FEValues<dim> &fev = *mixed_fev;
      fev.reinit(cell);
      const MaterialParameters &mp =
        part.material(cell->material_id()).get_parameters();
      const double                c = pressure_scale;
      std::vector<Tensor<1, dim>> dN(n);
      std::vector<double>         g_q(n);
      for (unsigned int q = 0; q < quad.size(); ++q)
        {
          const Tensor<2, dim> F =
            unit_symmetric_tensor<dim>() + cell_gradient(fev, comp, u_local, q);
          const double JxW = fev.JxW(q);
          for (unsigned int i = 0; i < n; ++i)
            dN[i] = fev.shape_grad_component(i, q, comp[i]);
          const double         J     = determinant(F);
          const Tensor<2, dim> FinvT = transpose(invert(F));
          for (unsigned int i = 0; i < n; ++i)
            g_q[i] = J * (FinvT[comp[i]] * dN[i]);
          // P1 pressure shape functions (affine in the unit cell)
          std::vector<double> M(m);
          for (unsigned int k = 0; k < m; ++k)
            M[k] = pressure_fe->shape_value(k, quad.point(q));
          double p_q = 0;
          for (unsigned int k = 0; k < m; ++k)
            p_q += p_local[k] * M[k];
          const double e = std::exp(p_q / mp.beta);
          for (unsigned int i = 0; i < n; ++i)
            r(i) -= p_q * g_q[i] * JxW;
          for (unsigned int k = 0; k < m; ++k)
            r(n + k) -= c * (J - e) * M[k] * JxW;
          if (!with_matrix)
            continue;
          add_cofactor_derivative(K, p_q, J, FinvT, dN, comp, JxW);
          for (unsigned int i = 0; i < n; ++i)
            for (unsigned int k = 0; k < m; ++k)
              {
                const double b = c * g_q[i] * M[k] * JxW;
                K(i, n + k) += b;
                K(n + k, i) += b;
              }
          // Schur complement model: -c^2 int (exp(p/Beta)/Beta + 1/mu_t)
          // M_k M_l (K_qq plus the displacement block's B A^-1 B^T ~ M /
          // mu_t), mu_t the shear modulus of the isochoric tangent A: for
          // isotropic A = lambda I x I + 2 mu II, mu = (3 A_abab - A_aabb) /
          // 30; it follows the stiffening of the law under load (62 -> 56
          // iterations per Newton step on problem 2, h = 4). At least a
          // tenth of the small-strain one.
          const Tensor<4, 3> &A  = elastic->cell_tangents()[q];
          double              s1 = 0, s2 = 0;
          for (unsigned int a1 = 0; a1 < 3; ++a1)
            for (unsigned int b1 = 0; b1 < 3; ++b1)
              {
                s1 += A[a1][b1][a1][b1];
                s2 += A[a1][a1][b1][b1];
              }
          const double mu_t =
            std::max((3 * s1 - s2) / 30.0, 0.1 * mp.shear_modulus());
          const double wS = c * c * (e / mp.beta + 1.0 / mu_t);
          for (unsigned int k = 0; k < m; ++k)
            for (unsigned int l = 0; l < m; ++l)
              {
                K(n + k, n + l) -= c * c * e / mp.beta * M[k] * M[l] * JxW;
                if (amg_blocks)
                  S(k, l) += wS * M[k] * M[l] * JxW;
              }
        }
    }

    template <int dim>
    double
    QuasiStaticSolver<dim>::residual_norm(
      const TrilinosWrappers::MPI::Vector &x_owned,
      const double                         load,
      const double                         cavity_p)
    {
      TrilinosWrappers::MPI::Vector u, p;
      unpack_state(x_owned, u, p);
      int failed = 0;
      try
        {
          assemble(u, p, load, cavity_p, false);
        }
      catch (const NonPhysicalDeformation &)
        {
          failed = 1;
        }
      // Every rank must agree on the outcome.
      if (Utilities::MPI::max(failed, comm) > 0)
        return std::numeric_limits<double>::infinity();
      if (!volume_control)
        return rhs.l2_norm();
      volume_residual = cavity_volume(u) - prescribed_volume(load);
      return std::sqrt(rhs.norm_sqr() +
                       std::pow(volume_weight * volume_residual, 2));
    }

#define IFED_INSTANTIATE(dim)                                          \
  template void QuasiStaticSolver<dim>::assemble(                      \
    const TrilinosWrappers::MPI::Vector &u,                            \
    const TrilinosWrappers::MPI::Vector &p_field,                      \
    const double                         load,                         \
    const double                         cavity_p,                     \
    const bool                           with_matrix);                                           \
  template void QuasiStaticSolver<dim>::assemble_cells(                \
    const TrilinosWrappers::MPI::Vector &u,                            \
    const TrilinosWrappers::MPI::Vector &p_field,                      \
    const double                         load,                         \
    const double                         cavity_p,                     \
    const bool                           with_matrix,                  \
    const bool                           amg_blocks);                                            \
  template void QuasiStaticSolver<dim>::add_mixed_terms(               \
    const typename DoFHandler<dim>::active_cell_iterator &cell,        \
    const Vector<double>                                 &u_local,     \
    const std::vector<double>                            &p_local,     \
    const bool                                            with_matrix, \
    const bool                                            amg_blocks,  \
    Vector<double>                                       &r,           \
    FullMatrix<double>                                   &K,           \
    FullMatrix<double>                                   &S);                                            \
  template double QuasiStaticSolver<dim>::residual_norm(               \
    const TrilinosWrappers::MPI::Vector &x_owned,                      \
    const double                         load,                         \
    const double                         cavity_p);

    IFED_INSTANTIATE(2)
    IFED_INSTANTIATE(3)
#undef IFED_INSTANTIATE
  } // namespace structure
} // namespace ifed
