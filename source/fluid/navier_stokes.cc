// ifed-heart: the staggered-grid Navier-Stokes solver.
#include <deal.II/base/hdf5.h>
#include <deal.II/base/point.h>

#include <ifed/base/binary_io.h>
#include <ifed/base/exceptions.h>
#include <ifed/base/strings.h>
#include <ifed/base/units.h>
#include <ifed/fluid/navier_stokes.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <sstream>

#include <unistd.h>

namespace ifed
{
  namespace fluid
  {
    namespace
    {


      // Cubic-upwind interpolation in normalised variables (Waterson &
      // Deconinck 1995, as in IBAMR's CUI): U upwind-upwind, C upwind, D
      // downwind.
      inline double
      cui_face(const double qU, const double qC, const double qD)
      {
        const double den = qD - qU;
        if (std::abs(den) <= 1e-14 * (std::abs(qU) + std::abs(qD)) ||
            den == 0.0)
          return qC;
        const double c = (qC - qU) / den;
        double       f;
        if (c > 0.0 && c <= 2.0 / 13.0)
          f = 3.0 * c;
        else if (c > 2.0 / 13.0 && c <= 0.8)
          f = 5.0 * c / 6.0 + 1.0 / 3.0;
        else if (c > 0.8 && c <= 1.0)
          f = 1.0;
        else
          f = c;
        return qU + f * den;
      }

      template <Convection scheme>
      inline double
      face_value(const double        *q,
                 const std::ptrdiff_t a,
                 const std::ptrdiff_t b,
                 const std::ptrdiff_t s,
                 const double         V)
      {
        if (scheme == Convection::centred)
          return 0.5 * (q[a] + q[b]);
        else if (scheme == Convection::upwind)
          return V > 0 ? q[a] : q[b];
        else
          return V > 0 ? cui_face(q[a - s], q[a], q[b])
                       : cui_face(q[b + s], q[b], q[a]);
      }

      template <Convection scheme>
      void
      convect(const Layout                        &L,
              const int                            c,
              const double                         h,
              const std::array<const double *, 3> &u,
              double                              *n)
      {
        Index3 b, e;
        L.owned_range(c, b, e);
        const std::ptrdiff_t sc  = L.stride[c];
        const double        *uc  = u[c];
        const double         inv = 1.0 / h;
        for (int k = b[2]; k < e[2]; ++k)
          for (int j = b[1]; j < e[1]; ++j)
            {
              const std::size_t row = L.index(b[0], j, k);
              for (int i = 0; i < e[0] - b[0]; ++i)
                {
                  const std::ptrdiff_t id = row + i;
                  double               s  = 0;
                  for (unsigned int d = 0; d < L.dim; ++d)
                    {
                      const std::ptrdiff_t sd = L.stride[d];
                      double               Vp, Vm;
                      if (int(d) == c)
                        {
                          Vp = 0.5 * (uc[id] + uc[id + sd]);
                          Vm = 0.5 * (uc[id - sd] + uc[id]);
                        }
                      else
                        {
                          const double *ud = u[d];
                          Vp = 0.5 * (ud[id + sd] + ud[id + sd - sc]);
                          Vm = 0.5 * (ud[id] + ud[id - sc]);
                        }
                      const double qp =
                        face_value<scheme>(uc, id, id + sd, sd, Vp);
                      const double qm =
                        face_value<scheme>(uc, id - sd, id, sd, Vm);
                      s += 0.5 * (Vp + Vm) * (qp - qm);
                    }
                  n[id] = s * inv;
                }
            }
      }

      double
      seconds()
      {
        return MPI_Wtime();
      }

      // f(id, d) for every owned cell id, with d = sum over c of
      // u_c(upper face) - u_c(lower face) (h times the divergence; the
      // ghosts of u filled), row by row
      template <int dim, typename F>
      void
      for_each_divergence(const Layout                             &grid,
                          const std::array<std::vector<double>, 3> &u,
                          const F                                  &f)
      {
        Index3 b, e;
        grid.owned_range(-1, b, e);
        for (int k = b[2]; k < e[2]; ++k)
          for (int j = b[1]; j < e[1]; ++j)
            {
              const std::size_t row = grid.index(b[0], j, k);
              for (int i = 0; i < e[0] - b[0]; ++i)
                {
                  const std::size_t id  = row + i;
                  double            div = 0;
                  for (unsigned int c = 0; c < dim; ++c)
                    div += u[c][id + grid.stride[c]] - u[c][id];
                  f(id, div);
                }
            }
      }

      // Output that some ranks write: a failure on one rank stops all of
      // them (every rank calls this, so the collectives stay matched).
      void
      collective_output(MPI_Comm                     comm,
                        const bool                   active,
                        const std::string           &directory,
                        const std::function<void()> &write)
      {
        std::string message;
        if (active)
          {
            try
              {
                write();
              }
            catch (const std::exception &e)
              {
                message = e.what();
                if (message.empty())
                  message = "unknown error";
              }
          }
        int failed = message.empty() ? 0 : 1;
        MPI_Allreduce(MPI_IN_PLACE, &failed, 1, MPI_INT, MPI_MAX, comm);
        if (failed)
          throw InputError(
            "Fluid: cannot write the output in <" + directory + ">: " +
            (message.empty() ? std::string("another rank failed") : message));
      }
    } // namespace

    template <int dim>
    NavierStokes<dim>::NavierStokes(const FluidParameters &parameters,
                                    MPI_Comm               comm_,
                                    std::ostream          &log_)
        : prm(parameters)
        , comm(comm_)
        , log(log_)
        , h(parameters.h)
    {
      require(prm.dim == dim, "Fluid/Dimension does not match the solver");
    }

    template <int dim>
    std::unique_ptr<dealii::FunctionParser<dim>>
    NavierStokes<dim>::make_function(const std::string &expressions,
                                     const unsigned int components,
                                     const std::string &name) const
    {
      std::vector<std::string> parts;
      for (const auto &piece :
           dealii::Utilities::split_string_list(expressions, ';'))
        parts.push_back(trim(piece));
      if (components == 1 && parts.size() != 1)
        throw InputError(name + ": <" + expressions +
                         "> must be one expression");
      if (parts.size() == 3 && dim == 2 && components == 2)
        parts.resize(2); // allow the 3-component defaults in 2D
      require(parts.size() == components,
              name + ": <" + expressions + "> needs " +
                std::to_string(components) + " expressions separated by ';'");
      auto f = std::make_unique<dealii::FunctionParser<dim>>(components);
      try
        {
          f->initialize(dim == 2 ? "x,y,t" : "x,y,z,t", parts, constants, true);
          // evaluate once so that unknown names show up here
          dealii::Point<dim> p;
          for (unsigned int c = 0; c < components; ++c)
            (void)f->value(p, c);
        }
      catch (const std::exception &e)
        {
          const std::string what = e.what();
          const auto        pos  = what.find("The parser said:");
          std::string       detail;
          if (pos != std::string::npos)
            {
              // one line: the parser's words up to the stack trace
              std::string words =
                what.substr(pos + 16, what.find("Stacktrace", pos) - pos - 16);
              std::replace(words.begin(), words.end(), '\n', ' ');
              std::string squeezed;
              for (const char ch : words)
                if (!(ch == ' ' && !squeezed.empty() && squeezed.back() == ' '))
                  squeezed += ch;
              detail = " (" + trim(squeezed) + "; known names: x, y" +
                       (dim == 3 ? ", z" : "") +
                       ", t, rho, mu, nu, pi and Fluid/Constants)";
            }
          throw InputError(name + ": cannot parse <" + expressions + ">" +
                           detail);
        }
      return f;
    }

    template <int dim>
    std::array<double, 3>
    NavierStokes<dim>::position(const int centring,
                                const int i,
                                const int j,
                                const int k) const
    {
      const int             idx[3] = {i, j, k};
      std::array<double, 3> p{{0, 0, 0}};
      for (unsigned int d = 0; d < dim; ++d)
        p[d] = prm.lower[d] + (idx[d] + (int(d) == centring ? 0.0 : 0.5)) * h;
      return p;
    }

    template <int dim>
    dealii::Point<dim>
    NavierStokes<dim>::point(const int centring,
                             const int i,
                             const int j,
                             const int k) const
    {
      const auto         q = position(centring, i, j, k);
      dealii::Point<dim> pt;
      for (unsigned int d = 0; d < dim; ++d)
        pt[d] = q[d];
      return pt;
    }

    template <int dim>
    void
    NavierStokes<dim>::sample(const dealii::Function<dim> &f,
                              const int                    centring,
                              const unsigned int           component,
                              std::vector<double>         &a) const
    {
      Index3 b, e;
      grid.owned_range(centring, b, e);
      for (int k = b[2]; k < e[2]; ++k)
        for (int j = b[1]; j < e[1]; ++j)
          for (int i = b[0]; i < e[0]; ++i)
            a[grid.index(i, j, k)] =
              f.value(point(centring, i, j, k), component);
    }

    template <int dim>
    int
    NavierStokes<dim>::region_of(const unsigned int           side,
                                 const std::array<double, 3> &x) const
    {
      for (unsigned int r = 0; r < prm.regions.size(); ++r)
        if (prm.regions[r].side == side && prm.regions[r].contains(x, dim))
          return int(r);
      return -1;
    }

    template <int dim>
    bool
    NavierStokes<dim>::is_open(const unsigned int           side,
                               const std::array<double, 3> &x) const
    {
      return region_of(side, x) >= 0;
    }

