// ifed-heart: the Boundary subsection of the fluid parameters (sides, open
// regions, Windkessels) and the pressure sources.
#include <deal.II/base/utilities.h>

#include <ifed/base/exceptions.h>
#include <ifed/base/strings.h>
#include <ifed/base/units.h>
#include <ifed/fluid/fluid_parameters.h>
#include <ifed/fluid/grid.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "parameter_helpers.h"

namespace ifed
{
  namespace fluid
  {
    using namespace internal;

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
  } // namespace fluid
} // namespace ifed
