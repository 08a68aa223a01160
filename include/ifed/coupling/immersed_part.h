// ifed-heart: one structure immersed in the fluid, the operations a coupling
// scheme composes into a step.
#ifndef ifed_coupling_immersed_part_h
#define ifed_coupling_immersed_part_h

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/timer.h>

#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <deal.II/fe/fe_values.h>

#include <ifed/base/summary.h>
#include <ifed/coupling/coupling_parameters.h>
#include <ifed/coupling/excess_mass.h>
#include <ifed/coupling/mac_transfer.h>
#include <ifed/coupling/mass_solver.h>
#include <ifed/fluid/fluid_parameters.h>
#include <ifed/fluid/navier_stokes.h>
#include <ifed/fluid/nested_grids.h>
#include <ifed/structure/force.h>
#include <ifed/structure/part.h>
#include <ifed/structure/part_output.h>
#include <ifed/structure/probes.h>
#include <ifed/structure/structure_parameters.h>

#include <array>
#include <deque>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

class Epetra_Vector;

namespace ifed
{
  namespace coupling
  {
    /**
     * One structure immersed in the fluid: its mesh, laws and forces, its
     * kernel and its coupling (nodal, Wells et al. 2023, or elemental,
     * Griffith & Luo 2017), its measurements, outputs and checkpoint record.
     * A CouplingScheme composes the operations below into a time step; the
     * fluid belongs to the scene (ImmersedScene), which hands it to every
     * part. With u the displacement, U the structure velocity, v the fluid
     * velocity: predict_midpoint() sets X + u^n + dt/2 U^n, compute_forces()
     * the nodal load b there, spread_forces() adds S b into the fluid's body
     * force, correct() moves the part with J (v^n + v^{n+1})/2 and routes its
     * points to their new positions, update_velocity() sets U^{n+1} = J
     * v^{n+1}, finish_step() records. The structure keeps its own partition
     * (METIS), the fluid its boxes; MacTransfer routes between them.
     */
    template <int dim>
    class ImmersedPart
    {
    public:
      /** @p name names the files and summary keys of the part when @p named
       * (a scene with Structure/Parts); otherwise they are
       * structure_series.csv, structure.pvd and structure_* keys. */
      ImmersedPart(const std::string                    &name,
                   const bool                            named,
                   const structure::StructureParameters &structure_parameters,
                   const fluid::FluidParameters         &fluid_parameters,
                   const CouplingParameters             &parameters,
                   fluid::NestedGrids<dim>              &levels,
                   MPI_Comm                              comm,
                   dealii::ConditionalOStream           &log);
      ~ImmersedPart();

      const std::string &
      name() const
      {
        return part_name;
      }
      /** The volumetric stability estimate of explicit coupling,
       * C h sqrt(rho / Beta) with the part's largest Beta (s). */
      double
      stable_time_step() const;
      /** Refuse @p dt above stable_time_step(), naming the parameters. */
      void
      check_time_step(const double dt) const;
      /** Before the fluid's set-up: the density check, the mesh, the forces
       * and the owned nodes. */
      void
      setup_structure();
      /** After the fluid's set-up: the transfer (spreading into the fluid's
       * box widened by @p reach cells, at least the kernel's), the vectors,
       * the initial state, the first series row and output. */
      void
      setup_coupling(const int reach);
      /** The reach of the part's kernel in cells. */
      int
      kernel_reach() const;
      /** The widened box spread_forces() adds into. */
      const fluid::Layout &
      spread_layout() const
      {
        return transfer->wide_layout();
      }