    template <int dim>
    void
    NavierStokes<dim>::setup()
    {
      // constants of the expressions
      constants["rho"] = prm.density;
      constants["mu"]  = prm.viscosity;
      constants["nu"]  = prm.viscosity / prm.density;
      constants["pi"]  = M_PI;
      constants["Pi"]  = M_PI;
      for (const auto &entry :
           dealii::Utilities::split_string_list(prm.constants, ','))
        {
          if (trim(entry).empty())
            continue;
          const auto eq = entry.find('=');
          require(eq != std::string::npos,
                  "Fluid/Constants: <" + entry + "> is not 'name=value'");
          constants[trim(entry.substr(0, eq))] =
            to_double(trim(entry.substr(eq + 1)), "Fluid/Constants");
        }

      Index3 n{{prm.cells[0], prm.cells[1], dim == 3 ? prm.cells[2] : 1}};
      grid = decompose(comm, dim, n, prm.periodic, prm.ghost);

      const OpenTest open = [this](unsigned int                 side,
                                   const std::array<double, 3> &p) {
        return is_open(side, p);
      };
      MultigridParameters mp;
      mp.pre_smoothing = mp.post_smoothing = prm.smoothing;
      mp.gather_cells                      = prm.gather_cells;
      mp.overlap_exchange                  = prm.overlap_exchange;
      mp.single_precision                  = prm.single_precision_helmholtz;
      for (unsigned int c = 0; c < dim; ++c)
        {
          helmholtz[c] =
            std::make_unique<Multigrid>(grid, int(c), prm.lower, h, open, mp);
          velocity_signs[c] = helmholtz[c]->fine_signs();
        }
      mp.single_precision = prm.single_precision_poisson;
      poisson = std::make_unique<Multigrid>(grid, -1, prm.lower, h, open, mp);
      pressure_signs = poisson->fine_signs();
      poisson->set_coefficients(0.0, 1.0);
      pressure_singular = poisson->singular();

      // boundary functions
      for (unsigned int s = 0; s < 2 * dim; ++s)
        if (prm.side_type[s] == "wall")
          wall_functions[s] = make_function(prm.side_velocity[s],
                                            dim,
                                            std::string("Fluid/Boundary/") +
                                              side_name(s) + " velocity");
      region_pressure.assign(prm.regions.size(), 0.0);
      region_overridden.assign(prm.regions.size(), false);
      for (const auto &r : prm.regions)
        region_functions.push_back(
          make_function(r.pressure_expression,
                        1,
                        "Fluid/Boundary: pressure of open region <" + r.name +
                          ">"));
      for (const auto &src : prm.pressure_sources)
        {
          source_models.emplace_back(src.name,
                                     src.centre,
                                     src.radius,
                                     src.R,
                                     src.L,
                                     src.p_source,
                                     src.Q0);
          std::vector<std::pair<std::size_t, double>> cells;
          double                                      sum = 0;
          Index3                                      b, e;
          grid.owned_range(-1, b, e);
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              for (int i = b[0]; i < e[0]; ++i)
                {
                  const double w =
                    source_models.back().weight(position(-1, i, j, k), dim);
                  if (w > 0)
                    {
                      cells.emplace_back(grid.index(i, j, k), w);
                      sum += w * std::pow(h, dim);
                    }
                }
          sum = dealii::Utilities::MPI::sum(sum, comm);
          for (auto &c : cells)
            c.second /= sum;
          source_cells.push_back(cells);
          source_pressure.push_back(0.0);
        }
      require(prm.pressure_sources.empty() || !pressure_singular,
              "Fluid/Pressure sources: the flow of a source must leave the "
              "box, but it has no open side or region");
      for (const auto &w : prm.windkessels)
        {
          windkessels.emplace_back(w.region, w.R_c, w.R_p, w.C, w.p0);
          for (unsigned int r = 0; r < prm.regions.size(); ++r)
            if (prm.regions[r].name == w.region)
              windkessel_region.push_back(r);
          windkessel_flow.push_back(0.0);
        }
      if (!trim(prm.body_force).empty())
        force_function = make_function(prm.body_force, dim, "Fluid/Body force");
      if (!trim(prm.source).empty())
        source_function = make_function(prm.source, 1, "Fluid/Source");
      std::unique_ptr<dealii::FunctionParser<dim>> exact_u, exact_p;
      if (!trim(prm.exact_velocity).empty())
        exact_u = make_function(prm.exact_velocity,
                                dim,
                                "Fluid/Exact solution/Velocity");
      if (!trim(prm.exact_pressure).empty())
        exact_p =
          make_function(prm.exact_pressure, 1, "Fluid/Exact solution/Pressure");

      allocate(x);
      allocate(F);
      allocate(work);
      allocate(scratch);
      for (unsigned int c = 0; c < dim; ++c)
        for (auto *a : {&u_n[c],
                        &n_now[c],
                        &n_old[c],
                        &explicit_part[c],
                        &force[c],
                        &scene_force[c]})
          a->assign(grid.size, 0.0);
      source.assign(grid.size, 0.0);
      scene_source.assign(grid.size, 0.0);
      tmp_p.assign(grid.size, 0.0);
      phi.assign(grid.size, 0.0);

      // initial velocity at the faces
      const auto u0 =
        make_function(prm.initial_velocity, dim, "Fluid/Initial velocity");
      for (unsigned int c = 0; c < dim; ++c)
        sample(*u0, int(c), c, x.u[c]);
      boundary_values(0.0, bv_new);
      bv_new_time = 0.0;
      fill_velocity_ghosts(x.u, &bv_new);

      std::size_t cells = 1;
      for (unsigned int d = 0; d < dim; ++d)
        cells *= prm.cells[d];
      {
        const Layout &coarsest = poisson->level_layout(poisson->n_levels() - 1);
        std::size_t   coarse   = 1;
        for (unsigned int d = 0; d < dim; ++d)
          coarse *= coarsest.n[d];
        if (coarse > prm.gather_cells || poisson->n_levels() < 3)
          log << "Fluid: warning: the multigrid stops at " << coarse
              << " cells after " << poisson->n_levels()
              << " level(s) (Fluid/Cells = " << prm.cells[0]
              << ", ...): the coarsest level is smoothed, not "
              << "solved, and FGMRES may need many iterations; cell counts of "
                 "the form m 2^k with small m "
              << "give the multigrid its levels\n";
      }
      log << "Fluid: " << dim << "D staggered grid ";
      for (unsigned int d = 0; d < dim; ++d)
        log << (d ? " x " : "") << prm.cells[d];
      log << " (" << cells << " cells, h = " << h << "), convection "
          << prm.convection_name << ", " << poisson->n_levels()
          << " multigrid levels, "
          << (pressure_singular ? "pressure up to a constant"
                                : "open boundaries")
          << "\n";
    }

    template <int dim>
    void
    NavierStokes<dim>::allocate(StokesVector &v) const
    {
      for (unsigned int c = 0; c < dim; ++c)
        v.u[c].assign(grid.size, 0.0);
      v.p.assign(grid.size, 0.0);
    }

    template <int dim>
    void
    NavierStokes<dim>::boundary_values(const double           time,
                                       std::array<Planes, 3> &velocity) const
    {
      for (unsigned int c = 0; c < dim; ++c)
        for (unsigned int d = 0; d < dim; ++d)
          for (unsigned int hi = 0; hi < 2; ++hi)
            {
              const unsigned int side  = 2 * d + hi;
              auto              &plane = velocity[c][side];
              if (!(hi ? grid.upper_boundary(d) : grid.lower_boundary(d)))
                {
                  plane.clear();
                  continue;
                }
              unsigned int a, b;
              other_directions(d, a, b);
              plane.assign(std::size_t(grid.ext[a]) * grid.ext[b], 0.0);
              if (provided_sides[c][side])
                {
                  plane_provider(time, c, side, plane);
                  continue;
                }
              if (!wall_functions[side])
                continue;
              wall_functions[side]->set_time(time);
              for (int ib = 0; ib < grid.ext[b]; ++ib)
                for (int ia = 0; ia < grid.ext[a]; ++ia)
                  {
                    if (velocity_signs[c].sign(side, ia, ib) > 0)
                      continue; // open: no wall velocity
                    const dealii::Point<dim> pt = plane_point(c, side, ia, ib);
                    // tangential components on an open part are zero: sign
                    // tells
                    if (c != d)
                      {
                        std::array<double, 3> q{{0, 0, 0}};
                        for (unsigned int e = 0; e < dim; ++e)
                          q[e] = pt[e];
                        if (is_open(side, q))
                          continue;
                      }
                    plane[std::size_t(ia) + std::size_t(ib) * grid.ext[a]] =
                      wall_functions[side]->value(pt, c);
                  }
            }
    }

    template <int dim>
    dealii::Point<dim>
    NavierStokes<dim>::plane_point(const unsigned int c,
                                   const unsigned int side,
                                   const int          ia,
                                   const int          ib,
                                   const bool         periodic_images) const
    {
      // on the side; along the others at the component's own positions,
      // ghost positions clamped to the box (or, along a periodic direction,
      // the images beyond it)
      const unsigned int d = side / 2;
      unsigned int       a, b;
      other_directions(d, a, b);
      dealii::Point<dim> pt;
      pt[d] = prm.lower[d] + (side % 2 ? grid.n[d] * h : 0.0);
      for (const unsigned int e : {a, b})
        if (e < dim)
          {
            const double x =
              grid.lo[e] + (e == a ? ia : ib) + ((e == c) ? 0.0 : 0.5);
            pt[e] = prm.lower[e] +
                    (periodic_images && grid.periodic[e]
                       ? x
                       : std::min(std::max(x, 0.0), double(grid.n[e]))) *
                      h;
          }
      return pt;
    }

    template <int dim>
    void
    NavierStokes<dim>::set_boundary_provider(
      const std::array<std::array<bool, 6>, 3> &sides,
      PlaneProvider                             provider)
    {
      for (unsigned int c = 0; c < dim; ++c)
        for (unsigned int s = 0; s < 2 * dim; ++s)
          require(
            !sides[c][s] || prm.side_type[s] == "wall",
            std::string(
              "NavierStokes: provided boundary values need a wall at side ") +
              side_name(s));
      provided_sides = sides;
      plane_provider = std::move(provider);
    }

    template <int dim>
    std::vector<std::array<double, 3>>
    NavierStokes<dim>::boundary_points(const unsigned int c,
                                       const unsigned int side) const
    {
      std::vector<std::array<double, 3>> points;
      const unsigned int                 d = side / 2;
      if (!(side % 2 ? grid.upper_boundary(d) : grid.lower_boundary(d)))
        return points;
      unsigned int a, b;
      other_directions(d, a, b);
      for (int ib = 0; ib < grid.ext[b]; ++ib)
        for (int ia = 0; ia < grid.ext[a]; ++ia)
          {
            const dealii::Point<dim> pt = plane_point(c, side, ia, ib, true);
            std::array<double, 3>    q{{0, 0, 0}};
            for (unsigned int e = 0; e < dim; ++e)
              q[e] = pt[e];
            points.push_back(q);
          }
      return points;
    }

    template <int dim>
    void
    NavierStokes<dim>::add_owned_values(
      const int                                 centring,
      const std::vector<std::array<double, 3>> &points,
      double                                   *values) const
    {
      const std::vector<double> &a = centring < 0 ? x.p : x.u[centring];
      for (std::size_t q = 0; q < points.size(); ++q)
        if (owns_point(points[q]))
          values[q] += interpolate_at(a, centring, points[q]);
    }

    template <int dim>
    void
    NavierStokes<dim>::velocity_changed(const bool new_boundary_values)
    {
      if (new_boundary_values)
        {
          boundary_values(t, bv_new);
          bv_new_time = t;
        }
      fill_velocity_ghosts(x.u, &bv_new);
      umax     = max_velocity();
      last_div = relative_divergence(umax);
      if (n_steps > 0) // (the statistic is of the steps' states)
        max_rel_divergence = std::max(max_rel_divergence, last_div);
    }

    template <int dim>
    void
    NavierStokes<dim>::shift_pressure(const double shift)
    {
      for (auto &v : x.p)
        v += shift;
    }

    template <int dim>
    void
    NavierStokes<dim>::pressure_planes(const double time, Planes &planes) const
    {
      for (auto &f : region_functions)
        f->set_time(time);
      for (unsigned int d = 0; d < dim; ++d)
        for (unsigned int hi = 0; hi < 2; ++hi)
          {
            const unsigned int side = 2 * d + hi;
            planes[side].clear();
            if (!(hi ? grid.upper_boundary(d) : grid.lower_boundary(d)))
              continue;
            unsigned int a, b;
            other_directions(d, a, b);
            planes[side].assign(std::size_t(grid.ext[a]) * grid.ext[b], 0.0);
            for (int ib = 0; ib < grid.ext[b]; ++ib)
              for (int ia = 0; ia < grid.ext[a]; ++ia)
                {
                  std::array<double, 3> q{{0, 0, 0}};
                  q[d] = prm.lower[d] + (hi ? grid.n[d] * h : 0.0);
                  for (const unsigned int e : {a, b})
                    if (e < dim)
                      {
                        const int i = grid.lo[e] + (e == a ? ia : ib);
                        q[e] = prm.lower[e] + std::min(std::max(i + 0.5, 0.0),
                                                       double(grid.n[e])) *
                                                h;
                      }
                  const int r = region_of(side, q);
                  if (r < 0)
                    continue;
                  double value = region_pressure[r];
                  if (!region_overridden[r])
                    {
                      // the expression at this boundary point
                      dealii::Point<dim> pt;
                      for (unsigned int e = 0; e < dim; ++e)
                        pt[e] = q[e];
                      value = region_functions[r]->value(pt);
                    }
                  planes[side][std::size_t(ia) +
                               std::size_t(ib) * grid.ext[a]] = value;
                }
          }
    }


    template <int dim>
    void
    NavierStokes<dim>::fill_velocity_ghosts(
      std::array<std::vector<double>, 3> &u,
      const std::array<Planes, 3>        *values,
      const int                           width)
    {
      const double t0 = seconds();
      for (unsigned int c = 0; c < dim; ++c)
        grid.exchange(u[c], width);
      times.exchange += seconds() - t0;
      for (unsigned int c = 0; c < dim; ++c)
        velocity_signs[c].fill_ghosts(
          grid, u[c].data(), width, values ? &(*values)[c] : nullptr, true);
    }

    template <int dim>
    void
    NavierStokes<dim>::fill_pressure_ghosts(std::vector<double> &p,
                                            const Planes        *values,
                                            const int            width)
    {
      const double t0 = seconds();
      grid.exchange(p, width);
      times.exchange += seconds() - t0;
      pressure_signs.fill_ghosts(grid, p.data(), width, values, false);
    }

    template <int dim>
    void
    NavierStokes<dim>::laplacian_add(const std::vector<double> &uv,
                                     const int                  c,
                                     const double               factor,
                                     std::vector<double>       &y) const
    {
      Index3 b, e;
      grid.owned_range(c, b, e);
      const std::ptrdiff_t sy = grid.stride[1],
                           sz = dim == 3 ? grid.stride[2] : 0;
      const double  f         = factor / (h * h);
      const double *u         = uv.data();
      for (int k = b[2]; k < e[2]; ++k)
        for (int j = b[1]; j < e[1]; ++j)
          {
            const std::size_t row = grid.index(b[0], j, k);
            const double     *q   = u + row;
            double           *r   = y.data() + row;
            const int         len = e[0] - b[0];
            if (dim == 2)
              for (int i = 0; i < len; ++i)
                r[i] += f * (q[i - 1] + q[i + 1] + q[i - sy] + q[i + sy] -
                             4.0 * q[i]);
            else
              for (int i = 0; i < len; ++i)
                r[i] += f * (q[i - 1] + q[i + 1] + q[i - sy] + q[i + sy] +
                             q[i - sz] + q[i + sz] - 6.0 * q[i]);
          }
    }

