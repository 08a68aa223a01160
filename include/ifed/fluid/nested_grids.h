// ifed-heart: the fluid on a coarse grid with a refined box nested in it.
//
// Two-way nesting with one time step for both grids. A step: the box's force
// averaged onto the coarse faces it covers, the coarse step, the box's side
// velocities interpolated from the coarse grid (conservatively for the
// normal component, so the box's net inflow is the coarse grid's, zero to
// the solver's tolerance), the box's step, then the coarse faces inside the
// box set to the average of the box's faces on them, and the box's
// pressure constant matched to the coarse pressure along its sides.
// Without Fluid/Refinement it is the one grid (every call forwarded).
#ifndef ifed_fluid_nested_grids_h
#define ifed_fluid_nested_grids_h

#include <ifed/base/summary.h>
#include <ifed/fluid/fluid_parameters.h>
#include <ifed/fluid/navier_stokes.h>

#include <array>
#include <iosfwd>
#include <map>
#include <memory>
#include <vector>

namespace ifed
{
  namespace fluid
  {
    template <int dim>
    class NestedGrids
    {
    public:
      /** Checks Fluid/Refinement against the grid (InputError naming the
       * parameter). */
      NestedGrids(const FluidParameters &parameters,
                  MPI_Comm               comm,
                  std::ostream          &log);
      // the box's boundary callback points to this object: neither copied nor
      // moved
      NestedGrids(const NestedGrids &) = delete;
      NestedGrids &
      operator=(const NestedGrids &) = delete;

      void
      setup();
      void
      start_run(bool write_files = true);
      bool
      finished() const;
      /** The smaller of the grids' next steps. */
      double
      next_time_step();
      /** One step of both grids (see the file's head); the checks of
       * NavierStokes::advance on each. */
      void
      advance(double dt);
      void
      finish_run();
      /** The coarse grid's keys, and the box's with the prefix level1_. */
      void
      fill_summary(Summary &summary) const;
      void
      save_state(std::ostream &out) const;
      void
      load_state(std::istream &in);

      bool
      refined() const
      {
        return fine != nullptr;
      }
      /** The grid an immersed structure couples to: the box if refined. */
      NavierStokes<dim> &
      finest()
      {
        return fine ? *fine : coarse;
      }
      const NavierStokes<dim> &
      finest() const
      {
        return fine ? *fine : coarse;
      }
      NavierStokes<dim> &
      coarsest()
      {
        return coarse;
      }
      /** The sides of the box that lie on walls of the domain (not nested in
       * the coarse grid). */
      const std::array<bool, 6> &
      box_on_domain_wall() const
      {
        return on_wall;
      }

    private:
      /** A linear combination of coarse-grid samples: plane entry = sum w *
       * sample. */
      struct Stencil
      {
        std::vector<std::size_t> sample;
        std::vector<double>      weight;
      };