      /** The momentum at the start of the step (the last step's end). */
      Tensor<1, dim>
      start_momentum() const;
      /** u* = u^n + dt/2 U^n, and the ghosts of u* and U^n. */
      void
      predict_midpoint(const double dt);
      /** The nodal load b at u*, t + dt/2 (and the excess mass's), and its
       * net force. */
      void
      compute_forces(const double t, const double dt);
      /** Route the points at u* and add the spread load into @p w, arrays
       * on spread_layout() (add_spread_to_grid() sums them into the fluid).
       */
      void
      spread_forces(std::array<std::vector<double>, 3> &w);
      /** sum_i b_i of the last load (over the ranks). */
      const Tensor<1, dim> &
      net_force() const
      {
        return last_total_force;
      }
      /** sum_i |b_i| of the last load (over the ranks). */
      double
      load_magnitude() const
      {
        return load_size;
      }
      /** U^{n+1/2} = J[u*] @p mean_velocity, u^{n+1} = u^n + dt U^{n+1/2}, and
       * the points routed to X + u^{n+1}. */
      void
      correct(const std::array<std::vector<double>, 3> &mean_velocity,
              const double                              dt);
      /** U^{n+1} = J[u^{n+1}] @p v. */
      void
      update_velocity(const std::array<std::vector<double>, 3> &v);
      /** The fluid's force on the part over the step and the outputs due. */
      void
      finish_step(const Tensor<1, dim> &momentum_at_start,
                  const double          t,
                  const double          dt);
      void
      finish();
      unsigned int
      steps() const
      {
        return n_steps;
      }
      /** The part's summary keys (structure_*, its probes, ...). */
      void
      fill_summary(Summary &summary) const;
      /** The wall seconds of forces, spread, interpolation, routing and mass
       * solves on this rank. */
      std::array<double, 5>
      seconds() const
      {
        return {{force_seconds,
                 spread_seconds,
                 interpolation_seconds,
                 routing_seconds,
                 mass_solve_seconds}};
      }
      /** This rank's state after a step in raw bytes, for checkpoints;
       * @p spread_error: the scene's largest spread error, kept in the
       * record. */
      void
      save_state(std::ostream &out, const double spread_error) const;
      /** Restore the state of save_state() after setup(), without
       * communication; returns the spread error. */
      double
      load_state(std::istream &in);
      /** A hash of every rank's displacement and velocity, to compare runs bit
       * for bit. Collective. */
      std::string
      state_checksum() const;
      /** For a failure message: the cause of a likely explicit-coupling
       * instability and its remedy, or empty. */
      std::string
      instability_diagnosis() const;
      /** The reference positions of all the part's nodes (every rank's), on
       * every rank. Collective; after setup_structure(). */
      std::vector<Point<dim>>
      all_reference_nodes() const;
      /** How many of @p points lie strictly inside a reference cell of the
       * part, over the ranks. Collective; after setup_structure(). */
      unsigned long long
      count_points_inside(const std::vector<Point<dim>> &points) const;
      /** Rewrite the series file with the rows so far (rank 0). */
      void
      flush_series() const;

      /** Area (2D) or volume (3D) of the structure, int J dX; its centroid and
       * smallest J if asked. */
      double
      structure_measure(Point<dim> *centroid   = nullptr,
                        double     *smallest_J = nullptr) const;
      /** Area or volume inside the boundary Enclosed boundary id (current
       * configuration). */
      double
      enclosed_measure() const;

    private:
      /** Node positions chi = X + @p u at the owned nodes. */
      std::vector<Point<dim>>
      node_positions(const dealii::TrilinosWrappers::MPI::Vector &u) const;
      /**
       * The interaction points at the positions X + @p u (the nodes, or the
       * elemental quadrature points), routed with their stencils
       * (MacTransfer::prepare): the spread and the interpolations that
       * follow work on them. @p node_positions_known: the node positions
       * X + @p u when already computed (the nodal coupling's points; empty:
       * computed here).
       */
      void
      prepare_points(const dealii::TrilinosWrappers::MPI::Vector &u,
                     bool                      with_surface         = false,
                     std::vector<Point<dim>> &&node_positions_known = {});
      /** The last solution but one of a mass solve repeated every step (first
       * guesses by extrapolation). */
      struct SolveHistory
      {
        dealii::TrilinosWrappers::MPI::Vector previous;
        unsigned int                          n_solutions = 0;
      };
      /** Interpolate the fluid field @p v at the prepared points into the nodal
       * vector @p U. */
      void
      interpolate_velocity(const std::array<std::vector<double>, 3> &v,
                           dealii::TrilinosWrappers::MPI::Vector    &U,
                           SolveHistory                             &history);
      /**
       * The node positions X + @p u; the run stops with a message if one
       * leaves the fluid's domain or @p u is not finite.
       */
      std::vector<Point<dim>>
      checked_node_positions(const dealii::TrilinosWrappers::MPI::Vector &u);