    template <int dim>
    void
    NavierStokes<dim>::convection(const std::array<std::vector<double>, 3> &u,
                                  std::array<std::vector<double>, 3>       &n)
    {
      const double                        t0 = seconds();
      const std::array<const double *, 3> up{
        {u[0].data(), u[1].data(), dim == 3 ? u[2].data() : u[0].data()}};
      for (unsigned int c = 0; c < dim; ++c)
        {
          switch (prm.convection)
            {
              case Convection::none:
                std::fill(n[c].begin(), n[c].end(), 0.0);
                break;
              case Convection::centred:
                convect<Convection::centred>(grid, int(c), h, up, n[c].data());
                break;
              case Convection::upwind:
                convect<Convection::upwind>(grid, int(c), h, up, n[c].data());
                break;
              case Convection::cui:
                convect<Convection::cui>(grid, int(c), h, up, n[c].data());
                break;
            }
          helmholtz[c]->zero_fixed(n[c].data());
        }
      times.convection += seconds() - t0;
    }

    template <int dim>
    void
    NavierStokes<dim>::zero_fixed(StokesVector &v) const
    {
      for (unsigned int c = 0; c < dim; ++c)
        helmholtz[c]->zero_fixed(v.u[c].data());
    }

    template <int dim>
    void
    NavierStokes<dim>::apply_stokes(StokesVector &v,
                                    StokesVector &y,
                                    const bool    homogeneous)
    {
      if (homogeneous)
        {
          // the Stokes operator reaches one layer
          fill_velocity_ghosts(v.u, nullptr, 1);
          fill_pressure_ghosts(v.p, nullptr, 1);
        }
      else
        {
          fill_velocity_ghosts(v.u, &bv_new, 1);
          fill_pressure_ghosts(v.p, &p_planes, 1);
        }
      const double t0    = seconds();
      const double alpha = prm.density / dt, half_mu = 0.5 * prm.viscosity,
                   inv_h = 1.0 / h;
      for (unsigned int c = 0; c < dim; ++c)
        {
          Index3 b, e;
          grid.owned_range(int(c), b, e);
          const std::ptrdiff_t sc = grid.stride[c];
          const double        *u  = v.u[c].data();
          const double        *p  = v.p.data();
          double              *r  = y.u[c].data();
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              {
                const std::size_t row = grid.index(b[0], j, k);
                for (int i = 0; i < e[0] - b[0]; ++i)
                  r[row + i] =
                    alpha * u[row + i] + (p[row + i] - p[row + i - sc]) * inv_h;
              }
          laplacian_add(v.u[c], int(c), -half_mu, y.u[c]);
          helmholtz[c]->zero_fixed(y.u[c].data());
        }
      for_each_divergence<dim>(grid,
                               v.u,
                               [&](const std::size_t id, const double div) {
                                 y.p[id] = -div * inv_h * continuity_scale;
                               });
      times.operator_apply += seconds() - t0;
    }

    template <int dim>
    void
    NavierStokes<dim>::precondition(StokesVector &r, StokesVector &z)
    {
      // 1. U* = H^{-1} r_u (V-cycles)
      double t0 = seconds();
      for (unsigned int c = 0; c < dim; ++c)
        {
          helmholtz[c]->vcycle(r.u[c].data(), z.u[c].data());
          for (unsigned int cycle = 1; cycle < prm.helmholtz_cycles; ++cycle)
            {
              helmholtz[c]->apply(z.u[c].data(), scratch.u[c].data());
              for (std::size_t m = 0; m < grid.size; ++m)
                scratch.u[c][m] = r.u[c][m] - scratch.u[c][m];
              helmholtz[c]->vcycle(scratch.u[c].data(), tmp_p.data());
              for (std::size_t m = 0; m < grid.size; ++m)
                z.u[c][m] += tmp_p[m];
            }
        }
      times.helmholtz += seconds() - t0;
      // 2. D G phi = D U* + r_p
      fill_velocity_ghosts(z.u, nullptr, 1);
      t0                 = seconds();
      const double inv_h = 1.0 / h;
      for_each_divergence<dim>(grid,
                               z.u,
                               [&](const std::size_t id, const double div) {
                                 tmp_p[id] =
                                   div * inv_h + r.p[id] / continuity_scale;
                                 scratch.p[id] = -tmp_p[id];
                               });
      if (pressure_singular)
        poisson->remove_mean(grid, scratch.p.data());
      poisson->vcycle(scratch.p.data(), phi.data());
      for (unsigned int cycle = 1; cycle < prm.poisson_cycles; ++cycle)
        {
          poisson->apply(phi.data(), z.p.data());
          for (std::size_t m = 0; m < grid.size; ++m)
            z.p[m] = scratch.p[m] - z.p[m];
          std::vector<double> dphi(grid.size);
          poisson->vcycle(z.p.data(), dphi.data());
          for (std::size_t m = 0; m < grid.size; ++m)
            phi[m] += dphi[m];
        }
      times.poisson += seconds() - t0;
      // 3. u = U* - G phi, p = rho/dt phi - mu/2 (D U* + r_p)
      fill_pressure_ghosts(phi, nullptr, 1);
      for (unsigned int c = 0; c < dim; ++c)
        {
          Index3 cb, ce;
          grid.owned_range(int(c), cb, ce);
          const std::ptrdiff_t sc = grid.stride[c];
          for (int k = cb[2]; k < ce[2]; ++k)
            for (int j = cb[1]; j < ce[1]; ++j)
              {
                const std::size_t row = grid.index(cb[0], j, k);
                for (int i = 0; i < ce[0] - cb[0]; ++i)
                  z.u[c][row + i] -= (phi[row + i] - phi[row + i - sc]) * inv_h;
              }
          helmholtz[c]->zero_fixed(z.u[c].data());
        }
      const double alpha = prm.density / dt, half_mu = 0.5 * prm.viscosity;
      for (std::size_t m = 0; m < grid.size; ++m)
        z.p[m] = alpha * phi[m] - half_mu * tmp_p[m];
    }

    template <int dim>
    double
    NavierStokes<dim>::dot(const StokesVector &a, const StokesVector &b) const
    {
      double s = grid.local_dot(-1, a.p.data(), b.p.data());
      for (unsigned int c = 0; c < dim; ++c)
        s += grid.local_dot(int(c), a.u[c].data(), b.u[c].data());
      if (grid.distributed)
        MPI_Allreduce(MPI_IN_PLACE, &s, 1, MPI_DOUBLE, MPI_SUM, grid.comm);
      return s;
    }

    template <int dim>
    void
    NavierStokes<dim>::add(StokesVector       &y,
                           const double        a,
                           const StokesVector &v) const
    {
      for (unsigned int c = 0; c < dim; ++c)
        {
          double       *yp = y.u[c].data();
          const double *xp = v.u[c].data();
          for (std::size_t m = 0; m < grid.size; ++m)
            yp[m] += a * xp[m];
        }
      double       *yp = y.p.data();
      const double *xp = v.p.data();
      for (std::size_t m = 0; m < grid.size; ++m)
        yp[m] += a * xp[m];
    }

    template <int dim>
    double
    NavierStokes<dim>::add_and_local_dot(StokesVector       &y,
                                         const double        a,
                                         const StokesVector &x,
                                         const StokesVector &z) const
    {
      // per component in the order of dot(): the pressure, then u_0, u_1, ...
      auto component =
        [&](const int c, double *yp, const double *xp, const double *zp) {
          Index3 b, e;
          grid.owned_range(c, b, e);
          double s = 0;
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              {
                const std::size_t i0  = grid.index(b[0], j, k);
                const int         len = e[0] - b[0];
                for (int i = 0; i < len; ++i)
                  {
                    const double v = yp[i0 + i] + a * xp[i0 + i];
                    yp[i0 + i]     = v;
                    s += v * zp[i0 + i];
                  }
              }
          return s;
        };
      double s = component(-1, y.p.data(), x.p.data(), z.p.data());
      for (unsigned int c = 0; c < dim; ++c)
        s += component(int(c), y.u[c].data(), x.u[c].data(), z.u[c].data());
      return s;
    }

    template <int dim>
    void
    NavierStokes<dim>::scale_owned(StokesVector       &y,
                                   const double        a,
                                   const StokesVector &x) const
    {
      auto component = [&](const int c, double *yp, const double *xp) {
        Index3 b, e;
        grid.owned_range(c, b, e);
        for (int k = b[2]; k < e[2]; ++k)
          for (int j = b[1]; j < e[1]; ++j)
            {
              const std::size_t i0  = grid.index(b[0], j, k);
              const int         len = e[0] - b[0];
              for (int i = 0; i < len; ++i)
                yp[i0 + i] = a * xp[i0 + i];
            }
      };
      component(-1, y.p.data(), x.p.data());
      for (unsigned int c = 0; c < dim; ++c)
        component(int(c), y.u[c].data(), x.u[c].data());
    }

    template <int dim>
    unsigned int
    NavierStokes<dim>::solve(const StokesVector &rhs,
                             StokesVector       &sol,
                             double             &residual)
    {
      const double t0 = seconds();
      // r = F - A x (inhomogeneous)
      StokesVector &r = work;
      apply_stokes(sol, r, false);
      for (unsigned int c = 0; c < dim; ++c)
        for (std::size_t m = 0; m < grid.size; ++m)
          r.u[c][m] = rhs.u[c][m] - r.u[c][m];
      for (std::size_t m = 0; m < grid.size; ++m)
        r.p[m] = rhs.p[m] - r.p[m];
      zero_fixed(r);
      if (pressure_singular)
        poisson->remove_mean(grid, r.p.data());
      // relative to the right-hand side, or to the initial residual when the
      // forcing is all in the boundary data (F = 0)
      double             beta   = std::sqrt(dot(r, r));
      const double       norm_F = std::max(std::sqrt(dot(rhs, rhs)), beta);
      const double       target = prm.tolerance * std::max(norm_F, 1e-300);
      const unsigned int m      = prm.restart;
      // Krylov vectors are allocated when first needed (memory: a few per
      // step instead of 2 x Restart)
      auto ensure = [&](std::vector<StokesVector> &list,
                        const unsigned int         count) {
        while (list.size() < count)
          {
            list.emplace_back();
            allocate(list.back());
          }
      };
      ensure(V, 1);
      std::vector<std::vector<double>> H(m + 1, std::vector<double>(m, 0.0));
      std::vector<double>              cs(m), sn(m), g(m + 1);
      unsigned int                     its = 0;
      residual                             = beta;
      // V[0] = r / beta
      while (beta > target && its < prm.max_iterations)
        {
          // the Krylov vectors are used on their owned entries only
          // (every operator fills the ghosts of its input first)
          scale_owned(V[0], 1.0 / beta, r);
          std::fill(g.begin(), g.end(), 0.0);
          g[0]           = beta;
          unsigned int j = 0;
          for (; j < m && its < prm.max_iterations; ++j)
            {
              ++its;
              ensure(V, j + 2);
              ensure(Z, j + 1);
              precondition(V[j], Z[j]);
              apply_stokes(Z[j], V[j + 1], true);
              if (pressure_singular)
                poisson->remove_mean(grid, V[j + 1].p.data());
              // modified Gram-Schmidt; each subtraction computes the next
              // product (the last one the squared norm) in the same pass
              H[0][j] = dot(V[j + 1], V[0]);
              for (unsigned int i = 0; i <= j; ++i)
                {
                  double next = add_and_local_dot(V[j + 1],
                                                  -H[i][j],
                                                  V[i],
                                                  i < j ? V[i + 1] : V[j + 1]);
                  if (grid.distributed)
                    MPI_Allreduce(
                      MPI_IN_PLACE, &next, 1, MPI_DOUBLE, MPI_SUM, grid.comm);
                  if (i < j)
                    H[i + 1][j] = next;
                  else
                    H[j + 1][j] = std::sqrt(next);
                }
              if (H[j + 1][j] > 0)
                scale_owned(V[j + 1], 1.0 / H[j + 1][j], V[j + 1]);
              for (unsigned int i = 0; i < j; ++i)
                {
                  const double a = cs[i] * H[i][j] + sn[i] * H[i + 1][j];
                  H[i + 1][j]    = -sn[i] * H[i][j] + cs[i] * H[i + 1][j];
                  H[i][j]        = a;
                }
              const double rho = std::hypot(H[j][j], H[j + 1][j]);
              cs[j]            = H[j][j] / rho;
              sn[j]            = H[j + 1][j] / rho;
              H[j][j]          = rho;
              H[j + 1][j]      = 0;
              g[j + 1]         = -sn[j] * g[j];
              g[j]             = cs[j] * g[j];
              residual         = std::abs(g[j + 1]);
              if (!std::isfinite(residual))
                break;
              if (residual <= target)
                {
                  ++j;
                  break;
                }
            }
          // y = H^{-1} g, x += Z y
          std::vector<double> y(j, 0.0);
          for (int i = int(j) - 1; i >= 0; --i)
            {
              double s = g[i];
              for (unsigned int k = i + 1; k < j; ++k)
                s -= H[i][k] * y[k];
              y[i] = s / H[i][i];
            }
          for (unsigned int i = 0; i < j; ++i)
            add(sol, y[i], Z[i]);
          if (!std::isfinite(residual) || residual <= target ||
              its >= prm.max_iterations)
            break;
          // restart: true residual
          apply_stokes(sol, r, false);
          for (unsigned int c = 0; c < dim; ++c)
            for (std::size_t q = 0; q < grid.size; ++q)
              r.u[c][q] = rhs.u[c][q] - r.u[c][q];
          for (std::size_t q = 0; q < grid.size; ++q)
            r.p[q] = rhs.p[q] - r.p[q];
          zero_fixed(r);
          if (pressure_singular)
            poisson->remove_mean(grid, r.p.data());
          beta     = std::sqrt(dot(r, r));
          residual = beta;
        }
      if (pressure_singular)
        poisson->remove_mean(grid, sol.p.data());
      times.krylov += seconds() - t0;
      if (!std::isfinite(residual))
        {
          std::ostringstream msg;
          msg << "Fluid: the Stokes solve diverged (residual is not finite) at "
                 "t = "
              << t
              << ": a body force, source or boundary value is not finite, or "
                 "Fluid/Time/Time step is too large";
          throw InputError(msg.str());
        }
      if (residual > target)
        {
          std::ostringstream s;
          s << "Fluid/Solver: FGMRES did not reach Tolerance = "
            << prm.tolerance << " in " << prm.max_iterations
            << " iterations at t = " << t << " (relative residual "
            << residual / std::max(norm_F, 1e-300)
            << "); raise Maximum iterations or reduce Fluid/Time/Time step";
          throw InputError(s.str());
        }
      return its;
    }

