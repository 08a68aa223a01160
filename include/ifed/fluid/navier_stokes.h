// ifed-heart: incompressible Navier-Stokes on a staggered (MAC) grid.
//
// One step (the defaults of IBAMR's INSStaggeredHierarchyIntegrator,
// Griffith 2009, J. Comput. Phys. 228: 7565): unknowns u^{n+1}
// (faces) and p^{n+1/2} (cells),
//   rho (u^{n+1} - u^n)/dt + G p = mu/2 L (u^{n+1} + u^n) - rho N^{n+1/2} + f,
//   D u^{n+1} = q^{n+1/2}  (f and q evaluated at t^{n+1/2}, as in IBAMR),
// N^{n+1/2} by Adams-Bashforth 2 with variable-step weights; the first step
// takes two cycles (forward Euler, then the midpoint value). The coupled
// system is solved by FGMRES preconditioned by the projection method, whose
// Helmholtz and Poisson solves are V-cycles of our multigrid.
#ifndef ifed_fluid_navier_stokes_h
#define ifed_fluid_navier_stokes_h

#include <deal.II/base/function_parser.h>

#include <ifed/base/summary.h>
#include <ifed/fluid/flow_meter.h>
#include <ifed/fluid/fluid_parameters.h>
#include <ifed/fluid/grid.h>
#include <ifed/fluid/multigrid.h>
#include <ifed/fluid/pressure_source.h>
#include <ifed/fluid/windkessel.h>

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace ifed
{
  namespace fluid
  {
    /** Velocity components and pressure on the fluid layout. */
    struct StokesVector
    {
      std::array<std::vector<double>, 3> u;
      std::vector<double>                p;
    };

    /** Wall time of the parts of the steps, seconds (this rank). */
    struct FluidTimes
    {
      double convection = 0, helmholtz = 0, poisson = 0, exchange = 0,
             operator_apply = 0, krylov = 0, step = 0;
      double circulation =
        0; ///< the 0D models (Windkessels, sources) and the flow meters
      double windkessel_responses =
        0; ///< of which the implicit Windkessels' response solves
    };

    template <int dim>
    class NavierStokes
    {
    public:
      NavierStokes(const FluidParameters &parameters,
                   MPI_Comm               comm,
                   std::ostream          &log);

      /** Grid, multigrid, boundary data and the initial state. */
      void
      setup();

      /**
       * Time steps up to End time (or Maximum steps), with output files
       * unless @p write_files is false: start_run(), then advance(
       * next_time_step()) until finished(), then finish_run().
       */
      void
      run(bool write_files = true);

      // The pieces of run(), for a time loop that lives outside (a scene, the
      // FSI integrator): the same checks, series and output as run().
      /** Open the series, refuse a Time step above the CFL limit, write the
       * initial output. */
      void
      start_run(bool write_files = true);
      /** End time or Maximum steps reached. */
      bool
      finished() const;
      /** The scene's time step (CFL-controlled if so set), cut to end at End
       * time. */
      double
      next_time_step();
      /**
       * One step of size @p dt with the checks around it: refuse a CFL above
       * Maximum CFL, then step(), mass balance, divergence, NaN guard,
       * series row and output at their intervals. Throws InputError naming
       * the step, the time and the limit.
       */
      void
      advance(double dt);
      /**
       * advance() in two parts: the step with its checks, then the series
       * row, output and progress line of the state after it, for a caller
       * that changes the state in between (a nested grid).
       */
      void
      advance_state(double dt);
      void
      record_step();
      /** Flush the series, final output and profiles. */
      void
      finish_run();

      /** One step of size @p dt without checks; returns the FGMRES iterations
       * it took. The same as begin_step(), solve_step(), end_step(). */
      unsigned int
      step(double dt);
      /** The part of a step known at its start: boundary data at t^n and
       * t^{n+1}, the initial guess, the convection of u^n, the scene's
       * forces and sources, and the explicit part of the right-hand side with
       * the body force (set body_force() before this). */
      void
      begin_step(double dt);
      /** The Stokes solves of the step begun (two in the first step, the
       * convection predicted and corrected); returns the FGMRES iterations.
       * The state x holds the new velocity and pressure, while time and
       * history stay at t^n until end_step(). */
      unsigned int
      solve_step();
      /** Commits the step: time, history, ghosts and the Krylov counters. */
      void
      end_step(unsigned int iterations);

      void
      fill_summary(Summary &summary) const;

      /**
       * The state of a run after a step, this rank's part, in raw bytes (a
       * checkpoint): the fields with their ghosts, the histories of the
       * step and of the initial guess, the 0D models, meters, statistics,
       * and on rank 0 the series and the output records. load_state(),
       * after setup() and start_run(), restores it; the steps that follow
       * repeat the original run's bit for bit.
       */
      void
      save_state(std::ostream &out) const;
      void
      load_state(std::istream &in);
      /** A fingerprint of the velocity and pressure of every rank (the same on
       * all ranks). */
      std::string
      state_checksum() const;

      // The interface of the coupling and circulation components.
      /**
       * Body force f on the faces, added to the scene's Body force: f[c] is
       * the force per unit volume (N/m^3) in direction c at the faces normal
       * to c, on the layout() (index layout().index(i, j, k) is the face at
       * face_position(c, i, j, k)). The caller owns the values: the fluid
       * never zeroes them, and step() reads the owned entries of c < dim as
       * f at t^{n+1/2}. Ghost entries are not read: a caller that spreads
       * into them first calls layout().accumulate_ghosts(f[c]) (which wraps
       * periodic sides). Faces on a wall carry a prescribed velocity, so
       * the force there has no effect; values beyond walls and open sides
       * are discarded.
       */
      std::array<std::vector<double>, 3> &
      body_force()
      {
        return force;
      }
      /** Divergence source q on the cells. */
      std::vector<double> &
      divergence_source()
      {
        return source;
      }
      /** Override the pressure of open region @p r from now on. */
      void
      set_region_pressure(unsigned int r, double value);
      /**
       * Advance the Windkessels over the step just taken (@p dt) from their
       * regions' outflow and set the regions' pressures for the next step.
       */
      void
      update_windkessels(double dt);
      /** Sample the pressure over each source's ball and advance its flow to
       * the end of a step of @p dt. */
      void
      update_pressure_sources(double dt);
      /** Add the pressure sources' divergence Q w to @p q (cells). */
      void
      add_pressure_sources(std::vector<double> &q) const;
      /** Outward flux through an open region or a side ("x+"). */
      double
      flux(const std::string &region) const;
      /** The same of the velocity field @p u (with the grid's layout). */
      double
      flux_of(const std::array<std::vector<double>, 3> &u,
              const std::string                        &region) const;
      /** p and u at a point (all ranks get the value). */
      std::array<double, 4>
      probe(const std::array<double, 3> &x) const;
      /** The flow through each of Fluid/Output/Flow meters now (all ranks get
       * the values). */
      std::vector<double>
      meter_flows() const;

      /** The velocity u^n at the start of the last step (its ghosts filled,
       * like state()). */
      const std::array<std::vector<double>, 3> &
      start_of_step_velocity() const
      {
        return u_n;
      }
      /** Grid spacing h (m; equal in every direction). */
      double
      cell_size() const
      {
        return h;
      }
      /** Lower corner of the box (m). */
      std::array<double, 3>
      lower_corner() const
      {
        return prm.lower;
      }
      /**
       * Position (m) of the point (i, j, k) of an array centred on cells
       * (@p centring = -1) or on the faces normal to direction @p centring.
       */
      std::array<double, 3>
      face_position(int centring, int i, int j, int k) const
      {
        return position(centring, i, j, k);
      }
      /** Kinetic energy rho/2 sum |u|^2 h^dim of the current state (J, per
       * metre in 2D). */
      double
      kinetic_energy() const;
      const Layout &
      layout() const
      {
        return grid;
      }
      double
      time() const
      {
        return t;
      }
      const StokesVector &
      state() const
      {
        return x;
      }
      /** max over cells of |D u - q| h / max|u| after the last step. */
      double
      relative_divergence() const;
      /** The same with max|u| given (saves a pass over the velocity). */
      double
      relative_divergence(double max_abs_velocity) const;
      /**
       * Errors against the scene's exact solution at the current time (L2 and
       * L1 with the cell volume as weight; the pressure's mean difference
       * removed when the pressure is fixed only up to a constant).
       */
      void
      errors(double &u_l2,
             double &u_linf,
             double &p_l2,
             double &p_linf,
             double *u_l1 = nullptr,
             double *p_l1 = nullptr) const;

      // The seam of a nested grid (NestedGrids): boundary data from another
      // grid, and the state written back.
      /** Fills @p plane, the values of component @p c on side @p side at @p
       * time (plane order). */
      using PlaneProvider = std::function<void(double               time,
                                               unsigned int         c,
                                               unsigned int         side,
                                               std::vector<double> &plane)>;
      /**
       * The velocity components c on the wall sides s marked in sides[c][s]
       * from @p provider instead of their expressions (set before setup()).
       */
      void
      set_boundary_provider(const std::array<std::array<bool, 6>, 3> &sides,
                            PlaneProvider                             provider);
      /**
       * The positions of the boundary values of component @p c on side
       * @p side in plane order (empty where this rank's box is not on it).
       */
      std::vector<std::array<double, 3>>
      boundary_points(unsigned int c, unsigned int side) const;
      /**
       * Add to values[q] the (bi/tri)linear interpolation at points[q] of the
       * pressure (@p centring -1) or a velocity component, for the points
       * this rank owns (no communication).
       */
      void
      add_owned_values(int                                       centring,
                       const std::vector<std::array<double, 3>> &points,
                       double                                   *values) const;
      /** Whether this rank's box holds the cell around @p q (exactly one rank
       * does; outside: clamped). */
      bool
      owns_point(const std::array<double, 3> &q) const;
      /** The velocity, whose owned entries a caller may overwrite; then
       * velocity_changed(). */
      std::array<std::vector<double>, 3> &
      velocity_for_update()
      {
        return x.u;
      }
      /**
       * Refill the velocity's ghosts after velocity_for_update(), with the
       * boundary values recomputed at the current time if @p
       * new_boundary_values; max |u| and the divergence of the changed state.
       */
      void
      velocity_changed(bool new_boundary_values);
      /** Add @p shift to the pressure (fixed up to a constant, matched to
       * another grid's). */
      void
      shift_pressure(double shift);

      FluidTimes times;

    private:
      /**
       * The position of entry (ia, ib) of the boundary plane of component @p c
       * on @p side (ghost entries clamped to the box, or their images along
       * periodic directions if @p periodic_images).
       */
      dealii::Point<dim>
                                         plane_point(unsigned int c,
                                                     unsigned int side,
                                                     int          ia,
                                                     int          ib,
                                                     bool         periodic_images = false) const;
      std::array<std::array<bool, 6>, 3> provided_sides{};
      PlaneProvider                      plane_provider;

      using Planes = std::array<std::vector<double>, 6>;

      /** The (bi/tri)linear interpolation at @p q of @p a, the pressure (@p
       * centring -1) or velocity component. */
      double
      interpolate_at(const std::vector<double>   &a,
                     int                          centring,
                     const std::array<double, 3> &q) const;

      std::unique_ptr<dealii::FunctionParser<dim>>
      make_function(const std::string &expressions,
                    unsigned int       components,
                    const std::string &name) const;
      std::array<double, 3>
      position(int centring, int i, int j, int k) const;
      dealii::Point<dim>
      point(int centring, int i, int j, int k) const;
      /** a = f (component) at the owned points of a (centring)-centred array.
       */
      void
      sample(const dealii::Function<dim> &f,
             int                          centring,
             unsigned int                 component,
             std::vector<double>         &a) const;
      bool
      is_open(unsigned int side, const std::array<double, 3> &x) const;
      int
      region_of(unsigned int side, const std::array<double, 3> &x) const;

      // The steps of setup().
      void
      set_constants();
      void
      setup_multigrids();
      void
      setup_boundary_functions();
      void
      setup_pressure_sources();
      void
      setup_windkessels();
      /** Body force and Source; the exact solution's expressions are only
       * checked. */
      void
      setup_force_and_source_functions();
      void
      allocate_fields();
      void
      set_initial_state();
      /** The log line of the grid (after a warning if the multigrid has few
       * levels). */
      void
      log_grid() const;

      // The parts of fill_summary().
      void
      fill_run_summary(Summary &summary) const;
      void
      fill_error_summary(Summary &summary) const;
      void
      fill_field_summary(Summary &summary) const;
      void
      fill_time_summary(Summary &summary) const;
      void
      fill_circulation_summary(Summary &summary) const;

      void
      set_boundary_data(double t_new);
      void
      set_initial_guess();
      void
      sample_scene_forces(double alpha);
      void
      assemble_explicit_part(double alpha);

      void
      boundary_values(double time, std::array<Planes, 3> &velocity) const;
      void
      pressure_planes(double time, Planes &p) const;
      void
      fill_velocity_ghosts(std::array<std::vector<double>, 3> &u,
                           const std::array<Planes, 3>        *values,
                           int                                 width = -1);
      void
      fill_pressure_ghosts(std::vector<double> &p,
                           const Planes        *values,
                           int                  width = -1);

      void
      convection(const std::array<std::vector<double>, 3> &u,
                 std::array<std::vector<double>, 3>       &n);
      void
      laplacian_add(const std::vector<double> &u,
                    int                        c,
                    double                     factor,
                    std::vector<double>       &y) const;
      void
      apply_stokes(StokesVector &v, StokesVector &y, bool homogeneous);
      void
      precondition(StokesVector &r, StokesVector &z);
      unsigned int
      solve(const StokesVector &F, StokesVector &x, double &residual);
      void
      stokes_residual(const StokesVector &F, StokesVector &x, StokesVector &r);
      void
      orthonormalize(unsigned int j, std::vector<std::vector<double>> &H);
      void
      rotate(unsigned int                      j,
             std::vector<std::vector<double>> &H,
             std::vector<double>              &cs,
             std::vector<double>              &sn,
             std::vector<double>              &g) const;
      void
      add_krylov_correction(unsigned int                            j,
                            const std::vector<std::vector<double>> &H,
                            const std::vector<double>              &g,
                            StokesVector                           &x) const;
      /** Throws if FGMRES diverged or missed its target. */
      void
      check_krylov_result(double residual, double target, double norm_F) const;

      double
      dot(const StokesVector &a, const StokesVector &b) const;
      void
      add(StokesVector &y, double a, const StokesVector &x) const;
      /**
       * y += a x on the owned entries, and the local (not reduced) sum of
       * y z over them after the update, summed like dot() (z may be y).
       * One pass for a step of modified Gram-Schmidt and the next product.
       */
      double
      add_and_local_dot(StokesVector       &y,
                        double              a,
                        const StokesVector &x,
                        const StokesVector &z) const;
      /** y = a x on the owned entries. */
      void
      scale_owned(StokesVector &y, double a, const StokesVector &x) const;
      void
      allocate(StokesVector &v) const;
      void
      zero_fixed(StokesVector &v) const;
      double
      max_velocity() const;

      /**
       * Implicit Windkessels: the step's solution for a unit pressure on
       * each Windkessel region (zero forcing, velocities and other
       * pressures), with ghosts, and the outflows it drives through every
       * Windkessel region; solved when the time step size changes.
       */
      void
      compute_windkessel_responses();
      /**
       * Implicit Windkessels: after a step taken with the regions'
       * pressures p*, find the pressures p = p_wk(t^{n+1}) + R_c Q^{n+1}
       * that the step's outflow with them implies (a linear system of the
       * Windkessels' size, the step being affine in the region pressures)
       * and add the responses times p - p* to the solution.
       */
      void
      correct_windkessel_pressures(double dt);

      /** VTU/HDF5 output at this step if due (always if @p force_vtu). */
      void
      output(bool force_vtu);
      void
      write_vtu(unsigned int number) const;
      /** The cell fields (u, p, vorticity, divergence) of one step. */
      void
      cell_fields(std::vector<double> &u,
                  std::vector<double> &p,
                  std::vector<double> &vorticity,
                  std::vector<double> &divergence) const;
      void
      write_hdf5(unsigned int number) const;
      void
      write_profiles();

      const FluidParameters prm;
      MPI_Comm              comm;
      std::ostream         &log;
      Layout                grid;
      double                h;
      double                dt = 0, dt_old = 0, t = 0, continuity_scale = 1;
      unsigned int          n_steps = 0;
      // the last step, for its series row: size, FGMRES iterations, CFL,
      // relative divergence
      double       last_dt = 0, last_cfl = 0, last_div = 0;
      unsigned int last_its     = 0;
      bool         have_history = false;
      // the state of a run (start_run() ... finish_run())
      bool write_files = false, writer = false; ///< writer: rank 0 writes files
      // the progress line on a terminal: shown at all, wall time of the start
      // and the last refresh, width
      bool        progress       = false;
      double      progress_start = 0, progress_last = 0, progress_t0 = 0;
      std::size_t progress_width = 0;
      /** Refresh the progress line (at most twice a second); @p done: clear it.
       */
      void
                   show_progress(bool done);
      unsigned int vtu_count = 0;
      double       eps       = 0,
             umax = 0; ///< end-time tolerance; max |u| of the current state

      std::array<std::unique_ptr<Multigrid>, 3> helmholtz;
      std::unique_ptr<Multigrid>                poisson;
      std::array<BoundarySigns, 3>              velocity_signs;
      BoundarySigns                             pressure_signs;
      bool                                      pressure_singular = false;

      StokesVector                       x, F, work, scratch;
      std::array<std::vector<double>, 3> u_n, n_now, n_old, explicit_part,
        force, scene_force;
      std::vector<double>       source, scene_source;
      std::vector<StokesVector> V, Z;
      std::vector<double>       tmp_p, phi;
      std::vector<double> p_old; // the pressure at the start of the last step

      std::array<Planes, 3> bv_old, bv_new;
      double                bv_old_time = -1, bv_new_time = -1;
      Planes                p_planes;
      std::vector<double>   region_pressure;
      std::vector<bool>     region_overridden;
      std::vector<std::unique_ptr<dealii::FunctionParser<dim>>>
        region_functions;
      // the Windkessels of Fluid/Boundary/Windkessels: model, open region
      // index, last outflow (m^3/s)
      std::vector<Windkessel>   windkessels;
      std::vector<unsigned int> windkessel_region;
      std::vector<double>       windkessel_flow;
      std::vector<StokesVector>
        windkessel_response; ///< per Windkessel (implicit coupling)
      std::vector<std::vector<double>>
        windkessel_outflow; ///< [v][w]: outflow at v per unit pressure at w
      double windkessel_response_dt = 0;
      // the pressure-driven sources of Fluid/Pressure sources: model, owned
      // cells of their ball with the normalised weight (sum w h^dim = 1), the
      // last sampled pressure (Pa)
      std::vector<PressureSource>                              source_models;
      std::vector<std::vector<std::pair<std::size_t, double>>> source_cells;
      std::vector<double>                                      source_pressure;
      std::vector<FlowMeter> meters; ///< Fluid/Output/Flow meters
      std::array<std::unique_ptr<dealii::FunctionParser<dim>>, 6>
                                                   wall_functions;
      std::unique_ptr<dealii::FunctionParser<dim>> force_function,
        source_function;
      std::map<std::string, double> constants;

      // statistics
      unsigned int krylov_total = 0, krylov_max = 0, solves = 0;
      double       steady_seconds     = 0;
      double       step_start         = 0; ///< MPI_Wtime at begin_step()
      double       max_rel_divergence = 0, max_cfl_seen = 0, max_net_flux = 0,
             max_gross_flux = 0;
      std::array<double, 2>                       profile_errors{{-1, -1}};
      CsvSeries                                   series;
      std::vector<std::pair<double, std::string>> pvd_entries;
    };
  } // namespace fluid
} // namespace ifed

#endif
