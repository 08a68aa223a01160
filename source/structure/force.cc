// ifed-heart: force contributions of a structure part.
#include <deal.II/base/mpi.h>

#include <ifed/structure/force.h>

#include <algorithm>

#include <Epetra_Vector.h>

namespace ifed
{
  namespace structure
  {
    namespace
    {
      /** A dim x dim deformation gradient as the 3x3 one of the laws (plane
       * strain: F_33 = 1). */
      template <int dim>
      Tensor<2, 3>
      embed(const Tensor<2, dim> &F)
      {
        Tensor<2, 3> F3;
        for (unsigned int a = 0; a < 3; ++a)
          for (unsigned int b = 0; b < 3; ++b)
            F3[a][b] = (a < dim && b < dim) ? F[a][b] : (a == b ? 1.0 : 0.0);
        return F3;
      }

      /** u at quadrature point @p q from the cell's DoF values. */
      template <int dim, class Values>
      Tensor<1, dim>
      value(const Values                    &fev,
            const std::vector<unsigned int> &comp,
            const Vector<double>            &u,
            const unsigned int               q)
      {
        Tensor<1, dim> v;
        for (unsigned int i = 0; i < u.size(); ++i)
          v[comp[i]] += u(i) * fev.shape_value_component(i, q, comp[i]);
        return v;
      }

    } // namespace

    template <int dim>
    void
    add_cofactor_derivative(FullMatrix<double>                &T,
                            const double                       s,
                            const double                       J,
                            const Tensor<2, dim>              &FinvT,
                            const std::vector<Tensor<1, dim>> &dN,
                            const std::vector<unsigned int>   &comp,
                            const double                       JxW)
    {
      const unsigned int n = dN.size();
      for (unsigned int i = 0; i < n; ++i)
        {
          const double a = FinvT[comp[i]] * dN[i];
          for (unsigned int j = 0; j < n; ++j)
            {
              const double b = FinvT[comp[j]] * dN[j];
              const double e = FinvT[comp[i]] * dN[j],
                           f = FinvT[comp[j]] * dN[i];
              T(i, j) += s * (J * (a * b - e * f) * JxW);
            }
        }
    }

    template <int dim>
    void
    mesh_stress(const Material       &mat,
                const Tensor<2, dim> &F,
                const Tensor<2, dim> *G_dim,
                const FibreFrame     &frame,
                const double          gamma_f,
                const double          Ta,
                Tensor<2, 3>         &P,
                Tensor<4, 3>         *A,
                const bool            in_plane_only)
    {
      Assert(!in_plane_only || (dim == 2 && !A), ExcInternalError());
      if (!G_dim)
        {
          if (A)
            mat.stress_and_tangent(embed(F), frame, gamma_f, Ta, P, *A);
          else
            P = mat.stress(embed(F), frame, gamma_f, Ta, in_plane_only);
          return;
        }
      // the energy per mesh volume W(F G) / det G: P = P(F G) G^T / det G,
      // dP_iJ/dF_kL = A_iMkN(F G) G_JM G_LN / det G
      const Tensor<2, 3> G     = embed(*G_dim);
      const double       scale = 1.0 / determinant(G);
      Tensor<2, 3>       P_ref;
      Tensor<4, 3>       A_ref;
      if (A)
        mat.stress_and_tangent(embed(F) * G, frame, gamma_f, Ta, P_ref, A_ref);
      else
        P_ref = mat.stress(embed(F) * G, frame, gamma_f, Ta, in_plane_only);
      P = scale * P_ref * transpose(G);
      if (!A)
        return;
      *A = 0;
      for (unsigned int i = 0; i < 3; ++i)
        for (unsigned int J = 0; J < 3; ++J)
          for (unsigned int k = 0; k < 3; ++k)
            for (unsigned int L = 0; L < 3; ++L)
              for (unsigned int M = 0; M < 3; ++M)
                for (unsigned int N = 0; N < 3; ++N)
                  (*A)[i][J][k][L] +=
                    scale * A_ref[i][M][k][N] * G[J][M] * G[L][N];
    }