    template <int dim>
    double
    NavierStokes<dim>::max_velocity() const
    {
      double m = 0;
      for (unsigned int c = 0; c < dim; ++c)
        {
          Index3 b, e;
          grid.owned_range(int(c), b, e);
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              for (int i = b[0]; i < e[0]; ++i)
                {
                  const double v = std::abs(x.u[c][grid.index(i, j, k)]);
                  // NaN would vanish in std::max: make it infinite instead
                  m = std::isfinite(v) ? std::max(m, v) : HUGE_VAL;
                }
        }
      MPI_Allreduce(MPI_IN_PLACE, &m, 1, MPI_DOUBLE, MPI_MAX, comm);
      return m;
    }

    template <int dim>
    void
    NavierStokes<dim>::set_region_pressure(const unsigned int r,
                                           const double       value)
    {
      require(r < region_pressure.size(),
              "set_region_pressure: no such open region");
      region_pressure[r]   = value;
      region_overridden[r] = true;
    }

    template <int dim>
    unsigned int
    NavierStokes<dim>::step(const double dt_)
    {
      const double t_step = seconds();
      if (dt_ != dt)
        for (unsigned int c = 0; c < dim; ++c)
          helmholtz[c]->set_coefficients(prm.density / dt_,
                                         0.5 * prm.viscosity);
      dt = dt_;
      // The continuity rows are scaled by rho h / dt, so that they carry the
      // units of the momentum rows and the FGMRES tolerance relative to the
      // right-hand side bounds h |div u| / |u| by about the same tolerance.
      continuity_scale   = prm.density * h / dt;
      const double t_new = t + dt;
      // boundary data at t^n (from the previous step) and t^{n+1}
      if (bv_new_time == t)
        {
          std::swap(bv_old, bv_new);
          bv_old_time = t;
        }
      else
        {
          boundary_values(t, bv_old);
          bv_old_time = t;
        }
      boundary_values(t_new, bv_new);
      bv_new_time = t_new;
      pressure_planes(t + 0.5 * dt, p_planes);

      // u_n = u^n; the initial guess of FGMRES: u^n and p^{n-1/2}, or,
      // extrapolated linearly in time from the last two steps (Solver/
      // Extrapolated initial guess), 2 u^n - u^{n-1} and 2 p^{n-1/2} -
      // p^{n-3/2} at a constant step: its residual, relative to the
      // right-hand side, is O(dt^2) instead of O(dt), which saves FGMRES
      // iterations when the flow changes smoothly over a step.
      // (u_n still holds u^{n-1} here, p_old p^{n-3/2}; from the third step
      // on, when p_old is a solution and not the initial pressure.)
      const bool extrapolate =
        prm.extrapolate_guess && have_history && n_steps >= 2;
      if (extrapolate)
        {
          const double w = dt / dt_old;
          for (unsigned int c = 0; c < dim; ++c)
            {
              double *xu = x.u[c].data(), *un = u_n[c].data();
              for (std::size_t m = 0; m < grid.size; ++m)
                {
                  const double now = xu[m];
                  xu[m]            = now + w * (now - un[m]);
                  un[m]            = now;
                }
            }
          double *xp = x.p.data(), *po = p_old.data();
          for (std::size_t m = 0; m < grid.size; ++m)
            {
              const double now = xp[m];
              xp[m]            = now + w * (now - po[m]);
              po[m]            = now;
            }
        }
      else
        {
          for (unsigned int c = 0; c < dim; ++c)
            u_n[c] = x.u[c];
          if (prm.extrapolate_guess) // needed from the third step on
            p_old = x.p;
        }
      fill_velocity_ghosts(u_n, &bv_old);
      convection(u_n, n_now);

      // body force and source at t + dt/2
      const double alpha = prm.density / dt;
      for (unsigned int c = 0; c < dim; ++c)
        {
          std::fill(scene_force[c].begin(), scene_force[c].end(), 0.0);
          if (force_function)
            {
              force_function->set_time(t + 0.5 * dt);
              sample(*force_function, int(c), c, scene_force[c]);
            }
        }
      // backflow stabilisation (IBAMR's open-boundary stabiliser): within
      // the zone of an open region, inflow (u.n < 0) is damped by
      // psi(d/w) rho/(2 dt) (0 - u_n), psi(r) = (1 + cos(pi r))/2.
      for (const auto &r : prm.regions)
        {
          if (!r.backflow_stabilization)
            continue;
          const unsigned int d = r.side / 2, hi = r.side % 2;
          const double       w       = prm.backflow_width * h;
          const double       outward = hi ? 1.0 : -1.0;
          Index3             b, e;
          grid.owned_range(int(d), b, e);
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              for (int i = b[0]; i < e[0]; ++i)
                {
                  const auto   q = position(int(d), i, j, k);
                  const double dist =
                    hi ? prm.upper[d] - q[d] : q[d] - prm.lower[d];
                  if (dist >= w)
                    continue;
                  std::array<double, 3> on = q;
                  on[d]                    = hi ? prm.upper[d] : prm.lower[d];
                  if (!r.contains(on, dim))
                    continue;
                  const std::size_t id = grid.index(i, j, k);
                  const double      un = u_n[d][id] * outward;
                  if (un < 0)
                    scene_force[d][id] += 0.5 *
                                          (1 + std::cos(M_PI * dist / w)) *
                                          alpha * 0.5 * (-u_n[d][id]);
                }
        }
      std::fill(scene_source.begin(), scene_source.end(), 0.0);
      if (source_function)
        {
          source_function->set_time(t + 0.5 * dt);
          sample(*source_function, -1, 0, scene_source);
        }
      add_pressure_sources(scene_source);

      // explicit part: rho/dt u^n + mu/2 L u^n + f
      for (unsigned int c = 0; c < dim; ++c)
        {
          for (std::size_t m = 0; m < grid.size; ++m)
            explicit_part[c][m] =
              alpha * u_n[c][m] + force[c][m] + scene_force[c][m];
          laplacian_add(u_n[c], int(c), 0.5 * prm.viscosity, explicit_part[c]);
        }
      for (std::size_t m = 0; m < grid.size; ++m)
        F.p[m] = -(source[m] + scene_source[m]) * continuity_scale;

      // initial guess: see above (boundary values: the new ones, filled by the
      // solve)
      const unsigned int cycles = have_history ? 1 : 2;
      const double       omega  = have_history ? dt / dt_old : 0.0;
      unsigned int       its    = 0;
      double             residual;
      for (unsigned int cycle = 0; cycle < cycles; ++cycle)
        {
          if (cycle == 1)
            {
              // midpoint value: N((u^n + u*)/2)
              for (unsigned int c = 0; c < dim; ++c)
                for (std::size_t m = 0; m < grid.size; ++m)
                  work.u[c][m] = 0.5 * (u_n[c][m] + x.u[c][m]);
              std::array<Planes, 3> mid;
              boundary_values(t + 0.5 * dt, mid);
              fill_velocity_ghosts(work.u, &mid);
              convection(work.u, n_old); // n_old is free in the first step
            }
          for (unsigned int c = 0; c < dim; ++c)
            for (std::size_t m = 0; m < grid.size; ++m)
              {
                const double N = !have_history
                                   ? (cycle == 0 ? n_now[c][m] : n_old[c][m])
                                   : (1 + 0.5 * omega) * n_now[c][m] -
                                       0.5 * omega * n_old[c][m];
                F.u[c][m]      = explicit_part[c][m] - prm.density * N;
              }
          zero_fixed(F);
          its += solve(F, x, residual);
        }
      for (unsigned int c = 0; c < dim; ++c)
        std::swap(n_old[c], n_now[c]);
      have_history = true;
      dt_old       = dt;
      t            = t_new;
      ++n_steps;
      fill_velocity_ghosts(x.u, &bv_new);
      fill_pressure_ghosts(x.p, &p_planes);
      krylov_total += its;
      krylov_max = std::max(krylov_max, its);
      ++solves;
      times.step += seconds() - t_step;
      if (n_steps > 2)
        steady_seconds += seconds() - t_step;
      return its;
    }

    template <int dim>
    double
    NavierStokes<dim>::relative_divergence() const
    {
      return relative_divergence(max_velocity());
    }

    template <int dim>
    double
    NavierStokes<dim>::relative_divergence(const double umax) const
    {
      // x has its ghosts filled at the end of each step
      double m = 0;
      for_each_divergence<dim>(
        grid, x.u, [&](const std::size_t id, const double div) {
          const double v = std::abs(div / h - source[id] - scene_source[id]);
          m              = std::isfinite(v) ? std::max(m, v) : HUGE_VAL;
        });
      MPI_Allreduce(MPI_IN_PLACE, &m, 1, MPI_DOUBLE, MPI_MAX, comm);
      return umax > 0 ? m * h / umax : m;
    }

    template <int dim>
    void
    NavierStokes<dim>::save_state(std::ostream &out) const
    {
      using binary::write;
      write(out, std::uint32_t(dim));
      write(out, grid.size);
      for (const double v : {t,
                             dt,
                             dt_old,
                             continuity_scale,
                             max_rel_divergence,
                             max_cfl_seen,
                             max_net_flux,
                             max_gross_flux,
                             umax})
        write(out, v);
      for (const unsigned int v : {n_steps,
                                   (unsigned int)have_history,
                                   vtu_count,
                                   krylov_total,
                                   krylov_max,
                                   solves})
        write(out, v);
      for (unsigned int c = 0; c < dim; ++c)
        for (const auto *a : {&x.u[c], &u_n[c], &n_now[c], &n_old[c]})
          write(out, *a);
      write(out, x.p);
      write(out, p_old);
      write(out, region_pressure);
      write(out,
            std::vector<char>(region_overridden.begin(),
                              region_overridden.end()));
      write(out, windkessel_flow);
      for (const auto &w : windkessels)
        write(out, w.pressure());
      for (const auto &src : source_models)
        write(out, src.flow());
      write(out, source_pressure);
      for (const auto &m : meters)
        write(out, m.state());
      // rank 0: the series rows and the output records
      binary::write_rows_and_records(out, series.all_rows(), pvd_entries);
    }

