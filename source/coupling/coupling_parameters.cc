#include <ifed/base/exceptions.h>
#include <ifed/base/strings.h>
#include <ifed/coupling/coupling_parameters.h>
#include <ifed/fluid/grid.h>

namespace ifed
{
  namespace coupling
  {
    using namespace dealii;

    void
    CouplingParameters::declare_parameters(
      ParameterHandler               &prm,
      const std::vector<std::string> &parts)
    {
      prm.enter_subsection("Coupling");
      declare_scheme_parameters(prm);
      if (parts.empty())
        {
          declare_interaction_parameters(prm);
          declare_part_state_parameters(prm);
        }
      prm.leave_subsection();
      // a scene of several parts: each part's coupling in its subsection
      for (const std::string &part : parts)
        {
          prm.enter_subsection("Structure");
          prm.enter_subsection(part);
          prm.enter_subsection("Coupling");
          declare_interaction_parameters(prm);
          declare_part_state_parameters(prm);
          prm.leave_subsection();
          prm.leave_subsection();
          prm.leave_subsection();
        }
    }

    void
    CouplingParameters::declare_interaction_parameters(ParameterHandler &prm)
    {
      prm.declare_entry(
        "Kernel",
        "BSPLINE_3",
        Patterns::Selection(
          "PIECEWISE_LINEAR|IB_3|IB_4|IB_6|BSPLINE_3|BSPLINE_4"),
        "The regularized delta function of spreading and interpolation "
        "(BSPLINE_3: the paper's).");
      prm.declare_entry(
        "Interaction",
        "nodal",
        Patterns::Selection("nodal|elemental"),
        "nodal: spread the nodal load vector from the nodes and interpolate "
        "the velocity at "
        "the nodes, no mass solve (Wells et al. 2023; the paper's choice). "
        "elemental (Griffith "
        "& Luo 2017): the force density F = M^-1 b spread from Gauss points "
        "chosen per "
        "deformed element (Point density), the velocity by an L2 projection.");
      prm.declare_entry("Point density",
                        "2",
                        Patterns::Double(0),
                        "elemental: Gauss points per fluid cell along an "
                        "element: an element whose deformed "
                        "size is d fluid cells gets max(ceil(density d), "
                        "degree + 1) points per direction "
                        "(IBAMR's IB_point_density).");
      prm.declare_entry("Interaction points",
                        "degree",
                        Patterns::Selection("degree|spacing"),
                        "elemental: the rule of an element with m points per "
                        "direction. degree: the spacing "
                        "of m Gauss points per direction, by a symmetric rule "
                        "exact to degree 2m - 1 (up to "
                        "m = 7 in 2D, 5 in 3D; above, copies of such rules on "
                        "sub-simplices or the collapsed "
                        "Gauss rule), as IBAMR's Gauss rules; spacing: the "
                        "fewest points of a symmetric rule "
                        "(or its copies) exact to degree 2p on the reference "
                        "simplex (the P_p mass matrix of "
                        "affine elements) with at least m^dim / dim! points, "
                        "per reference area (volume) as "
                        "many as m^dim Gauss points on the unit square (cube): "
                        "fewer points than degree.");
      prm.declare_entry("Mass matrix",
                        "consistent",
                        Patterns::Selection("lumped|consistent"),
                        "elemental: the mass matrix of the force-density and "
                        "velocity projections, the "
                        "consistent one (preconditioned CG from the "
                        "extrapolation of the last two steps' "
                        "solutions, tolerance 1e-12) or the nodal-quadrature "
                        "lumped one (a division; P1 only: "
                        "for P2 it is not the row sum of the Gauss-point "
                        "projection, whose vertex functions "
                        "integrate to 0 on triangles, so the vertices would "
                        "not follow the fluid).");
      prm.declare_entry(
        "Split forces",
        "false",
        Patterns::Bool(),
        "elemental: split the elastic force (Griffith & Luo 2017): the "
        "traction -P N of the "
        "boundary is spread from points on the structure's boundary (Gauss "
        "points of each "
        "boundary face, spaced by the Point density over the reference face), "
        "the force "
        "density projected from the weak form without that boundary term (the "
        "divergence of "
        "P). Sharper pressure jumps at the structure's surface. Pointwise "
        "volumetric law only; the "
        "fibre frame of a boundary point is its element's first.");
    }

    void
    CouplingParameters::declare_scheme_parameters(ParameterHandler &prm)
    {
      prm.declare_entry("Series interval",
                        "1",
                        Patterns::Integer(1),
                        "Steps between rows of structure_series.csv.");
      prm.declare_entry("Stability constant",
                        "1.25",
                        Patterns::Double(0),
                        "C of the volumetric stability estimate dt <= C h "
                        "sqrt(rho / Beta) of explicit "
                        "coupling (the paper's 1.25); a Time step above it is "
                        "refused before any work.");
      prm.declare_entry(
        "Averages from",
        "-1",
        Patterns::Double(),
        "Time [s] from which the net force of the structure on the fluid "
        "(force_x, ... of "
        "structure_series.csv) and the fluid's force on the structure "
        "(traction_x, ...: its "
        "momentum rate less force_x, the drag and lift of a moving body) are "
        "averaged over "
        "every step, for the summary keys structure_force_x_mean, "
        "structure_traction_x_mean, "
        "... (e.g. the mean drag of a periodic state); < 0: none. "
        "From the series rows (every Series interval steps) at t >= this time "
        "also the "
        "midrange (max + min)/2, amplitude (max - min)/2 and frequency (upward "
        "crossings of "
        "the midrange) of both forces and of every probe's displacement, Turek "
        "& Hron's "
        "mean +- amplitude [frequency]: structure_traction_y_amplitude, "
        "A_uy_frequency, ...");
    }

