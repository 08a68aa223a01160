// ifed-heart: the scalar mass matrix applied to all components at once.
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/trilinos_sparsity_pattern.h>

#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_values.h>

#include <ifed/base/exceptions.h>
#include <ifed/coupling/mass_solver.h>

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include <Epetra_Import.h>
#include <Epetra_Vector.h>

namespace ifed
{
  namespace coupling
  {
    using namespace dealii;

    template <int dim>
    MassSolver<dim>::MassSolver() = default;

    template <int dim>
    MassSolver<dim>::~MassSolver() = default;

    template <int dim>
    void
    MassSolver<dim>::initialize(const structure::Part<dim> &part,
                                const unsigned int          quadrature_points,
                                const bool                  allow_factor)
    {
      TrilinosWrappers::SparsityPattern sparsity(part.owned,
                                                 part.owned,
                                                 part.relevant,
                                                 part.comm);
      // the components do not couple: no stored zeros between them
      Table<2, DoFTools::Coupling> coupling(dim, dim);
      for (unsigned int c = 0; c < dim; ++c)
        for (unsigned int d = 0; d < dim; ++d)
          coupling(c, d) = c == d ? DoFTools::always : DoFTools::none;
      DoFTools::make_sparsity_pattern(part.dof_handler,
                                      coupling,
                                      sparsity,
                                      AffineConstraints<double>(),
                                      false,
                                      Utilities::MPI::this_mpi_process(
                                        part.comm));
      sparsity.compress();
      TrilinosWrappers::SparseMatrix       M(sparsity);
      const QGaussSimplex<dim>             quad(quadrature_points);
      FEValues<dim>                        fev(*part.mapping,
                        *part.fe,
                        quad,
                        update_values | update_JxW_values);
      const unsigned int                   n = part.fe->n_dofs_per_cell();
      FullMatrix<double>                   cell_matrix(n, n);
      std::vector<types::global_dof_index> ind(n);
      for (const auto &cell : part.dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            fev.reinit(cell);
            cell_matrix = 0;
            for (unsigned int q = 0; q < quad.size(); ++q)
              for (unsigned int i = 0; i < n; ++i)
                for (unsigned int j = 0; j < n; ++j)
                  if (part.component[i] == part.component[j])
                    cell_matrix(i, j) +=
                      fev.shape_value_component(i, q, part.component[i]) *
                      fev.shape_value_component(j, q, part.component[j]) *
                      fev.JxW(q);
            cell->get_dof_indices(ind);
            M.add(ind, cell_matrix);
          }
      M.compress(VectorOperation::add);
      take_scalar_matrix(part, M, allow_factor);
    }

