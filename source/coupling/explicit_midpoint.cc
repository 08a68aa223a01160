#include <deal.II/base/mpi.h>
#include <deal.II/base/timer.h>

#include <ifed/base/exceptions.h>
#include <ifed/coupling/coupling_scheme.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ifed
{
  namespace coupling
  {
    using namespace dealii;

    template <int dim>
    void
    CouplingScheme<dim>::record_spread_error(
      const std::array<std::vector<double>, 3> &f,
      const Parts                              &parts,
      const fluid::NavierStokes<dim>           &fluid)
    {
      // the total force on the grid against the total nodal load (equal for
      // nodal coupling and for the consistent elemental projection)
      double grid_total[3] = {0, 0, 0};
      for (unsigned int c = 0; c < dim; ++c)
        {
          fluid::Index3 b, e;
          fluid.layout().owned_range(int(c), b, e);
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              for (int i = b[0]; i < e[0]; ++i)
                grid_total[c] += f[c][fluid.layout().index(i, j, k)];
          grid_total[c] *= std::pow(fluid.cell_size(), dim);
        }
      MPI_Allreduce(
        MPI_IN_PLACE, grid_total, 3, MPI_DOUBLE, MPI_SUM, fluid.layout().comm);
      Tensor<1, dim> load_total = parts[0]->net_force();
      double         load_size  = parts[0]->load_magnitude();
      for (std::size_t p = 1; p < parts.size(); ++p)
        {
          load_total += parts[p]->net_force();
          load_size += parts[p]->load_magnitude();
        }
      double d = 0;
      for (unsigned int c = 0; c < dim; ++c)
        d = std::max(d, std::abs(grid_total[c] - load_total[c]));
      if (load_size > 0)
        spread_error_max = std::max(spread_error_max, d / load_size);
    }

    template <int dim>
    void
    ExplicitMidpoint<dim>::check_time_step(const double dt,
                                           const Parts &parts) const
    {
      for (const auto &part : parts)
        part->check_time_step(dt);
    }

    template <int dim>
    double
    ExplicitMidpoint<dim>::largest_stable_time_step(const Parts &parts) const
    {
      double dt = std::numeric_limits<double>::max();
      for (const auto &part : parts)
        dt = std::min(dt, part->stable_time_step());
      return dt;
    }

    template <int dim>
    void
    ExplicitMidpoint<dim>::advance(Parts                   &parts,
                                   fluid::NestedGrids<dim> &levels)
    {
      auto                       &fluid = levels.finest();
      const double                dt    = levels.next_time_step();
      const double                t     = fluid.time();
      std::vector<Tensor<1, dim>> momentum_at_start;
      for (const auto &part : parts)
        momentum_at_start.push_back(part->start_momentum());
      // 1, 2: the predictor and the forces at the midpoint
      for (const auto &part : parts)
        {
          part->predict_midpoint(dt);
          part->compute_forces(t, dt);
        }
      // 3: every part's load into the one widened box, its ghost bands summed
      // once into the body force
      auto                &f    = fluid.body_force();
      const fluid::Layout &wide = parts[0]->spread_layout();
      for (unsigned int c = 0; c < dim; ++c)
        {
          std::fill(f[c].begin(), f[c].end(), 0.0);
          wide_force[c].assign(wide.size, 0.0);
        }
      for (const auto &part : parts)
        part->spread_forces(wide_force);
      add_spread_to_grid(wide, fluid.layout(), dim, wide_force, f);
      this->record_spread_error(f, parts, fluid);
      // 4
      advance_fluid(dt, parts, levels);
      // 5, 6: the corrector and the end velocity
      const auto &v0 = fluid.start_of_step_velocity();
      const auto &v1 = fluid.state().u;
      for (unsigned int c = 0; c < dim; ++c)
        {
          mean_velocity[c].resize(v1[c].size());
          for (std::size_t m = 0; m < v1[c].size(); ++m)
            mean_velocity[c][m] = 0.5 * (v0[c][m] + v1[c][m]);
        }
      for (std::size_t p = 0; p < parts.size(); ++p)
        {
          parts[p]->correct(mean_velocity, dt);
          parts[p]->update_velocity(v1);
          parts[p]->finish_step(momentum_at_start[p], t, dt);
        }
    }

    template <int dim>
    void
    ExplicitMidpoint<dim>::advance_fluid(const double             dt,
                                         const Parts             &parts,
                                         fluid::NestedGrids<dim> &levels)
    {
      Timer timer;
      try
        {
          levels.advance(dt);
        }
      catch (const InputError &e)
        {
          std::string message = e.what();
          for (const auto &part : parts)
            message += part->instability_diagnosis();
          throw InputError(message);
        }
      this->fluid_wall_seconds += timer.wall_time();
    }

    template class CouplingScheme<2>;
    template class CouplingScheme<3>;
    template class ExplicitMidpoint<2>;
    template class ExplicitMidpoint<3>;
  } // namespace coupling
} // namespace ifed
