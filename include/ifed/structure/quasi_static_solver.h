// ifed-heart: quasi-static Newton-Krylov solver for the heart-wall mechanics.
#ifndef ifed_structure_quasi_static_solver_h
#define ifed_structure_quasi_static_solver_h

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/timer.h>

#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <deal.II/distributed/fully_distributed_tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping.h>

#include <ifed/base/summary.h>
#include <ifed/structure/direct_solver.h>
#include <ifed/structure/force.h>
#include <ifed/structure/part.h>
#include <ifed/structure/part_output.h>
#include <ifed/structure/probes.h>
#include <ifed/structure/structure_parameters.h>

#include <memory>
#include <vector>

class Epetra_MultiVector;

namespace ifed
{
  namespace structure
  {
    /** Results of one recorded load level. */
    struct LoadLevelResult
    {
      double load;
      double cavity_volume;   ///< m^3, NaN without a cavity
      double cavity_pressure; ///< Pa on the cavity surface, NaN without one
      std::vector<Point<3>> probe_positions; ///< deformed, m
    };

    /**
     * Quasi-static finite-strain elasticity on tetrahedra (P1 or P2,
     * isoparametric curved P2 geometry on the Land ellipsoid), distributed
     * with parallel::fullydistributed::Triangulation partitioned by METIS.
     * Loads (follower pressure, active tension, active strain, prestrain)
     * scale with a load factor in [0, 1]; Newton with line search per load
     * step; the step is halved when Newton fails.
     */
    template <int dim>
    class QuasiStaticSolver
    {
    public:
      QuasiStaticSolver(const StructureParameters &parameters,
                        const MPI_Comm             comm,
                        ConditionalOStream        &log);
      ~QuasiStaticSolver();

      /** Build mesh, DoFs, fibres. */
      void
      setup();

      /** Solve through all load levels. */
      void
      run();

      /** Key results and costs. */
      void
      fill_summary(Summary &summary) const;

      /** Whether run() stopped because the load step fell below its minimum. */
      bool
      failed() const
      {
        return run_failed;
      }

      /** The load steps that converged. */
      unsigned int
      converged_load_steps() const
      {
        return n_load_steps;
      }

      /**
       * After failed(): the attempted load, the last converged load and its
       * key results (cavity volume and pressure, probes), the limit-load
       * diagnosis, and the costs so far.
       */
      void
      fill_failure_summary(Summary &summary) const;

      const std::vector<LoadLevelResult> &
      get_results() const
      {
        return results;
      }

      /** Cavity volume at the current state (m^3). */
      double
      cavity_volume() const
      {
        return cavity_volume(solution);
      }

      /** Cavity volume at the ghosted displacement @p u (m^3). */
      double
      cavity_volume(const TrilinosWrappers::MPI::Vector &u) const;

      /** A hash of the final state (displacement, pressure) on every rank. */
      std::string
      state_checksum() const;

      /** Deformed positions of the probes at the current state (m). */
      std::vector<Point<3>>
      probe_positions() const;

    private:
      struct StepStats
      {
        unsigned int newton_iterations = 0;
        unsigned int linear_iterations = 0;
        double       residual          = 0;
      };