    template <int dim>
    void
    MassSolver<dim>::take_scalar_matrix(const structure::Part<dim> &part,
                                        const TrilinosWrappers::SparseMatrix &M,
                                        const bool allow_factor)
    {
      comm = part.comm;
      // the layouts of the part's owned and ghosted vectors (kept by the import
      // and the vectors below)
      const TrilinosWrappers::MPI::Vector owned_layout(part.owned, comm),
        ghosted_layout(part.owned, part.relevant, comm);
      // the nodes of the owned and ghost cells, owned ones first, by the DoF of
      // component 0
      std::vector<std::array<types::global_dof_index, dim>> owned_nodes,
        ghost_nodes;
      std::unordered_map<types::global_dof_index, bool> seen;
      std::vector<types::global_dof_index> ind(part.fe->n_dofs_per_cell());
      const unsigned int                   n_cell_nodes = ind.size() / dim;
      for (const auto &cell : part.dof_handler.active_cell_iterators())
        if (!cell->is_artificial())
          {
            cell->get_dof_indices(ind);
            for (unsigned int a = 0; a < n_cell_nodes; ++a)
              {
                std::array<types::global_dof_index, dim> dofs;
                for (unsigned int c = 0; c < dim; ++c)
                  dofs[c] = ind[part.fe->component_to_system_index(c, a)];
                if (seen.emplace(dofs[0], true).second)
                  (part.owned.is_element(dofs[0]) ? owned_nodes : ghost_nodes)
                    .push_back(dofs);
              }
          }
      n_owned = owned_nodes.size();
      n_nodes = n_owned + ghost_nodes.size();
      owned_nodes.insert(owned_nodes.end(),
                         ghost_nodes.begin(),
                         ghost_nodes.end());
      std::unordered_map<types::global_dof_index, unsigned int> node_of;
      owned_lid.assign(n_owned * dim, -1);
      ghosted_lid.resize(n_nodes * dim);
      const auto &owned_map   = owned_layout.trilinos_partitioner(),
                 &ghosted_map = ghosted_layout.trilinos_partitioner();
      for (std::size_t n = 0; n < n_nodes; ++n)
        {
          node_of[owned_nodes[n][0]] = n;
          for (unsigned int c = 0; c < dim; ++c)
            {
              const auto gid = static_cast<TrilinosWrappers::types::int_type>(
                owned_nodes[n][c]);
              ghosted_lid[n * dim + c] = ghosted_map.LID(gid);
              if (n < n_owned)
                owned_lid[n * dim + c] = owned_map.LID(gid);
            }
        }
      // the component-0 rows of M: M_s
      row_start.assign(1, 0);
      column.clear();
      value.clear();
      inverse_diagonal.assign(n_owned, 0.0);
      for (std::size_t n = 0; n < n_owned; ++n)
        {
          for (auto entry = M.begin(owned_nodes[n][0]);
               entry != M.end(owned_nodes[n][0]);
               ++entry)
            {
              const auto node = node_of.find(entry->column());
              if (node == node_of.end())
                continue; // another component's column (a zero: the components
                          // do not couple)
              column.push_back(node->second);
              value.push_back(entry->value());
              if (node->second == n)
                inverse_diagonal[n] = 1.0 / entry->value();
            }
          row_start.push_back(column.size());
          AssertThrow(inverse_diagonal[n] > 0, ExcInternalError());
        }
      factorize_own_block(allow_factor);
      has_ghosts     = Utilities::MPI::max(int(n_nodes > n_owned), comm) > 0;
      owned_values   = std::make_unique<Epetra_Vector>(owned_map);
      ghosted_values = std::make_unique<Epetra_Vector>(ghosted_map);
      importer       = std::make_unique<Epetra_Import>(ghosted_map, owned_map);
      for (auto *v : {&r, &z, &p, &q, &x})
        v->assign(n_nodes * dim, 0.0);
      b.assign(n_owned * dim, 0.0);
    }