    template <int dim>
    void
    NavierStokes<dim>::load_state(std::istream &in)
    {
      using binary::read;
      std::uint32_t d = 0;
      read(in, d);
      std::size_t size = 0;
      read(in, size);
      require(
        d == dim && size == grid.size,
        "the checkpoint's fluid grid is not this scene's (another scene or "
        "rank count)");
      for (double *v : {&t,
                        &dt,
                        &dt_old,
                        &continuity_scale,
                        &max_rel_divergence,
                        &max_cfl_seen,
                        &max_net_flux,
                        &max_gross_flux,
                        &umax})
        read(in, *v);
      unsigned int history = 0;
      for (unsigned int *v : {&n_steps,
                              &history,
                              &vtu_count,
                              &krylov_total,
                              &krylov_max,
                              &solves})
        read(in, *v);
      have_history      = history != 0;
      const long long n = (long long)grid.size;
      for (unsigned int c = 0; c < dim; ++c)
        for (auto *a : {&x.u[c], &u_n[c], &n_now[c], &n_old[c]})
          read(in, *a, n);
      read(in, x.p, n);
      read(in, p_old); // allocated at the first step with an extrapolated guess
      require(p_old.empty() || p_old.size() == grid.size,
              "the checkpoint's pressure history does not fit the grid");
      read(in, region_pressure, (long long)region_pressure.size());
      std::vector<char> overridden;
      read(in, overridden, (long long)region_overridden.size());
      region_overridden.assign(overridden.begin(), overridden.end());
      read(in, windkessel_flow, (long long)windkessel_flow.size());
      for (auto &w : windkessels)
        {
          double p = 0;
          read(in, p);
          w.set_pressure(p);
        }
      for (auto &src : source_models)
        {
          double Q = 0;
          read(in, Q);
          src.set_flow(Q);
        }
      read(in, source_pressure, (long long)source_pressure.size());
      for (auto &m : meters)
        {
          std::array<double, 4> state;
          read(in, state);
          m.set_state(state);
        }
      std::vector<std::vector<double>> rows;
      binary::read_rows_and_records(in, rows, pvd_entries);
      series.set_rows(rows);
      // the operators of the restored step size, the boundary data from t
      for (unsigned int c = 0; c < dim; ++c)
        helmholtz[c]->set_coefficients(prm.density / dt, 0.5 * prm.viscosity);
      // (no communication here: a rank whose file is bad must not leave the
      // others waiting)
      bv_old_time = bv_new_time = -1;
    }

    template <int dim>
    std::string
    NavierStokes<dim>::state_checksum() const
    {
      // the owned entries of each rank, hashed in rank order
      std::uint64_t h = binary::fnv1a(nullptr, 0);
      for (int c = -1; c < int(dim); ++c)
        {
          const std::vector<double> &a = c < 0 ? x.p : x.u[c];
          Index3                     b, e;
          grid.owned_range(c, b, e);
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              for (int i = b[0]; i < e[0]; ++i)
                h = binary::fnv1a(&a[grid.index(i, j, k)], sizeof(double), h);
        }
      return binary::checksum_over_ranks(h, comm);
    }

    template <int dim>
    bool
    NavierStokes<dim>::owns_point(const std::array<double, 3> &q) const
    {
      bool mine = true;
      for (unsigned int d = 0; d < dim; ++d)
        {
          int cell = int(std::floor((q[d] - prm.lower[d]) / h));
          cell     = std::min(std::max(cell, 0), grid.n[d] - 1);
          mine     = mine && cell >= grid.begin[d] && cell < grid.end[d];
        }
      return mine;
    }

    template <int dim>
    double
    NavierStokes<dim>::interpolate_at(const std::vector<double>   &a,
                                      const int                    c,
                                      const std::array<double, 3> &q) const
    {
      int    i0[3] = {0, 0, 0};
      double w[3]  = {0, 0, 0};
      for (unsigned int d = 0; d < dim; ++d)
        {
          const double s =
            (q[d] - prm.lower[d]) / h - (int(d) == c ? 0.0 : 0.5);
          // stay inside the stored band (points outside the box are clamped)
          i0[d] = std::min(std::max(int(std::floor(s)), grid.lo[d]),
                           grid.lo[d] + grid.ext[d] - 2);
          w[d]  = std::min(std::max(s - i0[d], 0.0), 1.0);
        }
      double s = 0;
      for (int kk = 0; kk < (dim == 3 ? 2 : 1); ++kk)
        for (int jj = 0; jj < 2; ++jj)
          for (int ii = 0; ii < 2; ++ii)
            {
              const double wt = (ii ? w[0] : 1 - w[0]) *
                                (jj ? w[1] : 1 - w[1]) *
                                (dim == 3 ? (kk ? w[2] : 1 - w[2]) : 1.0);
              s += wt * a[grid.index(i0[0] + ii, i0[1] + jj, i0[2] + kk)];
            }
      return s;
    }

    template <int dim>
    std::array<double, 4>
    NavierStokes<dim>::probe(const std::array<double, 3> &q) const
    {
      std::array<double, 4> v{{0, 0, 0, 0}};
      if (owns_point(q))
        for (int c = -1; c < dim; ++c)
          v[c + 1] = interpolate_at(c < 0 ? x.p : x.u[c], c, q);
      MPI_Allreduce(MPI_IN_PLACE, v.data(), 4, MPI_DOUBLE, MPI_SUM, comm);
      return v;
    }

    template <int dim>
    std::vector<double>
    NavierStokes<dim>::meter_flows() const
    {
      std::vector<double> Q(meters.size(), 0.0);
      for (std::size_t m = 0; m < meters.size(); ++m)
        {
          const auto &X = meters[m].points();
          const auto &w = meters[m].weighted_normals();
          for (std::size_t q = 0; q < X.size(); ++q)
            if (owns_point(X[q]))
              for (unsigned int c = 0; c < dim; ++c)
                Q[m] += w[q][c] * interpolate_at(x.u[c], int(c), X[q]);
        }
      MPI_Allreduce(
        MPI_IN_PLACE, Q.data(), int(Q.size()), MPI_DOUBLE, MPI_SUM, comm);
      return Q;
    }

    template <int dim>
    double
    NavierStokes<dim>::flux(const std::string &name) const
    {
      return flux_of(x.u, name);
    }

    template <int dim>
    double
    NavierStokes<dim>::flux_of(const std::array<std::vector<double>, 3> &u,
                               const std::string &name) const
    {
      int side = side_index(name, dim), region = -1;
      for (unsigned int r = 0; r < prm.regions.size(); ++r)
        if (prm.regions[r].name == name)
          {
            region = int(r);
            side   = int(prm.regions[r].side);
          }
      require(side >= 0, "Fluid: no open region or side named <" + name + ">");
      const unsigned int d = side / 2, hi = side % 2;
      double             s = 0;
      if (hi ? grid.upper_boundary(d) : grid.lower_boundary(d))
        {
          Index3 b, e;
          grid.owned_range(int(d), b, e);
          b[d] = hi ? grid.n[d] : 0;
          e[d] = b[d] + 1;
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              for (int i = b[0]; i < e[0]; ++i)
                {
                  const auto q = position(int(d), i, j, k);
                  if (region >= 0 && !prm.regions[region].contains(q, dim))
                    continue;
                  s += u[d][grid.index(i, j, k)] * (hi ? 1.0 : -1.0);
                }
        }
      MPI_Allreduce(MPI_IN_PLACE, &s, 1, MPI_DOUBLE, MPI_SUM, comm);
      return s * std::pow(h, dim - 1);
    }

    template <int dim>
    void
    NavierStokes<dim>::errors(double &u_l2,
                              double &u_linf,
                              double &p_l2,
                              double &p_linf,
                              double *u_l1,
                              double *p_l1) const
    {
      u_l2 = u_linf = p_l2 = p_linf = 0;
      const double cell_volume      = std::pow(h, dim);
      double       s[4]  = {0, 0, 0, 0}; // u l2^2, u linf, p l2^2, p linf
      double       l1[2] = {0, 0};       // u, p
      std::unique_ptr<dealii::FunctionParser<dim>> eu;
      if (!trim(prm.exact_velocity).empty())
        {
          eu = make_function(prm.exact_velocity,
                             dim,
                             "Fluid/Exact solution/Velocity");
          eu->set_time(t);
        }
      for (unsigned int c = 0; c < dim && eu; ++c)
        {
          Index3 b, e;
          grid.owned_range(int(c), b, e);
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              for (int i = b[0]; i < e[0]; ++i)
                {
                  const double err = x.u[c][grid.index(i, j, k)] -
                                     eu->value(point(int(c), i, j, k), c);
                  s[0] += err * err * cell_volume;
                  s[1] = std::max(s[1], std::abs(err));
                  l1[0] += std::abs(err) * cell_volume;
                }
        }
      if (!trim(prm.exact_pressure).empty())
        {
          auto ep = make_function(prm.exact_pressure,
                                  1,
                                  "Fluid/Exact solution/Pressure");
          ep->set_time(t - 0.5 * dt); // p is at t^{n+1/2}
          Index3 b, e;
          grid.owned_range(-1, b, e);
          std::vector<double> diff;
          double              mean[2] = {0, 0};
          for (int k = b[2]; k < e[2]; ++k)
            for (int j = b[1]; j < e[1]; ++j)
              for (int i = b[0]; i < e[0]; ++i)
                {
                  diff.push_back(x.p[grid.index(i, j, k)] -
                                 ep->value(point(-1, i, j, k)));
                  mean[0] += diff.back();
                  mean[1] += 1;
                }
          MPI_Allreduce(MPI_IN_PLACE, mean, 2, MPI_DOUBLE, MPI_SUM, comm);
          const double shift = pressure_singular ? mean[0] / mean[1] : 0.0;
          for (const double d : diff)
            {
              s[2] += (d - shift) * (d - shift) * cell_volume;
              s[3] = std::max(s[3], std::abs(d - shift));
              l1[1] += std::abs(d - shift) * cell_volume;
            }
        }
      double sum[2] = {s[0], s[2]}, mx[2] = {s[1], s[3]};
      MPI_Allreduce(MPI_IN_PLACE, sum, 2, MPI_DOUBLE, MPI_SUM, comm);
      MPI_Allreduce(MPI_IN_PLACE, mx, 2, MPI_DOUBLE, MPI_MAX, comm);
      u_l2   = std::sqrt(sum[0]);
      u_linf = mx[0];
      p_l2   = std::sqrt(sum[1]);
      p_linf = mx[1];
      MPI_Allreduce(MPI_IN_PLACE, l1, 2, MPI_DOUBLE, MPI_SUM, comm);
      if (u_l1)
        *u_l1 = l1[0];
      if (p_l1)
        *p_l1 = l1[1];
    }

    template <int dim>
    void
    NavierStokes<dim>::cell_fields(std::vector<double> &u,
                                   std::vector<double> &p,
                                   std::vector<double> &w,
                                   std::vector<double> &divergence) const
    {
      // owned cells in C order (z slowest, x fastest); x has its ghosts filled
      const Index3 b = grid.begin, e = grid.end;
      u.clear();
      p.clear();
      w.clear();
      divergence.clear();
      auto uc = [&](int c, int i, int j, int k) {
        const std::size_t id = grid.index(i, j, k);
        return 0.5 * (x.u[c][id] + x.u[c][id + grid.stride[c]]);
      };
      const double inv2h = 0.5 / h;
      for (int k = b[2]; k < e[2]; ++k)
        for (int j = b[1]; j < e[1]; ++j)
          for (int i = b[0]; i < e[0]; ++i)
            {
              const std::size_t id = grid.index(i, j, k);
              for (unsigned int c = 0; c < 3; ++c)
                u.push_back(c < dim ? uc(c, i, j, k) : 0.0);
              p.push_back(x.p[id]);
              // vorticity by central differences of the cell-centred velocity
              auto dd = [&](int c, int d) {
                int ip[3] = {i, j, k}, im[3] = {i, j, k};
                ip[d] += 1;
                im[d] -= 1;
                return (uc(c, ip[0], ip[1], ip[2]) -
                        uc(c, im[0], im[1], im[2])) *
                       inv2h;
              };
              if (dim == 2)
                {
                  w.push_back(0.0);
                  w.push_back(0.0);
                  w.push_back(dd(1, 0) - dd(0, 1));
                }
              else
                {
                  w.push_back(dd(2, 1) - dd(1, 2));
                  w.push_back(dd(0, 2) - dd(2, 0));
                  w.push_back(dd(1, 0) - dd(0, 1));
                }
              double div = 0;
              for (unsigned int c = 0; c < dim; ++c)
                div += x.u[c][id + grid.stride[c]] - x.u[c][id];
              divergence.push_back(div / h - source[id] - scene_source[id]);
            }
    }

    template <int dim>
    void
    NavierStokes<dim>::write_hdf5(const unsigned int number) const
    {
      std::ostringstream base;
      base << "fluid-" << std::setw(5) << std::setfill('0') << number << ".h5";
      std::vector<double> uc, pc, wc, dc;
      cell_fields(uc, pc, wc, dc);
      dealii::HDF5::File   file(prm.output_directory + "/" + base.str(),
                              dealii::HDF5::File::FileAccessMode::create,
                              comm);
      std::vector<hsize_t> dims, offset, count;
      for (int d = dim - 1; d >= 0; --d)
        {
          dims.push_back(grid.n[d]);
          offset.push_back(grid.begin[d]);
          count.push_back(grid.end[d] - grid.begin[d]);
        }
      auto write = [&](const char                *name,
                       const std::vector<double> &v,
                       const unsigned int         components) {
        std::vector<hsize_t> d = dims, o = offset, c = count;
        if (components > 1)
          {
            d.push_back(components);
            o.push_back(0);
            c.push_back(components);
          }
        auto set = file.create_dataset<double>(name, d);
        set.write_hyperslab(v, o, c);
      };
      write("u", uc, 3);
      write("p", pc, 1);
      write("vorticity", wc, 3);
      write("divergence", dc, 1);
    }

