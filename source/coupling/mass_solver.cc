// ifed-heart: the scalar mass matrix applied to all components at once.
#include <deal.II/base/mpi.h>

#include <ifed/base/exceptions.h>

#include <Epetra_Import.h>
#include <Epetra_Vector.h>
#include <ifed/coupling/mass_solver.h>

#include <cmath>
#include <unordered_map>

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
    MassSolver<dim>::initialize(const structure::Part<dim> &part, const TrilinosWrappers::SparseMatrix &M)
    {
      comm = part.comm;
      // the layouts of the part's owned and ghosted vectors (kept by the import and the vectors below)
      const TrilinosWrappers::MPI::Vector owned_layout(part.owned, comm), ghosted_layout(part.owned, part.relevant, comm);
      // the nodes of the owned and ghost cells, owned ones first, by the DoF of component 0
      std::vector<std::array<types::global_dof_index, dim>> owned_nodes, ghost_nodes;
      std::unordered_map<types::global_dof_index, bool>     seen;
      std::vector<types::global_dof_index>                  ind(part.fe->n_dofs_per_cell());
      const unsigned int                                    n_cell_nodes = ind.size() / dim;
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
                  (part.owned.is_element(dofs[0]) ? owned_nodes : ghost_nodes).push_back(dofs);
              }
          }
      n_owned = owned_nodes.size();
      n_nodes = n_owned + ghost_nodes.size();
      owned_nodes.insert(owned_nodes.end(), ghost_nodes.begin(), ghost_nodes.end());
      std::unordered_map<types::global_dof_index, unsigned int> node_of;
      owned_lid.assign(n_owned * dim, -1);
      ghosted_lid.resize(n_nodes * dim);
      const auto &owned_map = owned_layout.trilinos_partitioner(), &ghosted_map = ghosted_layout.trilinos_partitioner();
      for (std::size_t n = 0; n < n_nodes; ++n)
        {
          node_of[owned_nodes[n][0]] = n;
          for (unsigned int c = 0; c < dim; ++c)
            {
              const auto gid = static_cast<TrilinosWrappers::types::int_type>(owned_nodes[n][c]);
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
          for (auto entry = M.begin(owned_nodes[n][0]); entry != M.end(owned_nodes[n][0]); ++entry)
            {
              const auto node = node_of.find(entry->column());
              if (node == node_of.end())
                continue; // another component's column (a zero: the components do not couple)
              column.push_back(node->second);
              value.push_back(entry->value());
              if (node->second == n)
                inverse_diagonal[n] = 1.0 / entry->value();
            }
          row_start.push_back(column.size());
          AssertThrow(inverse_diagonal[n] > 0, ExcInternalError());
        }
      has_ghosts = Utilities::MPI::max(int(n_nodes > n_owned), comm) > 0;
      owned_values   = std::make_unique<Epetra_Vector>(owned_map);
      ghosted_values = std::make_unique<Epetra_Vector>(ghosted_map);
      importer       = std::make_unique<Epetra_Import>(ghosted_map, owned_map);
      for (auto *v : {&r, &z, &p, &q, &x})
        v->assign(n_nodes * dim, 0.0);
      b.assign(n_owned * dim, 0.0);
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
    MassSolver<dim>::dot(const std::vector<double> &a, const std::vector<double> &b) const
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
                           const double                         relative_tolerance)
    {
      const std::size_t   m = n_owned * dim;
      const double       *bv = b_vector.trilinos_vector()[0];
      double             *xv = x_vector.trilinos_vector()[0];
      for (std::size_t i = 0; i < m; ++i)
        {
          b[i] = bv[owned_lid[i]];
          x[i] = xv[owned_lid[i]];
        }
      const double tolerance = relative_tolerance * std::sqrt(Utilities::MPI::sum(dot(b, b), comm));
      // Jacobi-preconditioned CG, the residual and r.z in one reduction
      multiply(x, q);
      for (std::size_t n = 0; n < n_owned; ++n)
        for (unsigned int c = 0; c < dim; ++c)
          {
            const std::size_t i = n * dim + c;
            r[i]                = b[i] - q[i];
            z[i]                = inverse_diagonal[n] * r[i];
            p[i]                = z[i];
          }
      double sums[2] = {dot(r, r), dot(r, z)};
      Utilities::MPI::sum(ArrayView<const double>(sums, 2), comm, ArrayView<double>(sums, 2));
      unsigned int k = 0;
      while (std::sqrt(sums[0]) > tolerance)
        {
          AssertThrow(k < 1000, ExcMessage("Coupling: the mass solve does not converge in 1000 iterations"));
          multiply(p, q);
          const double alpha = sums[1] / Utilities::MPI::sum(dot(p, q), comm);
          for (std::size_t n = 0; n < n_owned; ++n)
            for (unsigned int c = 0; c < dim; ++c)
              {
                const std::size_t i = n * dim + c;
                x[i] += alpha * p[i];
                r[i] -= alpha * q[i];
                z[i] = inverse_diagonal[n] * r[i];
              }
          const double rz = sums[1];
          sums[0]         = dot(r, r);
          sums[1]         = dot(r, z);
          Utilities::MPI::sum(ArrayView<const double>(sums, 2), comm, ArrayView<double>(sums, 2));
          const double beta = sums[1] / rz;
          for (std::size_t i = 0; i < m; ++i)
            p[i] = z[i] + beta * p[i];
          ++k;
        }
      for (std::size_t i = 0; i < m; ++i)
        xv[owned_lid[i]] = x[i];
      return k;
    }

    template class MassSolver<2>;
    template class MassSolver<3>;
  } // namespace coupling
} // namespace ifed