    template <int dim>
    ElasticForce<dim>::ElasticForce(const Part<dim> &part,
                                    const double     active_tension,
                                    const bool       mean_dilatation,
                                    const bool       isochoric_only)
        : part(part)
        , active_tension(active_tension)
        , mean_dilatation(mean_dilatation)
        , isochoric_only(isochoric_only)
        , fev(*part.mapping,
              *part.fe,
              part.quadrature(),
              update_gradients | update_JxW_values)
        , dN(part.fe->n_dofs_per_cell())
        , g(part.fe->n_dofs_per_cell())
        , G(part.fe->n_dofs_per_cell(), part.fe->n_dofs_per_cell())
        , tangents(part.quadrature().size())
    {
    }

    template <int dim>
    void
    ElasticForce<dim>::add_cell(const CellState<dim> &state,
                                Vector<double>       &b,
                                FullMatrix<double>   *K)
    {
      fev.reinit(state.cell);
      const unsigned int               n    = dN.size();
      const std::vector<unsigned int> &comp = part.component;
      const unsigned int               id   = state.cell->material_id();
      const Material                  &mat =
        part.material(id, mean_dilatation || isochoric_only);
      const double beta    = part.material(id).get_parameters().beta;
      const double gamma_f = state.load * part.active_fibre_strain(id);
      const double Ta      = state.load * active_tension;
      const auto  &frames  = part.fibre_frames(state.cell);
      // mean dilatation: V_e, v_e = int J, g_i = int cof F : grad N_i,
      // G_ij = int d(cof F)/dF [grad N_j] : grad N_i
      double V_e = 0, v_e = 0;
      if (mean_dilatation)
        {
          std::fill(g.begin(), g.end(), 0.0);
          if (K)
            G = 0;
        }
      Tensor<2, 3> P;
      Tensor<4, 3> A;
      const auto  &Gs = part.reference_gradients(state.cell);
      for (unsigned int q = 0; q < fev.n_quadrature_points; ++q)
        {
          const Tensor<2, dim> F =
            unit_symmetric_tensor<dim>() +
            cell_gradient(fev, comp, state.displacement, q);
          // plane strain without the tangent: the in-plane P only (4 AD
          // directions, not 9)
          mesh_stress(mat,
                      F,
                      Gs.empty() ? nullptr : &Gs[q],
                      frames[q],
                      gamma_f,
                      Ta,
                      P,
                      K ? &A : nullptr,
                      dim == 2 && !K);
          if (K)
            tangents[q] = A;
          const double JxW = fev.JxW(q);
          for (unsigned int i = 0; i < n; ++i)
            dN[i] = fev.shape_grad_component(i, q, comp[i]);
          if (mean_dilatation)
            {
              const double         J     = determinant(F);
              const Tensor<2, dim> FinvT = transpose(invert(F));
              V_e += JxW;
              v_e += J * JxW;
              for (unsigned int i = 0; i < n; ++i)
                g[i] += J * (FinvT[comp[i]] * dN[i]) * JxW;
              if (K)
                add_cofactor_derivative(G, 1.0, J, FinvT, dN, comp, JxW);
            }
          for (unsigned int i = 0; i < n; ++i)
            {
              double Pg = 0;
              for (unsigned int a = 0; a < dim; ++a)
                Pg += P[comp[i]][a] * dN[i][a];
              b(i) -= Pg * JxW;
              if (K)
                for (unsigned int j = 0; j < n; ++j)
                  {
                    double k = 0;
                    for (unsigned int a = 0; a < dim; ++a)
                      for (unsigned int c = 0; c < dim; ++c)
                        k += dN[i][a] * A[comp[i]][a][comp[j]][c] * dN[j][c];
                    (*K)(i, j) += k * JxW;
                  }
            }
        }
      if (mean_dilatation)
        {
          // U(theta) V_e with theta = v_e / V_e: internal force U'(theta) g_i,
          // tangent U''/V_e g_i g_j + U' G_ij
          const double theta = v_e / V_e;
          if (!(theta > 0))
            throw NonPhysicalDeformation("element volume ratio theta <= 0");
          const double dU  = VolumetricEnergy::first_derivative(beta, theta);
          const double d2U = VolumetricEnergy::second_derivative(beta, theta);
          for (unsigned int i = 0; i < n; ++i)
            {
              b(i) -= dU * g[i];
              if (K)
                for (unsigned int j = 0; j < n; ++j)
                  (*K)(i, j) += d2U / V_e * g[i] * g[j] + dU * G(i, j);
            }
        }
    }

