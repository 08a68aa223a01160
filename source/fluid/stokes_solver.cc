#include <ifed/base/exceptions.h>
#include <ifed/fluid/navier_stokes.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "navier_stokes_internal.h"

namespace ifed
{
  namespace fluid
  {
    using namespace internal;

    template <int dim>
    unsigned int
    NavierStokes<dim>::solve(const StokesVector &rhs,
                             StokesVector       &sol,
                             double             &residual)
    {
      const double  t0 = seconds();
      StokesVector &r  = work;
      stokes_residual(rhs, sol, r);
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
              orthonormalize(j, H);
              rotate(j, H, cs, sn, g);
              residual = std::abs(g[j + 1]);
              if (!std::isfinite(residual))
                break;
              if (residual <= target)
                {
                  ++j;
                  break;
                }
            }
          add_krylov_correction(j, H, g, sol);
          if (!std::isfinite(residual) || residual <= target ||
              its >= prm.max_iterations)
            break;
          // restart: true residual
          stokes_residual(rhs, sol, r);
          beta     = std::sqrt(dot(r, r));
          residual = beta;
        }
      if (pressure_singular)
        poisson->remove_mean(grid, sol.p.data());
      times.krylov += seconds() - t0;
      check_krylov_result(residual, target, norm_F);
      return its;
    }

    // r = F - A x (inhomogeneous)
    template <int dim>
    void
    NavierStokes<dim>::stokes_residual(const StokesVector &rhs,
                                       StokesVector       &sol,
                                       StokesVector       &r)
    {
      apply_stokes(sol, r, false);
      for (unsigned int c = 0; c < dim; ++c)
        for (std::size_t m = 0; m < grid.size; ++m)
          r.u[c][m] = rhs.u[c][m] - r.u[c][m];
      for (std::size_t m = 0; m < grid.size; ++m)
        r.p[m] = rhs.p[m] - r.p[m];
      zero_fixed(r);
      if (pressure_singular)
        poisson->remove_mean(grid, r.p.data());
    }

    // V[j + 1] orthogonal to V[0..j] and normalised, H's column j
    template <int dim>
    void
    NavierStokes<dim>::orthonormalize(const unsigned int                j,
                                      std::vector<std::vector<double>> &H)
    {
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
    }

    // the Givens rotations of H's column j, applied to g as well
    template <int dim>
    void
    NavierStokes<dim>::rotate(const unsigned int                j,
                              std::vector<std::vector<double>> &H,
                              std::vector<double>              &cs,
                              std::vector<double>              &sn,
                              std::vector<double>              &g) const
    {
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
    }

    // y = H^{-1} g, x += Z y
    template <int dim>
    void
    NavierStokes<dim>::add_krylov_correction(
      const unsigned int                      j,
      const std::vector<std::vector<double>> &H,
      const std::vector<double>              &g,
      StokesVector                           &sol) const
    {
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
    }

    template <int dim>
    void
    NavierStokes<dim>::check_krylov_result(const double residual,
                                           const double target,
                                           const double norm_F) const
    {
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
    }

#define IFED_INSTANTIATE(dim)                                                   \
  template unsigned int NavierStokes<dim>::solve(const StokesVector &rhs,       \
                                                 StokesVector       &sol,       \
                                                 double             &residual);             \
  template void NavierStokes<dim>::stokes_residual(const StokesVector &rhs,     \
                                                   StokesVector       &sol,     \
                                                   StokesVector       &r);            \
  template void NavierStokes<dim>::orthonormalize(                              \
    const unsigned int j, std::vector<std::vector<double>> &H);                 \
  template void NavierStokes<dim>::rotate(const unsigned int                j,  \
                                          std::vector<std::vector<double>> &H,  \
                                          std::vector<double>              &cs, \
                                          std::vector<double>              &sn, \
                                          std::vector<double> &g) const;        \
  template void NavierStokes<dim>::add_krylov_correction(                       \
    const unsigned int                      j,                                  \
    const std::vector<std::vector<double>> &H,                                  \
    const std::vector<double>              &g,                                  \
    StokesVector                           &sol) const;                                                   \
  template void NavierStokes<dim>::check_krylov_result(const double residual,   \
                                                       const double target,     \
                                                       const double norm_F)     \
    const;

    IFED_INSTANTIATE(2)
    IFED_INSTANTIATE(3)
#undef IFED_INSTANTIATE
  } // namespace fluid
} // namespace ifed