    template <int dim>
    void
    MassSolver<dim>::factorize_own_block(const bool allow_factor)
    {
      // reverse Cuthill-McKee over the owned block's graph, one breadth-first
      // sweep per connected piece from a node of least degree
      const unsigned int        n = n_owned;
      std::vector<unsigned int> degree(n, 0), order;
      for (unsigned int i = 0; i < n; ++i)
        for (std::size_t k = row_start[i]; k < row_start[i + 1]; ++k)
          degree[i] += column[k] < n && column[k] != i;
      std::vector<bool>         placed(n, false);
      std::vector<unsigned int> by_degree(n);
      for (unsigned int i = 0; i < n; ++i)
        by_degree[i] = i;
      std::stable_sort(by_degree.begin(),
                       by_degree.end(),
                       [&](const unsigned int a, const unsigned int b) {
                         return degree[a] < degree[b];
                       });
      for (const unsigned int start : by_degree)
        {
          if (placed[start])
            continue;
          placed[start]    = true;
          std::size_t next = order.size();
          order.push_back(start);
          for (; next < order.size(); ++next)
            {
              const unsigned int        i = order[next];
              std::vector<unsigned int> neighbours;
              for (std::size_t k = row_start[i]; k < row_start[i + 1]; ++k)
                if (column[k] < n && !placed[column[k]])
                  {
                    placed[column[k]] = true;
                    neighbours.push_back(column[k]);
                  }
              std::stable_sort(neighbours.begin(),
                               neighbours.end(),
                               [&](const unsigned int a, const unsigned int b) {
                                 return degree[a] < degree[b];
                               });
              order.insert(order.end(), neighbours.begin(), neighbours.end());
            }
        }
      new_of_old.assign(n, 0);
      for (unsigned int k = 0; k < n; ++k)
        new_of_old[order[n - 1 - k]] = k;
      // the profile: in new row i, the lowest new column of its block entries
      profile_first.assign(n, 0);
      std::size_t block_nonzeros = 0;
      for (unsigned int i = 0; i < n; ++i)
        {
          unsigned int first = new_of_old[i];
          for (std::size_t k = row_start[i]; k < row_start[i + 1]; ++k)
            if (column[k] < n)
              {
                first = std::min(first, new_of_old[column[k]]);
                ++block_nonzeros;
              }
          profile_first[new_of_old[i]] = first;
        }
      profile_start.assign(n + 1, 0);
      for (unsigned int i = 0; i < n; ++i)
        profile_start[i + 1] = profile_start[i] + (i - profile_first[i] + 1);
      // only as the exact inverse: when the rank's block is all of its rows'
      // couplings (no ghost nodes: one rank, or whole pieces per rank); as a
      // block Jacobi preconditioner across ranks it took more time than the
      // diagonal (11 iterations against 15, each with two triangular solves)
      use_factor =
        allow_factor && n_nodes == n_owned &&
        double(profile_start[n]) <= max_profile_ratio * double(block_nonzeros);
      // the same choice on every rank, so that all run the same iteration
      use_factor = Utilities::MPI::min(int(use_factor), comm) > 0;
      if (!use_factor)
        {
          factor.clear();
          return;
        }
      factor.assign(profile_start[n], 0.0);
      for (unsigned int i = 0; i < n; ++i)
        for (std::size_t k = row_start[i]; k < row_start[i + 1]; ++k)
          if (column[k] < n && new_of_old[column[k]] <= new_of_old[i])
            {
              const unsigned int r = new_of_old[i], c = new_of_old[column[k]];
              factor[profile_start[r] + (c - profile_first[r])] = value[k];
            }
      // row by row: L(i, j) = (A(i, j) - sum_k L(i, k) L(j, k)) / L(j, j)
      for (unsigned int i = 0; i < n; ++i)
        {
          double *Li =
            &factor[profile_start[i] - profile_first[i]]; // Li[j]: L(i, j)
          for (unsigned int j = profile_first[i]; j <= i; ++j)
            {
              const double *Lj  = &factor[profile_start[j] - profile_first[j]];
              double        sum = Li[j];
              for (unsigned int k =
                     std::max(profile_first[i], profile_first[j]);
                   k < j;
                   ++k)
                sum -= Li[k] * Lj[k];
              if (j < i)
                Li[j] = sum / Lj[j];
              else
                {
                  AssertThrow(
                    sum > 0,
                    ExcMessage(
                      "Coupling: the mass matrix is not positive definite"));
                  Li[i] = std::sqrt(sum);
                }
            }
        }
      permuted.assign(std::size_t(n) * dim, 0.0);
    }

    template <int dim>
    void
    MassSolver<dim>::precondition(const std::vector<double> &r,
                                  std::vector<double>       &z)
    {
      if (!use_factor)
        {
          for (std::size_t i = 0; i < n_owned; ++i)
            for (unsigned int c = 0; c < dim; ++c)
              z[i * dim + c] = inverse_diagonal[i] * r[i * dim + c];
          return;
        }
      const unsigned int n = n_owned;
      double            *y = permuted.data();
      for (unsigned int i = 0; i < n; ++i)
        for (unsigned int c = 0; c < dim; ++c)
          y[new_of_old[i] * dim + c] = r[i * dim + c];
      // L y' = y by rows, then L^T z' = y' by columns, all components at once
      for (unsigned int i = 0; i < n; ++i)
        {
          // four partial sums per component, so that the adds do not wait on
          // each other
          const double *Li = &factor[profile_start[i] - profile_first[i]];
          double        s[4][dim] = {};
          unsigned int  k         = profile_first[i];
          for (; k + 4 <= i; k += 4)
            for (unsigned int u = 0; u < 4; ++u)
              for (unsigned int c = 0; c < dim; ++c)
                s[u][c] += Li[k + u] * y[(k + u) * dim + c];
          for (; k < i; ++k)
            for (unsigned int c = 0; c < dim; ++c)
              s[0][c] += Li[k] * y[k * dim + c];
          for (unsigned int c = 0; c < dim; ++c)
            y[i * dim + c] =
              (y[i * dim + c] - ((s[0][c] + s[1][c]) + (s[2][c] + s[3][c]))) /
              Li[i];
        }
      for (unsigned int i = n; i-- > 0;)
        {
          const double *Li = &factor[profile_start[i] - profile_first[i]];
          for (unsigned int c = 0; c < dim; ++c)
            y[i * dim + c] /= Li[i];
          for (unsigned int k = profile_first[i]; k < i; ++k)
            for (unsigned int c = 0; c < dim; ++c)
              y[k * dim + c] -= Li[k] * y[i * dim + c];
        }
      for (unsigned int i = 0; i < n; ++i)
        for (unsigned int c = 0; c < dim; ++c)
          z[i * dim + c] = y[new_of_old[i] * dim + c];
    }