    void
    CouplingParameters::declare_part_state_parameters(ParameterHandler &prm)
    {
      prm.declare_entry("Initial displacement",
                        "",
                        Patterns::Anything(),
                        "The structure's initial displacement u(x, y[, z]) in "
                        "m (dim expressions separated by "
                        "';', of the reference position); empty: none. E.g. an "
                        "ellipse from a circle: "
                        "0; 0.15*(y-0.5)");
      prm.declare_entry("Wall contact",
                        "",
                        Patterns::Anything(),
                        "Wall sides of the fluid box the structure may touch "
                        "(e.g. 'y-, y+' for a band "
                        "clamped between two walls): its nodes may lie on such "
                        "a wall or up to a quarter "
                        "cell beyond it; the force spread beyond the wall is "
                        "taken by the wall and the "
                        "velocity beyond it is the fluid's ghost values (the "
                        "reflection of the wall's "
                        "velocity). Elsewhere a node must keep the kernel's "
                        "support inside the box.");
      prm.declare_entry(
        "Structure density",
        "",
        Patterns::Anything(),
        "Density per material id in kg/m^3, e.g. '1: 10000' (several separated "
        "by ';'); "
        "materials not listed have the fluid's density (the IFED structure is "
        "neutrally "
        "buoyant). A denser material's excess density rho_s - rho_f sits on a "
        "massive copy "
        "of its nodes held to them by springs (penalty immersed boundary, Kim "
        "& Peskin 2007; "
        "Excess mass frequency); lighter than the fluid is not supported.");
      prm.declare_entry(
        "Excess mass frequency",
        "0",
        Patterns::Double(0),
        "Frequency f in Hz of the springs that hold the excess mass to the "
        "structure: the "
        "copy lags by about a / (2 pi f)^2 under an acceleration a; needs "
        "2 pi f Time step < 2 (the copy's explicit step). Required when a "
        "Structure density "
        "exceeds the fluid's.");
      prm.declare_entry("Enclosed boundary id",
                        "-1",
                        Patterns::Integer(-1, 254),
                        "The area (2D) or volume (3D) inside this boundary of "
                        "the structure (e.g. the inner "
                        "surface of a ring) is recorded each step; -1: none.");
    }

    void
    CouplingParameters::parse_parameters(ParameterHandler &prm)
    {
      prm.enter_subsection("Coupling");
      parse_scheme_parameters(prm);
      parse_part_entries(prm);
      prm.leave_subsection();
    }

    void
    CouplingParameters::parse_part_parameters(ParameterHandler  &prm,
                                              const std::string &part)
    {
      prm.enter_subsection("Coupling");
      parse_scheme_parameters(prm);
      prm.leave_subsection();
      prm.enter_subsection("Structure");
      prm.enter_subsection(part);
      prm.enter_subsection("Coupling");
      try
        {
          parse_part_entries(prm);
        }
      catch (const InputError &e)
        {
          throw InputError("Structure/" + part + "/" + e.what());
        }
      prm.leave_subsection();
      prm.leave_subsection();
      prm.leave_subsection();
    }

    void
    CouplingParameters::parse_scheme_parameters(ParameterHandler &prm)
    {
      series_interval    = prm.get_integer("Series interval");
      stability_constant = prm.get_double("Stability constant");
      average_from       = prm.get_double("Averages from");
    }

    void
    CouplingParameters::parse_part_entries(ParameterHandler &prm)
    {
      kernel            = prm.get("Kernel");
      interaction       = prm.get("Interaction");
      point_density     = prm.get_double("Point density");
      points_by_spacing = prm.get("Interaction points") == "spacing";
      consistent_mass   = prm.get("Mass matrix") == "consistent";
      split_forces      = prm.get_bool("Split forces");
      require(!split_forces || interaction == "elemental",
              "Coupling/Split forces = true needs Coupling/Interaction = "
              "elemental (nodal coupling spreads the nodal "
              "loads, boundary terms included)");
      initial_displacement  = prm.get("Initial displacement");
      enclosed_boundary_id  = prm.get_integer("Enclosed boundary id");
      structure_density     = values_per_id(prm.get("Structure density"),
                                        "Coupling/Structure density",
                                        true);
      excess_mass_frequency = prm.get_double("Excess mass frequency");
      for (const std::string &name :
           Utilities::split_string_list(prm.get("Wall contact")))
        {
          const int side = fluid::side_index(name);
          require(side >= 0,
                  "Coupling/Wall contact: <" + name +
                    "> is not a side (x-, x+, y-, y+, z-, z+)");
          wall_contact[side] = true;
        }
    }
  } // namespace coupling
} // namespace ifed
