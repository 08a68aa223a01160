#include <ifed/base/binary_io.h>
#include <ifed/base/exceptions.h>
#include <ifed/fluid/navier_stokes.h>

#include "navier_stokes_internal.h"

namespace ifed
{
  namespace fluid
  {
    using namespace internal;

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

#define IFED_INSTANTIATE(dim)                                                  \
  template void        NavierStokes<dim>::save_state(std::ostream &out) const; \
  template void        NavierStokes<dim>::load_state(std::istream &in);        \
  template std::string NavierStokes<dim>::state_checksum() const;

    IFED_INSTANTIATE(2)
    IFED_INSTANTIATE(3)
#undef IFED_INSTANTIATE
  } // namespace fluid
} // namespace ifed