    template <int dim>
    void
    MassSolver<dim>::fill_ghosts(std::vector<double> &v)
    {
      if (!has_ghosts)
        return;
      double *owned = owned_values->Values();
      for (std::size_t i = 0; i < n_owned * dim; ++i)
        owned[owned_lid[i]] = v[i];
      ghosted_values->Import(*owned_values, *importer, Insert);
      const double *all = ghosted_values->Values();
      for (std::size_t i = n_owned * dim; i < n_nodes * dim; ++i)
        v[i] = all[ghosted_lid[i]];
    }

    template <int dim>
    void
    MassSolver<dim>::multiply(std::vector<double> &x, std::vector<double> &y)
    {
      fill_ghosts(x);
      for (std::size_t n = 0; n < n_owned; ++n)
        {
          double sum[dim] = {};
          for (std::size_t k = row_start[n]; k < row_start[n + 1]; ++k)
            for (unsigned int c = 0; c < dim; ++c)
              sum[c] += value[k] * x[column[k] * dim + c];
          for (unsigned int c = 0; c < dim; ++c)
            y[n * dim + c] = sum[c];
        }
    }

    template <int dim>
    double
    MassSolver<dim>::dot(const std::vector<double> &a,
                         const std::vector<double> &b) const
    {
      double s = 0;
      for (std::size_t i = 0; i < n_owned * dim; ++i)
        s += a[i] * b[i];
      return s;
    }

    template <int dim>
    unsigned int
    MassSolver<dim>::solve(const TrilinosWrappers::MPI::Vector &b_vector,
                           TrilinosWrappers::MPI::Vector       &x_vector,
                           const double relative_tolerance)
    {
      const std::size_t m  = n_owned * dim;
      const double     *bv = b_vector.trilinos_vector()[0];
      double           *xv = x_vector.trilinos_vector()[0];
      for (std::size_t i = 0; i < m; ++i)
        {
          b[i] = bv[owned_lid[i]];
          x[i] = xv[owned_lid[i]];
        }
      const double tolerance =
        relative_tolerance * std::sqrt(Utilities::MPI::sum(dot(b, b), comm));
      // preconditioned CG. sums = (r.r, r.z) and z = P r; false when r is
      // small enough. With the diagonal both sums in one reduction; with the
      // factor, r.r first, so that a converged r is not preconditioned.
      double     sums[2];
      const auto precondition_unless_converged = [&]() {
        if (use_factor)
          {
            sums[0] = Utilities::MPI::sum(dot(r, r), comm);
            if (!(std::sqrt(sums[0]) > tolerance))
              return false;
            precondition(r, z);
            sums[1] = Utilities::MPI::sum(dot(r, z), comm);
            return true;
          }
        precondition(r, z);
        sums[0] = dot(r, r);
        sums[1] = dot(r, z);
        Utilities::MPI::sum(ArrayView<const double>(sums, 2),
                            comm,
                            ArrayView<double>(sums, 2));
        return std::sqrt(sums[0]) > tolerance;
      };
      multiply(x, q);
      for (std::size_t i = 0; i < m; ++i)
        r[i] = b[i] - q[i];
      unsigned int k = 0;
      if (precondition_unless_converged())
        {
          for (std::size_t i = 0; i < m; ++i)
            p[i] = z[i];
          while (true)
            {
              AssertThrow(k < 1000,
                          ExcMessage("Coupling: the mass solve does not "
                                     "converge in 1000 iterations"));
              multiply(p, q);
              const double alpha =
                sums[1] / Utilities::MPI::sum(dot(p, q), comm);
              for (std::size_t i = 0; i < m; ++i)
                {
                  x[i] += alpha * p[i];
                  r[i] -= alpha * q[i];
                }
              ++k;
              const double rz = sums[1];
              if (!precondition_unless_converged())
                break;
              const double beta = sums[1] / rz;
              for (std::size_t i = 0; i < m; ++i)
                p[i] = z[i] + beta * p[i];
            }
        }
      for (std::size_t i = 0; i < m; ++i)
        xv[owned_lid[i]] = x[i];
      return k;
    }

    template class MassSolver<2>;
    template class MassSolver<3>;
  } // namespace coupling
} // namespace ifed