    template <int dim>
    FollowerPressure<dim>::FollowerPressure(
      const Part<dim>                      &part,
      const std::map<unsigned int, double> &pressure)
        : part(part)
        , pressure(pressure)
        , ffv(*part.mapping,
              *part.fe,
              part.face_quadrature(),
              update_values | update_gradients | update_normal_vectors |
                update_JxW_values)
    {
    }

    template <int dim>
    void
    FollowerPressure<dim>::add_cell(const CellState<dim> &state,
                                    Vector<double>       &b,
                                    FullMatrix<double>   *K)
    {
      const std::vector<unsigned int> &comp = part.component;
      const unsigned int               n    = comp.size();
      std::vector<Tensor<1, dim>>      dcof(K ? n : 0);
      for (const auto f : state.cell->face_indices())
        {
          if (!state.cell->face(f)->at_boundary())
            continue;
          const auto it = pressure.find(state.cell->face(f)->boundary_id());
          if (it == pressure.end())
            continue;
          ffv.reinit(state.cell, f);
          const double p = state.load * it->second;
          for (unsigned int q = 0; q < ffv.n_quadrature_points; ++q)
            {
              const Tensor<1, dim> N   = ffv.normal_vector(q);
              const double         JxW = ffv.JxW(q);
              Tensor<2, dim>       F   = unit_symmetric_tensor<dim>();
              for (unsigned int i = 0; i < n; ++i)
                F[comp[i]] += state.displacement(i) *
                              ffv.shape_grad_component(i, q, comp[i]);
              const double         J     = determinant(F);
              const Tensor<2, dim> FinvT = transpose(invert(F));
              const Tensor<1, dim> FN    = FinvT * N;
              // d(J F^{-T} N)[grad phi_j], once per j
              if (K)
                for (unsigned int j = 0; j < n; ++j)
                  {
                    Tensor<2, dim> Gj;
                    Gj[comp[j]] = ffv.shape_grad_component(j, q, comp[j]);
                    dcof[j]     = J * (scalar_product(FinvT, Gj) * FN -
                                   FinvT * (transpose(Gj) * FN));
                  }
              for (unsigned int i = 0; i < n; ++i)
                {
                  const double Ni = ffv.shape_value_component(i, q, comp[i]);
                  if (Ni == 0)
                    continue;
                  b(i) -= p * J * FN[comp[i]] * Ni * JxW;
                  if (K)
                    for (unsigned int j = 0; j < n; ++j)
                      (*K)(i, j) += p * dcof[j][comp[i]] * Ni * JxW;
                }
            }
        }
    }

    template <int dim>
    NormalSprings<dim>::NormalSprings(
      const Part<dim>                      &part,
      const std::map<unsigned int, double> &stiffness)
        : part(part)
        , stiffness(stiffness)
        , ffv(*part.mapping,
              *part.fe,
              part.face_quadrature(),
              update_values | update_normal_vectors | update_JxW_values)
    {
    }

    template <int dim>
    void
    NormalSprings<dim>::add_cell(const CellState<dim> &state,
                                 Vector<double>       &b,
                                 FullMatrix<double>   *K)
    {
      const std::vector<unsigned int> &comp = part.component;
      const unsigned int               n    = comp.size();
      for (const auto f : state.cell->face_indices())
        {
          if (!state.cell->face(f)->at_boundary())
            continue;
          const auto it = stiffness.find(state.cell->face(f)->boundary_id());
          if (it == stiffness.end())
            continue;
          ffv.reinit(state.cell, f);
          const double k = it->second;
          for (unsigned int q = 0; q < ffv.n_quadrature_points; ++q)
            {
              const Tensor<1, dim> N   = ffv.normal_vector(q);
              const double         JxW = ffv.JxW(q);
              const double         un =
                value<dim>(ffv, comp, state.displacement, q) * N;
              for (unsigned int i = 0; i < n; ++i)
                {
                  const double Ni =
                    ffv.shape_value_component(i, q, comp[i]) * N[comp[i]];
                  b(i) -= k * un * Ni * JxW;
                  if (K)
                    for (unsigned int j = 0; j < n; ++j)
                      (*K)(i, j) += k * Ni *
                                    ffv.shape_value_component(j, q, comp[j]) *
                                    N[comp[j]] * JxW;
                }
            }
        }
    }

