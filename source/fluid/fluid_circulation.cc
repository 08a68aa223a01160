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

#define IFED_INSTANTIATE(dim)                                                \
  template void NavierStokes<dim>::update_pressure_sources(const double dt); \
  template void NavierStokes<dim>::add_pressure_sources(                     \
    std::vector<double> &q) const;                                           \
  template void NavierStokes<dim>::compute_windkessel_responses();           \
  template void NavierStokes<dim>::correct_windkessel_pressures(             \
    const double dt);                                                        \
  template void NavierStokes<dim>::update_windkessels(const double dt);

    IFED_INSTANTIATE(2)
    IFED_INSTANTIATE(3)
#undef IFED_INSTANTIATE
  } // namespace fluid
} // namespace ifed
