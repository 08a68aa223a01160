// ifed-heart: a structure denser than the fluid, by a massive copy on springs.
#include <deal.II/base/mpi.h>

#include <deal.II/fe/fe_values.h>

#include <ifed/base/binary_io.h>
#include <ifed/coupling/excess_mass.h>

#include <algorithm>
#include <cmath>

namespace ifed
{
  namespace coupling
  {
    using namespace dealii;

    namespace
    {
      /**
       * M_i = sum over the cells of (rho - rho_f) |K| m_ii / sum_j m_jj (j of
       * i's component): the consistent mass matrix's diagonal scaled to the
       * cell's mass (Hinton, Rock & Zienkiewicz 1976), positive where the
       * nodal-quadrature mass of P2 is zero or negative at the vertices.
       */
      template <int dim>
      void
      assemble_excess_mass(const structure::Part<dim>           &part,
                           const std::map<unsigned int, double> &excess,
                           TrilinosWrappers::MPI::Vector        &mass)
      {
        std::vector<double> diagonal_sum(dim);
        part.assemble_cell_sums(
          part.quadrature(),
          [&](const auto          &cell,
              const FEValues<dim> &fev,
              Vector<double>      &local) {
            const auto it = excess.find(cell->material_id());
            if (it == excess.end())
              return;
            double volume = 0;
            for (unsigned int q = 0; q < fev.n_quadrature_points; ++q)
              volume += fev.JxW(q);
            std::fill(diagonal_sum.begin(), diagonal_sum.end(), 0.0);
            for (unsigned int i = 0; i < local.size(); ++i)
              {
                for (unsigned int q = 0; q < fev.n_quadrature_points; ++q)
                  local(i) +=
                    std::pow(fev.shape_value_component(i, q, part.component[i]),
                             2) *
                    fev.JxW(q);
                diagonal_sum[part.component[i]] += local(i);
              }
            for (unsigned int i = 0; i < local.size(); ++i)
              local(i) *= it->second * volume / diagonal_sum[part.component[i]];
          },
          mass);
      }
    } // namespace

    template <int dim>
    ExcessMass<dim>::ExcessMass(const structure::Part<dim>           &part,
                                const std::map<unsigned int, double> &densities,
                                const double fluid_density,
                                const double frequency,
                                const TrilinosWrappers::MPI::Vector &u,
                                const TrilinosWrappers::MPI::Vector &U)
        : mass(part.owned, part.comm)
        , displacement(u)
        , velocity(U)
        , omega2(std::pow(2 * M_PI * frequency, 2))
    {
      std::map<unsigned int, double> excess;
      for (const auto &d : densities)
        if (d.second > fluid_density)
          excess[d.first] = d.second - fluid_density;
      assemble_excess_mass(part, excess, mass);
    }

    template <int dim>
    void
    ExcessMass<dim>::step(const TrilinosWrappers::MPI::Vector &u_half,
                          const double                         dt,
                          TrilinosWrappers::MPI::Vector       &load)
    {
      // drift to t^{n+1/2}, the springs' force there, kick, drift to t^{n+1}
      const double *M      = mass.trilinos_vector()[0],
                   *x      = u_half.trilinos_vector()[0];
      double *Y            = displacement.trilinos_vector()[0],
             *V            = velocity.trilinos_vector()[0];
      double            *b = load.trilinos_vector()[0];
      const unsigned int n = mass.locally_owned_size();
      for (unsigned int i = 0; i < n; ++i)
        {
          // DoFs of materials at the fluid's density carry no copy
          if (M[i] == 0)
            continue;
          const double y = Y[i] + 0.5 * dt * V[i], stretch = y - x[i];
          b[i] += M[i] * omega2 * stretch;
          V[i] -= dt * omega2 * stretch;
          Y[i] = y + 0.5 * dt * V[i];
          lag  = std::max(lag, std::abs(stretch));
        }
    }

    template <int dim>
    double
    ExcessMass<dim>::kinetic_energy() const
    {
      const double *M = mass.trilinos_vector()[0],
                   *V = velocity.trilinos_vector()[0];
      double e        = 0;
      for (unsigned int i = 0; i < mass.locally_owned_size(); ++i)
        e += 0.5 * M[i] * V[i] * V[i];
      return Utilities::MPI::sum(e, mass.get_mpi_communicator());
    }

    template <int dim>
    double
    ExcessMass<dim>::total_mass() const
    {
      // each component carries the whole mass
      return mass.l1_norm() / dim;
    }

    template <int dim>
    double
    ExcessMass<dim>::max_lag() const
    {
      return Utilities::MPI::max(lag, mass.get_mpi_communicator());
    }

    template <int dim>
    void
    ExcessMass<dim>::save_state(std::ostream &out) const
    {
      binary::write_owned(out, displacement);
      binary::write_owned(out, velocity);
      binary::write(out, lag);
    }

    template <int dim>
    void
    ExcessMass<dim>::load_state(std::istream &in)
    {
      binary::read_owned(in, displacement);
      binary::read_owned(in, velocity);
      binary::read(in, lag);
    }

    template class ExcessMass<2>;
    template class ExcessMass<3>;
  } // namespace coupling
} // namespace ifed