    template <int dim>
    void
    NavierStokes<dim>::write_vtu(const unsigned int number) const
    {
      const int rank = grid.rank;
      int       n_ranks;
      MPI_Comm_size(comm, &n_ranks);
      std::ostringstream base;
      base << "fluid-" << std::setw(5) << std::setfill('0') << number;
      Index3 b = grid.begin, e = grid.end;
      Index3 np{{1, 1, 1}};
      for (unsigned int d = 0; d < 3; ++d)
        np[d] = (d < dim) ? e[d] - b[d] + 1 : 1;
      const std::size_t n_points = std::size_t(np[0]) * np[1] * np[2];
      std::size_t       n_cells  = 1;
      for (unsigned int d = 0; d < dim; ++d)
        n_cells *= e[d] - b[d];
      std::ostringstream out;
      out << std::setprecision(9);
      out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" "
             "version=\"0.1\">\n<UnstructuredGrid>\n"
          << "<Piece NumberOfPoints=\"" << n_points << "\" NumberOfCells=\""
          << n_cells << "\">\n"
          << "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" "
             "format=\"ascii\">\n";
      for (int k = 0; k < np[2]; ++k)
        for (int j = 0; j < np[1]; ++j)
          for (int i = 0; i < np[0]; ++i)
            out << prm.lower[0] + (b[0] + i) * h << ' '
                << prm.lower[1] + (b[1] + j) * h << ' '
                << (dim == 3 ? prm.lower[2] + (b[2] + k) * h : 0.0) << '\n';
      out << "</DataArray></Points>\n<Cells><DataArray type=\"Int64\" "
             "Name=\"connectivity\" format=\"ascii\">\n";
      auto pid = [&](int i, int j, int k) {
        return std::size_t(i) + std::size_t(j) * np[0] +
               std::size_t(k) * np[0] * np[1];
      };
      for (int k = 0; k < (dim == 3 ? e[2] - b[2] : 1); ++k)
        for (int j = 0; j < e[1] - b[1]; ++j)
          for (int i = 0; i < e[0] - b[0]; ++i)
            {
              out << pid(i, j, k) << ' ' << pid(i + 1, j, k) << ' '
                  << pid(i + 1, j + 1, k) << ' ' << pid(i, j + 1, k);
              if (dim == 3)
                out << ' ' << pid(i, j, k + 1) << ' ' << pid(i + 1, j, k + 1)
                    << ' ' << pid(i + 1, j + 1, k + 1) << ' '
                    << pid(i, j + 1, k + 1);
              out << '\n';
            }
      out << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" "
             "format=\"ascii\">\n";
      for (std::size_t c = 1; c <= n_cells; ++c)
        out << c * (dim == 3 ? 8 : 4) << '\n';
      out << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" "
             "format=\"ascii\">\n";
      for (std::size_t c = 0; c < n_cells; ++c)
        out << (dim == 3 ? 12 : 9) << '\n';
      out << "</DataArray></Cells>\n<CellData Scalars=\"p\" Vectors=\"u\">\n";
      std::vector<double> uc, pc, wc, dc;
      cell_fields(uc, pc, wc, dc);
      auto array = [&](const char                *name,
                       const std::vector<double> &v,
                       const unsigned int         components) {
        out << "<DataArray type=\"Float64\" Name=\"" << name << "\""
            << (components > 1 ? " NumberOfComponents=\"3\"" : "")
            << " format=\"ascii\">\n";
        for (std::size_t m = 0; m < v.size(); ++m)
          out << v[m] << ((m + 1) % components == 0 ? '\n' : ' ');
        out << "</DataArray>\n";
      };
      array("u", uc, 3);
      array("p", pc, 1);
      array("vorticity", wc, 3);
      array("divergence", dc, 1);
      out << "</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
      write_file_atomically(prm.output_directory + "/" + base.str() + "." +
                              std::to_string(rank) + ".vtu",
                            out.str());
      if (rank == 0)
        {
          std::ostringstream p;
          p << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" "
               "version=\"0.1\">\n"
            << "<PUnstructuredGrid GhostLevel=\"0\">\n<PPoints><PDataArray "
               "type=\"Float64\" NumberOfComponents=\"3\"/></PPoints>\n"
            << "<PCellData Scalars=\"p\" Vectors=\"u\">\n<PDataArray "
               "type=\"Float64\" Name=\"u\" NumberOfComponents=\"3\"/>\n"
            << "<PDataArray type=\"Float64\" Name=\"p\"/>\n<PDataArray "
               "type=\"Float64\" Name=\"vorticity\" "
               "NumberOfComponents=\"3\"/>\n"
            << "<PDataArray type=\"Float64\" "
               "Name=\"divergence\"/>\n</PCellData>\n";
          for (int r = 0; r < n_ranks; ++r)
            p << "<Piece Source=\"" << base.str() << "." << r << ".vtu\"/>\n";
          p << "</PUnstructuredGrid>\n</VTKFile>\n";
          write_file_atomically(prm.output_directory + "/" + base.str() +
                                  ".pvtu",
                                p.str());
        }
    }

    template <int dim>
    void
    NavierStokes<dim>::write_profiles()
    {
      // u along the vertical centre line, v along the horizontal one (cavity)
      const int nx = grid.n[0], ny = grid.n[1];
      require(nx % 2 == 0 && ny % 2 == 0,
              "Fluid/Output/Centreline profiles needs even cell counts");
      std::vector<double> u_line(ny, 0.0), v_line(nx, 0.0);
      const int           kz = dim == 3 ? grid.n[2] / 2 : 0;
      const bool k_mine = dim == 2 || (kz >= grid.begin[2] && kz < grid.end[2]);
      if (k_mine && nx / 2 >= grid.begin[0] && nx / 2 < grid.end[0])
        for (int j = grid.begin[1]; j < grid.end[1]; ++j)
          u_line[j] = x.u[0][grid.index(nx / 2, j, kz)];
      if (k_mine && ny / 2 >= grid.begin[1] && ny / 2 < grid.end[1])
        for (int i = grid.begin[0]; i < grid.end[0]; ++i)
          v_line[i] = x.u[1][grid.index(i, ny / 2, kz)];
      MPI_Allreduce(MPI_IN_PLACE, u_line.data(), ny, MPI_DOUBLE, MPI_SUM, comm);
      MPI_Allreduce(MPI_IN_PLACE, v_line.data(), nx, MPI_DOUBLE, MPI_SUM, comm);
      collective_output(comm, grid.rank == 0, prm.output_directory, [&]() {
        std::ostringstream out;
        out << std::setprecision(12) << "line,coordinate,value\n";
        for (int j = 0; j < ny; ++j)
          out << "u_vertical," << prm.lower[1] + (j + 0.5) * h << ","
              << u_line[j] << "\n";
        for (int i = 0; i < nx; ++i)
          out << "v_horizontal," << prm.lower[0] + (i + 0.5) * h << ","
              << v_line[i] << "\n";
        write_file_atomically(prm.output_directory + "/centrelines.csv",
                              out.str());
      });
      if (prm.reference_profiles.empty())
        return;
      // compare with the reference at its points: linear interpolation
      // between cell centres and the wall values at the ends
      auto wall_value = [&](const unsigned int side,
                            const unsigned int c,
                            const double       coordinate) {
        if (!wall_functions[side])
          return 0.0;
        dealii::Point<dim> pt;
        for (unsigned int d = 0; d < dim; ++d)
          pt[d] = 0.5 * (prm.lower[d] + prm.upper[d]);
        pt[side / 2] = (side % 2) ? prm.upper[side / 2] : prm.lower[side / 2];
        (void)coordinate;
        wall_functions[side]->set_time(t);
        return wall_functions[side]->value(pt, c);
      };
      auto interpolate = [&](const std::vector<double> &line,
                             const unsigned int         d,
                             const unsigned int         c,
                             const double               coordinate) {
        std::vector<double> xs{prm.lower[d]},
          vs{wall_value(2 * d, c, coordinate)};
        for (unsigned int m = 0; m < line.size(); ++m)
          {
            xs.push_back(prm.lower[d] + (m + 0.5) * h);
            vs.push_back(line[m]);
          }
        xs.push_back(prm.upper[d]);
        vs.push_back(wall_value(2 * d + 1, c, coordinate));
        const auto it = std::upper_bound(xs.begin(), xs.end(), coordinate);
        const std::size_t m =
          std::min<std::size_t>(std::max<std::ptrdiff_t>(it - xs.begin(), 1),
                                xs.size() - 1);
        const double w = (coordinate - xs[m - 1]) / (xs[m] - xs[m - 1]);
        return (1 - w) * vs[m - 1] + w * vs[m];
      };
      std::ifstream in(prm.reference_profiles);
      std::string   text, header;
      int           column = -1;
      double        err_u = 0, err_v = 0;
      unsigned int  n_points = 0;
      while (std::getline(in, text))
        {
          if (trim(text).empty() || trim(text)[0] == '#')
            continue;
          const auto fields = dealii::Utilities::split_string_list(text, ',');
          if (column < 0)
            {
              for (unsigned int f = 0; f < fields.size(); ++f)
                if (trim(fields[f]) == prm.reference_column)
                  column = int(f);
              require(column >= 2,
                      "Fluid/Output/Reference column: no column <" +
                        prm.reference_column + "> in <" +
                        prm.reference_profiles + ">");
              continue;
            }
          require(int(fields.size()) > column,
                  "Fluid/Output/Reference profiles: short line <" + text + ">");
          const double coordinate = std::stod(fields[1]),
                       value      = std::stod(fields[column]);
          if (trim(fields[0]) == "u_vertical")
            err_u =
              std::max(err_u,
                       std::abs(interpolate(u_line, 1, 0, coordinate) - value));
          else if (trim(fields[0]) == "v_horizontal")
            err_v =
              std::max(err_v,
                       std::abs(interpolate(v_line, 0, 1, coordinate) - value));
          ++n_points;
        }
      require(n_points > 0,
              "Fluid/Output/Reference profiles: no data in <" +
                prm.reference_profiles + ">");
      profile_errors = {{err_u, err_v}};
      log << "Fluid: centreline profiles against " << prm.reference_profiles
          << " (" << prm.reference_column << "): max |u - ref| = " << err_u
          << ", max |v - ref| = " << err_v << "\n";
    }

    template <int dim>
    double
    NavierStokes<dim>::kinetic_energy() const
    {
      double s = 0;
      for (unsigned int c = 0; c < dim; ++c)
        s += grid.local_dot(int(c), x.u[c].data(), x.u[c].data());
      MPI_Allreduce(MPI_IN_PLACE, &s, 1, MPI_DOUBLE, MPI_SUM, comm);
      return 0.5 * prm.density * s * std::pow(h, dim);
    }