      /** The fine grid's parameters from the coarse one's and the box (with the
       * checks). */
      FluidParameters
      box_parameters(const FluidParameters &coarse_prm);
      /** Coarse samples (of one component) by coarse index: their place in this
       * rank's list. */
      using SampleIndex = std::map<std::array<int, 3>, std::size_t>;
      /** The stencil of the value of component @p c at @p q on @p side, its
       * samples added to @p mine. */
      Stencil
      plane_stencil(unsigned int                        c,
                    unsigned int                        side,
                    const std::array<double, 3>        &q,
                    SampleIndex                        &sample_of,
                    std::vector<std::array<double, 3>> &mine) const;
      /** The sample points and stencils of every nested side's boundary planes
       * on this rank. */
      void
      setup_planes();
      /** Which rank computes each of this rank's samples, and whose this one
       * computes (collective). */
      void
      route_samples(
        const std::array<std::vector<std::array<double, 3>>, 3> &mine);
      /** The box's side velocities from the coarse grid's state now
       * (collective). */
      void
      sample_planes(std::vector<std::vector<double>> &planes) const;
      /** The coarse faces inside the box := the mean of the box's faces on them
       * (collective). */
      void
      restrict_velocity(const std::array<std::vector<double>, 3> &from,
                        std::array<std::vector<double>, 3>       &to) const;
      /**
       * The coarse force := the box's, on the coarse faces of the box, its
       * total kept (full weighting along each component); zero elsewhere.
       */
      void
      restrict_force(const std::array<std::vector<double>, 3> &from,
                     std::array<std::vector<double>, 3>       &to) const;
      void
      restrict_to_coarse(const std::array<std::vector<double>, 3> &from,
                         std::array<std::vector<double>, 3>       &to,
                         bool                                      force) const;
      /**
       * One restriction's routing (a component, velocity or force): this
       * rank's partial sums over the coarse faces its fine faces touch, in a
       * compact array, and the messages that add them into their owners'
       * faces, so that no rank holds the whole box.
       */
      struct RestrictionRoute
      {
        Index3 first{{0, 0, 0}}, extent{{1, 1, 1}}; ///< the box's coarse faces
        std::array<std::vector<int>, 3>
          offset; ///< per owned fine index: its offset from its coarse face
        std::array<std::vector<long>, 3> slot,
          slot_up; ///< its strided place in the partial sums (-1: none)
        std::size_t n_sums = 0;
        std::vector<int>
          ranks; ///< the ranks it sends to or receives from (itself too)
        std::vector<std::vector<std::size_t>>
          send_from; ///< per rank: the partial sums it gets
        std::vector<std::vector<std::size_t>>
          add_to; ///< per rank: the owned coarse entries its values add to
        std::vector<std::size_t>
          region; ///< this rank's coarse entries of the box's faces
      };
      /** The routes of every component's restrictions (collective). */
      void
      setup_restrictions();
      /** The route of the restriction of component @p c (velocity or force;
       * collective). */
      RestrictionRoute
      restriction_route(unsigned int c, bool force) const;
      /** The route's compact partial sums (each owned fine index's slots);
       * returns the touched faces per direction. */
      std::array<std::vector<int>, 3>
      route_partial_sums(unsigned int      c,
                         bool              force,
                         RestrictionRoute &route) const;
      /** The route's messages: which partial sums go to which owner, and where
       * they add (collective). */
      void
      route_to_owners(unsigned int                           c,
                      const std::array<std::vector<int>, 3> &touched,
                      RestrictionRoute                      &route) const;
      /** The largest relative difference of the two grids' total force so far
       * (max_force_error). */
      void
      record_force_error();
      /** Shift the box's pressure to the coarse pressure's mean in the coarse
       * cells along its nested sides. */
      void
      match_pressure();

      const FluidParameters              prm;
      MPI_Comm                           comm;
      std::ostream                      &log;
      NavierStokes<dim>                  coarse;
      std::unique_ptr<NavierStokes<dim>> fine;
      unsigned int                       ratio = 1;
      Index3                             box_begin{{0, 0, 0}},
        box_end{{1, 1, 1}}; ///< coarse cells [begin, end)
      std::array<bool, 6> nested{{false, false, false, false, false, false}};
      std::array<bool, 6> on_wall{{false, false, false, false, false, false}};
      std::array<bool, 3> spans{
        {false, false, false}}; ///< periodic direction the box spans
      std::array<std::array<RestrictionRoute, 3>, 2>
        routes; ///< [force][component]

      // the boundary planes: per (component, side) slot, its stencils over the
      // samples
      std::vector<std::array<unsigned int, 2>> plane_slots; ///< (c, side)
      std::vector<std::vector<Stencil>>        plane_stencils;
      std::vector<std::vector<bool>>
        plane_owned; ///< normal slots: this rank's faces
      /**
       * The side samples' routes: per rank (by its number), the points this
       * rank computes for it and where its values go among this rank's
       * samples, per component; ranks: those with either (itself too).
       */
      struct SampleRoute
      {
        std::vector<int>                                               ranks;
        std::vector<std::array<std::vector<std::array<double, 3>>, 3>> evaluate;
        std::vector<std::array<std::vector<std::size_t>, 3>>           receive;
      };
      SampleRoute                sample_route;
      std::array<std::size_t, 3> n_samples{
        {0, 0, 0}}; ///< this rank's, per component
      std::vector<std::vector<double>> planes_old, planes_new;
      double                           t_old = 0, t_new = 0;
      double       nested_area      = 0; ///< of the nested sides (m^(dim-1))
      double       max_force_error  = 0;
      double       transfer_seconds = 0; ///< this run's transfers (not saved)
      unsigned int n_advances       = 0; ///< this run's steps
    };
  } // namespace fluid
} // namespace ifed

#endif