      // elemental coupling (Griffith & Luo 2017)
      /** The size of a deformed element from its node positions x[a * dim + c]:
       * its largest vertex distance. */
      double
      deformed_size(const double *x) const;
      /** The rule of an element: its scalar shape values N[q * n_nodes + a] and
       * its reference JxW. */
      struct ElementRule
      {
        const std::vector<double> *N;
        const std::vector<double> *JxW;
        unsigned int
        n_points() const
        {
          return JxW->size();
        }
      };
      /**
       * The quadrature of @p cell when its deformed size is @p size_in_cells
       * fluid cells. The shape values are cached per rule and the reference
       * JxW per cell (recomputed only when the cell's rule changes).
       */
      ElementRule
      element_rule(
        const typename dealii::DoFHandler<dim>::active_cell_iterator &cell,
        double size_in_cells);
      /** The interaction points of every owned cell at the positions X + @p u
       * (ghosted), into `points`. */
      void
      elemental_points(const dealii::TrilinosWrappers::MPI::Vector &u);
      /**
       * The nodes per cell, the ghosted scratch and the per-cell rules of
       * the elemental coupling (its passes over the cells use Part::local:
       * the DoF of node a and component c of cell k at
       * cell_dofs[(k n_nodes + a) dim + c]).
       */
      void
      setup_elemental();
      /** Solve M x = b with the lumped or the consistent mass matrix (unit
       * density); @p x: the first guess. */
      void
      mass_solve(const dealii::TrilinosWrappers::MPI::Vector &b,
                 dealii::TrilinosWrappers::MPI::Vector       &x,
                 SolveHistory                                &history);
      /** Spread the force density of the nodal load (and, split, the boundary
       * tractions) from the prepared points. */
      void
      spread_elemental(std::array<std::vector<double>, 3> &w);
      /**
       * Split forces: the boundary faces of the owned cells with their face
       * rules (shape values and reference gradients, normals, JxW), once.
       */
      void
      setup_boundary_faces();
      /**
       * Split forces at the positions X + @p u (ghosted): the boundary
       * points and their forces -P N dA into `surface`, and the nodal load
       * without its boundary term into `interior_load`.
       */
      void
      split_boundary_forces(const dealii::TrilinosWrappers::MPI::Vector &u);
      void
      interpolate_elemental(const std::array<std::vector<double>, 3> &v,
                            dealii::TrilinosWrappers::MPI::Vector    &U,
                            SolveHistory                             &history);
      void
      record();
      /** momentum_weights: int phi_i dX of each DoF on the reference
       * configuration. */
      void
      setup_momentum_weights();
      /** 1/2 rho U^T M_lumped U of the structure's velocity (rho the fluid's),
       * plus the excess mass's. */
      double
      kinetic_energy() const;
      /** Whether the kinetic energy grew tenfold over the last 8 steps without
       * slowing (as an instability does; a start from rest grows like a power
       * of t, ever slower per step). */
      bool
      exponential_growth() const;
      /** Keep the series written so far and throw @p message (with
       * instability_diagnosis() if @p diagnose). */
      [[noreturn]] void
      stop_run(const std::string &message, const bool diagnose = true) const;
      /** "the explicit coupling went unstable ...; reduce the Time step (...)":
       * the cause and its remedy. */
      std::string
      instability_remedy() const;
      /** Whether a material is denser than the fluid (Coupling/Structure
       * density); refuses what cannot run. */
      bool
      check_excess_mass() const;
      /** The largest Beta of the part's materials (Pa). */
      double
      largest_beta() const;
      /** "structure", or "part <name>" in a scene of several parts. */
      std::string
      described() const
      {
        return named ? "part " + part_name : std::string("structure");
      }
      /** The structure's momentum rho int U dX (U owned; rho the fluid's: a
       * neutrally buoyant structure). */
      Tensor<1, dim>
      momentum(const dealii::TrilinosWrappers::MPI::Vector &U) const;
      /** The midrange, amplitude and frequency of the series' force and probe
       * columns since Averages from. */
      void
      add_oscillation_statistics(Summary &s) const;
      void
      write_structure(unsigned int index);