    template <int dim>
    void
    NavierStokes<dim>::output(const bool force_vtu)
    {
      const bool root = writer;
      if (write_files && prm.write_vtu &&
          (force_vtu ||
           (prm.vtu_interval > 0 && n_steps % prm.vtu_interval == 0)))
        {
          if (prm.hdf5_output)
            write_hdf5(vtu_count);
          else
            collective_output(comm, true, prm.output_directory, [&]() {
              write_vtu(vtu_count);
            });
          collective_output(comm, root, prm.output_directory, [&]() {
            std::ostringstream name;
            name << "fluid-" << std::setw(5) << std::setfill('0') << vtu_count
                 << (prm.hdf5_output ? ".h5" : ".pvtu");
            pvd_entries.emplace_back(t, name.str());
            if (prm.hdf5_output)
              {
                // XDMF time series of the HDF5 files (C order: z y x)
                std::ostringstream cells, points, origin, spacing, xdmf;
                for (int d = dim - 1; d >= 0; --d)
                  {
                    cells << (d == dim - 1 ? "" : " ") << grid.n[d];
                    points << (d == dim - 1 ? "" : " ") << grid.n[d] + 1;
                    origin << (d == dim - 1 ? "" : " ") << std::setprecision(17)
                           << prm.lower[d];
                    spacing << (d == dim - 1 ? "" : " ")
                            << std::setprecision(17) << h;
                  }
                xdmf << "<?xml version=\"1.0\" ?>\n<Xdmf "
                        "Version=\"2.0\">\n<Domain>\n"
                     << "<Grid Name=\"fluid\" GridType=\"Collection\" "
                        "CollectionType=\"Temporal\">\n";
                for (const auto &entry : pvd_entries)
                  {
                    xdmf << "<Grid Name=\"step\" GridType=\"Uniform\">\n<Time "
                            "Value=\""
                         << std::setprecision(12) << entry.first
                         << "\"/>\n<Topology TopologyType=\"" << dim
                         << "DCoRectMesh\" Dimensions=\"" << points.str()
                         << "\"/>\n<Geometry GeometryType=\""
                         << (dim == 3 ? "ORIGIN_DXDYDZ" : "ORIGIN_DXDY")
                         << "\">\n<DataItem Dimensions=\"" << dim
                         << "\" Format=\"XML\">" << origin.str()
                         << "</DataItem>\n<DataItem Dimensions=\"" << dim
                         << "\" Format=\"XML\">" << spacing.str()
                         << "</DataItem>\n</Geometry>\n";
                    for (const char *field :
                         {"u", "p", "vorticity", "divergence"})
                      {
                        const bool vector = field[0] == 'u' || field[0] == 'v';
                        xdmf << "<Attribute Name=\"" << field
                             << "\" AttributeType=\""
                             << (vector ? "Vector" : "Scalar")
                             << "\" Center=\"Cell\">\n<DataItem Dimensions=\""
                             << cells.str() << (vector ? " 3" : "")
                             << "\" NumberType=\"Float\" Precision=\"8\" "
                                "Format=\"HDF\">"
                             << entry.second << ":/" << field
                             << "</DataItem>\n</Attribute>\n";
                      }
                    xdmf << "</Grid>\n";
                  }
                xdmf << "</Grid>\n</Domain>\n</Xdmf>\n";
                write_file_atomically(prm.output_directory + "/fluid.xdmf",
                                      xdmf.str());
              }
            std::ostringstream pvd;
            pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" "
                   "version=\"0.1\">\n<Collection>\n";
            for (const auto &entry : pvd_entries)
              pvd << "<DataSet timestep=\"" << std::setprecision(12)
                  << entry.first << "\" file=\"" << entry.second << "\"/>\n";
            pvd << "</Collection>\n</VTKFile>\n";
            if (!prm.hdf5_output)
              write_file_atomically(prm.output_directory + "/fluid.pvd",
                                    pvd.str());
          });
          ++vtu_count;
        }
    }

    template <int dim>
    void
    NavierStokes<dim>::start_run(const bool write_files_)
    {
      write_files      = write_files_;
      int rank_in_comm = 0;
      MPI_Comm_rank(comm, &rank_in_comm);
      writer = rank_in_comm == 0 && write_files;
      progress =
        prm.progress_line && rank_in_comm == 0 && isatty(STDOUT_FILENO);
      progress_t0                   = t;
      const bool               root = writer;
      std::vector<std::string> columns{"step",
                                       "t",
                                       "dt",
                                       "krylov_its",
                                       "cfl",
                                       "kinetic_energy",
                                       "relative_divergence"};
      for (unsigned int q = 0; q < prm.probes.size(); ++q)
        for (const char *v : {"p", "u", "v", "w"})
          if (std::string(v) != "w" || dim == 3)
            columns.push_back(prm.probe_names[q] + "_" + v);
      for (const auto &r : prm.flux_regions)
        columns.push_back("flux_" + r);
      meters.clear();
      for (const auto &spec : prm.flow_meters)
        {
          meters.emplace_back(spec, h, dim);
          columns.push_back("meter_" + spec.name + "_Q");
          columns.push_back("meter_" + spec.name + "_volume");
        }
      {
        const auto Q = meter_flows();
        for (std::size_t m = 0; m < meters.size(); ++m)
          meters[m].sample(t, Q[m]);
      }
      for (const auto &src : source_models)
        for (const char *v : {"_Q_mL_per_s", "_p_sampled_mmHg"})
          columns.push_back(src.name() + v);
      for (unsigned int w = 0; w < windkessels.size(); ++w)
        {
          for (const char *v : {"_Q_mL_per_s", "_p_wk_mmHg", "_p_mmHg"})
            columns.push_back(windkessels[w].region() + v);
          // the region's pressure at the start: p0 + R_c Q with the initial
          // outflow
          windkessel_flow[w] = flux(windkessels[w].region());
          set_region_pressure(windkessel_region[w],
                              windkessels[w].boundary_pressure(
                                windkessel_flow[w]));
        }
      if (root)
        series = CsvSeries(prm.output_directory + "/fluid_series.csv", columns);

      // refuse a time step above the stability limit before any work
      double u0max = max_velocity();
      for (unsigned int c = 0; c < dim; ++c)
        for (const auto &plane : bv_new[c])
          for (const double v : plane)
            u0max = std::max(u0max, std::abs(v));
      MPI_Allreduce(MPI_IN_PLACE, &u0max, 1, MPI_DOUBLE, MPI_MAX, comm);
      u0max = std::max(u0max, 1e-300);
      if (!prm.cfl_control)
        {
          const double cfl0 = u0max * prm.time_step / h;
          if (cfl0 > prm.max_cfl)
            {
              std::ostringstream s;
              s << "Fluid/Time/Time step = " << prm.time_step << " gives CFL "
                << cfl0 << " with the initial and boundary velocity (max |u| = "
                << u0max
                << "), above the stability limit Maximum CFL = " << prm.max_cfl
                << " of the explicit convection: the time step must be <= "
                << prm.max_cfl * h / u0max;
              throw InputError(s.str());
            }
        }
      output(true);
      // the end-time tolerance: a remainder below 1e-3 dt joins the last step
      // (the time summed over 1e5 steps falls short by ~1e-11 s, and a step
      // of that length would give a meaningless force row)
      eps  = 1e-3 * prm.time_step;
      umax = max_velocity(); // of the current state; updated after each step
    }

    template <int dim>
    bool
    NavierStokes<dim>::finished() const
    {
      return !(t < prm.end_time - eps &&
               (prm.max_steps == 0 || n_steps < prm.max_steps));
    }

    template <int dim>
    double
    NavierStokes<dim>::next_time_step()
    {
      const bool root = writer;
      double     dt_n = prm.time_step;
      if (prm.cfl_control && umax > 0)
        dt_n = std::min(dt_n, prm.cfl * h / umax);
      if (prm.cfl_control && dt_n < prm.min_time_step)
        {
          std::ostringstream msg;
          msg << "Fluid: at t = " << t << " (step " << n_steps
              << ") max |u| = " << umax << " needs dt = " << dt_n << " for CFL "
              << prm.cfl
              << ", below Fluid/Time/Minimum time step = " << prm.min_time_step
              << ": the flow is diverging (the series so far is in "
              << prm.output_directory << "/fluid_series.csv)";
          if (root)
            series.flush();
          throw InputError(msg.str());
        }
      if (t + dt_n > prm.end_time - eps)
        dt_n = prm.end_time - t;
      return dt_n;
    }

    template <int dim>
    void
    NavierStokes<dim>::advance(const double dt_n)
    {
      advance_state(dt_n);
      record_step();
    }

    template <int dim>
    void
    NavierStokes<dim>::advance_state(const double dt_n)
    {
      const bool   root = writer;
      const double cfl  = umax * dt_n / h;
      max_cfl_seen      = std::max(max_cfl_seen, cfl);
      if (cfl > prm.max_cfl)
        {
          std::ostringstream s;
          s << "Fluid: at t = " << t << " (step " << n_steps
            << ") max |u| = " << umax << " gives CFL " << cfl
            << " above the stability limit Maximum CFL = " << prm.max_cfl
            << " of the explicit convection; the run stops (the series so far "
               "is in "
            << prm.output_directory
            << "/fluid_series.csv). Use Time step <= " << prm.max_cfl * h / umax
            << " or Time step control = cfl";
          if (prm.windkessel_coupling == "explicit" && !windkessels.empty())
            s << " (with Windkessel coupling = explicit, flows that oscillate "
                 "from step to step between the "
                 "Windkessel outlets point to the coupling's lag: set "
                 "Fluid/Boundary/Windkessel coupling = "
                 "implicit)";
          if (root)
            series.flush();
          throw InputError(s.str());
        }
      double t0 = seconds();
      update_pressure_sources(dt_n);
      times.circulation += seconds() - t0;
      last_its = step(dt_n);
      last_dt  = dt_n;
      last_cfl = cfl;
      t0       = seconds();
      if (prm.windkessel_coupling == "implicit" && !windkessels.empty())
        correct_windkessel_pressures(dt_n);
      update_windkessels(dt_n);
      times.circulation += seconds() - t0;
      // mass balance: net outflow through the sides against the sources
      {
        double net = 0, gross = 0;
        for (unsigned int side = 0; side < 2 * dim; ++side)
          if (!prm.periodic[side / 2])
            {
              const double f = flux(side_name(side));
              net += f;
              gross += std::abs(f);
            }
        double q_total = 0;
        Index3 b, e;
        grid.owned_range(-1, b, e);
        for (int k = b[2]; k < e[2]; ++k)
          for (int j = b[1]; j < e[1]; ++j)
            for (int i = b[0]; i < e[0]; ++i)
              {
                const std::size_t id = grid.index(i, j, k);
                q_total += source[id] + scene_source[id];
              }
        MPI_Allreduce(MPI_IN_PLACE, &q_total, 1, MPI_DOUBLE, MPI_SUM, comm);
        q_total *= std::pow(h, dim);
        max_net_flux   = std::max(max_net_flux, std::abs(net - q_total));
        max_gross_flux = std::max(max_gross_flux, gross + std::abs(q_total));
      }
      umax               = max_velocity();
      const double div   = relative_divergence(umax);
      max_rel_divergence = std::max(max_rel_divergence, div);
      if (!std::isfinite(div) || !std::isfinite(umax))
        {
          if (root)
            series.flush();
          std::ostringstream msg;
          msg << "Fluid: the solution is not finite at t = " << t
              << "; reduce Fluid/Time/Time step (the series so far is kept)";
          throw InputError(msg.str());
        }
      last_div = div;
    }

    template <int dim>
    void
    NavierStokes<dim>::record_step()
    {
      const bool root = writer;
      if (n_steps % prm.series_interval == 0 || t >= prm.end_time - eps)
        {
          std::vector<double> row{double(n_steps),
                                  t,
                                  last_dt,
                                  double(last_its),
                                  last_cfl,
                                  kinetic_energy(),
                                  last_div};
          for (const auto &q : prm.probes)
            {
              const auto v = probe(q);
              for (unsigned int c = 0; c <= dim; ++c)
                row.push_back(v[c]);
            }
          for (const auto &r : prm.flux_regions)
            row.push_back(flux(r));
          const double t0 = seconds();
          const auto   Q  = meter_flows();
          times.circulation += seconds() - t0;
          for (std::size_t m = 0; m < meters.size(); ++m)
            {
              meters[m].sample(t, Q[m]);
              row.push_back(meters[m].flow());
              row.push_back(meters[m].volume());
            }
          for (unsigned int src = 0; src < source_models.size(); ++src)
            {
              row.push_back(source_models[src].flow() / units::mL);
              row.push_back(source_pressure[src] / units::mmHg);
            }
          for (unsigned int w = 0; w < windkessels.size(); ++w)
            {
              row.push_back(windkessel_flow[w] / units::mL);
              row.push_back(windkessels[w].pressure() / units::mmHg);
              row.push_back(
                windkessels[w].boundary_pressure(windkessel_flow[w]) /
                units::mmHg);
            }
          if (root)
            series.add_row(row);
          if (write_files && n_steps % (50 * prm.series_interval) == 0)
            collective_output(comm, root, prm.output_directory, [&]() {
              series.flush();
            });
        }
      if (prm.vtu_interval > 0)
        output(false);
      if (progress)
        show_progress(false);
    }

    template <int dim>
    void
    NavierStokes<dim>::show_progress(const bool done)
    {
      const double now = std::chrono::duration<double>(
                           std::chrono::steady_clock::now().time_since_epoch())
                           .count();
      if (progress_start == 0)
        progress_start = progress_last = now;
      if (!done && now - progress_last < 0.5)
        return;
      progress_last = now;
      std::ostringstream line;
      if (!done)
        {
          const double elapsed = std::max(now - progress_start, 1e-9);
          const double rate =
            (t - progress_t0) / elapsed; // simulated seconds per wall second
          line << "step " << n_steps << "  t = " << std::setprecision(6) << t
               << " s  " << std::setprecision(3) << n_steps / elapsed
               << " steps/s";
          if (rate > 0)
            line << "  ETA " << std::setprecision(3)
                 << (prm.end_time - t) / rate << " s";
        }
      // the line in place: carriage return, the text, blanks over a longer old
      // one
      std::string       text  = line.str();
      const std::size_t width = text.size();
      if (text.size() < progress_width)
        text.append(progress_width - text.size(), ' ');
      progress_width = width;
      std::cout << '\r' << text << (done ? "\r" : "") << std::flush;
    }

