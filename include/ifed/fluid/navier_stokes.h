// ifed-heart: incompressible Navier-Stokes on a staggered (MAC) grid.
//
// One step (IBAMR's INSStaggeredHierarchyIntegrator defaults, see
// ../shared/research/ifed_anchors.md section 2.2-2.3): unknowns u^{n+1}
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
#include <ifed/fluid/fluid_parameters.h>
#include <ifed/fluid/grid.h>
#include <ifed/fluid/multigrid.h>

#include <array>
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
      double convection = 0, helmholtz = 0, poisson = 0, exchange = 0, operator_apply = 0,
             krylov = 0, step = 0;
    };

    template <int dim>
    class NavierStokes
    {
    public:
      NavierStokes(const FluidParameters &parameters, MPI_Comm comm, std::ostream &log);

      /** Grid, multigrid, boundary data and the initial state. */
      void
      setup();

      /** Time steps up to End time (or Maximum steps), with output files unless @p write_files is false. */
      void
      run(bool write_files = true);

      /** One step of size @p dt; returns the FGMRES iterations it took. */
      unsigned int
      step(double dt);

      void
      fill_summary(Summary &summary) const;

      // The interface of the coupling and circulation components.
      /** Body force f on the faces (added to the scene's Body force). */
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
      /** Outward flux through an open region or a side ("x+"). */
      double
      flux(const std::string &region) const;
      /** p and u at a point (all ranks get the value). */
      std::array<double, 4>
      probe(const std::array<double, 3> &x) const;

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
      /** Errors against the scene's exact solution at the current time. */
      void
      errors(double &u_l2, double &u_linf, double &p_l2, double &p_linf) const;

      FluidTimes times;

    private:
      using Planes = std::array<std::vector<double>, 6>;

      std::unique_ptr<dealii::FunctionParser<dim>>
      make_function(const std::string &expressions, unsigned int components, const std::string &name) const;
      std::array<double, 3>
      position(int centring, int i, int j, int k) const;
      dealii::Point<dim>
      point(int centring, int i, int j, int k) const;
      /** a = f (component) at the owned points of a (centring)-centred array. */
      void
      sample(const dealii::Function<dim> &f, int centring, unsigned int component, std::vector<double> &a) const;
      bool
      is_open(unsigned int side, const std::array<double, 3> &x) const;
      int
      region_of(unsigned int side, const std::array<double, 3> &x) const;

      void
      boundary_values(double time, std::array<Planes, 3> &velocity) const;
      void
      pressure_planes(double time, Planes &p) const;
      void
      fill_velocity_ghosts(std::array<std::vector<double>, 3> &u, const std::array<Planes, 3> *values,
                           int width = -1);
      void
      fill_pressure_ghosts(std::vector<double> &p, const Planes *values, int width = -1);

      void
      convection(const std::array<std::vector<double>, 3> &u, std::array<std::vector<double>, 3> &n);
      void
      laplacian_add(const std::vector<double> &u, int c, double factor, std::vector<double> &y) const;
      void
      apply_stokes(StokesVector &v, StokesVector &y, bool homogeneous);
      void
      precondition(StokesVector &r, StokesVector &z);
      unsigned int
      solve(const StokesVector &F, StokesVector &x, double &residual);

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
      add_and_local_dot(StokesVector &y, double a, const StokesVector &x, const StokesVector &z) const;
      /** y = a x on the owned entries. */
      void
      scale_owned(StokesVector &y, double a, const StokesVector &x) const;
      void
      allocate(StokesVector &v) const;
      void
      zero_fixed(StokesVector &v) const;
      double
      max_velocity() const;

      void
      write_vtu(unsigned int number) const;
      /** The cell fields (u, p, vorticity, divergence) of one step. */
      void
      cell_fields(std::vector<double> &u, std::vector<double> &p, std::vector<double> &vorticity,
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
      bool                  have_history = false;

      std::array<std::unique_ptr<Multigrid>, 3> helmholtz;
      std::unique_ptr<Multigrid>                poisson;
      std::array<BoundarySigns, 3>              velocity_signs;
      BoundarySigns                             pressure_signs;
      bool                                      pressure_singular = false;

      StokesVector                       x, F, work, scratch;
      std::array<std::vector<double>, 3> u_n, n_now, n_old, explicit_part, force, scene_force;
      std::vector<double>                source, scene_source;
      std::vector<StokesVector>          V, Z;
      std::vector<double>                tmp_p, phi;
      std::vector<double>                p_old; // the pressure at the start of the last step

      std::array<Planes, 3> bv_old, bv_new;
      double                bv_old_time = -1, bv_new_time = -1;
      Planes                p_planes;
      std::vector<double>   region_pressure;
      std::vector<bool>     region_overridden;
      std::vector<std::unique_ptr<dealii::FunctionParser<dim>>> region_functions;
      std::array<std::unique_ptr<dealii::FunctionParser<dim>>, 6> wall_functions;
      std::unique_ptr<dealii::FunctionParser<dim>> force_function, source_function;
      std::map<std::string, double>               constants;

      // statistics
      unsigned int krylov_total = 0, krylov_max = 0, solves = 0;
      double       steady_seconds = 0;
      double       max_rel_divergence = 0, max_cfl_seen = 0, max_net_flux = 0, max_gross_flux = 0;
      std::array<double, 2> profile_errors{{-1, -1}};
      CsvSeries    series;
      std::vector<std::pair<double, std::string>> pvd_entries;
    };
  } // namespace fluid
} // namespace ifed

#endif
