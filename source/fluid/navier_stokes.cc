#include <deal.II/base/point.h>

#include <ifed/base/exceptions.h>
#include <ifed/base/strings.h>
#include <ifed/base/units.h>
#include <ifed/fluid/navier_stokes.h>

#include <algorithm>
#include <cmath>

#include "navier_stokes_internal.h"

namespace ifed
{
  namespace fluid
  {
    using namespace internal;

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
      set_constants();

      Index3 n{{prm.cells[0], prm.cells[1], dim == 3 ? prm.cells[2] : 1}};
      grid = decompose(comm, dim, n, prm.periodic, prm.ghost);

      setup_multigrids();
      setup_boundary_functions();
      setup_pressure_sources();
      setup_windkessels();
      setup_force_and_source_functions();

      allocate_fields();
      set_initial_state();
      log_grid();
    }

    template <int dim>
    void
    NavierStokes<dim>::set_constants()
    {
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
    }

    template <int dim>
    void
    NavierStokes<dim>::setup_multigrids()
    {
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
    }

    template <int dim>
    void
    NavierStokes<dim>::setup_boundary_functions()
    {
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
    }

    template <int dim>
    void
    NavierStokes<dim>::setup_pressure_sources()
    {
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
    }

    template <int dim>
    void
    NavierStokes<dim>::setup_windkessels()
    {
      for (const auto &w : prm.windkessels)
        {
          windkessels.emplace_back(w.region, w.R_c, w.R_p, w.C, w.p0);
          for (unsigned int r = 0; r < prm.regions.size(); ++r)
            if (prm.regions[r].name == w.region)
              windkessel_region.push_back(r);
          windkessel_flow.push_back(0.0);
        }
    }

    template <int dim>
    void
    NavierStokes<dim>::setup_force_and_source_functions()
    {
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
    }

    template <int dim>
    void
    NavierStokes<dim>::allocate_fields()
    {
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
    }

    template <int dim>
    void
    NavierStokes<dim>::set_initial_state()
    {
      // initial velocity at the faces
      const auto u0 =
        make_function(prm.initial_velocity, dim, "Fluid/Initial velocity");
      for (unsigned int c = 0; c < dim; ++c)
        sample(*u0, int(c), c, x.u[c]);
      boundary_values(0.0, bv_new);
      bv_new_time = 0.0;
      fill_velocity_ghosts(x.u, &bv_new);
    }

    template <int dim>
    void
    NavierStokes<dim>::log_grid() const
    {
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
    NavierStokes<dim>::set_region_pressure(const unsigned int r,
                                           const double       value)
    {
      require(r < region_pressure.size(),
              "set_region_pressure: no such open region");
      region_pressure[r]   = value;
      region_overridden[r] = true;
    }

    template <int dim>
    void
    NavierStokes<dim>::fill_summary(Summary &summary) const
    {
      if (!poisson)
        return; // setup() did not get that far
      fill_run_summary(summary);
      fill_error_summary(summary);
      fill_field_summary(summary);
      fill_time_summary(summary);
      fill_circulation_summary(summary);
    }

    template <int dim>
    void
    NavierStokes<dim>::fill_run_summary(Summary &summary) const
    {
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
    }

    template <int dim>
    void
    NavierStokes<dim>::fill_error_summary(Summary &summary) const
    {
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
    }

    template <int dim>
    void
    NavierStokes<dim>::fill_field_summary(Summary &summary) const
    {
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
    }

    template <int dim>
    void
    NavierStokes<dim>::fill_time_summary(Summary &summary) const
    {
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
    }

    template <int dim>
    void
    NavierStokes<dim>::fill_circulation_summary(Summary &summary) const
    {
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