    template <int dim>
    Tether<dim>::Tether(const Part<dim>                      &part,
                        const std::map<unsigned int, double> &kappa,
                        const Tensor<1, dim>                 &offset)
        : part(part)
        , kappa(kappa)
        , offset(offset)
        , fev(*part.mapping,
              *part.fe,
              part.quadrature(),
              update_values | update_JxW_values)
    {
    }

    template <int dim>
    void
    Tether<dim>::add_cell(const CellState<dim> &state,
                          Vector<double>       &b,
                          FullMatrix<double>   *K)
    {
      const auto it = kappa.find(state.cell->material_id());
      if (it == kappa.end())
        return;
      fev.reinit(state.cell);
      const std::vector<unsigned int> &comp = part.component;
      const unsigned int               n    = comp.size();
      for (unsigned int q = 0; q < fev.n_quadrature_points; ++q)
        {
          // X_target - x = offset - u
          const Tensor<1, dim> gap =
            offset - value<dim>(fev, comp, state.displacement, q);
          const double w = it->second * fev.JxW(q);
          for (unsigned int i = 0; i < n; ++i)
            {
              const double Ni = fev.shape_value_component(i, q, comp[i]);
              b(i) += w * gap[comp[i]] * Ni;
              if (K)
                for (unsigned int j = 0; j < n; ++j)
                  if (comp[j] == comp[i])
                    (*K)(i, j) +=
                      w * Ni * fev.shape_value_component(j, q, comp[j]);
            }
        }
    }

    template <int dim>
    BodyDamping<dim>::BodyDamping(const Part<dim>                      &part,
                                  const std::map<unsigned int, double> &eta)
        : part(part)
        , eta(eta)
        , fev(*part.mapping,
              *part.fe,
              part.quadrature(),
              update_values | update_JxW_values)
    {
    }

    template <int dim>
    void
    BodyDamping<dim>::add_cell(const CellState<dim> &state,
                               Vector<double>       &b,
                               FullMatrix<double> *)
    {
      const auto it = eta.find(state.cell->material_id());
      if (it == eta.end())
        return;
      fev.reinit(state.cell);
      const std::vector<unsigned int> &comp = part.component;
      for (unsigned int q = 0; q < fev.n_quadrature_points; ++q)
        {
          const Tensor<1, dim> U = value<dim>(fev, comp, state.velocity, q);
          const double         w = it->second * fev.JxW(q);
          for (unsigned int i = 0; i < comp.size(); ++i)
            b(i) -= w * U[comp[i]] * fev.shape_value_component(i, q, comp[i]);
        }
    }

    template <int dim>
    ForceSet<dim>::ForceSet() = default;

    template <int dim>
    ForceSet<dim>::~ForceSet() = default;

    namespace
    {
      /** Whether two maps hold the same elements on this rank, in the same
       * order (no communication). */
      bool
      same_local_elements(const Epetra_BlockMap &a, const Epetra_BlockMap &b)
      {
        if (&a == &b)
          return true;
        if (a.NumMyElements() != b.NumMyElements())
          return false;
        TrilinosWrappers::types::int_type *ga = nullptr, *gb = nullptr;
        a.MyGlobalElementsPtr(ga);
        b.MyGlobalElementsPtr(gb);
        return std::equal(ga, ga + a.NumMyElements(), gb);
      }
    } // namespace

    template <int dim>
    bool
    ForceSet<dim>::has_part_layout(const Part<dim>                     &part,
                                   const TrilinosWrappers::MPI::Vector &v)
    {
      return same_local_elements(
        v.trilinos_partitioner(),
        part.reference_position.trilinos_partitioner());
    }

