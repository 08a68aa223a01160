// ifed-heart: declaration and checking of the fluid parameters.
#include <deal.II/base/utilities.h>

#include <ifed/base/exceptions.h>
#include <ifed/base/strings.h>
#include <ifed/base/units.h>
#include <ifed/fluid/fluid_parameters.h>
#include <ifed/fluid/grid.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace ifed
{
  namespace fluid
  {
    namespace
    {

      std::vector<double>
      numbers(const std::string &text, const std::string &name)
      {
        std::vector<double> v;
        for (const auto &piece :
             dealii::Utilities::split_string_list(text, ','))
          {
            if (trim(piece).empty())
              continue;
            v.push_back(to_double(trim(piece), name + " (in <" + text + ">)"));
          }
        return v;
      }
    } // namespace

    bool
    OpenRegion::contains(const std::array<double, 3> &x,
                         const unsigned int           dim) const
    {
      const unsigned int d = side / 2;
      if (shape == whole)
        return true;
      if (shape == polygon)
        {
          // even-odd rule in the tangential coordinates (a, b) of the side
          const unsigned int a = d == 0 ? 1 : 0, b = d == 2 ? 1 : 2;
          bool               inside = false;
          for (std::size_t i = 0, j = vertices.size() - 1; i < vertices.size();
               j = i++)
            {
              const auto &p = vertices[i], &q = vertices[j];
              if ((p[1] > x[b]) != (q[1] > x[b]) &&
                  x[a] < (q[0] - p[0]) * (x[b] - p[1]) / (q[1] - p[1]) + p[0])
                inside = !inside;
            }
          return inside;
        }
      double r2 = 0;
      for (unsigned int e = 0; e < dim; ++e)
        if (e != d)
          {
            const double dx = x[e] - centre[e];
            if (shape == rectangle &&
                std::abs(dx) > half_width[e] * (1 + 1e-12))
              return false;
            r2 += dx * dx;
          }
      return shape == rectangle || r2 <= radius * radius * (1 + 1e-12);
    }

    void
    FluidParameters::declare_parameters(dealii::ParameterHandler &prm)
    {
      prm.enter_subsection("Fluid");
      declare_fluid_entries(prm);
      declare_time_parameters(prm);
      declare_boundary_parameters(prm);
      declare_solver_parameters(prm);
      declare_output_parameters(prm);
      declare_refinement_parameters(prm);
      declare_exact_solution_parameters(prm);
      prm.leave_subsection();
    }

    void
    FluidParameters::declare_fluid_entries(dealii::ParameterHandler &prm)
    {
      using namespace dealii;
      prm.declare_entry("Dimension", "2", Patterns::Integer(2, 3), "2 or 3.");
      prm.declare_entry(
        "Domain lower",
        "0, 0, 0",
        Patterns::List(Patterns::Double()),
        "Lower corner of the box [m] (dim numbers; extra ones are ignored).");
      prm.declare_entry("Domain upper",
                        "1, 1, 1",
                        Patterns::List(Patterns::Double()),
                        "Upper corner of the box [m].");
      prm.declare_entry(
        "Cells",
        "32, 32, 32",
        Patterns::List(Patterns::Integer(1)),
        "Cells per direction. Cells must be cubes (squares in 2D): "
        "(upper - lower) / cells must agree in every direction. Even "
        "counts with many factors of 2 give the multigrid its levels.");
      prm.declare_entry("Density",
                        "1",
                        Patterns::Double(0),
                        "rho [kg/m^3] (> 0).");
      prm.declare_entry("Viscosity",
                        "0.01",
                        Patterns::Double(0),
                        "Dynamic viscosity mu [Pa s] (>= 0).");
      prm.declare_entry(
        "Constants",
        "",
        Patterns::Anything(),
        "Constants for the expressions below, 'name=value, ...'. "
        "rho, mu, nu = mu/rho and pi are always defined.");
      prm.declare_entry(
        "Initial velocity",
        "0; 0; 0",
        Patterns::Anything(),
        "u(x, y, z) at t = 0 [m/s]: dim expressions separated by ';' "
        "(deal.II FunctionParser syntax; variables x, y, z, t).");
      prm.declare_entry(
        "Body force",
        "",
        Patterns::Anything(),
        "f(x, y, z, t) [N/m^3], dim expressions; empty: none. Evaluated at "
        "t + dt/2; the coupling adds its spread force to this.");
      prm.declare_entry(
        "Source",
        "",
        Patterns::Anything(),
        "Divergence source q(x, y, z, t) [1/s] (div u = q); empty: none.");
      prm.declare_entry(
        "Pressure sources",
        "",
        Patterns::Anything(),
        "Pressure-driven sources (3D; the paper's venous return), 'name: x, y, "
        "z, "
        "radius, R, L, p_source[, Q0]; ...': L dQ/dt + R Q = p_source - p, p "
        "the "
        "pressure averaged over the source's ball with its cosine weight, and "
        "the "
        "flow Q enters as a divergence source of that weight (radius in m, at "
        "least "
        "2 cells, the ball inside the box). R in mmHg s/mL, L in mmHg s^2/mL "
        "or as a "
        "multiple of the time step ('300 dt'), p_source in mmHg, Q0 (initial "
        "flow) in "
        "mL/s. Q is advanced by backward Euler before each step from the "
        "pressure of "
        "the step before. The flow must leave through open sides or regions.");
      prm.declare_entry(
        "Convection",
        "cui",
        Patterns::Selection("none|centred|upwind|cui"),
        "Convective term (advective form) u . grad u: centred (second order, "
        "no dissipation), upwind (first order), cui (limited third-order "
        "upwind, bounded: the cubic-upwind interpolation of Waterson & "
        "Deconinck), none (Stokes).");
      prm.declare_entry(
        "Ghost width",
        "4",
        Patterns::Integer(2, 8),
        "Ghost cells around each rank's box (>= 3 for cui; the delta "
        "kernels of the coupling need up to 4).");
    }

    void
    FluidParameters::declare_time_parameters(dealii::ParameterHandler &prm)
    {
      using namespace dealii;
      prm.enter_subsection("Time");
      prm.declare_entry("Time step control",
                        "fixed",
                        Patterns::Selection("fixed|cfl"),
                        "fixed: Time step; cfl: dt = CFL number * h / max|u| "
                        "(capped by Time step).");
      prm.declare_entry("Time step",
                        "0.01",
                        Patterns::Double(0),
                        "dt [s] (the cap with cfl control).");
      prm.declare_entry("CFL number",
                        "0.5",
                        Patterns::Double(0),
                        "Target CFL for cfl control.");
      prm.declare_entry(
        "Maximum CFL",
        "1.0",
        Patterns::Double(0),
        "Stability limit of the explicit (Adams-Bashforth 2) convection: a "
        "time step with max|u| dt / h above it is refused.");
      prm.declare_entry(
        "Minimum time step",
        "0",
        Patterns::Double(0),
        "With cfl control, a step below this stops the run as diverging "
        "(0: 1e-6 x Time step).");
      prm.declare_entry("End time", "1", Patterns::Double(0), "[s]");
      prm.declare_entry("Maximum steps",
                        "0",
                        Patterns::Integer(0),
                        "Stop after this many steps (0: no limit).");
      prm.leave_subsection();
    }

    void
    FluidParameters::declare_boundary_parameters(dealii::ParameterHandler &prm)
    {
      using namespace dealii;
      prm.enter_subsection("Boundary");
      for (unsigned int s = 0; s < 6; ++s)
        {
          prm.declare_entry(
            side_name(s),
            "wall",
            Patterns::Selection("wall|open|periodic"),
            std::string("Side ") + side_name(s) +
              ": wall (prescribed velocity, no-slip by default), open "
              "(prescribed normal traction -p, zero tangential velocity) or "
              "periodic (both sides of the direction).");
          prm.declare_entry(
            std::string(side_name(s)) + " velocity",
            "0; 0; 0",
            Patterns::Anything(),
            "Velocity of a wall side [m/s], dim expressions of x, y, z, t.");
          prm.declare_entry(std::string(side_name(s)) + " pressure",
                            "0",
                            Patterns::Anything(),
                            "Pressure (= -normal traction) [Pa] on an open "
                            "side, expression of x, y, z, t.");
        }
      prm.declare_entry(
        "Open regions",
        "",
        Patterns::Anything(),
        "Open (traction) regions on wall sides, 'name: side: shape [: "
        "backflow]; ...' "
        "with shape 'disc cx, cy[, cz], r' (an interval in 2D), 'rectangle "
        "cx, cy[, cz], hx, hy[, hz]' (centre and half widths; the normal "
        "coordinate is ignored) or, in 3D, 'polygon a1, b1, a2, b2, ...' "
        "(vertices in "
        "the side's two tangential coordinates in axis order, e.g. x, y on "
        "z+). 'backflow' adds the open-boundary "
        "stabilisation (a damping force on re-entering flow).");
      prm.declare_entry("Open region pressures",
                        "",
                        Patterns::Anything(),
                        "'name: expression; ...' pressure [Pa] of each open "
                        "region (default 0).");
      prm.declare_entry(
        "Windkessels",
        "",
        Patterns::Anything(),
        "Three-element Windkessels on open regions (3D), 'region: R_c, R_p, "
        "C[, p0]; ...' "
        "with R_c, R_p in mmHg s/mL, C in mL/mmHg and the initial compliance "
        "pressure p0 "
        "in mmHg (default 0): C dp/dt + p/R_p = Q with Q the region's outflow, "
        "and the "
        "region's pressure p + R_c Q, advanced over each step exactly for Q "
        "linear over the "
        "step. The region's Open region pressure must be left unset.");
      prm.declare_entry("Windkessel coupling",
                        "implicit",
                        Patterns::Selection("implicit|explicit"),
                        "implicit: the pressure a step imposes on a Windkessel "
                        "region is the Windkessel's at "
                        "the end of that step, with the step's own outflow "
                        "(the step's response to a unit "
                        "pressure on each region is solved once per time step "
                        "size and added; no limit on "
                        "the time step). explicit: the pressure of the step "
                        "before (a lag of one step, "
                        "unstable when R_c dt exceeds about twice the "
                        "inertance of the fluid between the "
                        "outlets).");
      prm.declare_entry("Backflow width",
                        "2",
                        Patterns::Double(0),
                        "Width of the backflow stabilisation zone [cells].");
      prm.leave_subsection();
    }

    void
    FluidParameters::declare_solver_parameters(dealii::ParameterHandler &prm)
    {
      using namespace dealii;
      prm.enter_subsection("Solver");
      prm.declare_entry(
        "Tolerance",
        "1e-11",
        Patterns::Double(0),
        "FGMRES stops when ||r|| <= Tolerance ||F|| (F: right-hand side).");
      prm.declare_entry("Maximum iterations",
                        "100",
                        Patterns::Integer(1),
                        "FGMRES iterations per solve.");
      prm.declare_entry("Restart",
                        "20",
                        Patterns::Integer(1),
                        "FGMRES restart length.");
      prm.declare_entry("Helmholtz V-cycles",
                        "1",
                        Patterns::Integer(1),
                        "Per preconditioner application.");
      prm.declare_entry("Poisson V-cycles",
                        "1",
                        Patterns::Integer(1),
                        "Per preconditioner application.");
      prm.declare_entry("Smoothing steps",
                        "2",
                        Patterns::Integer(1),
                        "Red-black Gauss-Seidel sweeps before and after.");
      prm.declare_entry("Gather cells",
                        "8192",
                        Patterns::Integer(1),
                        "Multigrid levels with at most this many cells are "
                        "held whole on every rank.");
      prm.declare_entry(
        "Overlap exchange",
        "true",
        Patterns::Bool(),
        "Multigrid sweeps across ranks exchange once (two ghost planes) "
        "instead of "
        "twice and update the inner planes while the ghost planes are in "
        "flight "
        "(the same results; false: the plain scheme, for timing comparisons).");
      prm.declare_entry(
        "Extrapolated initial guess",
        "true",
        Patterns::Bool(),
        "FGMRES starts from u and p extrapolated linearly in time from the "
        "last "
        "two steps (false: from the last step's u and p). The same tolerance "
        "either way; the extrapolated guess is closer and needs fewer "
        "iterations "
        "when the flow changes smoothly over a step.");
      prm.declare_entry(
        "Multigrid precision",
        "single velocity",
        Patterns::Selection("double|single velocity|single"),
        "Arithmetic of the V-cycles inside FGMRES, which works in double and "
        "stops "
        "at the same Tolerance whatever this is. 'single velocity': the "
        "velocity "
        "(Helmholtz) cycles on float arrays (less memory traffic, the same "
        "FGMRES "
        "iterations); 'single': the pressure (Poisson) cycles too (their float "
        "round-off, differentiated by the projection, costs FGMRES "
        "iterations); "
        "double: both in double. Cycles that are only fine-level sweeps (small "
        "viscosity or time step) stay double. Measured costs: "
        "doc/performance.md.");
      prm.leave_subsection();
    }

    void
    FluidParameters::declare_output_parameters(dealii::ParameterHandler &prm)
    {
      using namespace dealii;
      prm.enter_subsection("Output");
      prm.declare_entry(
        "Write VTU",
        "true",
        Patterns::Bool(),
        "Write u, p, vorticity, divergence at the cells (see Format).");
      prm.declare_entry(
        "Format",
        "vtu",
        Patterns::Selection("vtu|hdf5"),
        "vtu: one ASCII VTU file per rank, a PVTU per step and fluid.pvd; "
        "hdf5: one "
        "HDF5 file per step written in parallel by all ranks and the XDMF time "
        "series "
        "fluid.xdmf (for large grids; ParaView and VisIt read both).");
      prm.declare_entry(
        "VTU interval",
        "0",
        Patterns::Integer(0),
        "Steps between VTU files (0: first and last step only).");
      prm.declare_entry("Series interval",
                        "1",
                        Patterns::Integer(1),
                        "Steps between rows of fluid_series.csv.");
      prm.declare_entry(
        "Progress",
        "auto",
        Patterns::Selection("auto|off"),
        "auto: rank 0 shows one line, refreshed about twice a second, with the "
        "step, the "
        "simulated time, steps per second and the estimated time to End time, "
        "when its "
        "standard output is a terminal (never in files or pipes); off: never.");
      prm.declare_entry(
        "Probes",
        "",
        Patterns::Anything(),
        "Points '[name:] x, y[, z]; ...' where p and u are written to "
        "fluid_series.csv "
        "(columns <name>_p, <name>_u, ...; unnamed: probe<index>_p, ...).");
      prm.declare_entry(
        "Flow meters",
        "",
        Patterns::Anything(),
        "Planar surfaces anywhere in the box whose flow Q = int u.n dS [m^3/s; "
        "2D: m^2/s] "
        "and volume (the trapezoid rule over the series rows) are written to "
        "fluid_series.csv (meter_<name>_Q, meter_<name>_volume): 'name: disc, "
        "centre, "
        "normal, radius' (3D: cx, cy, cz, nx, ny, nz, R; 2D: a segment cx, cy, "
        "nx, ny, "
        "half length) or 'name: polygon, vertices' (3D: x1, y1, z1, x2, ..., "
        "planar, "
        "counter-clockwise about the normal; 2D: a segment x1, y1, x2, y2 with "
        "the normal "
        "to the right of its direction), separated by ';'.");
      prm.declare_entry("Flux regions",
                        "",
                        Patterns::Anything(),
                        "Open regions or sides ('x+', ...) whose outward flux "
                        "[m^3/s] is written "
                        "to fluid_series.csv.");
      prm.declare_entry("Centreline profiles",
                        "false",
                        Patterns::Bool(),
                        "Write u along x = centre and v along y = centre "
                        "(centrelines.csv) at the end.");
      prm.declare_entry(
        "Reference profiles",
        "",
        Patterns::Anything(),
        "CSV file 'line,coordinate,<columns>' with lines u_vertical (u at x = "
        "centre against y) and v_horizontal (v at y = centre against x), such "
        "as "
        "contrib/benchmarks/ghia1982.csv; relative to the scene's folder. The "
        "largest differences go to summary.json (profile_u_max_error, "
        "profile_v_max_error). Needs Centreline profiles = true.");
      prm.declare_entry("Reference column",
                        "re100",
                        Patterns::Anything(),
                        "Column of Reference profiles to compare with.");
      prm.leave_subsection();
    }

    void
    FluidParameters::declare_refinement_parameters(
      dealii::ParameterHandler &prm)
    {
      using namespace dealii;
      prm.enter_subsection("Refinement");
      prm.declare_entry("Ratio",
                        "1",
                        Patterns::Integer(1, 8),
                        "Refine the box [Box lower, Box upper] by this integer "
                        "ratio (1: no refinement). The "
                        "box is a second grid nested in the first (two-way "
                        "nesting): its sides take their "
                        "velocity from the coarse grid, and the coarse grid "
                        "under it takes the box's velocity "
                        "after every step. An immersed structure couples to "
                        "the box, and must stay inside it.");
      prm.declare_entry("Box lower",
                        "",
                        Patterns::Anything(),
                        "Lower corner of the refined box (m, dim numbers on "
                        "faces of the coarse grid).");
      prm.declare_entry("Box upper",
                        "",
                        Patterns::Anything(),
                        "Upper corner of the refined box (m, dim numbers on "
                        "faces of the coarse grid).");
      prm.leave_subsection();
    }

    void
    FluidParameters::declare_exact_solution_parameters(
      dealii::ParameterHandler &prm)
    {
      using namespace dealii;
      prm.enter_subsection("Exact solution");
      prm.declare_entry("Velocity",
                        "",
                        Patterns::Anything(),
                        "Exact u(x, y, z, t) (dim expressions); when set the "
                        "errors are in summary.json.");
      prm.declare_entry("Pressure",
                        "",
                        Patterns::Anything(),
                        "Exact p(x, y, z, t) (compared up to a constant when "
                        "no boundary is open).");
      prm.leave_subsection();
    }

    void
    FluidParameters::parse_parameters(dealii::ParameterHandler &prm,
                                      const std::string        &scene_directory)
    {
      prm.enter_subsection("Fluid");
      parse_fluid_entries(prm);
      parse_time_parameters(prm);
      parse_boundary_parameters(prm);
      parse_solver_parameters(prm);
      parse_output_parameters(prm, scene_directory);

      // pressure sources (after the time step, which L may refer to)
      parse_pressure_sources(prm.get("Pressure sources"));

      parse_refinement_parameters(prm);
      parse_exact_solution_parameters(prm);
      prm.leave_subsection();
    }

    void
    FluidParameters::parse_fluid_entries(dealii::ParameterHandler &prm)
    {
      dim           = prm.get_integer("Dimension");
      const auto lo = numbers(prm.get("Domain lower"), "Fluid/Domain lower");
      const auto hi = numbers(prm.get("Domain upper"), "Fluid/Domain upper");
      const auto nc = numbers(prm.get("Cells"), "Fluid/Cells");
      require(lo.size() >= dim && hi.size() >= dim && nc.size() >= dim,
              "Fluid/Domain lower, Domain upper and Cells need " +
                std::to_string(dim) + " entries each");
      for (unsigned int d = 0; d < 3; ++d)
        {
          lower[d] = d < dim ? lo[d] : 0.0;
          upper[d] = d < dim ? hi[d] : 1.0;
          cells[d] = d < dim ? int(nc[d]) : 1;
          if (d < dim)
            require(
              upper[d] > lower[d],
              "Fluid/Domain upper must exceed Domain lower in direction " +
                std::to_string(d));
        }
      h = (upper[0] - lower[0]) / cells[0];
      for (unsigned int d = 1; d < dim; ++d)
        {
          const double hd = (upper[d] - lower[d]) / cells[d];
          if (std::abs(hd - h) > 1e-10 * h)
            {
              std::ostringstream s;
              s << "Fluid/Cells: the cells do not fit the domain as cubes: h = "
                << h << " in x but " << hd << " in direction " << d
                << " ((upper - lower) / cells must agree)";
              throw InputError(s.str());
            }
        }
      density   = prm.get_double("Density");
      viscosity = prm.get_double("Viscosity");
      require(density > 0, "Fluid/Density must be positive");
      constants        = prm.get("Constants");
      initial_velocity = prm.get("Initial velocity");
      body_force       = prm.get("Body force");
      source           = prm.get("Source");
      convection_name  = prm.get("Convection");
      convection       = convection_name == "none"      ? Convection::none
                         : convection_name == "centred" ? Convection::centred
                         : convection_name == "upwind"  ? Convection::upwind
                                                        : Convection::cui;
      ghost            = prm.get_integer("Ghost width");
      require(convection != Convection::cui || ghost >= 3,
              "Fluid/Ghost width must be >= 3 with Convection = cui");
    }

    void
    FluidParameters::parse_time_parameters(dealii::ParameterHandler &prm)
    {
      prm.enter_subsection("Time");
      cfl_control   = prm.get("Time step control") == "cfl";
      time_step     = prm.get_double("Time step");
      cfl           = prm.get_double("CFL number");
      max_cfl       = prm.get_double("Maximum CFL");
      end_time      = prm.get_double("End time");
      min_time_step = prm.get_double("Minimum time step");
      if (min_time_step == 0)
        min_time_step = 1e-6 * time_step;
      max_steps = prm.get_integer("Maximum steps");
      require(time_step > 0, "Fluid/Time/Time step must be positive");
      require(!cfl_control || cfl <= max_cfl,
              "Fluid/Time/CFL number exceeds Maximum CFL, the stability limit "
              "of the explicit convection");
      prm.leave_subsection();
    }

    void
    FluidParameters::parse_boundary_parameters(dealii::ParameterHandler &prm)
    {
      prm.enter_subsection("Boundary");
      parse_sides(prm);
      for (const auto &entry :
           dealii::Utilities::split_string_list(prm.get("Open regions"), ';'))
        {
          if (trim(entry).empty())
            continue;
          regions.push_back(parse_open_region(entry));
        }
      parse_open_region_pressures(prm.get("Open region pressures"));
      windkessel_coupling = prm.get("Windkessel coupling");
      parse_windkessels(prm.get("Windkessels"));
      backflow_width = prm.get_double("Backflow width");
      prm.leave_subsection();
    }

    void
    FluidParameters::parse_sides(dealii::ParameterHandler &prm)
    {
      for (unsigned int s = 0; s < 6; ++s)
        {
          side_type[s]     = prm.get(side_name(s));
          side_velocity[s] = prm.get(std::string(side_name(s)) + " velocity");
          if (s < 2 * dim && side_type[s] == "open")
            {
              OpenRegion r;
              r.name  = side_name(s);
              r.side  = s;
              r.shape = OpenRegion::whole;
              for (unsigned int e = 0; e < 3; ++e)
                r.centre[e] = e < dim ? 0.5 * (lower[e] + upper[e]) : 0.0;
              r.centre[s / 2] = (s % 2) ? upper[s / 2] : lower[s / 2];
              r.pressure_expression =
                prm.get(std::string(side_name(s)) + " pressure");
              regions.push_back(r);
            }
        }
      for (unsigned int d = 0; d < dim; ++d)
        {
          const bool p0 = side_type[2 * d] == "periodic",
                     p1 = side_type[2 * d + 1] == "periodic";
          require(p0 == p1,
                  std::string("Fluid/Boundary: ") + side_name(2 * d) + " and " +
                    side_name(2 * d + 1) + " must both be periodic or neither");
          periodic[d] = p0;
        }
    }

    OpenRegion
    FluidParameters::parse_open_region(const std::string &entry) const
    {
      const auto parts = dealii::Utilities::split_string_list(entry, ':');
      require(parts.size() >= 3 && parts.size() <= 4,
              "Fluid/Boundary/Open regions: <" + entry +
                "> is not 'name: side: shape [: backflow]'");
      OpenRegion r;
      r.name         = trim(parts[0]);
      const int side = side_index(trim(parts[1]), dim);
      require(side >= 0,
              "Fluid/Boundary/Open regions: unknown side <" + trim(parts[1]) +
                ">; allowed: x-, x+, y-, y+" + (dim == 3 ? ", z-, z+" : ""));
      r.side = unsigned(side);
      require(side_type[r.side] == "wall",
              "Fluid/Boundary/Open regions: region <" + r.name +
                "> lies on side " + side_name(r.side) +
                ", which is not a wall side");
      const std::string shape = trim(parts[2]);
      parse_open_region_shape(shape, r);
      if (parts.size() == 4)
        {
          require(trim(parts[3]) == "backflow",
                  "Fluid/Boundary/Open regions: <" + parts[3] +
                    "> is not 'backflow'");
          r.backflow_stabilization = true;
        }
      place_open_region(r);
      for (const auto &other : regions)
        require(other.name != r.name,
                "Fluid/Boundary/Open regions: two regions are named <" +
                  r.name + ">");
      return r;
    }

    void
    FluidParameters::parse_open_region_shape(const std::string &shape,
                                             OpenRegion        &r) const
    {
      const auto        sp   = shape.find(' ');
      const std::string kind = shape.substr(0, sp);
      const auto        v =
        numbers(sp == std::string::npos ? "" : shape.substr(sp + 1),
                "Fluid/Boundary/Open regions (" + r.name + ")");
      if (kind == "disc")
        {
          require(v.size() == dim + 1,
                  "Fluid/Boundary/Open regions: disc <" + r.name + "> needs " +
                    std::to_string(dim) + " centre coordinates and a radius");
          r.shape = OpenRegion::disc;
          for (unsigned int d = 0; d < dim; ++d)
            r.centre[d] = v[d];
          r.radius = v[dim];
          require(r.radius > 0,
                  "Fluid/Boundary/Open regions: disc <" + r.name +
                    "> needs a positive radius");
        }
      else if (kind == "rectangle")
        {
          require(v.size() == 2 * dim,
                  "Fluid/Boundary/Open regions: rectangle <" + r.name +
                    "> needs " + std::to_string(dim) +
                    " centre coordinates and " + std::to_string(dim) +
                    " half widths");
          r.shape = OpenRegion::rectangle;
          for (unsigned int d = 0; d < dim; ++d)
            {
              r.centre[d]     = v[d];
              r.half_width[d] = v[dim + d];
            }
        }
      else if (kind == "polygon")
        {
          require(dim == 3,
                  "Fluid/Boundary/Open regions: polygon <" + r.name +
                    "> needs a 3D box (in 2D a region on a side is an "
                    "interval: use disc or rectangle)");
          require(v.size() >= 6 && v.size() % 2 == 0,
                  "Fluid/Boundary/Open regions: polygon <" + r.name +
                    "> needs at least 3 vertices 'a1, b1, a2, b2, ...' in "
                    "the side's two tangential coordinates");
          r.shape = OpenRegion::polygon;
          for (std::size_t q = 0; q < v.size(); q += 2)
            r.vertices.push_back({{v[q], v[q + 1]}});
        }
      else
        throw InputError("Fluid/Boundary/Open regions: unknown shape <" + kind +
                         "> of region <" + r.name +
                         ">; allowed: disc, rectangle, polygon");
    }

    void
    FluidParameters::place_open_region(OpenRegion &r) const
    {
      // the region must lie inside its face
      const unsigned int nd = r.side / 2;
      if (r.shape == OpenRegion::polygon)
        {
          const unsigned int a = nd == 0 ? 1 : 0, b = nd == 2 ? 1 : 2;
          double             lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
          for (const auto &p : r.vertices)
            for (unsigned int q = 0; q < 2; ++q)
              {
                lo[q] = std::min(lo[q], p[q]);
                hi[q] = std::max(hi[q], p[q]);
              }
          r.centre[a]     = 0.5 * (lo[0] + hi[0]);
          r.centre[b]     = 0.5 * (lo[1] + hi[1]);
          r.half_width[a] = 0.5 * (hi[0] - lo[0]);
          r.half_width[b] = 0.5 * (hi[1] - lo[1]);
        }
      r.centre[nd] = r.side % 2 ? upper[nd] : lower[nd];
      for (unsigned int e = 0; e < dim; ++e)
        if (e != nd)
          {
            const double w =
              r.shape == OpenRegion::disc ? r.radius : r.half_width[e];
            if (r.centre[e] - w < lower[e] - 1e-12 * h ||
                r.centre[e] + w > upper[e] + 1e-12 * h)
              {
                std::ostringstream s;
                s << "Fluid/Boundary/Open regions: region <" << r.name
                  << "> leaves its face " << side_name(r.side)
                  << " in direction " << e << " ([" << r.centre[e] - w << ", "
                  << r.centre[e] + w << "] is not inside [" << lower[e] << ", "
                  << upper[e] << "])";
                throw InputError(s.str());
              }
          }
    }

    void
    FluidParameters::parse_open_region_pressures(const std::string &text)
    {
      for (const auto &entry : dealii::Utilities::split_string_list(text, ';'))
        {
          if (trim(entry).empty())
            continue;
          const auto colon = entry.find(':');
          require(colon != std::string::npos,
                  "Fluid/Boundary/Open region pressures: <" + entry +
                    "> is not 'name: expression'");
          const std::string name  = trim(entry.substr(0, colon));
          bool              found = false;
          for (auto &r : regions)
            if (r.name == name)
              {
                r.pressure_expression = trim(entry.substr(colon + 1));
                found                 = true;
              }
          require(
            found,
            "Fluid/Boundary/Open region pressures: no open region named <" +
              name + ">");
        }
    }

    void
    FluidParameters::parse_windkessels(const std::string &text)
    {
      for (const auto &entry : dealii::Utilities::split_string_list(text, ';'))
        {
          if (trim(entry).empty())
            continue;
          const std::string where = "Fluid/Boundary/Windkessels";
          const auto        colon = entry.find(':');
          require(colon != std::string::npos,
                  where + ": <" + entry +
                    "> is not 'region: R_c, R_p, C[, p0]'");
          WindkesselSpec w;
          w.region = trim(entry.substr(0, colon));
          const auto v =
            numbers(entry.substr(colon + 1), where + " (" + w.region + ")");
          require(v.size() == 3 || v.size() == 4,
                  where + ": Windkessel <" + w.region +
                    "> needs R_c, R_p, C and optionally p0");
          require(
            dim == 3,
            where +
              ": Windkessels need a 3D fluid (their units are mL and mmHg)");
          const OpenRegion *region = nullptr;
          for (const auto &r : regions)
            if (r.name == w.region)
              region = &r;
          require(region != nullptr,
                  where + ": no open region named <" + w.region +
                    "> (a Windkessel sits on an open region of "
                    "Fluid/Boundary/Open regions)");
          require(
            trim(region->pressure_expression) == "0",
            where + ": region <" + w.region +
              "> has an Open region pressure as well; give one or the other");
          require(v[0] >= 0,
                  where + ": R_c of <" + w.region + "> must be >= 0");
          require(v[1] > 0 && v[2] > 0,
                  where + ": R_p and C of <" + w.region + "> must be > 0");
          for (const auto &other : windkessels)
            require(other.region != w.region,
                    where + ": two Windkessels on region <" + w.region + ">");
          w.R_c = v[0] * units::mmHg / units::mL;
          w.R_p = v[1] * units::mmHg / units::mL;
          w.C   = v[2] * units::mL / units::mmHg;
          w.p0  = v.size() == 4 ? v[3] * units::mmHg : 0.0;
          windkessels.push_back(w);
        }
    }

    void
    FluidParameters::parse_solver_parameters(dealii::ParameterHandler &prm)
    {
      prm.enter_subsection("Solver");
      tolerance                  = prm.get_double("Tolerance");
      max_iterations             = prm.get_integer("Maximum iterations");
      restart                    = prm.get_integer("Restart");
      helmholtz_cycles           = prm.get_integer("Helmholtz V-cycles");
      poisson_cycles             = prm.get_integer("Poisson V-cycles");
      smoothing                  = prm.get_integer("Smoothing steps");
      gather_cells               = prm.get_integer("Gather cells");
      overlap_exchange           = prm.get_bool("Overlap exchange");
      extrapolate_guess          = prm.get_bool("Extrapolated initial guess");
      single_precision_helmholtz = prm.get("Multigrid precision") != "double";
      single_precision_poisson   = prm.get("Multigrid precision") == "single";
      prm.leave_subsection();
    }

    void
    FluidParameters::parse_output_parameters(dealii::ParameterHandler &prm,
                                             const std::string &scene_directory)
    {
      prm.enter_subsection("Output");
      write_vtu       = prm.get_bool("Write VTU");
      hdf5_output     = prm.get("Format") == "hdf5";
      vtu_interval    = prm.get_integer("VTU interval");
      series_interval = prm.get_integer("Series interval");
      progress_line   = prm.get("Progress") == "auto";
      parse_probes(prm.get("Probes"));
      parse_flow_meters(prm.get("Flow meters"));
      parse_flux_regions(prm.get("Flux regions"));
      parse_profiles(prm, scene_directory);
      prm.leave_subsection();
    }

    void
    FluidParameters::parse_probes(const std::string &text)
    {
      for (const auto &entry : dealii::Utilities::split_string_list(text, ';'))
        {
          if (trim(entry).empty())
            continue;
          const auto  colon = entry.find(':');
          std::string name  = colon == std::string::npos
                                ? "probe" + std::to_string(probes.size())
                                : trim(entry.substr(0, colon));
          const auto  v =
            numbers(colon == std::string::npos ? entry
                                               : entry.substr(colon + 1),
                    "Fluid/Output/Probes");
          require(v.size() == dim,
                  "Fluid/Output/Probes: <" + entry + "> needs " +
                    std::to_string(dim) + " coordinates");
          std::array<double, 3> x{{0, 0, 0}};
          for (unsigned int d = 0; d < dim; ++d)
            {
              x[d] = v[d];
              require(x[d] >= lower[d] && x[d] <= upper[d],
                      "Fluid/Output/Probes: <" + entry +
                        "> lies outside the box");
            }
          require(!name.empty(),
                  "Fluid/Output/Probes: <" + entry + "> has an empty name");
          probes.push_back(x);
          probe_names.push_back(name);
        }
    }

    void
    FluidParameters::parse_flow_meters(const std::string &text)
    {
      for (const auto &entry : dealii::Utilities::split_string_list(text, ';'))
        {
          if (trim(entry).empty())
            continue;
          const std::string where =
            "Fluid/Output/Flow meters: <" + trim(entry) + ">";
          const auto colon = entry.find(':');
          require(
            colon != std::string::npos,
            where +
              " needs the form 'name: disc, ...' or 'name: polygon, ...'");
          FlowMeterSpec m;
          m.name = trim(entry.substr(0, colon));
          const auto fields =
            dealii::Utilities::split_string_list(entry.substr(colon + 1), ',');
          require(!m.name.empty() && !fields.empty(),
                  where + " needs a name and a shape");
          const std::string shape = trim(fields[0]);
          require(shape == "disc" || shape == "polygon",
                  where + ": the shape is 'disc' or 'polygon', not <" + shape +
                    ">");
          std::string rest;
          for (std::size_t i = 1; i < fields.size(); ++i)
            rest += (i > 1 ? "," : "") + fields[i];
          const auto v = numbers(rest, "Fluid/Output/Flow meters");
          m.polygon    = shape == "polygon";
          if (!m.polygon)
            {
              require(v.size() == 2 * dim + 1,
                      where + ": a disc needs " + std::to_string(2 * dim + 1) +
                        " numbers (centre, normal, " +
                        (dim == 2 ? "half length)" : "radius)"));
              for (unsigned int d = 0; d < dim; ++d)
                {
                  m.centre[d] = v[d];
                  m.normal[d] = v[dim + d];
                }
              m.radius = v[2 * dim];
            }
          else
            {
              require(v.size() % dim == 0,
                      where + ": the vertices need " + std::to_string(dim) +
                        " coordinates each");
              for (std::size_t i = 0; i < v.size(); i += dim)
                {
                  std::array<double, 3> x{{0, 0, 0}};
                  for (unsigned int d = 0; d < dim; ++d)
                    x[d] = v[i + d];
                  m.vertices.push_back(x);
                }
            }
          const std::string problem = flow_meter_problem(m, lower, upper, dim);
          require(problem.empty(), where + ": " + problem);
          for (const auto &other : flow_meters)
            require(other.name != m.name,
                    where + ": the name " + m.name + " is used twice");
          flow_meters.push_back(m);
        }
    }

    void
    FluidParameters::parse_flux_regions(const std::string &text)
    {
      for (const auto &entry : dealii::Utilities::split_string_list(text, ';'))
        {
          if (trim(entry).empty())
            continue;
          bool known = side_index(trim(entry), dim) >= 0;
          for (const auto &r : regions)
            known = known || r.name == trim(entry);
          require(known,
                  "Fluid/Output/Flux regions: <" + trim(entry) +
                    "> is neither an open region nor a side");
          flux_regions.push_back(trim(entry));
        }
    }

    void
    FluidParameters::parse_profiles(dealii::ParameterHandler &prm,
                                    const std::string        &scene_directory)
    {
      centreline_profiles = prm.get_bool("Centreline profiles");
      require(!centreline_profiles || (cells[0] % 2 == 0 && cells[1] % 2 == 0),
              "Fluid/Output/Centreline profiles needs even Fluid/Cells in x "
              "and y (the centre lines are faces)");
      reference_profiles = trim(prm.get("Reference profiles"));
      reference_column   = trim(prm.get("Reference column"));
      if (!reference_profiles.empty())
        {
          if (reference_profiles[0] != '/')
            reference_profiles = scene_directory + "/" + reference_profiles;
          require(std::ifstream(reference_profiles).good(),
                  "Fluid/Output/Reference profiles: cannot open <" +
                    reference_profiles + ">");
          require(
            centreline_profiles,
            "Fluid/Output/Reference profiles needs Centreline profiles = true");
        }
    }

    void
    FluidParameters::parse_pressure_sources(const std::string &text)
    {
      for (const auto &entry : dealii::Utilities::split_string_list(text, ';'))
        {
          if (trim(entry).empty())
            continue;
          const std::string where = "Fluid/Pressure sources";
          const auto        colon = entry.find(':');
          require(colon != std::string::npos,
                  where + ": <" + entry +
                    "> is not 'name: x, y, z, radius, R, L, p_source[, Q0]'");
          PressureSourceSpec src;
          src.name = trim(entry.substr(0, colon));
          auto fields =
            dealii::Utilities::split_string_list(entry.substr(colon + 1), ',');
          require(
            fields.size() == 7 || fields.size() == 8,
            where + ": source <" + src.name +
              "> needs x, y, z, radius, R, L, p_source and optionally Q0");
          require(dim == 3,
                  where + ": pressure sources need a 3D fluid (their units are "
                          "mL and mmHg)");
          // L as 'k dt': k time steps
          std::string L_text   = trim(fields[5]);
          double      L_factor = units::mmHg / units::mL;
          if (L_text.size() > 2 && L_text.substr(L_text.size() - 2) == "dt")
            {
              L_text = trim(L_text.substr(0, L_text.size() - 2));
              L_factor *= time_step;
            }
          fields[5] = L_text;
          std::string joined;
          for (const auto &f : fields)
            joined += (joined.empty() ? "" : ",") + f;
          const auto v = numbers(joined, where + " (" + src.name + ")");
          for (unsigned int d = 0; d < 3; ++d)
            src.centre[d] = v[d];
          src.radius   = v[3];
          src.R        = v[4] * units::mmHg / units::mL;
          src.L        = v[5] * L_factor;
          src.p_source = v[6] * units::mmHg;
          src.Q0       = fields.size() == 8 ? v[7] * units::mL : 0.0;
          require(src.radius >= 2 * h,
                  where + ": the radius of <" + src.name +
                    "> must be at least 2 cells (" + std::to_string(2 * h) +
                    " m)");
          for (unsigned int d = 0; d < 3; ++d)
            require(src.centre[d] - src.radius >= lower[d] &&
                      src.centre[d] + src.radius <= upper[d],
                    where + ": the ball of <" + src.name + "> leaves the box");
          require(src.R > 0 && src.L >= 0,
                  where + ": R of <" + src.name + "> must be > 0 and L >= 0");
          for (const auto &other : pressure_sources)
            require(other.name != src.name,
                    where + ": two sources are named <" + src.name + ">");
          pressure_sources.push_back(src);
        }
    }

    void
    FluidParameters::parse_refinement_parameters(dealii::ParameterHandler &prm)
    {
      prm.enter_subsection("Refinement");
      refinement.ratio = prm.get_integer("Ratio");
      if (refinement.ratio > 1)
        {
          const auto box_lo =
            numbers(prm.get("Box lower"), "Fluid/Refinement/Box lower");
          const auto box_hi =
            numbers(prm.get("Box upper"), "Fluid/Refinement/Box upper");
          require(box_lo.size() == dim && box_hi.size() == dim,
                  "Fluid/Refinement/Box lower and Box upper need " +
                    std::to_string(dim) + " numbers each");
          for (unsigned int d = 0; d < dim; ++d)
            {
              refinement.lower[d] = box_lo[d];
              refinement.upper[d] = box_hi[d];
            }
        }
      prm.leave_subsection();
    }

    void
    FluidParameters::parse_exact_solution_parameters(
      dealii::ParameterHandler &prm)
    {
      prm.enter_subsection("Exact solution");
      exact_velocity = prm.get("Velocity");
      exact_pressure = prm.get("Pressure");
      prm.leave_subsection();
    }
  } // namespace fluid
} // namespace ifed