      /** The cell of the pressure DoFHandler that is @p cell. */
      typename DoFHandler<dim>::active_cell_iterator
      pressure_cell(
        const typename DoFHandler<dim>::active_cell_iterator &cell) const
      {
        return typename DoFHandler<dim>::active_cell_iterator(
          &part.tria, cell->level(), cell->index(), &pressure_dof_handler);
      }
      /** Build the serial mesh, check it and distribute it into part. */
      void
      setup_part();
      /** The P1 pressure DoFs, the system index sets and pressure_scale. */
      void
      setup_pressure_space();
      void
      setup_forces();
      /** The residual norm's reference_residual (under volume control also
       * reference_volume and volume_weight) at u = 0. */
      void
      setup_reference_residual();
      void
      log_discretization() const;
      void
      setup_probes_and_csv_series();
      void
      setup_system();
      /**
       * Assemble the residual (and the tangent if @p with_matrix) at the
       * displacement @p u_ghosted and, for the mixed formulation, the
       * pressure @p p_ghosted (Pa); under volume control with the cavity
       * pressure @p cavity_p (Pa) and the gradient of the cavity volume in
       * cavity_gradient.
       */
      void
      assemble(const TrilinosWrappers::MPI::Vector &u_ghosted,
               const TrilinosWrappers::MPI::Vector &p_ghosted,
               const double                         load,
               const double                         cavity_p,
               const bool                           with_matrix);
      /** assemble()'s loop over the owned cells; throws
       * NonPhysicalDeformation at det F <= 0. */
      void
      assemble_cells(const TrilinosWrappers::MPI::Vector &u_ghosted,
                     const TrilinosWrappers::MPI::Vector &p_ghosted,
                     const double                         load,
                     const double                         cavity_p,
                     const bool                           with_matrix,
                     const bool                           amg_blocks);
      /**
       * The mixed formulation's terms of one cell: the pressure's internal
       * forces, the volume constraint rows and their tangents (and the
       * Schur model @p S for AMG), added to the cell's @p r, @p K.
       */
      void
      add_mixed_terms(
        const typename DoFHandler<dim>::active_cell_iterator &cell,
        const Vector<double>                                 &u_local,
        const std::vector<double>                            &p_local,
        bool                                                  with_matrix,
        bool                                                  amg_blocks,
        Vector<double>                                       &r,
        FullMatrix<double>                                   &K,
        FullMatrix<double>                                   &S);
      /**
       * Norm of the residual at the state @p x_owned (system layout) and,
       * under volume control, the cavity pressure @p cavity_p: the force rows
       * and the volume constraint V - V*(load) (in volume_residual) weighted
       * by volume_weight.
       */
      double
      residual_norm(const TrilinosWrappers::MPI::Vector &x_owned,
                    const double                         load,
                    const double                         cavity_p);
      /** Solve K x_k = b_k for each right-hand side with one factorisation or
       * preconditioner. */
      unsigned int
      solve_linear(const std::vector<const TrilinosWrappers::MPI::Vector *> &b,
                   const std::vector<TrilinosWrappers::MPI::Vector *>       &x);
      /** The prescribed cavity volume at load factor @p load (m^3). */
      double
      prescribed_volume(const double load) const;
      /**
       * The Newton unknowns in one vector over system_owned: the
       * displacement DoFs, then (mixed formulation) the pressure DoFs shifted
       * by the number of displacement DoFs, as q = p / pressure_scale.
       */
      void
      pack_state(TrilinosWrappers::MPI::Vector &x) const;
      /** A cell's system indices: displacement @p ind, then pressure @p pind +
       * n_u. */
      void
      system_dof_indices(const std::vector<types::global_dof_index> &ind,
                         const std::vector<types::global_dof_index> &pind,
                         std::vector<types::global_dof_index>       &all) const;
      /** Split @p x into the ghosted displacement and pressure (Pa). */
      void
      unpack_state(const TrilinosWrappers::MPI::Vector &x,
                   TrilinosWrappers::MPI::Vector       &u_ghosted,
                   TrilinosWrappers::MPI::Vector       &p_ghosted) const;
      /** Newton at load @p load from the current state; false on failure. */
      bool
      newton(const double load, StepStats &stats);
      /** Residual and tangent at the state @p x_owned; false (with
       * newton_failure) when det F <= 0 on any rank. */
      bool
      assemble_newton_system(const TrilinosWrappers::MPI::Vector &x_owned,
                             const double                         load,
                             const double                         cavity_p);
      /** The Newton direction @p du (and under volume control @p dP, with
       * @p w = K^-1 g); false (with newton_failure) if the solver fails. */
      bool
      solve_newton_step(TrilinosWrappers::MPI::Vector &du,
                        TrilinosWrappers::MPI::Vector &w,
                        double                        &dP,
                        StepStats                     &stats);
      /** The key results of the current state at load @p load. */
      LoadLevelResult
      current_result(const double load) const;
      void
      record_level(const double load);
      /** Structure/Measurements/Thick sphere: the levels against the closed
       * form. */
      void
      fill_thick_sphere_summary(Summary &summary) const;
      void
      summarize_discretization(Summary &summary) const;
      void
      summarize_costs(Summary &summary) const;
      void
      summarize_body_volume_change(Summary &summary) const;
      /** The probes and cavity of the last level (and the cavity pressure at
       * every level under volume control). */
      void
      summarize_last_level(Summary &summary) const;
      /** Structure/Measurements/Thick cylinder: the inner radius against the
       * closed form. */
      void
      fill_thick_cylinder_summary(Summary &summary) const;
      /** Structure/Measurements/Klotz: the levels against the Klotz curve,
       * klotz.csv. */
      void
      fill_klotz_summary(Summary &summary) const;
      /** V30 of the Klotz curve (m^3): at the level of 30 mmHg, interpolated
       * under volume control. */
      double
      klotz_volume_at_30_mmhg() const;
      /** The l2 norm of the current displacement vector (m). */
      double
      displacement_norm() const;
      /**
       * The message when the load step falls below its minimum between the
       * converged load @p from and the attempted @p to: the cause, the limit
       * load diagnosis, and only remedies that differ from the scene's
       * settings. Sets the failure's summary data.
       */
      std::string
      failure_message(const double from, const double to);
      void
      write_output(const double load, const unsigned int index);