      /** The serial mesh, checked against the parameters, into the part. */
      void
      setup_part();
      void
      add_forces();
      /** nodes, node_owned_lids and node_reference_lids. */
      void
      find_owned_nodes();
      /** The MacTransfer on the fluid's grid, with the Wall contact sides,
       * spreading into the box widened by @p reach. */
      void
      setup_transfer(const int reach);
      void
      warn_if_kernel_unstable_at_walls();
      /** The vectors on the part's layouts, and the momentum weights. */
      void
      reinit_vectors();
      void
      interpolate_initial_displacement();
      /** The probes and structure_series.csv (opened on rank 0). */
      void
      setup_series();

      // the stages of a step
      /** The load at the midpoint (ghosted_u, ghosted_v, t + dt/2) and the
       * excess mass's. */
      void
      compute_midpoint_forces(const double t, const double dt);
      /** last_total_force and load_size from the owned load values @p b (over
       * the ranks), their maxima and the averaged force integral. */
      void
      sum_net_force(const double *b, const double t, const double dt);
      /** last_traction and its integral from the step's momentum balance. */
      void
      update_traction(const Tensor<1, dim> &momentum_start,
                      const double          t,
                      const double          dt);
      /** The series row and the VTU output, when due. */
      void
      write_step_outputs();

      const std::string                    part_name;
      const bool                           named;
      const structure::StructureParameters sp;
      const fluid::FluidParameters         fp;
      const CouplingParameters             prm;
      const MPI_Comm                       comm;
      dealii::ConditionalOStream          &log;

