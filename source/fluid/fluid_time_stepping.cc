#include <ifed/base/exceptions.h>
#include <ifed/base/units.h>
#include <ifed/fluid/navier_stokes.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "navier_stokes_internal.h"

namespace ifed
{
  namespace fluid
  {
    using namespace internal;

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
    unsigned int
    NavierStokes<dim>::step(const double dt_)
    {
      begin_step(dt_);
      const unsigned int its = solve_step();
      end_step(its);
      return its;
    }

    template <int dim>
    void
    NavierStokes<dim>::begin_step(const double dt_)
    {
      step_start = seconds();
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
      set_boundary_data(t_new);
      set_initial_guess();
      fill_velocity_ghosts(u_n, &bv_old);
      convection(u_n, n_now);

      const double alpha = prm.density / dt;
      sample_scene_forces(alpha);
      assemble_explicit_part(alpha);
    }

    // boundary data at t^n (from the previous step) and t^{n+1}
    template <int dim>
    void
    NavierStokes<dim>::set_boundary_data(const double t_new)
    {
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
    }

    template <int dim>
    void
    NavierStokes<dim>::set_initial_guess()
    {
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
    }

    template <int dim>
    void
    NavierStokes<dim>::sample_scene_forces(const double alpha)
    {
      // body force and source at t + dt/2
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
    }

    template <int dim>
    void
    NavierStokes<dim>::assemble_explicit_part(const double alpha)
    {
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
    }

    template <int dim>
    unsigned int
    NavierStokes<dim>::solve_step()
    {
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
      return its;
    }

    template <int dim>
    void
    NavierStokes<dim>::end_step(const unsigned int its)
    {
      const double t_new = t + dt;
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
      times.step += seconds() - step_start;
      if (n_steps > 2)
        steady_seconds += seconds() - step_start;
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

#define IFED_INSTANTIATE(dim)                                                  \
  template double       NavierStokes<dim>::max_velocity() const;               \
  template unsigned int NavierStokes<dim>::step(const double dt_);             \
  template void         NavierStokes<dim>::begin_step(const double dt_);       \
  template void NavierStokes<dim>::set_boundary_data(const double t_new);      \
  template void NavierStokes<dim>::set_initial_guess();                        \
  template void NavierStokes<dim>::sample_scene_forces(const double alpha);    \
  template void NavierStokes<dim>::assemble_explicit_part(const double alpha); \
  template unsigned int NavierStokes<dim>::solve_step();                       \
  template void         NavierStokes<dim>::end_step(const unsigned int its);   \
  template void         NavierStokes<dim>::start_run(const bool write_files_); \
  template bool         NavierStokes<dim>::finished() const;                   \
  template double       NavierStokes<dim>::next_time_step();                   \
  template void         NavierStokes<dim>::advance(const double dt_n);         \
  template void         NavierStokes<dim>::advance_state(const double dt_n);   \
  template void         NavierStokes<dim>::record_step();                      \
  template void         NavierStokes<dim>::show_progress(const bool done);     \
  template void         NavierStokes<dim>::finish_run();                       \
  template void         NavierStokes<dim>::run(const bool write_files_);

    IFED_INSTANTIATE(2)
    IFED_INSTANTIATE(3)
#undef IFED_INSTANTIATE
  } // namespace fluid
} // namespace ifed