      const StructureParameters parameters;
      const MPI_Comm            comm;
      ConditionalOStream       &log;

      // mesh, FE, reference geometry, fibres and materials
      Part<dim> part;
      // the displacement terms of the residual and tangent: elastic (the
      // isochoric law with the mixed formulation), follower pressure, springs
      ForceSet<dim>                  forces;
      ElasticForce<dim>             *elastic = nullptr;
      std::unique_ptr<FEValues<dim>> mixed_fev; ///< add_mixed_terms()
      std::unique_ptr<MeshProbes<dim>>
        probes; ///< Structure/Measurements/Probes, located at setup
      AffineConstraints<double>      constraints;
      TrilinosWrappers::SparseMatrix matrix;
      TrilinosWrappers::MPI::Vector  rhs;
      TrilinosWrappers::MPI::Vector  solution; ///< ghosted
      // The mixed formulation (Taylor-Hood P2-P1): a P1 pressure on its own
      // DoFHandler; the system numbers displacement DoFs first, then the
      // pressure DoFs + n_u. Without it, system_owned == owned.
      bool                                mixed = false;
      std::unique_ptr<FiniteElement<dim>> pressure_fe;
      DoFHandler<dim>                     pressure_dof_handler;
      IndexSet                            pressure_owned, pressure_relevant;
      IndexSet                            system_owned, system_relevant;
      TrilinosWrappers::MPI::Vector       pressure; ///< ghosted, Pa
      double pressure_scale = 1;                    ///< Pa per unit of q
      TrilinosWrappers::SparseMatrix
        displacement_matrix; ///< K_uu for AMG (mixed)
      TrilinosWrappers::SparseMatrix
        schur_matrix; ///< weighted pressure mass (mixed)
      std::vector<std::vector<bool>>      constant_modes;
      std::unique_ptr<Epetra_MultiVector> rigid_body_modes;
      static constexpr unsigned int       n_rigid_body_modes = dim == 3 ? 6 : 3;
      std::unique_ptr<DirectSolver>       direct_solver;
      double                              reference_residual = 0;
      double                              reference_volume   = 0;
      // Volume control: the cavity pressure (Pa) is a scalar unknown beside
      // the Newton vector, the cavity's follower pressure at unit pressure
      // gives both its load and the volume's gradient g = dV/du.
      bool                                   volume_control  = false;
      double                                 cavity_pressure = 0;
      std::unique_ptr<FollowerPressure<dim>> cavity_force;
      TrilinosWrappers::MPI::Vector          cavity_gradient; ///< system layout
      double volume_residual = 0;                             ///< V - V*, m^3
      double volume_weight   = 0; ///< N per m^3 in the residual norm

      std::vector<LoadLevelResult> results;
      // the failure report: why the last Newton solve failed, the converged
      // (load, |u|) path, and what was known when the run stopped
      std::string                            newton_failure;
      std::vector<std::pair<double, double>> load_path;
      bool                                   run_failed  = false;
      double                                 failed_load = 0;
      LoadLevelResult                        last_converged;
      double                                 last_min_jacobian = 0;
      double                                 load_slope_ratio  = 0;
      bool                                   limit_suspected   = false;
      CsvSeries                              step_series;
      CsvSeries                              level_series;
      unsigned int                           n_load_steps      = 0;
      unsigned int                           n_cuts            = 0;
      unsigned int                           total_newton      = 0;
      unsigned int                           total_linear      = 0;
      unsigned int                           max_linear_newton = 0;
      double                                 assembly_seconds  = 0;
      unsigned int                           n_assemblies      = 0;
      double                                 solve_seconds     = 0;
      double                                 setup_seconds     = 0;
      PartOutput<dim>                        output;
    };
  } // namespace structure
} // namespace ifed

#endif
