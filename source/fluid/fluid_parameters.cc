// ifed-heart: declaration and checking of the fluid parameters.
#include <deal.II/base/utilities.h>

#include <ifed/base/exceptions.h>
#include <ifed/base/strings.h>
#include <ifed/fluid/fluid_parameters.h>
#include <ifed/fluid/grid.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "parameter_helpers.h"

namespace ifed
{
  namespace fluid
  {
    using namespace internal;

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