    template <int dim>
    void
    NavierStokes<dim>::update_pressure_sources(const double dt)
    {
      for (unsigned int s = 0; s < source_models.size(); ++s)
        {
          // the weighted mean of p^{n-1/2} over the ball
          double p_mean = 0;
          for (const auto &c : source_cells[s])
            p_mean += c.second * x.p[c.first];
          p_mean = dealii::Utilities::MPI::sum(p_mean * std::pow(h, dim), comm);
          source_pressure[s] = p_mean;
          source_models[s].advance(dt, p_mean);
        }
    }

    template <int dim>
    void
    NavierStokes<dim>::add_pressure_sources(std::vector<double> &q) const
    {
      for (unsigned int s = 0; s < source_models.size(); ++s)
        for (const auto &c : source_cells[s])
          q[c.first] += source_models[s].flow() * c.second;
    }

    template <int dim>
    void
    NavierStokes<dim>::compute_windkessel_responses()
    {
      const double t0 = seconds();
      // the boundary data of a response: no velocity, a unit pressure on one
      // region
      const std::array<Planes, 3> saved_velocity        = bv_new;
      const Planes                saved_pressure        = p_planes;
      const std::vector<double>   saved_region_pressure = region_pressure;
      const std::vector<bool>     saved_overridden      = region_overridden;
      for (auto &component : bv_new)
        for (auto &plane : component)
          std::fill(plane.begin(), plane.end(), 0.0);
      std::fill(region_overridden.begin(), region_overridden.end(), true);
      StokesVector zero;
      allocate(zero);
      const unsigned int n = windkessels.size();
      windkessel_response.assign(n, StokesVector());
      windkessel_outflow.assign(n, std::vector<double>(n, 0.0));
      for (unsigned int w = 0; w < n; ++w)
        {
          std::fill(region_pressure.begin(), region_pressure.end(), 0.0);
          region_pressure[windkessel_region[w]] = 1.0;
          pressure_planes(t, p_planes);
          StokesVector &r = windkessel_response[w];
          allocate(r);
          double residual = 0;
          solve(zero, r, residual);
          fill_velocity_ghosts(r.u, &bv_new);
          fill_pressure_ghosts(r.p, &p_planes);
          for (unsigned int v = 0; v < n; ++v)
            windkessel_outflow[v][w] = flux_of(r.u, windkessels[v].region());
        }
      bv_new                 = saved_velocity;
      p_planes               = saved_pressure;
      region_pressure        = saved_region_pressure;
      region_overridden      = saved_overridden;
      windkessel_response_dt = dt;
      times.windkessel_responses += seconds() - t0;
    }

    template <int dim>
    void
    NavierStokes<dim>::correct_windkessel_pressures(const double dt)
    {
      if (windkessel_response_dt != dt)
        compute_windkessel_responses();
      // region pressure p_v = c_v + s_v Q_v with Q = Q* + K (p - p*):
      // (I - S K) (p - p*) = c + S Q* - p*
      const unsigned int               n = windkessels.size();
      std::vector<std::vector<double>> A(n, std::vector<double>(n + 1, 0.0));
      for (unsigned int v = 0; v < n; ++v)
        {
          Windkessel at_zero = windkessels[v];
          at_zero.advance(dt, windkessel_flow[v], 0.0);
          const double slope = windkessels[v].boundary_pressure_slope(dt);
          for (unsigned int w = 0; w < n; ++w)
            A[v][w] = (v == w ? 1.0 : 0.0) - slope * windkessel_outflow[v][w];
          A[v][n] = at_zero.boundary_pressure(0.0) +
                    slope * flux(windkessels[v].region()) -
                    region_pressure[windkessel_region[v]];
        }
      // Gaussian elimination with partial pivoting (a handful of unknowns)
      for (unsigned int k = 0; k < n; ++k)
        {
          unsigned int pivot = k;
          for (unsigned int i = k + 1; i < n; ++i)
            if (std::abs(A[i][k]) > std::abs(A[pivot][k]))
              pivot = i;
          std::swap(A[k], A[pivot]);
          for (unsigned int i = k + 1; i < n; ++i)
            {
              const double f = A[i][k] / A[k][k];
              for (unsigned int j = k; j <= n; ++j)
                A[i][j] -= f * A[k][j];
            }
        }
      std::vector<double> dp(n);
      for (int k = int(n) - 1; k >= 0; --k)
        {
          double sum = A[k][n];
          for (unsigned int j = k + 1; j < n; ++j)
            sum -= A[k][j] * dp[j];
          dp[k] = sum / A[k][k];
        }
      for (unsigned int w = 0; w < n; ++w)
        {
          const StokesVector &r = windkessel_response[w];
          for (unsigned int c = 0; c < dim; ++c)
            for (std::size_t m = 0; m < grid.size; ++m)
              x.u[c][m] += dp[w] * r.u[c][m];
          for (std::size_t m = 0; m < grid.size; ++m)
            x.p[m] += dp[w] * r.p[m];
        }
    }

    template <int dim>
    void
    NavierStokes<dim>::update_windkessels(const double dt)
    {
      for (unsigned int w = 0; w < windkessels.size(); ++w)
        {
          const double Q = flux(windkessels[w].region());
          windkessels[w].advance(dt, windkessel_flow[w], Q);
          windkessel_flow[w] = Q;
          set_region_pressure(windkessel_region[w],
                              windkessels[w].boundary_pressure(Q));
        }
    }

    template <int dim>
    void
    NavierStokes<dim>::finish_run()
    {
      const bool root = writer;
      if (progress)
        show_progress(true);
      if (write_files)
        collective_output(comm, root, prm.output_directory, [&]() {
          series.flush();
        });
      if (prm.vtu_interval == 0 || n_steps % prm.vtu_interval != 0)
        output(true);
      if (prm.centreline_profiles && write_files)
        write_profiles();
      log << "Fluid: " << n_steps << " steps to t = " << t
          << ", FGMRES iterations " << krylov_total << " (max " << krylov_max
          << " per step), max relative divergence " << max_rel_divergence
          << "\n";
    }

    template <int dim>
    void
    NavierStokes<dim>::run(const bool write_files_)
    {
      start_run(write_files_);
      while (!finished())
        advance(next_time_step());
      finish_run();
    }

    template <int dim>
    void
    NavierStokes<dim>::fill_summary(Summary &summary) const
    {
      if (!poisson)
        return; // setup() did not get that far
      std::size_t cells = 1;
      for (unsigned int d = 0; d < dim; ++d)
        cells *= prm.cells[d];
      summary.set("fluid_cells", double(cells));
      summary.set("fluid_steps", double(n_steps));
      summary.set("fluid_time_s", t);
      summary.set("krylov_iterations_mean",
                  solves ? double(krylov_total) / solves : 0.0);
      summary.set("krylov_iterations_max", double(krylov_max));
      summary.set("max_relative_divergence", max_rel_divergence);
      summary.set("max_cfl", max_cfl_seen);
      // largest net outflow (minus sources) over the run, relative to the
      // largest gross boundary flux
      summary.set("max_mass_imbalance",
                  max_gross_flux > 0 ? max_net_flux / max_gross_flux : 0.0);
      summary.set("multigrid_levels", double(poisson->n_levels()));
      if (profile_errors[0] >= 0)
        {
          summary.set("profile_u_max_error", profile_errors[0]);
          summary.set("profile_v_max_error", profile_errors[1]);
        }
      double u_l2, u_linf, p_l2, p_linf, u_l1, p_l1;
      errors(u_l2, u_linf, p_l2, p_linf, &u_l1, &p_l1);
      if (!trim(prm.exact_velocity).empty())
        {
          summary.set("velocity_error_l1", u_l1);
          summary.set("velocity_error_l2", u_l2);
          summary.set("velocity_error_linf", u_linf);
        }
      if (!trim(prm.exact_pressure).empty())
        {
          summary.set("pressure_error_l1", p_l1);
          summary.set("pressure_error_l2", p_l2);
          summary.set("pressure_error_linf", p_linf);
        }
      double ke = 0;
      for (unsigned int c = 0; c < dim; ++c)
        ke += grid.local_dot(int(c), x.u[c].data(), x.u[c].data());
      MPI_Allreduce(MPI_IN_PLACE, &ke, 1, MPI_DOUBLE, MPI_SUM, comm);
      summary.set("kinetic_energy_J",
                  0.5 * prm.density * ke * std::pow(h, dim));
      for (unsigned int q = 0; q < prm.probes.size(); ++q)
        {
          const auto v = probe(prm.probes[q]);
          summary.set(prm.probe_names[q] + "_p", v[0]);
          for (unsigned int c = 0; c < dim; ++c)
            summary.set(prm.probe_names[q] + "_" + std::string(1, "uvw"[c]),
                        v[c + 1]);
        }
      for (const auto &r : prm.flux_regions)
        summary.set("flux_" + r, flux(r));
      // the fields' fingerprint: a resumed run must end with the same
      summary.set("fluid_state_checksum", state_checksum());
      // the flow and volume at the last series row
      for (const auto &m : meters)
        {
          summary.set("meter_" + m.name() + "_Q", m.flow());
          summary.set("meter_" + m.name() + "_volume", m.volume());
        }
      // time split (max over ranks)
      double tm[7] = {times.step,
                      times.convection,
                      times.helmholtz,
                      times.poisson,
                      times.exchange,
                      times.operator_apply,
                      times.krylov};
      tm[4]        = Layout::exchange_seconds;
      MPI_Allreduce(MPI_IN_PLACE, tm, 7, MPI_DOUBLE, MPI_MAX, comm);
      summary.set("fluid_step_seconds", n_steps ? tm[0] / n_steps : 0.0);
      double steady = steady_seconds;
      MPI_Allreduce(MPI_IN_PLACE, &steady, 1, MPI_DOUBLE, MPI_MAX, comm);
      // without the first two steps (two cycles in step 1, first touch of
      // memory)
      summary.set("fluid_steady_step_seconds",
                  n_steps > 2 ? steady / (n_steps - 2) : 0.0);
      summary.set("helmholtz_vcycles", double(helmholtz[0]->vcycles()));
      summary.set("poisson_vcycles", double(poisson->vcycles()));
      summary.set("fluid_convection_seconds", tm[1]);
      summary.set("fluid_helmholtz_seconds", tm[2]);
      summary.set("fluid_poisson_seconds", tm[3]);
      summary.set("fluid_exchange_seconds", tm[4]);
      summary.set("fluid_operator_seconds", tm[5]);
      summary.set("fluid_steps_seconds", tm[0]);
      summary.set("fluid_krylov_seconds", tm[6]);
      // Windkessels, pressure sources and flow meters (outside
      // fluid_steps_seconds) (the implicit Windkessels' response solves, once
      // per time step size, apart)
      double circulation[2] = {times.circulation - times.windkessel_responses,
                               times.windkessel_responses};
      MPI_Allreduce(MPI_IN_PLACE, circulation, 2, MPI_DOUBLE, MPI_MAX, comm);
      summary.set("fluid_circulation_seconds_per_step",
                  n_steps ? circulation[0] / n_steps : 0.0);
      if (prm.windkessel_coupling == "implicit" && !windkessels.empty())
        summary.set("fluid_windkessel_response_seconds", circulation[1]);
      // exchanges with messages to another rank per step (the synchronisation
      // points of the ghost exchange; 0 on one rank)
      unsigned long rounds = Layout::message_rounds;
      MPI_Allreduce(MPI_IN_PLACE, &rounds, 1, MPI_UNSIGNED_LONG, MPI_MAX, comm);
      summary.set("fluid_message_rounds_per_step",
                  n_steps ? double(rounds) / n_steps : 0.0);
      for (unsigned int src = 0; src < source_models.size(); ++src)
        {
          const std::string key = "source_" + source_models[src].name();
          summary.set(key + "_Q_mL_per_s_final",
                      source_models[src].flow() / units::mL);
          summary.set(key + "_p_sampled_mmHg_final",
                      source_pressure[src] / units::mmHg);
        }
      for (unsigned int w = 0; w < windkessels.size(); ++w)
        {
          const std::string key = "windkessel_" + windkessels[w].region();
          summary.set(key + "_Q_mL_per_s_final",
                      windkessel_flow[w] / units::mL);
          summary.set(key + "_p_wk_mmHg_final",
                      windkessels[w].pressure() / units::mmHg);
        }
    }

    template class NavierStokes<2>;
    template class NavierStokes<3>;
  } // namespace fluid
} // namespace ifed