    template <int dim>
    void
    ForceSet<dim>::compute_force(const Part<dim>                     &part,
                                 const TrilinosWrappers::MPI::Vector &u,
                                 const TrilinosWrappers::MPI::Vector &v,
                                 const double                         t,
                                 const double                         load,
                                 TrilinosWrappers::MPI::Vector       &b)
    {
      const unsigned int                   n = part.fe->n_dofs_per_cell();
      CellState<dim>                       state;
      Vector<double>                       cell_load(n);
      std::vector<types::global_dof_index> ind(n);
      state.displacement.reinit(n);
      state.velocity.reinit(n);
      state.time = t;
      state.load = load;
      prepare(part, u, &v, t);
      // the same choice on every rank, so that all take the same path
      // through the collective calls below: the fast path (vectors of the
      // part's layout)
      const bool fast = Utilities::MPI::min(int(has_part_layout(part, u) &&
                                                has_part_layout(part, v)),
                                            part.comm) > 0;
      if (!fast)
        {
          b = 0;
          on_every_rank(part.comm, [&]() {
            for (const auto &cell : part.local.cells)
              {
                state.cell = cell;
                cell->get_dof_values(u, state.displacement);
                cell->get_dof_values(v, state.velocity);
                cell_load = 0;
                add_cell(state, cell_load, nullptr);
                cell->get_dof_indices(ind);
                b.add(ind, cell_load);
              }
          });
          b.compress(VectorOperation::add);
          return;
        }
      const Epetra_BlockMap &map =
        part.reference_position.trilinos_partitioner();
      if (!sums || !same_local_elements(sums->Map(), map))
        sums = std::make_unique<Epetra_Vector>(map);
      const double *uv = u.trilinos_vector()[0], *vv = v.trilinos_vector()[0];
      sums->PutScalar(0.0);
      double *s = sums->Values();
      on_every_rank(part.comm, [&]() {
        for (std::size_t k = 0; k < part.local.cells.size(); ++k)
          {
            const int *dofs = &part.local.cell_dofs[k * n];
            state.cell      = part.local.cells[k];
            for (unsigned int i = 0; i < n; ++i)
              {
                state.displacement[i] = uv[dofs[i]];
                state.velocity[i]     = vv[dofs[i]];
              }
            cell_load = 0;
            add_cell(state, cell_load, nullptr);
            for (unsigned int i = 0; i < n; ++i)
              s[dofs[i]] += cell_load[i];
          }
      });
      part.export_sums(*sums, b);
    }

    template <int dim>
    Tensor<2, dim>
    cell_gradient(const FEValues<dim>             &fev,
                  const std::vector<unsigned int> &comp,
                  const Vector<double>            &u,
                  const unsigned int               q)
    {
      Tensor<2, dim> G;
      for (unsigned int i = 0; i < u.size(); ++i)
        G[comp[i]] += u(i) * fev.shape_grad_component(i, q, comp[i]);
      return G;
    }

    template Tensor<2, 2>
    cell_gradient<2>(const FEValues<2> &,
                     const std::vector<unsigned int> &,
                     const Vector<double> &,
                     unsigned int);
    template Tensor<2, 3>
    cell_gradient<3>(const FEValues<3> &,
                     const std::vector<unsigned int> &,
                     const Vector<double> &,
                     unsigned int);
    template void
    add_cofactor_derivative<2>(FullMatrix<double> &,
                               double,
                               double,
                               const Tensor<2, 2> &,
                               const std::vector<Tensor<1, 2>> &,
                               const std::vector<unsigned int> &,
                               double);
    template void
    add_cofactor_derivative<3>(FullMatrix<double> &,
                               double,
                               double,
                               const Tensor<2, 3> &,
                               const std::vector<Tensor<1, 3>> &,
                               const std::vector<unsigned int> &,
                               double);
    template void
    mesh_stress<2>(const Material &,
                   const Tensor<2, 2> &,
                   const Tensor<2, 2> *,
                   const FibreFrame &,
                   double,
                   double,
                   Tensor<2, 3> &,
                   Tensor<4, 3> *,
                   bool);
    template void
    mesh_stress<3>(const Material &,
                   const Tensor<2, 3> &,
                   const Tensor<2, 3> *,
                   const FibreFrame &,
                   double,
                   double,
                   Tensor<2, 3> &,
                   Tensor<4, 3> *,
                   bool);
    template class ElasticForce<2>;
    template class ElasticForce<3>;
    template class FollowerPressure<2>;
    template class FollowerPressure<3>;
    template class NormalSprings<2>;
    template class NormalSprings<3>;
    template class Tether<2>;
    template class Tether<3>;
    template class BodyDamping<2>;
    template class BodyDamping<3>;
    template class ForceSet<2>;
    template class ForceSet<3>;
  } // namespace structure
} // namespace ifed