      structure::Part<dim>       part;
      structure::PartOutput<dim> output;
      structure::ForceSet<dim>   forces;
      fluid::NestedGrids<dim>   &levels; ///< the scene's fluid
      fluid::NavierStokes<dim>
        &fluid; ///< the grid the structure couples to (the finest)
      std::unique_ptr<MacTransfer<dim>> transfer;
      std::unique_ptr<structure::MeshProbes<dim>>
        probes; ///< Structure/Measurements/Probes
      std::vector<Tensor<1, dim>>
        probe_displacements; ///< at the last recorded row
      /** The dim DoFs of every locally owned node. */
      std::vector<std::array<dealii::types::global_dof_index, dim>> nodes;
      /** Their local indices in owned vectors and in the ghosted reference
       * positions. */
      std::vector<std::array<int, dim>> node_owned_lids, node_reference_lids;
      dealii::TrilinosWrappers::MPI::Vector displacement, velocity; ///< owned
      dealii::TrilinosWrappers::MPI::Vector ghosted_u, ghosted_v, load;
      /** u^n + dt/2 U^n of the current step. */
      dealii::TrilinosWrappers::MPI::Vector midpoint_displacement;
      /** elemental: scratch on the ghosted layout (positions, force density).
       */
      dealii::TrilinosWrappers::MPI::Vector ghosted_work, load_scratch;
      unsigned int                          n_cell_nodes = 0;
      std::unique_ptr<Epetra_Vector> ghost_sums; ///< on the ghosted layout
      std::map<unsigned int, std::unique_ptr<dealii::FEValues<dim>>>
        element_rules; ///< by points per direction
      std::map<unsigned int, std::vector<double>>
        rule_shape_values; ///< by points per direction
      /** Per active cell: its rule's points per direction (0: none yet), shape
       * values and reference JxW. */
      struct CellRule
      {
        unsigned int               m = 0;
        const std::vector<double> *N = nullptr;
        std::vector<double>        JxW;
      };
      std::vector<CellRule> cell_rules;
      MassSolver<dim>       mass_solver;
      std::unique_ptr<ExcessMass<dim>>
        excess_mass; ///< null: the structure has the fluid's density
      /** U^{n+1/2} and (elemental) the force density of the last step: first
       * guesses of the mass solves. */
      dealii::TrilinosWrappers::MPI::Vector half_velocity, force_density;
      unsigned long long mass_cg_iterations = 0, mass_solves = 0;
      SolveHistory       force_density_history, half_velocity_history,
        velocity_history;
      /** Split forces: per boundary face of an owned cell its rule on the
       * reference configuration. */
      struct BoundaryFace
      {
        std::size_t                 cell;   ///< index in Part::local.cells
        std::vector<double>         N, JxW; ///< N[q n_nodes + a]
        std::vector<Tensor<1, dim>> grad_N, normal; ///< grad_N[q n_nodes + a]
        std::vector<Tensor<2, dim>>
          G; ///< the reference gradient at the points (empty: none)
      };
      std::vector<BoundaryFace> boundary_faces;
      struct SurfaceForces
      {
        std::vector<Point<dim>>     X;
        std::vector<Tensor<1, dim>> V; ///< -P N dA
      } surface;
      dealii::TrilinosWrappers::MPI::Vector interior_load;
      /** The prepared interaction points; elemental: per owned cell its rule
       * and first point (split: the boundary points after the interior ones).
       */
      struct InteractionPoints
      {
        std::vector<Point<dim>>  X;
        std::vector<std::size_t> first;
        std::vector<ElementRule> rules;
      } points;
      std::vector<Tensor<1, dim>>
        point_values; ///< scratch: values at the prepared points

      bool         denser_than_fluid = false;
      unsigned int n_steps           = 0;
      double       initial_measure = 0, initial_enclosed = 0;
      double       max_total_force = 0, max_load = 0;
      Tensor<1, dim>
             force_integral; ///< of the net force over the averaged steps (N s)
      double averaged_time     = 0; ///< s
      double load_size         = 0; ///< sum_i |b_i| of the last step
      double max_measure_drift = 0, max_enclosed_drift = 0,
             min_J         = std::numeric_limits<double>::max();
      double force_seconds = 0, routing_seconds = 0, spread_seconds = 0,
             mass_solve_seconds = 0, interpolation_seconds = 0;
      Tensor<1, dim> last_total_force;
      /** The fluid's force on the structure over the last step, (P^{n+1} - P^n)
       * / dt - F^{n+1/2}, and its integral. */
      Tensor<1, dim> last_traction, traction_integral;
      /** The momentum of the last step's end velocity (the next step's start),
       * if computed. */
      Tensor<1, dim> end_momentum;
      bool           end_momentum_known = false;
      /** The structure's kinetic energy after each of the last steps (oldest
       * first), for instability_diagnosis. */
      std::deque<double> recent_kinetic_energy;
      /** int phi_i dX of each DoF (owned): the momentum's weights. */
      dealii::TrilinosWrappers::MPI::Vector momentum_weights;
      CsvSeries                             series;
      unsigned int                          vtu_count = 0;
      /** The setup's advisory (log and summary.json's coupling_warning), or
       * empty. */
      std::string warning;
    };
  } // namespace coupling
} // namespace ifed

#endif
