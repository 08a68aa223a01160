#include <deal.II/base/timer.h>

#include <ifed/coupling/immersed_part.h>

#include <cmath>
#include <sstream>

#include <Epetra_Vector.h>

namespace ifed
{
  namespace coupling
  {
    using namespace dealii;

    template <int dim>
    std::vector<Point<dim>>
    ImmersedPart<dim>::node_positions(
      const TrilinosWrappers::MPI::Vector &u) const
    {
      AssertThrow(!u.has_ghost_elements() &&
                    u.locally_owned_size() == part.owned.n_elements(),
                  ExcInternalError());
      const double *X0 = part.reference_position.trilinos_vector()[0],
                   *du = u.trilinos_vector()[0];
      std::vector<Point<dim>> X(nodes.size());
      for (std::size_t q = 0; q < nodes.size(); ++q)
        for (unsigned int c = 0; c < dim; ++c)
          X[q][c] = X0[node_reference_lids[q][c]] + du[node_owned_lids[q][c]];
      return X;
    }

    template <int dim>
    void
    ImmersedPart<dim>::prepare_points(
      const TrilinosWrappers::MPI::Vector &u,
      const bool                           with_surface,
      std::vector<Point<dim>>            &&node_positions_known)
    {
      if (prm.interaction == "elemental")
        {
          part.import_ghosts(u, ghosted_work);
          elemental_points(ghosted_work);
          if (with_surface)
            points.X.insert(points.X.end(), surface.X.begin(), surface.X.end());
        }
      else if (node_positions_known.size() == node_owned_lids.size())
        points.X = std::move(node_positions_known);
      else
        points.X = node_positions(u);
      transfer->prepare(points.X);
    }

    template <int dim>
    void
    ImmersedPart<dim>::interpolate_velocity(
      const std::array<std::vector<double>, 3> &v,
      TrilinosWrappers::MPI::Vector            &U,
      SolveHistory                             &history)
    {
      Timer timer;
      if (prm.interaction == "elemental")
        interpolate_elemental(v, U, history);
      else
        {
          std::vector<Tensor<1, dim>> values;
          transfer->interpolate(v, values);
          double *Uv = U.trilinos_vector()[0];
          for (std::size_t q = 0; q < nodes.size(); ++q)
            for (unsigned int c = 0; c < dim; ++c)
              Uv[node_owned_lids[q][c]] = values[q][c];
        }
      interpolation_seconds += timer.wall_time();
    }

    template <int dim>
    std::vector<Point<dim>>
    ImmersedPart<dim>::checked_node_positions(
      const TrilinosWrappers::MPI::Vector &u)
    {
      std::vector<Point<dim>> X        = node_positions(u);
      double                  distance = 0;
      const auto bad = transfer->first_point_off_limits(X, distance);
      if (bad >= 0)
        {
          std::ostringstream s;
          const std::string  box =
            levels.refined() ? "a side of the refined box (Fluid/Refinement)"
                              : "a wall or open side of the fluid box";
          // the fluid's CFL limit bounds how far a node that follows the flow
          // moves in a step
          const double moved =
            half_velocity.linfty_norm() * fp.time_step / fluid.cell_size();
          if (moved > 1)
            s << "Coupling: at step " << n_steps << " (t = " << fluid.time()
              << ") structure nodes moved up to " << moved
              << " cells in one step and one is now " << distance
              << " cells from " << box << ": " << instability_remedy()
              << " (the series so far is kept)";
          else
            s << "Coupling: at step " << n_steps << " (t = " << fluid.time()
              << ") a structure node "
              << (distance >= 0 ? "comes within " : "lies beyond ")
              << std::abs(distance) << " cells of " << box << "; kernel "
              << prm.kernel << " needs "
              << 0.5 * transfer->kernel().support() + 1.0
              << " (-0.25, beyond it, at a Coupling/Wall contact side): the "
                 "structure is leaving "
              << (levels.refined() ? "the refined box (enlarge it"
                                   : "the fluid domain (enlarge the box")
              << " or move the structure; the series so far is kept)";
          stop_run(s.str(), false);
        }
      if (!std::isfinite(u.l2_norm()))
        stop_run(
          "Coupling: the structure's displacement is not finite at step " +
          std::to_string(n_steps) +
          "; reduce Fluid/Time/Time step (the series so far is kept)");
      return X;
    }

#define IFED_INSTANTIATE(dim)                                                 \
  template std::vector<Point<dim>> ImmersedPart<dim>::node_positions(         \
    const TrilinosWrappers::MPI::Vector &u) const;                            \
  template void ImmersedPart<dim>::prepare_points(                            \
    const TrilinosWrappers::MPI::Vector &u,                                   \
    const bool                           with_surface,                        \
    std::vector<Point<dim>>            &&node_positions_known);                          \
  template void ImmersedPart<dim>::interpolate_velocity(                      \
    const std::array<std::vector<double>, 3> &v,                              \
    TrilinosWrappers::MPI::Vector            &U,                              \
    SolveHistory                             &history);                                                   \
  template std::vector<Point<dim>> ImmersedPart<dim>::checked_node_positions( \
    const TrilinosWrappers::MPI::Vector &u);

    IFED_INSTANTIATE(2)
    IFED_INSTANTIATE(3)
#undef IFED_INSTANTIATE
  } // namespace coupling
} // namespace ifed
